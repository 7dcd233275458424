//! Walk files in, sequences out: the bridge between the simulator's CSV and the network.

use std::path::Path;

use srnpb_core::{Model, Sequence, resample, sample_period};
use srnpb_sim::Trajectory;

use super::error::{CliError, Result};

/// Relative difference of two sample periods above which a walk is resampled: below it the
/// model's per-step dynamics hardly change, and a recorder's clock may drift that much.
const PERIOD_TOLERANCE: f64 = 0.01;

/// A walk as read: its positions, and the seconds of each row when the file had a time column.
pub struct Walk {
    /// Positions, one row per sample.
    pub seq: Sequence,
    /// Sample times (s), None for a file without a time column.
    pub times: Option<Vec<f64>>,
}

impl Walk {
    /// The median step of the times; None without times or with a single row.
    pub fn period(&self) -> Result<Option<f64>> {
        match &self.times {
            Some(t) if t.len() >= 2 => Ok(Some(sample_period(t)?)),
            _ => Ok(None),
        }
    }

    /// Resample to `period` when the walk's own differs by more than 1 %, saying so on stdout
    /// with the file's name; a walk without a period is left as it is.
    pub fn conform(&mut self, path: &Path, period: f64) -> Result<()> {
        let (Some(own), Some(times)) = (self.period()?, &self.times) else {
            return Ok(());
        };
        if (own - period).abs() <= PERIOD_TOLERANCE * period {
            return Ok(());
        }
        let seq =
            resample(times, &self.seq, period).map_err(|e| CliError::from(e).in_file(path))?;
        let t0 = times[0];
        self.times = Some((0..seq.len()).map(|k| t0 + k as f64 * period).collect());
        self.seq = seq;
        crate::output::say(&format!(
            "resampled {} from {:.1} ms to {:.1} ms steps",
            path.display(),
            1e3 * own,
            1e3 * period
        ));
        Ok(())
    }
}

/// Read a walk and bring it to `model`'s sample period, unless `keep_rate` or the model has none.
pub fn read_walk_for(path: &Path, model: &Model, keep_rate: bool) -> Result<Walk> {
    let mut walk = read_walk(path)?;
    if let (false, Some(p)) = (keep_rate, model.sample_period()) {
        walk.conform(path, p)?;
    }
    Ok(walk)
}

/// Read a walk (any CSV with x,y columns, metres, optionally t in seconds); errors name the file.
pub fn read_walk(path: &Path) -> Result<Walk> {
    Trajectory::read_csv(path)
        .map_err(CliError::from)
        .and_then(|traj| {
            Ok(Walk {
                seq: walk_sequence(&traj)?,
                times: (!traj.meta.untimed).then_some(traj.t),
            })
        })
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
