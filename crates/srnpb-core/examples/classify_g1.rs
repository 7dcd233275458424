//! Gesture protocols of the shared data (`../shared/data/README.md`), scored with
//! `Model::classify` after `train` with the defaults:
//! `cargo run --release -p srnpb-core --example classify_g1 -- GESTURES.csv [every] [model.json] [protocol]`
//! (the CSV decompressed; every: score every n-th test recording; model.json: cache the trained
//! model; protocol: `g1` (default), `user` (user-dependent: s02-s11, repetitions 1-3 of medium
//! to train, the rest to test) or `one` (one recording per shape, s02's first medium, to train;
//! G1's test set)).
use std::collections::BTreeMap;
use std::time::Instant;

use srnpb_core::*;

struct Rec {
    subject: String,
    speed: String,
    label: String,
    xy: Vec<f64>,
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let every: usize = args.get(2).map(|s| s.parse().unwrap()).unwrap_or(1);
    let text = std::fs::read_to_string(&args[1]).unwrap();
    let mut recs: BTreeMap<usize, Rec> = BTreeMap::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let id: usize = f[0].parse().unwrap();
        let r = recs.entry(id).or_insert_with(|| Rec {
            subject: f[1][..3].to_string(),
            speed: f[2].to_string(),
            label: f[3].to_string(),
            xy: Vec::new(),
        });
        r.xy.push(f[5].parse().unwrap());
        r.xy.push(f[6].parse().unwrap());
    }
    let protocol = args.get(4).map(String::as_str).unwrap_or("g1");
    let mut count: BTreeMap<(String, String), usize> = BTreeMap::new();
    let mut train_set = Vec::new();
    let mut test = Vec::new();
    for r in recs.values() {
        let s: usize = r.subject[1..].parse().unwrap();
        let c = count
            .entry((r.subject.clone(), r.label.clone() + &r.speed))
            .or_default();
        *c += 1;
        let (train_it, test_it) = match protocol {
            "g1" => (s <= 5 && r.speed == "medium" && *c <= 3, s >= 6),
            "one" => (s == 2 && r.speed == "medium" && *c == 1, s >= 6),
            "user" => {
                let tr = s >= 2 && r.speed == "medium" && *c <= 3;
                (tr, s >= 2 && !tr)
            }
            p => panic!("unknown protocol {p}: g1, one or user"),
        };
        if train_it {
            train_set.push((r.label.clone(), Sequence::new(2, r.xy.clone()).unwrap()));
        } else if test_it {
            test.push(r);
        }
    }
    let t0 = Instant::now();
    let cache = args.get(3).map(std::path::PathBuf::from);
    let model = match &cache {
        Some(p) if p.exists() => Model::load(p).unwrap(),
        _ => {
            let m = train(&train_set, &Config::default()).unwrap();
            if let Some(p) = &cache {
                m.save(p).unwrap();
            }
            m
        }
    };
    eprintln!(
        "{} training recordings, trained in {:.1} s",
        train_set.len(),
        t0.elapsed().as_secs_f64()
    );
    let t1 = Instant::now();
    let (mut right, mut n, mut same) = (0, 0, 0);
    let mut by_speed: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    for r in test.iter().step_by(every) {
        let c = model
            .classify(&Sequence::new(2, r.xy.clone()).unwrap())
            .unwrap();
        let ok = (c.label == r.label) as usize;
        // The same recording scaled, shifted and at half the rate must get the same label.
        let moved: Vec<f64> =
            r.xy.iter()
                .enumerate()
                .map(|(i, v)| 3.7 * v + [250.0, -80.0][i % 2])
                .collect();
        let half: Vec<f64> = r.xy.chunks(2).step_by(2).flatten().copied().collect();
        let copies = [moved, half].map(|xy| {
            model
                .classify(&Sequence::new(2, xy).unwrap())
                .unwrap()
                .label
        });
        same += copies.iter().all(|l| *l == c.label) as usize;
        right += ok;
        n += 1;
        let e = by_speed.entry(r.speed.clone()).or_default();
        e.0 += ok;
        e.1 += 1;
    }
    let secs = t1.elapsed().as_secs_f64();
    println!(
        "G1 accuracy {:.4} ({right}/{n}); {:.0} classifications/s",
        right as f64 / n as f64,
        3.0 * n as f64 / secs
    );
    println!("scaled x3.7 + shifted, and every 2nd row: same label for {same}/{n}");
    for (s, (a, b)) in by_speed {
        println!("  {s}: {:.4} ({a}/{b})", a as f64 / b as f64);
    }
    // Early recognition: the first share of each test recording, labelled by classify, by the
    // online recogniser's label at the prefix's end, and by 1-NN on the training recordings'
    // prefixes of the same share (1-NN knows how far the stroke has got; the library does not).
    let prefix = |xy: &[f64], f: f64| -> Sequence {
        let rows = ((f * (xy.len() / 2) as f64).ceil() as usize).clamp(2, xy.len() / 2);
        Sequence::new(2, xy[..2 * rows].to_vec()).unwrap()
    };
    for f in [0.25, 0.5, 0.75, 1.0] {
        let templates: Vec<(String, Sequence)> = train_set
            .iter()
            .map(|(l, s)| {
                let p = prefix(s.as_slice(), f);
                (l.clone(), normalise_shape(&p, SHAPE_POINTS).unwrap())
            })
            .collect();
        let (mut c_ok, mut r_ok, mut nn_ok, mut n) = (0, 0, 0, 0);
        for r in test.iter().step_by(every) {
            let p = prefix(&r.xy, f);
            c_ok += (model.classify(&p).unwrap().label == r.label) as usize;
            let rec = model.recognise(&p, &RecogniserOptions::default()).unwrap();
            let last = *rec.labels.last().unwrap();
            r_ok += (model.labels()[last] == r.label) as usize;
            let q = normalise_shape(&p, SHAPE_POINTS).unwrap();
            let d = |s: &Sequence| -> f64 {
                s.as_slice()
                    .chunks(2)
                    .zip(q.as_slice().chunks(2))
                    .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
                    .sum()
            };
            let best = templates
                .iter()
                .min_by(|a, b| d(&a.1).total_cmp(&d(&b.1)))
                .unwrap();
            nn_ok += (best.0 == r.label) as usize;
            n += 1;
        }
        let share = |k: usize| k as f64 / n as f64;
        println!(
            "first {:.0} %: classify {:.3}, recognise (label at the end) {:.3}, 1-NN on prefixes {:.3}",
            100.0 * f,
            share(c_ok),
            share(r_ok),
            share(nn_ok)
        );
    }
}
