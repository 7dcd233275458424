//! `srnpb simulate`: walk a path and record the trajectory.

use std::path::{Path, PathBuf};

use clap::Args;
use srnpb_sim::{PRESETS, PathSpec, plot};

use super::data::{Input, InputArgs, is_mcap, read_walk};
use super::error::{CliError, Result, usage};
use super::interrupt;
use super::walker::{WalkerArgs, parse_path};

/// Arguments of `srnpb simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// A preset (sine, circle, line, sine2, circle2, line2), a JSON path file, or inline JSON.
    #[arg(required_unless_present = "points")]
    pub path: Option<String>,
    /// Or walk through the x,y rows of this CSV (any walk or plan file, metres), smoothed to the
    /// nearest path the walker can follow (see the `waypoints` path kind).
    #[arg(long, conflicts_with = "path")]
    pub points: Option<PathBuf>,
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub walker: WalkerArgs,
    /// Output CSV (t,x,y,heading; metadata in `#` comment lines), or a ROS 2 bag for a name
    /// ending in `.mcap` (`/walker/pose` PoseStamped, `/walker/odom` Odometry, frame `odom`).
    #[arg(long, short)]
    pub output: PathBuf,
    /// Also draw the walked trajectory over the reference path (SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

/// A waypoints path through the x,y rows of a CSV file; errors name the file.
fn waypoints(path: &Path, input: &Input) -> Result<PathSpec> {
    let points = read_walk(path, input)?
        .seq
        .as_slice()
        .chunks_exact(2)
        .map(|r| [r[0], r[1]])
        .collect();
    let spec = PathSpec::Waypoints { points };
    spec.validate()
        .map_err(|e| CliError::from(e).in_file(path))?;
    Ok(spec)
}

/// Run `srnpb simulate`.
pub fn run(a: &SimulateArgs, quiet: bool) -> Result<()> {
    let (spec, arg) = match (&a.path, &a.points) {
        (_, Some(csv)) => (waypoints(csv, &a.input.input()?)?, ""),
        (Some(p), None) => (parse_path(p)?, p.as_str()),
        (None, None) => return Err(usage("give a path or --points")),
    };
    let opts = a.walker.options()?;
    let mut traj = srnpb_sim::simulate_with(&spec, &opts, &interrupt::cancel())?;
    if PRESETS.contains(&arg) {
        traj.meta.preset = Some(arg.to_string());
    }
    if is_mcap(&a.output) {
        traj.write_bag(&a.output)?;
    } else {
        traj.write_csv(&a.output)?;
    }
    if let Some(svg) = &a.plot {
        plot::walk(svg, &traj, Some(&spec))?;
    }
    if quiet {
        return Ok(());
    }
    let (t_end, n) = (traj.t.last().copied().unwrap_or(0.0), traj.len());
    let name = if PRESETS.contains(&arg) {
        arg
    } else {
        "the path"
    };
    crate::output::say(&format!(
        "walked {name}: {n} samples over {t_end:.1} s -> {}",
        a.output.display()
    ));
    Ok(())
}
