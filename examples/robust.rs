//! Measures how a training recipe copes with walks that differ from the training walks: trains
//! the default config on simulated recordings of sine, circle and line (the experiment's walker
//! plus `VARIANTS`), then recognises the six presets clean and under the experiment's
//! perturbations (none of which is in the training set unless `VARIANTS` puts it there), scored
//! as `srnpb experiment` scores them: the share of the decidable steps labelled with the walk's
//! family (src/experiment/decidable.rs), for the network and the template baseline, and the
//! 40 ms walks resampled to the training period as `srnpb recognise` does.
//!
//! `cargo run --release --example robust`
//! Environment: SEEDS (model seeds, default "0"), VARIANTS (extra recordings per pattern, each
//! a comma-separated list of walker changes, variants separated by spaces; keys sway period
//! sample noise seed, and turn: the path walked turned by that many degrees; default the
//! experiment's six, "sway=0.015 sway=0.025 period=0.75 period=0.9 sample=0.028 sample=0.036",
//! "none" for none), and the config overrides of crates/srnpb-core/examples/shared/overrides.rs
//! (SEED is SEEDS'); LABELS, the label rules to score each model with, space-separated, each
//! `nearest` or `window_error` with an optional `/window` (default "nearest", the library's);
//! PRESMOOTH (k: every walk, trained on and tested, first smoothed by a trailing mean over its
//! last k positions); SPLIT (set: every training recording its own PB, labelled `name#i`, the
//! labels scored by family); TRIM (set: the sine and circle recordings trained from a window
//! and a warm-up before their first decidable step, without their straight start); PBMEAN (k:
//! the trained PB nearest the mean PB over the last k observations, whatever the rule); LINE_FROM (a step: lines scored from
//! it instead of from D, the trained sine's first decidable step); CLAMPED (set: also the one-step RMSE of every test
//! walk with each trained PB clamped, `Model::predict`).

#[path = "../src/experiment/decidable.rs"]
mod decidable;
#[path = "../crates/srnpb-core/examples/shared/overrides.rs"]
mod overrides;

use decidable::{
    decidable_start, first_curved, gait_samples, junctions, line_start, share_from, smooth,
    switch_after,
};
use srnpb::paper::family;
use srnpb::sim::{PRESETS, PathSpec, Trajectory, WalkerOptions, simulate};
use srnpb::*;

/// The experiment's extra recordings of each trained walk (src/experiment/robustness.rs).
const EXPERIMENT_VARIANTS: &str =
    "sway=0.015 sway=0.025 period=0.75 period=0.9 sample=0.028 sample=0.036";

/// The experiment's continuous chain (src/experiment/mod.rs): each walk after the first
/// follows one of another family without a stop.
const CHAIN: [&str; 7] = [
    "circle", "line", "sine", "circle2", "line2", "sine2", "circle",
];
/// A label counts as switched once it holds this many steps (the experiment's).
const HOLD: usize = 10;

/// The experiment's perturbations of the quality bar (src/experiment/robustness.rs); the 40 ms
/// walks are resampled to the training period.
const TESTS: [(&str, &str, f64); 7] = [
    ("noise", "noise", 0.0005),
    ("noise1", "noise", 0.001),
    ("noise2", "noise", 0.002),
    ("noise5", "noise", 0.005),
    ("sway", "sway", 0.03),
    ("period", "period", 0.7),
    ("sample_resampled", "sample", 0.04),
];

/// The walker options with `key` set to `v`.
fn with(mut o: WalkerOptions, key: &str, v: f64) -> WalkerOptions {
    match key {
        "sway" => o.sway = v,
        "period" => o.period = v,
        "sample" => o.sample = v,
        "noise" => o.noise = v,
        "seed" => o.seed = v as u64,
        _ => panic!("unknown walker option {key:?}"),
    }
    o
}

fn walk(name: &str, o: &WalkerOptions) -> Trajectory {
    turned(name, o, 0.0)
}

/// The preset walked turned by `deg` degrees: a 1 cm lead-in line at the turned start heading,
/// which a composite path's next segment follows tangentially.
fn turned(name: &str, o: &WalkerOptions, deg: f64) -> Trajectory {
    let path = PathSpec::preset(name).unwrap();
    let path = if deg == 0.0 {
        path
    } else {
        let heading = path.start_heading() + deg.to_radians();
        let lead = PathSpec::Line {
            length: 0.01,
            heading,
        };
        PathSpec::Composite {
            segments: vec![lead, path],
        }
    };
    simulate(&path, o).unwrap()
}

fn xy(traj: &Trajectory) -> Sequence {
    Sequence::from_xy(&traj.xy()).unwrap()
}

/// The walk smoothed by a trailing mean over its last `k` positions (as it is for k <= 1).
fn presmooth(s: Sequence, k: usize) -> Sequence {
    if k <= 1 {
        return s;
    }
    let rows: Vec<[f64; 2]> = (0..s.len())
        .map(|t| {
            let a = t.saturating_sub(k - 1);
            let m = (t - a + 1) as f64;
            let (mut x, mut y) = (0.0, 0.0);
            for i in a..=t {
                x += s.row(i)[0];
                y += s.row(i)[1];
            }
            [x / m, y / m]
        })
        .collect();
    Sequence::from_xy(&rows).unwrap()
}

/// The label of the trained PB nearest to the mean PB of the last `k` observations, at each.
fn mean_pb_labels(model: &Model, rec: &Recognition, k: usize) -> Result<Vec<usize>> {
    let np = rec.n_pb;
    let mut sum = vec![0.0; np];
    let mut labels = Vec::with_capacity(rec.labels.len());
    for t in 0..rec.labels.len() {
        sum.iter_mut()
            .zip(&rec.pb[t * np..(t + 1) * np])
            .for_each(|(a, v)| *a += v);
        if t >= k {
            sum.iter_mut()
                .zip(&rec.pb[(t - k) * np..(t - k + 1) * np])
                .for_each(|(a, v)| *a -= v);
        }
        let m = (t + 1).min(k) as f64;
        let mean: Vec<f64> = sum.iter().map(|a| a / m).collect();
        labels.push(model.nearest(&mean)?.label);
    }
    Ok(labels)
}

/// A test walk as the recogniser sees it, and its gait period in samples.
struct Test {
    name: &'static str,
    seq: Sequence,
    gait: usize,
}

/// The recogniser options named by one entry of LABELS.
fn label_options(spec: &str) -> RecogniserOptions {
    let (rule, window) = spec.split_once('/').unwrap_or((spec, ""));
    RecogniserOptions {
        label: Some(match rule {
            "nearest" => LabelRule::NearestPb,
            "window_error" => LabelRule::WindowError,
            "evidence" => LabelRule::Evidence,
            _ => panic!("LABELS: unknown rule {rule:?}"),
        }),
        window: (!window.is_empty()).then(|| window.parse().expect("LABELS: rule/window")),
        ..RecogniserOptions::default()
    }
}

/// The continuous chain walked by the default walker, the sample at each junction, and each
/// later walk's first scored step (a curve's first decidable one, a line's D after the
/// junction), as `srnpb experiment` counts switches.
struct ChainWalk {
    seq: Sequence,
    starts: Vec<usize>,
    from: Vec<Option<usize>>,
}

fn chain_walk(o: &WalkerOptions, line_from: usize) -> ChainWalk {
    let segments: Vec<PathSpec> = CHAIN.iter().map(|n| PathSpec::preset(n).unwrap()).collect();
    let ends: Vec<[f64; 2]> = (1..segments.len())
        .map(|j| {
            let prefix = PathSpec::Composite {
                segments: segments[..j].to_vec(),
            };
            *prefix.points(0.005).last().unwrap()
        })
        .collect();
    let seq = xy(&simulate(&PathSpec::Composite { segments }, o).unwrap());
    let mut starts = junctions(&seq, &ends, 0.05).expect("the chain reaches every junction");
    starts.insert(0, 0);
    starts.push(seq.len());
    let path = smooth(&seq, gait_samples(o.period, o.sample));
    let from = (1..CHAIN.len())
        .map(|i| {
            let (a, b) = (starts[i], starts[i + 1]);
            if family(CHAIN[i]) == "line" {
                Some(a + line_from).filter(|&f| f < b)
            } else {
                first_curved(&path, a, b)
            }
        })
        .collect();
    ChainWalk { seq, starts, from }
}

fn main() -> Result<()> {
    let config = Config {
        // Generation and classification are not scored here.
        course_networks: 0,
        shape_networks: 0,
        ..overrides::from_env(Config::default())
    };
    let labels_env = std::env::var("LABELS").unwrap_or_else(|_| "evidence".into());
    let rules: Vec<(&str, RecogniserOptions)> = labels_env
        .split_whitespace()
        .map(|s| (s, label_options(s)))
        .collect();
    let seeds: Vec<u64> = std::env::var("SEEDS")
        .unwrap_or_else(|_| "0".into())
        .split(',')
        .map(|s| s.trim().parse().expect("SEEDS: comma-separated integers"))
        .collect();
    let base = WalkerOptions::default();
    let mut recipes = vec![(base.clone(), 0.0)];
    let variants = std::env::var("VARIANTS").unwrap_or_else(|_| EXPERIMENT_VARIANTS.into());
    for v in variants.split_whitespace().filter(|v| *v != "none") {
        let mut turn = 0.0;
        let o = v.split(',').fold(base.clone(), |o, kv| {
            let (k, x) = kv.split_once('=').expect("VARIANTS: key=value");
            let x = x.parse().expect("VARIANTS: a number");
            if k == "turn" {
                turn = x;
                o
            } else {
                with(o, k, x)
            }
        });
        o.validate().unwrap();
        recipes.push((o, turn));
    }
    let smooth: usize = std::env::var("PRESMOOTH")
        .map(|v| v.parse().expect("PRESMOOTH: a number of samples"))
        .unwrap_or(1);
    let split = std::env::var("SPLIT").is_ok();
    let trim = std::env::var("TRIM").is_ok();
    // Lines count from D, the trained sine's first decidable step: until then a straight walk
    // and the sine's straight start are one observation.
    let line_from: usize = match std::env::var("LINE_FROM") {
        Ok(v) => v.parse().expect("LINE_FROM: a step"),
        Err(_) => {
            let sine = xy(&walk("sine", &base));
            line_start(&sine, gait_samples(base.period, base.sample)).unwrap()
        }
    };
    println!("lines scored from step {line_from}");
    let chain = chain_walk(&base, line_from);
    let clamped = std::env::var("CLAMPED").is_ok();
    let pb_mean: usize = std::env::var("PBMEAN")
        .map(|v| v.parse().expect("PBMEAN: a number of observations"))
        .unwrap_or(1);
    let fams = ["sine", "circle", "line"];
    let mut data = Vec::new();
    for name in fams {
        for (i, (o, turn)) in recipes.iter().enumerate() {
            let label = if split {
                format!("{name}#{i}")
            } else {
                name.to_string()
            };
            let seq = presmooth(xy(&turned(name, o, *turn)), smooth);
            let seq = if trim && name != "line" {
                let gait = gait_samples(o.period, o.sample);
                let from = decidable_start(&seq, true, gait, config.window, 0).unwrap();
                let a = from.saturating_sub(config.window + config.burn_in);
                Sequence::new(2, seq.as_slice()[2 * a..].to_vec()).unwrap()
            } else {
                seq
            };
            data.push((label, seq));
        }
    }
    let conditions: Vec<(&str, WalkerOptions)> = std::iter::once(("none", base.clone()))
        .chain(TESTS.iter().map(|&(n, k, v)| (n, with(base.clone(), k, v))))
        .collect();
    let tests: Vec<Vec<Test>> = conditions
        .iter()
        .map(|(_, o)| {
            PRESETS
                .iter()
                .map(|&name| {
                    let traj = walk(name, o);
                    let seq = if o.sample == base.sample {
                        xy(&traj)
                    } else {
                        resample(&traj.t, &xy(&traj), base.sample).unwrap()
                    };
                    let seq = presmooth(seq, smooth);
                    let gait = gait_samples(o.period, base.sample);
                    Test { name, seq, gait }
                })
                .collect()
        })
        .collect();
    println!(
        "config: epochs {} hidden {} window {} eta_r {} damping {} train_noise {} eta_pb {} \
         pb_init {}; {} recordings per pattern",
        config.epochs,
        config.hidden,
        config.window,
        config.eta_r,
        config.damping,
        config.train_noise,
        config.eta_pb,
        config.pb_init,
        recipes.len()
    );
    // [rule][seed][condition][walk] (network, baseline) share of the decidable steps right,
    // and [rule][seed][condition] pooled one-step RMSE.
    let mut right = vec![Vec::new(); rules.len()];
    let mut err = vec![Vec::new(); rules.len()];
    for &seed in &seeds {
        let t0 = std::time::Instant::now();
        let model = train(
            &data,
            &Config {
                seed,
                ..config.clone()
            },
        )?;
        let secs = t0.elapsed().as_secs_f64();
        let mut templates =
            TemplateRecogniser::new(&model, &data, None, TemplateMetric::Euclidean)?;
        if clamped {
            for ((cond, _), walks) in conditions.iter().zip(&tests) {
                for w in walks {
                    let mut errs = String::new();
                    for l in model.labels() {
                        let pred = model.predict(&w.seq, &PbChoice::Label(l.clone()))?;
                        let e = 1e3 * pooled(&one_step_rmse(&w.seq, &pred)?);
                        errs += &format!(" {l} {e:.4}");
                    }
                    println!(
                        "seed {seed}, {cond} {}: one-step mm, each PB clamped:{errs}",
                        w.name
                    );
                }
            }
        }
        for (k, (spec, opts)) in rules.iter().enumerate() {
            let window = opts.window.unwrap_or(model.config().window);
            let mut r_seed = Vec::new();
            let mut e_seed = Vec::new();
            for walks in &tests {
                let mut r = Vec::new();
                let mut sq = 0.0;
                for w in walks {
                    let rec = model.recognise(&w.seq, opts)?;
                    let fam = family(w.name);
                    let want = fams.iter().position(|l| *l == fam);
                    let from = decidable_start(&w.seq, fam != "line", w.gait, window, line_from);
                    // Label indices to family indices (the same with shared PBs).
                    let to_fam = |ls: &[usize]| -> Vec<usize> {
                        ls.iter()
                            .map(|&l| {
                                let n = model.labels()[l].split('#').next().unwrap();
                                fams.iter().position(|f| *f == n).unwrap()
                            })
                            .collect()
                    };
                    let base_labels = to_fam(&templates.recognise(&w.seq)?);
                    let labels = if pb_mean > 1 {
                        to_fam(&mean_pb_labels(&model, &rec, pb_mean)?)
                    } else {
                        to_fam(&rec.labels)
                    };
                    r.push((
                        100.0 * share_from(&labels, want, from),
                        100.0 * share_from(&base_labels, want, from),
                    ));
                    sq += pooled(&one_step_rmse(&w.seq, &rec.prediction)?).powi(2);
                }
                e_seed.push(1e3 * (sq / walks.len() as f64).sqrt());
                r_seed.push(r);
            }
            let clean: Vec<String> = r_seed[0].iter().map(|v| format!("{:.0}", v.0)).collect();
            println!(
                "seed {seed}, {spec}: trained in {secs:.1} s (heading smoothing {}), clean \
                 decidable right {}",
                model.config().heading_smoothing,
                clean.join(" "),
            );
            let labels = model.recognise(&chain.seq, opts)?.labels;
            let switches: Vec<String> = (1..CHAIN.len())
                .map(|i| {
                    let want = model.labels().iter().position(|l| l == family(CHAIN[i]));
                    let steps = chain.from[i - 1]
                        .zip(want)
                        .and_then(|(f, w)| switch_after(&labels, w, f, chain.starts[i + 1], HOLD));
                    format!(
                        "{} {}",
                        CHAIN[i],
                        steps.map_or("never".into(), |s| s.to_string())
                    )
                })
                .collect();
            println!(
                "seed {seed}, {spec}: chain switches {}",
                switches.join(", ")
            );
            right[k].push(r_seed);
            err[k].push(e_seed);
        }
    }
    let n = seeds.len() as f64;
    for (k, (spec, _)) in rules.iter().enumerate() {
        println!(
            "{spec}: share of decidable steps right, network (template baseline), mean over \
             seeds {seeds:?}"
        );
        println!("| condition | {} | rmse1 mm |", PRESETS.join(" | "));
        let mut worst = f64::INFINITY;
        for (c, (name, _)) in conditions.iter().enumerate() {
            let cells: Vec<(f64, f64)> = (0..PRESETS.len())
                .map(|w| {
                    let sum = |f: fn(&(f64, f64)) -> f64| {
                        right[k].iter().map(|r| f(&r[c][w])).sum::<f64>()
                    };
                    (sum(|v| v.0) / n, sum(|v| v.1) / n)
                })
                .collect();
            let e = err[k].iter().map(|e| e[c]).sum::<f64>() / n;
            worst = cells.iter().fold(worst, |m, v| m.min(v.0));
            let shown: Vec<String> = cells
                .iter()
                .map(|v| format!("{:.0} ({:.0})", v.0, v.1))
                .collect();
            println!("| {name} | {} | {e:.3} |", shown.join(" | "));
        }
        println!("{spec}: worst walk and condition: {worst:.0}%");
        // The bars hold on each seed, not on the mean: the cells short of them, per seed.
        for (si, seed) in seeds.iter().enumerate() {
            let mut short = String::new();
            for (c, (name, _)) in conditions.iter().enumerate() {
                for (w, walk) in PRESETS.iter().enumerate() {
                    let (net, base) = right[k][si][c][w];
                    if net < base || (net < 90.0 && *name != "noise5") {
                        short += &format!(" {name}/{walk} {net:.1} ({base:.1})");
                    }
                }
            }
            println!(
                "{spec}: seed {seed}, below the template or 90 % (5 mm: the template):{short}"
            );
        }
    }
    Ok(())
}
