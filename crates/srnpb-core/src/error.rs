//! The one error type of the core crate.

use std::path::PathBuf;

/// Result alias used by every fallible function of the crate.
pub type Result<T> = std::result::Result<T, Error>;

/// Everything that can go wrong; each message names the problem and the offending value.
#[derive(thiserror::Error, Debug)]
#[non_exhaustive]
pub enum Error {
    /// The training set holds no sequences.
    #[error("no training sequences given")]
    NoSequences,
    /// A label is the empty string.
    #[error("a sequence label is empty")]
    EmptyLabel,
    /// A label the model was not trained on.
    #[error("unknown label {0:?}")]
    UnknownLabel(String),
    /// A sequence without rows.
    #[error("{} is empty", sequence_name(label))]
    EmptySequence {
        /// Label of the sequence ("" where there is none).
        label: String,
    },
    /// A sequence with fewer rows than needed.
    #[error("{} has {len} rows, needs at least {min}", sequence_name(label))]
    TooShort {
        /// Label of the sequence ("" where there is none).
        label: String,
        /// Rows given.
        len: usize,
        /// Rows needed.
        min: usize,
    },
    /// Widths (dimensions) that do not match.
    #[error("{what}: expected width {expected}, got {got}")]
    WidthMismatch {
        /// What was being checked.
        what: String,
        /// Width needed.
        expected: usize,
        /// Width given.
        got: usize,
    },
    /// Sequences whose row counts do not match.
    #[error("{what}: expected {expected} rows, got {got}")]
    LengthMismatch {
        /// What was being checked.
        what: String,
        /// Rows needed.
        expected: usize,
        /// Rows given.
        got: usize,
    },
    /// A NaN or infinite value.
    #[error("{what}: the value at {} is not finite", position(*index, *dim))]
    NonFinite {
        /// Where the value was found.
        what: String,
        /// Flat (row-major) element index.
        index: usize,
        /// Values per row (1 for a plain vector), so the message can name row and column.
        dim: usize,
    },
    /// A value beyond [`MAX_NETWORK_VALUE`] in the network's units: data far larger than the
    /// model's training data (another unit), whose squared errors would overflow.
    #[error(
        "{what}: the value at {} is {value:e}, beyond the ±{MAX_NETWORK_VALUE:e} a network takes \
         (its training data spans about ±1 there: is the data in another unit?)",
        position(*index, *dim)
    )]
    OutOfScale {
        /// Where the value was found.
        what: String,
        /// Flat (row-major) element index.
        index: usize,
        /// Values per row (1 for a plain vector).
        dim: usize,
        /// The value, in network units.
        value: f64,
    },
    /// A PB vector of the wrong length.
    #[error("PB vector has {got} values, the model has {expected} PB units")]
    PbLength {
        /// PB units of the model.
        expected: usize,
        /// Values given.
        got: usize,
    },
    /// A configuration or call parameter out of its range.
    #[error("invalid parameter {name} = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// The offending value, printed.
        value: String,
        /// What the value must satisfy.
        reason: String,
    },
    /// The training loss became NaN or infinite, or grew far past where it started; no model
    /// is returned.
    #[error(
        "training diverged at epoch {epoch} ({reason}); lower the learning rate eta_bp (--eta-bp, \
         now {eta_bp:?}) or eta_pb (--eta-pb, now {eta_pb:?})"
    )]
    Diverged {
        /// Epoch (1-based) in which it happened.
        epoch: usize,
        /// What was seen: a non-finite value, or the loss and how far it grew.
        reason: String,
        /// The weights' learning rate of the run.
        eta_bp: f64,
        /// The PB learning rate of the run.
        eta_pb: f64,
    },
    /// A file could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// An input file refused before parsing: too large, binary, not UTF-8.
    #[error("{}: {message}", path.display())]
    Input {
        /// The file (`-` for standard input).
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A model file that is broken or not a srnpb model.
    #[error("not a valid srnpb model file: {0}")]
    ModelFormat(String),
    /// A long call stopped because its [`crate::Cancel`] asked it to; no partial result.
    #[error("cancelled before the end (Ctrl-C or a cancel request); nothing was returned")]
    Cancelled,
    /// A model file of another format version.
    #[error("model file has format version {found}, this library reads version {expected}")]
    ModelVersion {
        /// Version in the file.
        found: u32,
        /// Version this library writes.
        expected: u32,
    },
}

impl Error {
    /// Shorthand for [`Error::InvalidParameter`].
    pub(crate) fn param(name: &'static str, value: impl std::fmt::Debug, reason: &str) -> Error {
        // Debug, not Display: an f64 of 1e308 prints as `1e308`, not as 309 digits.
        Error::InvalidParameter {
            name,
            value: format!("{value:?}"),
            reason: reason.to_string(),
        }
    }
}

/// "the sequence" or `sequence "label"` for messages.
fn sequence_name(label: &str) -> String {
    if label.is_empty() {
        "the sequence".to_string()
    } else {
        format!("sequence {label:?}")
    }
}

/// "row r, column c" of a flat index into rows of `dim` values, or "index i" for a vector.
fn position(index: usize, dim: usize) -> String {
    if dim > 1 {
        format!("row {}, column {}", index / dim, index % dim)
    } else {
        format!("index {index}")
    }
}

/// Index of the first non-finite value, if any.
pub(crate) fn first_non_finite(values: &[f64]) -> Option<usize> {
    values.iter().position(|v| !v.is_finite())
}

/// Refuses a slice with a NaN or infinity, naming `what`.
pub(crate) fn check_finite(what: &str, values: &[f64]) -> Result<()> {
    check_finite_rows(what, values, 1)
}

/// Refuses rows of `dim` values with a NaN or infinity, naming `what`, row and column.
pub(crate) fn check_finite_rows(what: &str, values: &[f64], dim: usize) -> Result<()> {
    match first_non_finite(values) {
        Some(index) => Err(Error::NonFinite {
            what: what.to_string(),
            index,
            dim,
        }),
        None => Ok(()),
    }
}

/// Largest magnitude taken in network units. The training data spans about ±1 there, so a value
/// this large is data in another unit than the model's; the square of a value past 1e154
/// overflows, and recognition sums squared errors over its window.
pub const MAX_NETWORK_VALUE: f64 = 1e100;

/// Refuses network-unit rows of `dim` values that are not finite or beyond
/// [`MAX_NETWORK_VALUE`], naming `what`, row and column.
pub(crate) fn check_network_rows(what: &str, values: &[f64], dim: usize) -> Result<()> {
    check_finite_rows(what, values, dim)?;
    match values.iter().position(|v| v.abs() > MAX_NETWORK_VALUE) {
        Some(index) => Err(Error::OutOfScale {
            what: what.to_string(),
            index,
            dim,
            value: values[index],
        }),
        None => Ok(()),
    }
}
