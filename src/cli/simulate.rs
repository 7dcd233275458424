//! `srnpb simulate`: walk a path and record the trajectory.

use std::path::PathBuf;

use clap::Args;
use srnpb_sim::{PRESETS, plot};

use super::error::Result;
use super::interrupt;
use super::walker::{WalkerArgs, parse_path};

/// Arguments of `srnpb simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// A preset (sine, circle, line, sine2, circle2, line2), a JSON path file, or inline JSON.
    pub path: String,
    #[command(flatten)]
    pub walker: WalkerArgs,
    /// Output CSV (t,x,y,heading; metadata in `#` comment lines).
    #[arg(long, short)]
    pub output: PathBuf,
    /// Also draw the walked trajectory over the reference path (SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// Run `srnpb simulate`.
pub fn run(a: &SimulateArgs) -> Result<()> {
    let spec = parse_path(&a.path)?;
    let opts = a.walker.options()?;
    let mut traj = srnpb_sim::simulate_with(&spec, &opts, &interrupt::cancel())?;
    if PRESETS.contains(&a.path.as_str()) {
        traj.meta.preset = Some(a.path.clone());
    }
    traj.write_csv(&a.output)?;
    if let Some(svg) = &a.plot {
        plot::walk(svg, &traj, Some(&spec))?;
    }
    let (t_end, n) = (traj.t.last().copied().unwrap_or(0.0), traj.len());
    let name = if PRESETS.contains(&a.path.as_str()) {
        a.path.as_str()
    } else {
        "the path"
    };
    crate::output::say(&format!(
        "walked {name}: {n} samples over {t_end:.1} s -> {}",
        a.output.display()
    ));
    Ok(())
}
