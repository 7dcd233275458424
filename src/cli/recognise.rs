//! `srnpb recognise`: online recognition of a walk with a trained model.

use std::path::PathBuf;

use clap::Args;
use srnpb_core::{RecogniserOptions, one_step_rmse};

use super::data::{InputArgs, ReadFor, label_of, load_model, read_walk_for};
use super::error::{Result, usage};
use super::interrupt;
use crate::experiment::measures::label_fraction;
use crate::figures::pb_trace;
use crate::traces::write_recognition;

/// Arguments of `srnpb recognise`.
#[derive(Args, Debug)]
pub struct RecogniseArgs {
    /// Trained model (JSON from `srnpb train`).
    pub model: PathBuf,
    /// Walk to recognise (CSV with x,y columns).
    pub walk: PathBuf,
    /// Recognition window l in steps (default: the model's).
    #[arg(long)]
    pub window: Option<usize>,
    /// Recognition rate eta_r (default: the model's).
    #[arg(long)]
    pub eta: Option<f64>,
    /// Per-step trace CSV: position, prediction, PB, label, confidences.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Also draw the PB outputs over the steps (SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Use the walk at its own sample period even when the model was trained at another.
    #[arg(long)]
    pub no_resample: bool,
    #[command(flatten)]
    pub input: InputArgs,
}

/// Run `srnpb recognise`.
pub fn run(a: &RecogniseArgs, quiet: bool) -> Result<()> {
    let model = load_model(&a.model)?;
    let how = ReadFor {
        csv: a.input.csv()?,
        keep_rate: a.no_resample,
        quiet,
    };
    let walk = read_walk_for(&a.walk, &model, &how)?;
    let seq = walk.seq;
    if seq.dim() != model.dim() {
        return Err(usage(format!(
            "{} has {} coordinates per row but the model expects {}",
            a.walk.display(),
            seq.dim(),
            model.dim()
        )));
    }
    let opts = RecogniserOptions {
        window: a.window,
        eta: a.eta,
        ..RecogniserOptions::default()
    };
    let rec = model.recognise_with(&seq, &opts, &interrupt::cancel())?;
    let labels = model.labels();
    if let Some(out) = &a.output {
        write_recognition(out, &seq, walk.times.as_deref(), &rec, labels)?;
    }
    if let Some(svg) = &a.plot {
        let title = format!("PB outputs while recognising {}", label_of(&a.walk));
        pb_trace(svg, &title, &rec, seq.len(), &[])?;
    }
    let Some(&winner) = rec.labels.last() else {
        return Err(usage(format!("{} has no rows", a.walk.display())));
    };
    let last = rec.labels.len() - 1;
    let name = &labels[winner];
    let confidence = rec.confidence[last * labels.len() + winner];
    let window = a.window.unwrap_or(model.config().window);
    // A walk no longer than the window has no steps after it to count.
    let share = match label_fraction(&rec, name, labels, window) {
        f if f.is_finite() => format!("{:.0}% of steps after the first {window}", 100.0 * f),
        _ => format!("no steps after the first {window}"),
    };
    let err = one_step_rmse(&seq, &rec.prediction)?;
    if quiet {
        return Ok(());
    }
    crate::output::say(&format!(
        "recognised {}: {name} (confidence {confidence:.2}; {share}; \
         one-step RMSE x {:.4}, y {:.4} {}){}",
        a.walk.display(),
        err[0],
        err.get(1).copied().unwrap_or(0.0),
        model.unit_or_default(),
        a.output
            .as_ref()
            .map(|p| format!(" -> {}", p.display()))
            .unwrap_or_default()
    ));
    Ok(())
}
