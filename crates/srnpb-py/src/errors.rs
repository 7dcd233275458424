//! The Python exception hierarchy and the mapping of core and simulator errors onto it.
//!
//! Every srnpb problem with a value is an `SrnpbError`, itself a `ValueError`, so callers can catch
//! either; I/O problems become the built-in `OSError` family (`FileNotFoundError`, ...).

use pyo3::create_exception;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyValueError};
use pyo3::prelude::*;

create_exception!(
    srnpb,
    SrnpbError,
    PyValueError,
    "Base class of srnpb errors (a ValueError)."
);
create_exception!(
    srnpb,
    DataError,
    SrnpbError,
    "Input data with the wrong shape, length, labels or non-finite values."
);
create_exception!(
    srnpb,
    ParameterError,
    SrnpbError,
    "An invalid setting: configuration, walker option, path or preset."
);
create_exception!(
    srnpb,
    DivergedError,
    SrnpbError,
    "Training diverged (the loss became NaN or infinite, or grew over 1000 times the first epoch's); no model is returned."
);
create_exception!(
    srnpb,
    FormatError,
    SrnpbError,
    "A broken or foreign model file or CSV file, or one of another format version."
);
create_exception!(
    srnpb,
    SimulationError,
    SrnpbError,
    "The simulated walker fell or left its path."
);

/// A core or simulator error on its way to Python.
pub enum Failure {
    /// From srnpb-core.
    Core(srnpb_core::Error),
    /// From srnpb-sim.
    Sim(srnpb_sim::Error),
    /// Input data refused elsewhere (the message says why).
    Data(String),
}

impl From<srnpb_core::Error> for Failure {
    fn from(e: srnpb_core::Error) -> Self {
        Failure::Core(e)
    }
}

impl From<srnpb_sim::Error> for Failure {
    fn from(e: srnpb_sim::Error) -> Self {
        Failure::Sim(e)
    }
}

impl From<srnpb::imitate::Error> for Failure {
    fn from(e: srnpb::imitate::Error) -> Self {
        use srnpb::imitate::Error as E;
        match e {
            E::Core(e) => Failure::Core(e),
            E::Sim(e) => Failure::Sim(e),
            E::Input(m) => Failure::Data(format!("cannot imitate: {m}")),
        }
    }
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        match f {
            Failure::Core(e) => core_error(e),
            Failure::Sim(e) => sim_error(e),
            Failure::Data(m) => DataError::new_err(m),
        }
    }
}

/// Raises core and simulator errors as their Python exceptions: `core_call().to_py()?`.
pub trait ToPy<T> {
    /// The result with its error converted to the matching Python exception.
    fn to_py(self) -> PyResult<T>;
}

impl<T, E: Into<Failure>> ToPy<T> for std::result::Result<T, E> {
    fn to_py(self) -> PyResult<T> {
        self.map_err(|e| PyErr::from(e.into()))
    }
}

fn core_error(e: srnpb_core::Error) -> PyErr {
    use srnpb_core::Error as E;
    let msg = e.to_string();
    match e {
        E::Io { path, source } => io_error(&path, &source, &msg),
        E::NoSequences
        | E::EmptyLabel
        | E::UnknownLabel(_)
        | E::EmptySequence { .. }
        | E::TooShort { .. }
        | E::WidthMismatch { .. }
        | E::LengthMismatch { .. }
        | E::NonFinite { .. }
        | E::OutOfScale { .. }
        | E::PbLength { .. } => DataError::new_err(msg),
        E::InvalidParameter { .. } => ParameterError::new_err(msg),
        E::Diverged { .. } => DivergedError::new_err(msg),
        E::ModelFormat(_) | E::ModelVersion { .. } | E::Input { .. } => FormatError::new_err(msg),
        E::Cancelled => pyo3::exceptions::PyKeyboardInterrupt::new_err(msg),
        _ => SrnpbError::new_err(msg),
    }
}

fn sim_error(e: srnpb_sim::Error) -> PyErr {
    use srnpb_sim::Error as E;
    let msg = e.to_string();
    match e {
        E::Io { path, source } => io_error(&path, &source, &msg),
        E::InvalidPath(_) | E::InvalidOption { .. } | E::UnknownPreset(_) => {
            ParameterError::new_err(msg)
        }
        E::Fell { .. } => SimulationError::new_err(msg),
        E::Csv { .. } | E::Bag(_) => FormatError::new_err(msg),
        E::Cancelled => pyo3::exceptions::PyKeyboardInterrupt::new_err(msg),
        E::File(e) => core_error(e),
        _ => SrnpbError::new_err(msg),
    }
}

/// `OSError(errno, message, filename)`: Python picks the subclass (`FileNotFoundError`, ...) from
/// errno. A file that is there but not text (invalid UTF-8) is a broken file, not an I/O failure.
fn io_error(path: &std::path::Path, source: &std::io::Error, msg: &str) -> PyErr {
    use std::io::ErrorKind;
    let filename = path.display().to_string();
    match (source.raw_os_error(), source.kind()) {
        (Some(errno), _) => {
            // Python's own layout: "[Errno 2] No such file or directory: 'm.json'".
            let text = std::io::Error::from_raw_os_error(errno).to_string();
            let strerror = text.split(" (os error").next().unwrap_or(&text).to_owned();
            PyOSError::new_err((errno, strerror, filename))
        }
        (None, ErrorKind::InvalidData | ErrorKind::UnexpectedEof) => {
            FormatError::new_err(msg.to_owned())
        }
        (None, ErrorKind::NotFound) => {
            PyFileNotFoundError::new_err((libc_enoent(), msg.to_owned(), filename))
        }
        (None, _) => PyOSError::new_err(msg.to_owned()),
    }
}

/// ENOENT, the same on every platform Python runs on.
fn libc_enoent() -> i32 {
    2
}

/// A Python-side input problem (shape, type) as a `DataError`.
pub fn data_error(msg: impl Into<String>) -> PyErr {
    DataError::new_err(msg.into())
}

/// A Python-side setting problem as a `ParameterError`.
pub fn parameter_error(msg: impl Into<String>) -> PyErr {
    ParameterError::new_err(msg.into())
}

/// A broken pickled or serialised state as a `FormatError`.
pub fn format_error(msg: impl Into<String>) -> PyErr {
    FormatError::new_err(msg.into())
}

/// A `UserWarning` from the caller's line (which, with warnings as errors, raises).
pub fn warn(py: Python<'_>, msg: String) -> PyResult<()> {
    let msg = std::ffi::CString::new(msg).map_err(|e| data_error(e.to_string()))?;
    PyErr::warn(
        py,
        &py.get_type::<pyo3::exceptions::PyUserWarning>(),
        &msg,
        1,
    )
}

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SrnpbError", py.get_type::<SrnpbError>())?;
    m.add("DataError", py.get_type::<DataError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("DivergedError", py.get_type::<DivergedError>())?;
    m.add("FormatError", py.get_type::<FormatError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    Ok(())
}
