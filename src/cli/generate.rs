//! `srnpb generate`: closed-loop generation from a trained pattern's PB or a given PB vector.

use std::path::PathBuf;

use clap::Args;
use srnpb_core::{PbChoice, Sequence};
use srnpb_sim::plot::{Series, line_chart};

use super::data::{InputArgs, ReadFor, load_model, points, read_walk_for};
use super::error::{Result, usage};
use super::interrupt;
use crate::traces::write_positions;

/// Arguments of `srnpb generate`.
#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// Trained model (JSON from `srnpb train`).
    pub model: PathBuf,
    /// Generate the pattern trained under this label.
    #[arg(long, short, conflicts_with = "pb", required_unless_present = "pb")]
    pub label: Option<String>,
    /// Or generate from this PB vector (comma-separated PB outputs).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub pb: Option<Vec<f64>>,
    /// Number of steps to generate.
    #[arg(long, default_value_t = 300)]
    pub steps: usize,
    /// Start position x,y (the training walks' units).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, default_values_t = [0.0, 0.0])]
    pub start: Vec<f64>,
    /// Or start from the first rows of this walk (CSV), which warm the network's context up.
    #[arg(long, conflicts_with = "start")]
    pub primer: Option<PathBuf>,
    /// How many rows of `--primer` to use (after resampling it to the model's sample period).
    #[arg(long, default_value_t = 10, requires = "primer")]
    pub primer_rows: usize,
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
    let (choice, name) = match (&a.label, &a.pb) {
        (Some(l), _) => (PbChoice::Label(l.clone()), l.clone()),
        (None, Some(v)) => (PbChoice::Vector(v.clone()), "given PB".to_string()),
        (None, None) => return Err(usage("give --label or --pb")),
    };
    let primer = match &a.primer {
        Some(path) => {
            let how = ReadFor {
                csv: a.input.csv()?,
                keep_rate: a.no_resample,
                quiet,
            };
            let walk = read_walk_for(path, &model, &how)?.seq;
            if a.primer_rows == 0 {
                return Err(usage("--primer-rows must be at least 1"));
            }
            let rows = a.primer_rows.min(walk.len());
            Sequence::new(walk.dim(), walk.as_slice()[..rows * walk.dim()].to_vec())?
        }
        None => Sequence::new(model.dim(), a.start.clone())?,
    };
    let generated = model.generate_with(&choice, a.steps, &primer, &interrupt::cancel())?;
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
