//! `srnpb imitate`: walker B recognises walker A's walk and walks it itself, from its own pose.

use std::path::PathBuf;

use clap::Args;
use srnpb::imitate::{ImitationOptions, Pose, imitate_with};
use srnpb_sim::bag::{ResultBag, step_of, time_of};

use super::data::{InputArgs, ReadFor, is_mcap, load_model, read_placed_walk_for};
use super::error::{CliError, Result, usage};
use super::interrupt;
use super::recogniser::RecogniserArgs;
use super::walker::WalkerArgs;
use crate::figures;
use crate::output::fixed;
use crate::traces::write_series;

/// Arguments of `srnpb imitate`.
#[derive(Args, Debug)]
pub struct ImitateArgs {
    /// Trained model (JSON from `srnpb train`).
    pub model: PathBuf,
    /// Walker A's walk to imitate (CSV with x,y columns, metres, or a bag `.mcap` with --topic).
    pub observed: PathBuf,
    /// Output CSV `series,step,x,y`: the observed walk, B's plan and B's walk, in A's frame; or,
    /// for a name ending in `.mcap`, a ROS 2 bag: the recognition of A's walk step by step, as
    /// `recognise` writes it, and the Paths `/srnpb/plan` and `/srnpb/walked`.
    #[arg(long, short)]
    pub output: PathBuf,
    /// Walker B's start pose x,y,heading (m, m, radians) in A's frame (default: 1 m to the right
    /// of A's start, turned 90 degrees left).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub start: Option<Vec<f64>>,
    /// Also draw A's walk, the plan and B's walk (SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// How the walk is recognised.
    #[command(flatten)]
    pub recogniser: RecogniserArgs,
    /// Walker B's options.
    #[command(flatten)]
    pub walker: WalkerArgs,
    /// Use the walk at its own sample period even when the model was trained at another.
    #[arg(long)]
    pub no_resample: bool,
    #[command(flatten)]
    pub input: InputArgs,
}

/// Run `srnpb imitate`.
pub fn run(a: &ImitateArgs, quiet: bool) -> Result<()> {
    let model = load_model(&a.model)?;
    let how = ReadFor {
        input: a.input.input()?,
        keep_rate: a.no_resample,
        quiet,
    };
    let (walk, origin) = read_placed_walk_for(&a.observed, &model, &how)?;
    let seen = &walk.seq;
    let start = match a.start.as_deref() {
        None => None,
        Some(&[x, y, heading]) => Some(Pose { x, y, heading }),
        Some(v) => {
            return Err(usage(format!(
                "--start takes x,y,heading (3 values), got {}",
                v.len()
            )));
        }
    };
    let opts = ImitationOptions {
        start,
        walker: a.walker.options()?,
        recogniser: a.recogniser.options()?,
    };
    let done = imitate_with(&model, seen, &opts, &interrupt::cancel())
        .map_err(|e| CliError::from(e).values_in(&a.observed))?;
    let act = &done.act;
    if is_mcap(&a.output) {
        let mut bag = ResultBag::create(&a.output, origin)?;
        // What B saw, step by step as `recognise` writes it: its last label and PB are what
        // B walks from.
        bag.recognition(&walk, &done.recognition, model.labels())?;
        // B sets off when A's walk has been seen, at A's sample period.
        let end = time_of(&walk, seen.len().saturating_sub(1));
        let step = step_of(&walk, &model);
        bag.path("/srnpb/plan", end, step, &act.plan)?;
        bag.path("/srnpb/walked", end, step, &act.walked)?;
        bag.commit()?;
    } else {
        write_series(
            &a.output,
            &[
                ("observed", seen),
                ("plan", &act.plan),
                ("walked", &act.walked),
            ],
        )?;
    }
    if let Some(svg) = &a.plot {
        let title = format!(
            "imitating {} (recognised {})",
            a.observed.display(),
            done.label
        );
        figures::imitation(svg, &title, seen, &act.plan, &act.walked)?;
    }
    if quiet {
        return Ok(());
    }
    let s = act.score;
    crate::output::say(&format!(
        "recognised {} (PB {}); walker B from ({}, {}, {} rad) walked {} samples: mean \
         distance {} m, end error {} m, length ratio {} -> {}",
        done.label,
        done.pb
            .iter()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join(","),
        fixed(act.start.x, 3),
        fixed(act.start.y, 3),
        fixed(act.start.heading, 3),
        act.walked.len(),
        fixed(s.mean_dist, 4),
        fixed(s.end_error, 4),
        fixed(s.length_ratio, 3),
        a.output.display()
    ));
    Ok(())
}
