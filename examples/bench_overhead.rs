//! The Rust side of `python/benchmarks/bench_overhead.py`: the core calls the Python bindings
//! wrap, on the BPTT benches' walks and configs, timed one at a time on request.
//!
//! `cargo run --release --example bench_overhead -- DIR`
//! Writes the walks (DIR/walks.csv: label,x,y), the training config (DIR/train_config.json)
//! and the two recognition models (DIR/paper.json, DIR/default.json), prints `ready`, then
//! reads case names from stdin, one a line, and answers each with a JSON line
//! `{"case", "seconds", "check"}`; `check` is a number of the result the Python side must
//! reproduce bit for bit (the same work was done). Cases: `train` (`srnpb::train`),
//! `recognise_paper` / `recognise_default` (`Model::recognise` of the second walk) and
//! `push_paper` / `push_default` (a `Recogniser` fed the walk one row at a time, as the
//! `recognise_online` benches do).

#[path = "../benches/shared/walks.rs"]
mod walks;

use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use srnpb::{Config, Model, RecogniserOptions, Sequence};
use walks::{bench_config, data, default_config, paper_like};

/// Epochs of the timed training: long enough that a call takes a good fraction of a second.
const TRAIN_EPOCHS: usize = 100;

/// The timed training's config: `bptt_train/10`'s for a fixed number of epochs, without the
/// shape networks, so one call is `TRAIN_EPOCHS` times that bench's epoch.
fn train_config() -> Config {
    Config {
        epochs: TRAIN_EPOCHS,
        shape_networks: 0,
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

/// Runs `case` once: seconds taken and the check value.
fn run(
    case: &str,
    data: &[(String, Sequence)],
    models: &[(&str, Model)],
) -> Result<(f64, f64), String> {
    let walk = &data[1].1;
    let model = |name: &str| {
        models
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, m)| m)
            .ok_or_else(|| format!("unknown case {case:?}"))
    };
    let opts = RecogniserOptions::default();
    let start = Instant::now();
    let check = match case.split_once('_') {
        None if case == "train" => {
            let m = srnpb::train(data, &train_config()).map_err(|e| e.to_string())?;
            m.meta().final_loss
        }
        Some(("recognise", name)) => {
            let rec = model(name)?
                .recognise(walk, &opts)
                .map_err(|e| e.to_string())?;
            rec.pb.last().copied().unwrap_or(f64::NAN)
        }
        Some(("push", name)) => {
            let mut rec = model(name)?.recogniser(&opts).map_err(|e| e.to_string())?;
            let mut last = f64::NAN;
            for t in 0..walk.len() {
                let step = rec.push(walk.row(t)).map_err(|e| e.to_string())?;
                last = step.pb.last().copied().unwrap_or(f64::NAN);
            }
            last
        }
        _ => return Err(format!("unknown case {case:?}")),
    };
    Ok((start.elapsed().as_secs_f64(), check))
}

fn main() -> Result<(), String> {
    let dir = std::env::args()
        .nth(1)
        .map(PathBuf::from)
        .ok_or("usage: bench_overhead DIR")?;
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let data = data();
    write(&dir.join("walks.csv"), &csv(&data))?;
    let config = serde_json::to_string(&train_config()).map_err(|e| e.to_string())?;
    write(&dir.join("train_config.json"), &config)?;
    let mut models = Vec::new();
    for (name, config) in [("paper", paper_like()), ("default", default_config(20))] {
        let model = srnpb::train(&data, &config).map_err(|e| e.to_string())?;
        write(
            &dir.join(format!("{name}.json")),
            &model.to_json().map_err(|e| e.to_string())?,
        )?;
        models.push((name, model));
    }
    let mut out = std::io::stdout().lock();
    writeln!(out, "ready").map_err(|e| e.to_string())?;
    out.flush().map_err(|e| e.to_string())?;
    for line in std::io::stdin().lock().lines() {
        let case = line.map_err(|e| e.to_string())?;
        let (seconds, check) = run(case.trim(), &data, &models)?;
        let answer = serde_json::json!({"case": case.trim(), "seconds": seconds, "check": check});
        writeln!(out, "{answer}").map_err(|e| e.to_string())?;
        out.flush().map_err(|e| e.to_string())?;
    }
    Ok(())
}
