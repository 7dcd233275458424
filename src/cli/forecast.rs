//! `srnpb forecast`: recognise the start of a walk online, then continue it in closed loop.

use std::path::PathBuf;

use clap::Args;
use srnpb_core::Sequence;
use srnpb_sim::bag::{ResultBag, step_of, time_of};

use super::data::{InputArgs, ReadFor, is_mcap, load_model, read_placed_walk_for};
use super::error::{CliError, Result, usage};
use super::interrupt;
use super::recogniser::RecogniserArgs;
use crate::output::fixed;
use crate::traces::write_positions;

/// Arguments of `srnpb forecast`.
#[derive(Args, Debug)]
pub struct ForecastArgs {
    /// Trained model (JSON from `srnpb train`).
    pub model: PathBuf,
    /// Walk whose start is observed (CSV with x,y columns, or a bag `.mcap` with --topic).
    pub walk: PathBuf,
    /// Steps to forecast.
    #[arg(long, default_value_t = 30)]
    pub horizon: usize,
    /// Observe only the first this many rows (after resampling); the rows after them, if any,
    /// are compared with the forecast (default: the whole walk).
    #[arg(long)]
    pub at: Option<usize>,
    /// How the walk is recognised.
    #[command(flatten)]
    pub recogniser: RecogniserArgs,
    /// Use the walk at its own sample period even when the model was trained at another.
    #[arg(long)]
    pub no_resample: bool,
    /// Output CSV (step,x,y): the forecast rows; or, for a name ending in `.mcap`, a ROS 2 bag
    /// of the walk's rows (`/srnpb/observed`), the recognition of those observed (label,
    /// confidence, PB, prediction) and the forecast (`/srnpb/forecast`, a Path).
    #[arg(long, short)]
    pub output: PathBuf,
    #[command(flatten)]
    pub input: InputArgs,
}

/// Run `srnpb forecast`.
pub fn run(a: &ForecastArgs, quiet: bool) -> Result<()> {
    let model = load_model(&a.model)?;
    let how = ReadFor {
        input: a.input.input()?,
        keep_rate: a.no_resample,
        quiet,
    };
    let (walk, origin) = read_placed_walk_for(&a.walk, &model, &how)?;
    let seq = &walk.seq;
    let at = a.at.unwrap_or(seq.len());
    if at == 0 || at > seq.len() {
        return Err(usage(format!(
            "--at {at}: {} has {} rows; observe 1 to {} of them",
            a.walk.display(),
            seq.len(),
            seq.len()
        )));
    }
    let dim = seq.dim();
    let prefix = Sequence::new(dim, seq.as_slice()[..at * dim].to_vec())?;
    let opts = a.recogniser.options()?;
    let forecast = model
        .forecast_with(&prefix, a.horizon, &opts, &interrupt::cancel())
        .map_err(|e| CliError::from(e).values_in(&a.walk))?;
    if is_mcap(&a.output) {
        // The recognition of the rows observed beside the forecast: label, PB, predictions.
        let rec = model
            .recognise_with(&prefix, &opts, &interrupt::cancel())
            .map_err(|e| CliError::from(e).values_in(&a.walk))?;
        let mut bag = ResultBag::create(&a.output, origin)?;
        bag.recognition(&walk, &rec, model.labels())?;
        let at_time = time_of(&walk, at - 1);
        bag.path(
            "/srnpb/forecast",
            at_time,
            step_of(&walk, &model),
            &forecast,
        )?;
        bag.commit()?;
    } else {
        write_positions(&a.output, &forecast)?;
    }
    if quiet {
        return Ok(());
    }
    // The rows the walk really went on to, as far as it goes.
    let ahead = (seq.len() - at).min(forecast.len());
    let ade = match ahead {
        0 => String::new(),
        n => {
            let mean = (0..n)
                .map(|k| {
                    let (f, r) = (forecast.row(k), seq.row(at + k));
                    f.iter()
                        .zip(r)
                        .map(|(a, b)| (a - b) * (a - b))
                        .sum::<f64>()
                        .sqrt()
                })
                .sum::<f64>()
                / n as f64;
            format!(
                "; mean distance to the walk's next {n} rows {} {}",
                fixed(mean, 4),
                model.unit_or_default()
            )
        }
    };
    crate::output::say(&format!(
        "forecast {} steps after {at} rows of {}{ade} -> {}",
        forecast.len(),
        a.walk.display(),
        a.output.display()
    ));
    Ok(())
}
