//! Protocol P1 on pedestrian tracks (leave one scene out), the defaults with environment
//! overrides (`shared/overrides.rs`): one-step RMSE with online recognition and the 8 -> 12
//! forecast against constant velocity.
//!
//! `cargo run --release -p srnpb-core --example pedestrians -- pedestrians.csv [fold...]`
//! (the CSV unpacked: scene,frame,ped_id,x,y).

#[path = "shared/overrides.rs"]
mod overrides;

use std::collections::BTreeMap;

use rayon::prelude::*;
use srnpb_core::{Config, RecogniserOptions, Sequence, constant_velocity, extrapolate, train};

const FOLDS: [(&str, &[&str]); 3] = [
    ("eth", &["biwi_eth"]),
    ("hotel", &["biwi_hotel"]),
    ("univ", &["students001", "students003", "uni_examples"]),
];

/// Rows (frame, x, y) of each (scene, pedestrian).
type Rows = BTreeMap<(String, String), Vec<(f64, [f64; 2])>>;

fn tracks(path: &str) -> BTreeMap<String, Vec<Sequence>> {
    let text = std::fs::read_to_string(path).expect("pedestrians CSV");
    let mut by: Rows = BTreeMap::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let frame: f64 = f[1].parse().unwrap();
        by.entry((f[0].to_string(), f[2].to_string()))
            .or_default()
            .push((frame, [f[3].parse().unwrap(), f[4].parse().unwrap()]));
    }
    let mut out: BTreeMap<String, Vec<Sequence>> = BTreeMap::new();
    for ((scene, _), mut rows) in by {
        rows.sort_by(|a, b| a.0.total_cmp(&b.0));
        if rows.len() >= 20 {
            let xy: Vec<[f64; 2]> = rows.iter().map(|r| r.1).collect();
            out.entry(scene)
                .or_default()
                .push(Sequence::from_xy(&xy).unwrap());
        }
    }
    out
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let all = tracks(&args[1]);
    let only: Vec<&String> = args[2..].iter().collect();
    // P1 never classifies or generates whole tracks: no shape or course networks.
    let config = overrides::from_env(Config {
        shape_networks: 0,
        course_networks: 0,
        ..Config::default()
    });
    eprintln!("{config:?}");
    let fold_tracks = |scenes: &[&str]| -> Vec<Sequence> {
        scenes.iter().flat_map(|s| all[*s].clone()).collect()
    };
    let (mut ade_sum, mut fde_sum, mut cv_ade, mut cv_fde, mut windows) = (0.0, 0.0, 0.0, 0.0, 0);
    for (fold, scenes) in FOLDS {
        if !only.is_empty() && !only.iter().any(|o| *o == fold) {
            continue;
        }
        let mut test = fold_tracks(scenes);
        let data: Vec<(String, Sequence)> = FOLDS
            .iter()
            .filter(|(f, _)| *f != fold)
            .flat_map(|(_, s)| fold_tracks(s))
            .enumerate()
            .map(|(i, s)| (i.to_string(), s))
            .collect();
        if std::env::var("TEST_TRAIN").is_ok() {
            test = data.iter().map(|d| d.1.clone()).collect();
        }
        let t0 = std::time::Instant::now();
        let model = train(&data, &config).unwrap();
        let secs = t0.elapsed().as_secs_f64();
        let opts = RecogniserOptions::default();
        // (net sq x, net sq y, cv sq x, cv sq y, n, ade, fde, cv ade, cv fde, windows)
        let per: Vec<[f64; 10]> = test
            .par_iter()
            .map(|seq| {
                let mut r = [0.0; 10];
                let pred = model.recognise(seq, &opts).unwrap().prediction;
                let cv = constant_velocity(seq);
                for t in 1..seq.len() - 1 {
                    for k in 0..2 {
                        let a = seq.row(t + 1)[k];
                        r[k] += (pred.row(t)[k] - a).powi(2);
                        r[2 + k] += (cv.row(t)[k] - a).powi(2);
                    }
                    r[4] += 1.0;
                }
                for s in 0..=seq.len() - 20 {
                    let prefix =
                        Sequence::new(2, seq.as_slice()[2 * s..2 * (s + 8)].to_vec()).unwrap();
                    let f = model.forecast(&prefix, 12, &opts).unwrap();
                    let c = extrapolate(&prefix, 8, 12).unwrap();
                    for (out, j) in [(f, 5), (c, 7)] {
                        let d = |k: usize| {
                            let a = seq.row(s + 8 + k);
                            (out.row(k)[0] - a[0]).hypot(out.row(k)[1] - a[1])
                        };
                        r[j] += (0..12).map(d).sum::<f64>() / 12.0;
                        r[j + 1] += d(11);
                    }
                    r[9] += 1.0;
                }
                r
            })
            .collect();
        let s: Vec<f64> = (0..10).map(|i| per.iter().map(|r| r[i]).sum()).collect();
        let rm = |i: usize| (s[i] / s[4]).sqrt();
        println!(
            "{fold}: {} train tracks, {} epochs, heading smoothing {}, {secs:.1} s; one-step net {:.4}/{:.4} cv {:.4}/{:.4} ratio {:.3}/{:.3}; 8->12 ADE {:.3} (cv {:.3}, {:.3}x) FDE {:.3} (cv {:.3}, {:.3}x)",
            data.len(),
            model.meta().epochs,
            model.config().heading_smoothing,
            rm(0),
            rm(1),
            rm(2),
            rm(3),
            rm(0) / rm(2),
            rm(1) / rm(3),
            s[5] / s[9],
            s[7] / s[9],
            s[5] / s[7],
            s[6] / s[9],
            s[8] / s[9],
            s[6] / s[8]
        );
        ade_sum += s[5];
        fde_sum += s[6];
        cv_ade += s[7];
        cv_fde += s[8];
        windows += s[9] as usize;
    }
    println!(
        "pooled 8->12 over {windows} windows: ADE {:.3}x FDE {:.3}x of cv",
        ade_sum / cv_ade,
        fde_sum / cv_fde
    );
}
