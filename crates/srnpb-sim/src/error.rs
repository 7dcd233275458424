//! The crate's error type.

use std::path::PathBuf;

/// Result with the crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

/// Everything that can go wrong; every message names the problem and the offending value.
#[derive(thiserror::Error, Debug)]
#[non_exhaustive]
pub enum Error {
    /// A path spec field is out of range (the message names field and value).
    #[error("invalid path: {0}")]
    InvalidPath(String),
    /// A walker option is out of range.
    #[error("invalid option {name} = {value}: {reason}")]
    InvalidOption {
        /// Option name as in the Python API.
        name: &'static str,
        /// The offending value.
        value: String,
        /// Why it is refused.
        reason: String,
    },
    /// No preset of that name.
    #[error("unknown preset {0:?} (known: sine, circle, line, sine2, circle2, line2)")]
    UnknownPreset(String),
    /// The walker fell (tipped over, torso too low), strayed from the path or got stuck.
    #[error("walk failed at t = {time:.3} s at ({x:.3}, {y:.3}) m: {reason}")]
    Fell {
        /// Simulated time of the fall, seconds.
        time: f64,
        /// Torso x at the fall, metres.
        x: f64,
        /// Torso y at the fall, metres.
        y: f64,
        /// What was detected.
        reason: String,
    },
    /// A malformed CSV row or header.
    #[error("CSV line {line}, column {column:?}: {message}")]
    Csv {
        /// 1-based line number in the file.
        line: u64,
        /// Column name (or "" if the problem is not in one column).
        column: String,
        /// What is wrong.
        message: String,
    },
    /// Reading or writing a file failed.
    #[error("I/O error on {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The walk stopped because its `Cancel` asked it to (Ctrl-C); no trajectory.
    #[error("simulation cancelled before the end (Ctrl-C or a cancel request)")]
    Cancelled,
    /// The shared reader or writer of srnpb-core refused a file (too large, binary); the
    /// message names it.
    #[error(transparent)]
    File(srnpb_core::Error),
    /// A ROS 2 bag could not be read as asked (damaged container, foreign message type, missing
    /// topic or frame) or written; the message names the topic and what was expected.
    #[error("{0}")]
    Bag(String),
    /// Drawing a figure failed.
    #[error("plot failed: {0}")]
    Plot(String),
}

impl From<srnpb_core::Error> for Error {
    /// I/O errors keep their kind and path, a cancel stays a cancel.
    fn from(e: srnpb_core::Error) -> Error {
        match e {
            srnpb_core::Error::Io { path, source } => Error::Io { path, source },
            srnpb_core::Error::Cancelled => Error::Cancelled,
            other => Error::File(other),
        }
    }
}
