//! `srnpb generate`: closed-loop generation from a trained pattern's PB or a given PB vector.

use std::path::{Path, PathBuf};

use clap::Args;
use srnpb_core::{Model, PbChoice, Sequence};
use srnpb_sim::plot::{Series, line_chart};

use super::data::{InputArgs, ReadFor, load_model, points, read_walk_for};
use super::error::{CliError, Result, usage};
use super::interrupt;
use crate::traces::write_positions;

/// Arguments of `srnpb generate`.
#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// Trained model (JSON from `srnpb train`).
    pub model: PathBuf,
    /// Generate the pattern trained under this label.
    #[arg(long, short, conflicts_with_all = ["pb", "like"])]
    pub label: Option<String>,
    /// Or generate from this PB vector (comma-separated PB outputs).
    #[arg(
        long,
        value_delimiter = ',',
        allow_hyphen_values = true,
        conflicts_with = "like"
    )]
    pub pb: Option<Vec<f64>>,
    /// Or generate a walk like this one (CSV): the course networks' PBs are fitted to it, and
    /// its first rows (the model's window) are the primer.
    #[arg(long, conflicts_with_all = ["start", "primer"])]
    pub like: Option<PathBuf>,
    /// Number of steps to generate.
    #[arg(long, default_value_t = 300)]
    pub steps: usize,
    /// Start position x,y (the training walks' units).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, default_values_t = [0.0, 0.0])]
    pub start: Vec<f64>,
    /// Or start from the first rows of this walk (CSV), which warm the network's context up.
    #[arg(long, conflicts_with = "start")]
    pub primer: Option<PathBuf>,
    /// How many rows of `--primer` or `--like` warm the network's context up, after resampling
    /// to the model's sample period (default: 10 of `--primer`, the model's recognition window
    /// of `--like`).
    #[arg(long)]
    pub primer_rows: Option<usize>,
    /// Use the primer at its own sample period even when the model was trained at another.
    #[arg(long, requires = "primer")]
    pub no_resample: bool,
    /// Output CSV (step,x,y).
    #[arg(long, short)]
    pub output: PathBuf,
    /// Also draw the generated trajectory (SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub input: InputArgs,
}

/// Run `srnpb generate`.
pub fn run(a: &GenerateArgs, quiet: bool) -> Result<()> {
    let model = load_model(&a.model)?;
    if a.primer.is_none() && a.start.len() != model.dim() {
        return Err(usage(format!(
            "--start has {} values but the model works in {} coordinates",
            a.start.len(),
            model.dim()
        )));
    }
    let how = ReadFor {
        input: a.input.input()?,
        keep_rate: a.no_resample,
        quiet,
    };
    if let Some(path) = &a.like {
        let walk = read_walk_for(path, &model, &how)?.seq;
        if walk.len() < 2 {
            return Err(usage(format!(
                "--like {} has {} row: a walk to follow needs a primer row and a row after it",
                path.display(),
                walk.len()
            )));
        }
        // One row at least is left for the course to be fitted to.
        let rows = primer_rows(
            a.primer_rows,
            model.primer_rows(walk.len()),
            walk.len().saturating_sub(1),
            path,
        )?;
        let fit = model
            .fit_course_with(&walk, rows, &interrupt::cancel())
            .map_err(|e| CliError::from(e).in_file(path))?;
        let primer = Sequence::new(walk.dim(), walk.as_slice()[..rows * walk.dim()].to_vec())?;
        let name = format!(
            "the course fitted to {} (from {}'s: RMS distance {:.4} -> {:.4})",
            path.display(),
            fit.label,
            fit.label_rmse,
            fit.rmse
        );
        return finish(a, &model, &PbChoice::Course(fit.pbs), &primer, &name, quiet);
    }
    let (choice, name) = match (&a.label, &a.pb) {
        (Some(l), _) => (PbChoice::Label(l.clone()), l.clone()),
        (None, Some(v)) => (PbChoice::Vector(v.clone()), "given PB".to_string()),
        (None, None) => {
            return Err(usage(
                "no pattern to generate: give --label NAME (a trained label), --pb P1,P2,... \
                 (a PB vector) or --like WALK.csv (a walk to follow)",
            ));
        }
    };
    let primer = match &a.primer {
        Some(path) => {
            let walk = read_walk_for(path, &model, &how)?.seq;
            let rows = primer_rows(a.primer_rows, DEFAULT_PRIMER_ROWS, walk.len(), path)?;
            Sequence::new(walk.dim(), walk.as_slice()[..rows * walk.dim()].to_vec())?
        }
        None if a.primer_rows.is_some() => {
            return Err(usage(
                "--primer-rows counts rows of --primer or --like: give one of them, or drop it",
            ));
        }
        None => Sequence::new(model.dim(), a.start.clone())?,
    };
    finish(a, &model, &choice, &primer, &name, quiet)
}

/// Rows of `--primer` used when `--primer-rows` is not given (at most the walk's).
const DEFAULT_PRIMER_ROWS: usize = 10;

/// The primer rows of the walk at `path`: `given` (1 to `most`), or `default` capped at `most`.
fn primer_rows(given: Option<usize>, default: usize, most: usize, path: &Path) -> Result<usize> {
    match given {
        None => Ok(default.min(most)),
        Some(0) => Err(usage("--primer-rows must be at least 1")),
        Some(n) if n > most => Err(usage(format!(
            "--primer-rows {n}: {} gives {most} primer rows at most (at the model's sample \
             period); give 1 to {most}",
            path.display()
        ))),
        Some(n) => Ok(n),
    }
}

/// Generate, write the CSV (and the plot) and say what was done.
fn finish(
    a: &GenerateArgs,
    model: &Model,
    choice: &PbChoice,
    primer: &Sequence,
    name: &str,
    quiet: bool,
) -> Result<()> {
    let generated = model.generate_with(choice, a.steps, primer, &interrupt::cancel())?;
    write_positions(&a.output, &generated)?;
    if let Some(svg) = &a.plot {
        let pts = points(&generated);
        let title = format!("generated from {name}");
        let series = [Series {
            name: "generated",
            points: &pts,
            dashed: false,
        }];
        line_chart(svg, &title, "x", "y", &series, true)?;
    }
    if quiet {
        return Ok(());
    }
    crate::output::say(&format!(
        "generated {} steps from {name} -> {}",
        generated.len(),
        a.output.display()
    ));
    Ok(())
}
