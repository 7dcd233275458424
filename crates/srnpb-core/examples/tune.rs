//! Measures a configuration on walks: fit, one-step RMSE against the trivial predictors,
//! recognition of trained walks and of untrained variants (`sine2` -> `sine`), 30-step
//! forecasts, closed-loop generation of the trained walks, label switches.
//!
//! `cargo run --release -p srnpb-core --example tune -- [paper|default] [DIR|synthetic]`
//! DIR holds simulator CSVs (`t,x,y,heading` with `# ` comments) named after the presets.
//! Environment: the config overrides of `shared/overrides.rs`, and TRACE (print label traces).

#[path = "../tests/common/mod.rs"]
mod common;

#[path = "shared/overrides.rs"]
mod overrides;
#[path = "shared/walk_csv.rs"]
mod walk_csv;

use srnpb_core::*;
use walk_csv::read_csv;

/// Labelled walks.
type Walks = Vec<(String, Sequence)>;

/// Moves `seq` so it starts where `at` is.
fn shifted(seq: &Sequence, at: [f64; 2]) -> Sequence {
    let r0 = seq.row(0);
    let (dx, dy) = (at[0] - r0[0], at[1] - r0[1]);
    let rows: Vec<[f64; 2]> = (0..seq.len())
        .map(|t| [seq.row(t)[0] + dx, seq.row(t)[1] + dy])
        .collect();
    Sequence::from_xy(&rows).unwrap()
}

fn main() -> Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let config = overrides::from_env(Config::named(
        args.get(1).map(String::as_str).unwrap_or("default"),
    )?);
    let source = args.get(2).map(String::as_str).unwrap_or("/tmp/corewalks");
    let (train_set, variants): (Walks, Walks) = if source == "synthetic" {
        (common::three(), Vec::new())
    } else {
        let load = |n: &str| {
            (
                n.to_string(),
                read_csv(&std::path::Path::new(source).join(format!("{n}.csv"))),
            )
        };
        (
            ["sine", "circle", "line"].map(load).to_vec(),
            ["sine2", "circle2", "line2"].map(load).to_vec(),
        )
    };
    let t0 = std::time::Instant::now();
    let model = train_with(&train_set, &config, (config.epochs / 5).max(1), &mut |p| {
        println!("epoch {:6} loss {:.3e}", p.epoch, p.loss);
        Control::Continue
    })?;
    println!("trained in {:.2?}", t0.elapsed());
    for l in model.labels() {
        println!("pb {l:7} {:.3?}", model.pb(l)?);
    }
    let opts = RecogniserOptions::default();
    let w = config.window;
    let t1 = std::time::Instant::now();
    let mut obs = 0;
    for (_, seq) in train_set.iter().chain(&variants) {
        std::hint::black_box(model.recognise(seq, &opts)?);
        obs += seq.len();
    }
    println!(
        "recognition speed {:.0} k obs/s",
        obs as f64 / t1.elapsed().as_secs_f64() / 1e3
    );
    let mut worst_right: f64 = 1.0;
    for (name, seq) in train_set.iter().chain(&variants) {
        let want = model
            .labels()
            .iter()
            .position(|l| l == paper::family(name))
            .unwrap();
        let rec = model.recognise(seq, &opts)?;
        let right =
            rec.labels[w..].iter().filter(|&&l| l == want).count() as f64 / (seq.len() - w) as f64;
        worst_right = worst_right.min(right);
        let mm = |v: Vec<f64>| format!("{:5.2}/{:5.2}", v[0] * 1e3, v[1] * 1e3);
        let fixed = model.predict(seq, &PbChoice::Label(paper::family(name).into()))?;
        println!(
            "{name:8} n {:4} right {:5.1}%  rmse mm online {} fixed {} cv {} copy {}  \
             forecast30 mm {:5.1}",
            seq.len(),
            100.0 * right,
            mm(one_step_rmse(seq, &rec.prediction)?),
            mm(one_step_rmse(seq, &fixed)?),
            mm(one_step_rmse(seq, &constant_velocity(seq))?),
            mm(one_step_rmse(seq, &copy_last(seq))?),
            FORECAST.network(&model, seq, &opts)? * 1e3,
        );
        if std::env::var("TRACE").is_ok() {
            let trace: String = rec
                .labels
                .iter()
                .map(|&l| char::from(b'0' + l as u8))
                .collect();
            println!("  {trace}");
        }
    }
    // As `srnpb experiment` generates: a window of the walk as primer, then the rest of it.
    for (name, seq) in &train_set {
        let primed = w.min(seq.len() - 1);
        let primer = Sequence::new(2, seq.as_slice()[..2 * primed].to_vec())?;
        let walked = model.generate(&PbChoice::Label(name.clone()), seq.len() - primed, &primer)?;
        let truth = Sequence::new(2, seq.as_slice()[2 * primed..].to_vec())?;
        println!(
            "generation {name:7} rmse {:.1} mm",
            pooled(&rmse(&truth, &walked)?) * 1e3
        );
    }
    // One walk after another, each starting where the last ended (the paper's Fig. 3).
    let mut at = [0.0, 0.0];
    let mut rec = model.recogniser(&opts)?;
    let mut t = 0;
    let mut report = String::new();
    for (i, (name, seq)) in train_set.iter().chain(&variants).enumerate() {
        let seq = shifted(seq, at);
        let want = model
            .labels()
            .iter()
            .position(|l| l == paper::family(name))
            .unwrap();
        let labels: Vec<usize> = (0..seq.len())
            .map(|r| rec.push(seq.row(r)).map(|s| s.nearest.label))
            .collect::<Result<_>>()?;
        let switch = (0..labels.len()).find(|&s| labels[s..].iter().take(10).all(|&l| l == want));
        let right = labels.iter().filter(|&&l| l == want).count() as f64 / labels.len() as f64;
        if std::env::var("TRACE").is_ok() {
            println!(
                "  chain {name}: {}",
                labels
                    .iter()
                    .map(|&l| char::from(b'0' + l as u8))
                    .collect::<String>()
            );
        }
        report.push_str(&format!(
            " {name}:{}@{:.0}%",
            switch.map_or("never".into(), |s| s.to_string()),
            right * 100.0
        ));
        if i > 0 && switch.is_none_or(|s| s > 30) {
            worst_right = worst_right.min(0.0);
        }
        at = [seq.row(seq.len() - 1)[0], seq.row(seq.len() - 1)[1]];
        t += seq.len();
    }
    println!("chain of {t} steps, switch steps:{report}");
    println!("worst share right {:.1}%", worst_right * 100.0);
    Ok(())
}
