//! Walk files in, sequences out: the bridge between the simulator's CSV and the network.

use std::path::{Path, PathBuf};

use clap::Args;
use srnpb_core::{Model, Sequence, resample, sample_period};
use srnpb_sim::{CsvOptions, Trajectory};

use super::error::{CliError, Result, usage};

/// How input CSV files are read.
#[derive(Args, Debug, Clone)]
pub struct InputArgs {
    /// Field delimiter of the input CSV files (one ASCII character; `\t` for tabs).
    #[arg(long, default_value = ",")]
    pub delimiter: String,
}

impl InputArgs {
    /// The delimiter as the byte the CSV reader takes.
    pub fn delimiter(&self) -> Result<u8> {
        match self.delimiter.as_str() {
            "\\t" | "\t" => Ok(b'\t'),
            d if d.len() == 1 && d.is_ascii() && d != "\"" && d != "#" => Ok(d.as_bytes()[0]),
            d => Err(usage(format!(
                "--delimiter: expected one ASCII character other than '\"' and '#', got {d:?}"
            ))),
        }
    }
}

/// A training recording: its label, a name for messages, and its rows.
pub struct Labelled {
    /// The PB it trains.
    pub label: String,
    /// The file, or `file[id]` for a recording of a long table.
    pub name: PathBuf,
    /// Positions and times.
    pub walk: Walk,
}

/// The recordings of `files`: one per file (labels from `labels`, one per file, or the file
/// names), or with `id` every file is a long table split by that column, labelled by the one
/// column named in `labels` or, without it, by the id.
pub fn read_recordings(
    files: &[PathBuf],
    labels: &[String],
    id: Option<&str>,
    delimiter: u8,
) -> Result<Vec<Labelled>> {
    let Some(id) = id else {
        if !labels.is_empty() && labels.len() != files.len() {
            return Err(usage(format!(
                "{} labels for {} walk files: give one label per file or none",
                labels.len(),
                files.len()
            )));
        }
        return files
            .iter()
            .enumerate()
            .map(|(i, path)| {
                Ok(Labelled {
                    label: labels.get(i).cloned().unwrap_or_else(|| label_of(path)),
                    name: path.clone(),
                    walk: read_walk(path, delimiter)?,
                })
            })
            .collect();
    };
    if labels.len() > 1 {
        return Err(usage(format!(
            "with --id, --label names the one label column, got {labels:?}"
        )));
    }
    let opts = CsvOptions {
        delimiter,
        id: Some(id.to_string()),
        label: labels.first().cloned(),
    };
    let mut out = Vec::new();
    for path in files {
        let table =
            Trajectory::read_table(path, &opts).map_err(|e| CliError::from(e).in_file(path))?;
        for rec in table {
            let name = PathBuf::from(format!("{}[{}]", path.display(), rec.id));
            out.push(Labelled {
                label: rec.label.unwrap_or_else(|| rec.id.clone()),
                walk: walk_of(&rec.trajectory).map_err(|e| e.in_file(&name))?,
                name,
            });
        }
    }
    Ok(out)
}

/// Relative difference of two sample periods above which a walk is resampled: below it the
/// model's per-step dynamics hardly change, and a recorder's clock may drift that much.
const PERIOD_TOLERANCE: f64 = 0.01;

/// Whether a walk sampled every `own` seconds is resampled for a model trained at `period`.
pub fn needs_resampling(own: f64, period: f64) -> bool {
    (own - period).abs() > PERIOD_TOLERANCE * period
}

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
    /// with the file's name unless `quiet`; a walk without a period is left as it is.
    pub fn conform(&mut self, path: &Path, period: f64, quiet: bool) -> Result<()> {
        let (Some(own), Some(times)) = (self.period()?, &self.times) else {
            return Ok(());
        };
        if !needs_resampling(own, period) {
            return Ok(());
        }
        let seq =
            resample(times, &self.seq, period).map_err(|e| CliError::from(e).in_file(path))?;
        let t0 = times[0];
        self.times = Some((0..seq.len()).map(|k| t0 + k as f64 * period).collect());
        self.seq = seq;
        if quiet {
            return Ok(());
        }
        crate::output::say(&format!(
            "resampled {} from {:.1} ms to {:.1} ms steps",
            path.display(),
            1e3 * own,
            1e3 * period
        ));
        Ok(())
    }
}

/// How a walk is read for a model: its delimiter, whether to keep its own sample period, and
/// whether to stay silent about resampling.
#[derive(Clone, Copy, Debug)]
pub struct ReadFor {
    /// CSV field delimiter.
    pub delimiter: u8,
    /// Keep the walk's own sample period.
    pub keep_rate: bool,
    /// No message on stdout.
    pub quiet: bool,
}

/// Read a walk and bring it to `model`'s sample period, unless `keep_rate` or the model has none.
pub fn read_walk_for(path: &Path, model: &Model, how: ReadFor) -> Result<Walk> {
    let mut walk = read_walk(path, how.delimiter)?;
    if let (false, Some(p)) = (how.keep_rate, model.sample_period()) {
        walk.conform(path, p, how.quiet)?;
    }
    Ok(walk)
}

/// Read a walk (any CSV with x,y columns, optionally t in seconds); errors name the file.
pub fn read_walk(path: &Path, delimiter: u8) -> Result<Walk> {
    let opts = CsvOptions {
        delimiter,
        ..CsvOptions::default()
    };
    Trajectory::read_table(path, &opts)
        .map_err(CliError::from)
        .and_then(|mut table| walk_of(&table.remove(0).trajectory))
        .map_err(|e| e.in_file(path))
}

/// A trajectory's positions, and its times unless it had none.
fn walk_of(traj: &Trajectory) -> Result<Walk> {
    Ok(Walk {
        seq: walk_sequence(traj)?,
        times: (!traj.meta.untimed).then(|| traj.t.clone()),
    })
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
