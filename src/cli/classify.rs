//! `srnpb classify`: the trained label of whole recordings, by the model's shape network.

use std::path::PathBuf;

use clap::Args;

use super::data::{InputArgs, load_model, read_walk};
use super::error::{CliError, Result};
use super::interrupt;
use crate::output::{Csv, num};

/// Arguments of `srnpb classify`.
#[derive(Args, Debug)]
pub struct ClassifyArgs {
    /// Trained model (JSON from `srnpb train`, two or more labels).
    pub model: PathBuf,
    /// Recordings to classify (CSV with x,y columns, or bags `.mcap` with --topic; any scale,
    /// rate and speed).
    #[arg(required = true)]
    pub recordings: Vec<PathBuf>,
    /// Write one row per recording (file,label,confidence,error) to this CSV.
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub input: InputArgs,
}

/// Run `srnpb classify`.
pub fn run(a: &ClassifyArgs, quiet: bool) -> Result<()> {
    let model = load_model(&a.model)?;
    let input = a.input.input()?;
    let mut table = Csv::new(&["file", "label", "confidence", "error"])?;
    let cancel = interrupt::cancel();
    for path in &a.recordings {
        // Classification resamples by arc length itself: the sample period does not matter.
        let walk = read_walk(path, &input)?;
        // A model that cannot classify (no shape network) is the model file's fault.
        let c = model.classify_with(&walk.seq, &cancel).map_err(|e| {
            let blame = match e {
                srnpb_core::Error::ModelFormat(_) => &a.model,
                _ => path,
            };
            CliError::from(e).in_file(blame)
        })?;
        let label = model
            .labels()
            .iter()
            .position(|l| *l == c.label)
            .unwrap_or(0);
        let confidence = c.confidence[label];
        if !(confidence.is_finite() && c.error.is_finite()) {
            return Err(CliError::InFile {
                path: a.model.clone(),
                message: format!(
                    "classifying {} gave confidence {confidence} and error {}: the shape \
                     network's numbers overflow (is the model file damaged?); nothing written",
                    path.display(),
                    c.error
                ),
            });
        }
        if !quiet {
            crate::output::say(&format!(
                "{}: {} (confidence {confidence:.2}, error {:.3e})",
                path.display(),
                c.label,
                c.error
            ));
        }
        table.row(&[
            path.display().to_string(),
            c.label.clone(),
            num(confidence),
            num(c.error),
        ])?;
    }
    if let Some(out) = &a.output {
        table.write(out)?;
    }
    Ok(())
}
