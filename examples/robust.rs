//! Measures how a training recipe copes with walks that differ from the training walks: trains
//! the default config on simulated recordings of sine, circle and line (the experiment's walker
//! plus `VARIANTS`), then recognises the six presets clean and under the experiment's four
//! perturbations (none of which is in the training set unless `VARIANTS` puts it there).
//!
//! `cargo run --release --example robust`
//! Environment: SEEDS (model seeds, "0,1,2,3"), VARIANTS (extra recordings per pattern, each a
//! comma-separated list of walker changes, variants separated by spaces, e.g.
//! "sway=0.015 sway=0.025,period=0.85 period=0.75"; keys sway period sample noise seed), and
//! the config overrides of crates/srnpb-core/examples/shared/overrides.rs (SEED is SEEDS').

#[path = "../crates/srnpb-core/examples/shared/overrides.rs"]
mod overrides;

use srnpb::paper::family;
use srnpb::sim::{PRESETS, PathSpec, WalkerOptions, simulate};
use srnpb::*;

/// Steps not scored at the start of each walk, whatever the window: the experiment's l = 30.
const SKIP: usize = 30;

/// The experiment's perturbations (src/experiment/robustness.rs), the test conditions.
const TESTS: [(&str, &str, f64); 4] = [
    ("noise", "noise", 0.0005),
    ("sway", "sway", 0.03),
    ("period", "period", 0.7),
    ("sample", "sample", 0.04),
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

fn walk(name: &str, o: &WalkerOptions) -> Sequence {
    let traj = simulate(&PathSpec::preset(name).unwrap(), o).unwrap();
    Sequence::from_xy(&traj.xy()).unwrap()
}

fn main() -> Result<()> {
    let config = overrides::from_env(Config::default());
    let seeds: Vec<u64> = std::env::var("SEEDS")
        .unwrap_or_else(|_| "0".into())
        .split(',')
        .map(|s| s.trim().parse().expect("SEEDS: comma-separated integers"))
        .collect();
    let base = WalkerOptions::default();
    let mut recipes = vec![base.clone()];
    for v in std::env::var("VARIANTS")
        .unwrap_or_default()
        .split_whitespace()
    {
        let o = v.split(',').fold(base.clone(), |o, kv| {
            let (k, x) = kv.split_once('=').expect("VARIANTS: key=value");
            with(o, k, x.parse().expect("VARIANTS: a number"))
        });
        o.validate().unwrap();
        recipes.push(o);
    }
    let mut data = Vec::new();
    for name in ["sine", "circle", "line"] {
        for o in &recipes {
            data.push((name.to_string(), walk(name, o)));
        }
    }
    let conditions: Vec<(&str, WalkerOptions)> = std::iter::once(("none", base.clone()))
        .chain(TESTS.iter().map(|&(n, k, v)| (n, with(base.clone(), k, v))))
        .collect();
    let tests: Vec<Vec<Sequence>> = conditions
        .iter()
        .map(|(_, o)| PRESETS.iter().map(|p| walk(p, o)).collect())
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
    // [seed][condition][walk] share right, and [seed][condition] pooled one-step RMSE.
    let mut right = Vec::new();
    let mut err = Vec::new();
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
        let mut r_seed = Vec::new();
        let mut e_seed = Vec::new();
        for walks in &tests {
            let mut r = Vec::new();
            let mut sq = 0.0;
            for (p, seq) in PRESETS.iter().zip(walks) {
                let rec = model.recognise(seq, &RecogniserOptions::default())?;
                let want = model.labels().iter().position(|l| l == family(p)).unwrap();
                let hits = rec.labels[SKIP..].iter().filter(|&&l| l == want).count();
                r.push(100.0 * hits as f64 / (seq.len() - SKIP) as f64);
                sq += pooled(&one_step_rmse(seq, &rec.prediction)?).powi(2);
            }
            e_seed.push(1e3 * (sq / walks.len() as f64).sqrt());
            r_seed.push(r);
        }
        let mean = |rows: &[Vec<f64>]| {
            rows.iter().flatten().sum::<f64>() / rows.iter().map(Vec::len).sum::<usize>() as f64
        };
        let clean: Vec<String> = r_seed[0].iter().map(|v| format!("{v:.0}")).collect();
        println!(
            "seed {seed}: trained in {secs:.1} s, clean {:.1} ({}) perturbed {:.1}",
            mean(&r_seed[..1]),
            clean.join(" "),
            mean(&r_seed[1..])
        );
        right.push(r_seed);
        err.push(e_seed);
    }
    let n = seeds.len() as f64;
    println!("| condition | {} | rmse1 mm |", PRESETS.join(" | "));
    let (mut clean, mut perturbed) = (0.0, 0.0);
    for (c, (name, _)) in conditions.iter().enumerate() {
        let cells: Vec<f64> = (0..PRESETS.len())
            .map(|w| right.iter().map(|r| r[c][w]).sum::<f64>() / n)
            .collect();
        let e = err.iter().map(|e| e[c]).sum::<f64>() / n;
        let m = cells.iter().sum::<f64>() / cells.len() as f64;
        if c == 0 {
            clean = m;
        } else {
            perturbed += m / TESTS.len() as f64;
        }
        let shown: Vec<String> = cells.iter().map(|v| format!("{v:.0}")).collect();
        println!("| {name} | {} | {e:.3} |", shown.join(" | "));
    }
    println!("mean clean {clean:.1} perturbed {perturbed:.1}");
    Ok(())
}
