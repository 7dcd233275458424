//! The Rust side of `python/benchmarks/bench_overhead.py`: the core calls the Python bindings
//! wrap, on the BPTT benches' walks and configs, timed one at a time on request.
//!
//! `cargo run --release --example bench_overhead -- DIR [--quick]`
//!
//! Writes the walks (DIR/walks.csv: label,x,y), the training config (DIR/train_config.json)
//! and the two recognition models (DIR/paper.json, DIR/default.json), prints `ready`, then
//! reads lines `CASE [RUNS]` from stdin and answers each with a JSON line
//! `{"case", "seconds": [one per run]}`, the runs back to back. The first run of a case also
//! writes its result to DIR/CASE.out.json (after the clock stopped), which the Python side must
//! reproduce bit for bit: the same work was done. Cases:
//! - `train`: `srnpb::train` of the walks with DIR/train_config.json (out: the model's JSON);
//! - `recognise_paper` / `recognise_default`: `Model::recognise` of the second walk (out: the
//!   trace, `pb`, `prediction`, `labels`, `distance`, `confidence`, row-major);
//! - `push_paper` / `push_default`: a fresh `Recogniser` fed the walk one row at a time, as the
//!   `recognise_online` benches do (out: every step's `pb` and `prediction`, row-major).
//!
//! The recognisers use the models as read back from their files, as Python loads them: four
//! copies of each, apart in memory, one run each in turn (where a model lands changes how fast
//! it recognises; the Python side does the same).
//! `--quick` trains for a few epochs only (a smoke test of the script, not a measurement).

#[path = "../benches/shared/walks.rs"]
mod walks;

use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde_json::json;
use srnpb::{Config, Model, RecogniserOptions, RecognitionStep, Sequence};
use walks::{bench_config, data, default_config, paper_like};

/// Epochs of the timed training: `bptt_train/10`'s epoch 100 times, about 13 ms.
const TRAIN_EPOCHS: usize = 100;

/// Copies of each recognition model, one per run in turn.
const COPIES: usize = 4;

/// Epochs of everything under `--quick`.
const QUICK_EPOCHS: usize = 3;

/// The timed training's config: `bptt_train/10`'s for `epochs`, without the shape and course
/// networks (each trains networks of its own after the time network), so one call is `epochs`
/// times that bench's epoch.
fn train_config(epochs: usize) -> Config {
    Config {
        epochs,
        shape_networks: 0,
        course_networks: 0,
        ..bench_config(10)
    }
}

fn write(path: &Path, text: &str) -> Result<(), String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
}

/// The walks as CSV; Rust's `Display` of f64 is the shortest text that parses back exactly.
fn csv(data: &[(String, Sequence)]) -> String {
    let mut out = String::from("label,x,y\n");
    for (label, seq) in data {
        for t in 0..seq.len() {
            let r = seq.row(t);
            out.push_str(&format!("{label},{},{}\n", r[0], r[1]));
        }
    }
    out
}

/// What a case returns, kept until the clock stopped.
enum Outcome {
    Model(Box<Model>),
    Recognition(srnpb::Recognition),
    Steps(Vec<RecognitionStep>),
}

impl Outcome {
    /// The result as DIR/CASE.out.json holds it.
    fn to_json(&self) -> Result<serde_json::Value, String> {
        let flat = |steps: &[RecognitionStep], f: fn(&RecognitionStep) -> &[f64]| -> Vec<f64> {
            steps.iter().flat_map(|s| f(s).iter().copied()).collect()
        };
        Ok(match self {
            Outcome::Model(m) => json!(m.to_json().map_err(|e| e.to_string())?),
            Outcome::Recognition(rec) => json!({
                "pb": rec.pb,
                "prediction": rec.prediction.as_slice(),
                "labels": rec.labels,
                "distance": rec.distance,
                "confidence": rec.confidence,
            }),
            Outcome::Steps(steps) => json!({
                "pb": flat(steps, |s| s.pb.as_slice()),
                "prediction": flat(steps, |s| s.prediction.as_slice()),
            }),
        })
    }
}

/// Runs `case` once (run number `run`, which picks the model's copy): the seconds it took and
/// its result.
fn run(
    case: &str,
    data: &[(String, Sequence)],
    config: &Config,
    models: &[(&str, Vec<Model>)],
    run: usize,
) -> Result<(f64, Outcome), String> {
    let walk = &data[1].1;
    let (kind, name) = case.split_once('_').unwrap_or((case, ""));
    let model = models
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, copies)| &copies[run % copies.len()])
        .ok_or_else(|| format!("unknown case {case:?}"));
    let opts = RecogniserOptions::default();
    let start = Instant::now();
    let outcome = match kind {
        "train" if name.is_empty() => Outcome::Model(Box::new(
            srnpb::train(data, config).map_err(|e| e.to_string())?,
        )),
        "recognise" => {
            Outcome::Recognition(model?.recognise(walk, &opts).map_err(|e| e.to_string())?)
        }
        "push" => {
            let mut rec = model?.recogniser(&opts).map_err(|e| e.to_string())?;
            let mut steps = Vec::with_capacity(walk.len());
            for t in 0..walk.len() {
                steps.push(rec.push(walk.row(t)).map_err(|e| e.to_string())?);
            }
            Outcome::Steps(steps)
        }
        _ => return Err(format!("unknown case {case:?}")),
    };
    Ok((start.elapsed().as_secs_f64(), outcome))
}

fn main() -> Result<(), String> {
    let mut args = std::env::args().skip(1);
    let dir = args
        .next()
        .map(PathBuf::from)
        .ok_or("usage: bench_overhead DIR [--quick]")?;
    let quick = match args.next().as_deref() {
        None => false,
        Some("--quick") => true,
        Some(other) => return Err(format!("unknown argument {other:?}")),
    };
    let epochs = |n: usize| if quick { QUICK_EPOCHS } else { n };
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let data = data();
    write(&dir.join("walks.csv"), &csv(&data))?;
    let config = train_config(epochs(TRAIN_EPOCHS));
    let text = serde_json::to_string(&config).map_err(|e| e.to_string())?;
    write(&dir.join("train_config.json"), &text)?;
    let mut models = Vec::new();
    let mut pads = Vec::new();
    for (name, config) in [("paper", paper_like()), ("default", default_config(20))] {
        // The shape networks play no part in recognition.
        let config = Config {
            epochs: epochs(config.epochs),
            shape_networks: 0,
            ..config
        };
        let trained = srnpb::train(&data, &config).map_err(|e| e.to_string())?;
        let text = trained.to_json().map_err(|e| e.to_string())?;
        write(&dir.join(format!("{name}.json")), &text)?;
        // Copies apart in memory: how fast a model recognises depends on where it landed.
        let mut copies = Vec::new();
        for k in 0..COPIES {
            pads.push(vec![0u8; 1024 + 16 * k]);
            copies.push(Model::from_json(&text).map_err(|e| e.to_string())?);
        }
        models.push((name, copies));
    }
    let mut out = std::io::stdout().lock();
    writeln!(out, "ready").map_err(|e| e.to_string())?;
    out.flush().map_err(|e| e.to_string())?;
    for line in std::io::stdin().lock().lines() {
        let line = line.map_err(|e| e.to_string())?;
        let (case, runs) = match line.split_once(' ') {
            Some((case, n)) => (
                case,
                n.trim().parse().map_err(|e| format!("{line:?}: {e}"))?,
            ),
            None => (line.trim(), 1),
        };
        let mut seconds = Vec::with_capacity(runs);
        for i in 0..runs {
            let (secs, outcome) = run(case, &data, &config, &models, i)?;
            seconds.push(secs);
            let path = dir.join(format!("{case}.out.json"));
            if !path.exists() {
                write(&path, &outcome.to_json()?.to_string())?;
            }
        }
        let answer = json!({"case": case, "seconds": seconds});
        writeln!(out, "{answer}").map_err(|e| e.to_string())?;
        out.flush().map_err(|e| e.to_string())?;
    }
    Ok(())
}
