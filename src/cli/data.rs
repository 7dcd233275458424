//! Walk files in, sequences out: the bridge between the simulator's CSV and the network.

use std::path::Path;

use srnpb_core::{Model, Sequence};
use srnpb_sim::Trajectory;

use super::error::{CliError, Result};

/// Read a walk (any CSV with x,y columns, metres) as a network sequence; errors name the file.
pub fn read_walk(path: &Path) -> Result<Sequence> {
    Trajectory::read_csv(path)
        .map_err(CliError::from)
        .and_then(|traj| walk_sequence(&traj))
        .map_err(|e| e.in_file(path))
}

/// Load a model file; errors name the file.
pub fn load_model(path: &Path) -> Result<Model> {
    Model::load(path).map_err(|e| CliError::from(e).in_file(path))
}

/// A trajectory's ground-plane positions as a sequence.
pub fn walk_sequence(traj: &Trajectory) -> Result<Sequence> {
    Ok(Sequence::from_xy(&traj.xy())?)
}

/// The default label of a walk file: its name without directory and extension.
pub fn label_of(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A sequence's rows as (x, y) points for plots; the first two coordinates.
pub fn points(seq: &Sequence) -> Vec<[f64; 2]> {
    (0..seq.len())
        .map(|t| {
            let r = seq.row(t);
            [r[0], r.get(1).copied().unwrap_or(0.0)]
        })
        .collect()
}
