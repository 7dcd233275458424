//! A recorded walk: time, ground-plane position and heading of the torso, with metadata.

use crate::{PathSpec, Result, WalkerOptions};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Where a trajectory came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(default)]
pub struct Metadata {
    /// The reference path walked, if known.
    pub path: Option<PathSpec>,
    /// The preset name, if the path was one.
    pub preset: Option<String>,
    /// The walker options (including the seed), if simulated here.
    pub options: Option<WalkerOptions>,
    /// Version of srnpb-sim that recorded (or read) it.
    pub version: String,
    /// Free text: who produced it (e.g. "srnpb-sim rapier walker" or a file name).
    pub source: Option<String>,
    /// The source had no time column, so `t` is the sample index, not seconds.
    pub untimed: bool,
    /// The frame the positions are in, for a recording read from a bag (written bags put
    /// srnpb's results in it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub frame: Option<String>,
    /// The stamp of `t = 0`, nanoseconds since the epoch, for a recording read from a bag: the
    /// times are kept relative to it because seconds since the epoch in an `f64` lose the
    /// stamps' nanoseconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_ns: Option<i64>,
}

/// Samples of the torso: `t` seconds, `x`, `y` metres, `heading` radians (continuous, not
/// wrapped), all of one length.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Sample times, seconds, increasing.
    pub t: Vec<f64>,
    /// Ground-plane x, metres.
    pub x: Vec<f64>,
    /// Ground-plane y, metres.
    pub y: Vec<f64>,
    /// Heading of the torso's forward axis, radians from +x, unwrapped.
    pub heading: Vec<f64>,
    /// Provenance.
    pub meta: Metadata,
}

impl Trajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.x.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// The positions as (x, y) rows.
    pub fn xy(&self) -> Vec<[f64; 2]> {
        self.x.iter().zip(&self.y).map(|(&x, &y)| [x, y]).collect()
    }

    /// Write `t,x,y,heading` with the metadata in a `# ` header, atomically (`-`: stdout).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<()> {
        Ok(srnpb_core::write_atomic(
            path.as_ref(),
            self.to_csv_string()?.as_bytes(),
        )?)
    }

    /// Read any CSV with at least `x` and `y` columns (`t`/`time` and `heading` optional);
    /// `-` is standard input, files over `srnpb_core::MAX_INPUT_MB` are refused.
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Trajectory> {
        Self::from_csv_str(&read_text(path.as_ref())?)
    }

    /// The CSV text `write_csv` writes.
    pub fn to_csv_string(&self) -> Result<String> {
        crate::csv::write(self)
    }

    /// Parse CSV text as `read_csv` does.
    pub fn from_csv_str(s: &str) -> Result<Trajectory> {
        crate::csv::read(s)
    }

    /// Read a CSV file with another delimiter, or one long table of several recordings split by
    /// an id column (`opts`); one recording per id, in the order the ids first appear.
    pub fn read_table(
        path: impl AsRef<Path>,
        opts: &crate::CsvOptions,
    ) -> Result<Vec<crate::Recording>> {
        Self::table_from_str(&read_text(path.as_ref())?, opts)
    }

    /// Parse CSV text as `read_table` does.
    pub fn table_from_str(s: &str, opts: &crate::CsvOptions) -> Result<Vec<crate::Recording>> {
        crate::csv::read_table(s, opts)
    }
}

/// A file's text, read within the input limits (`-` is stdin); errors name the file.
fn read_text(path: &Path) -> Result<String> {
    Ok(srnpb_core::read_text(path, srnpb_core::InputKind::Data)?)
}
