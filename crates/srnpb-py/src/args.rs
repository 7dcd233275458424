//! Number arguments that raise `ParameterError` (a `ValueError`) rather than `OverflowError`
//! when they are negative or too large: a negative step count, or a rate of 10**400, is a value
//! problem. A bool is refused with `TypeError`: `window=True` or `eta=True` is a mistake.

use pyo3::exceptions::{PyOverflowError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt};

use crate::errors::parameter_error;

/// The argument's repr for a message, cut to 40 characters (a huge int has thousands of digits).
fn shown(ob: Borrowed<'_, '_, PyAny>) -> String {
    let repr = ob.repr().map(|r| r.to_string()).unwrap_or_default();
    match repr.char_indices().nth(40) {
        Some((cut, _)) => format!("{}... ({} characters)", &repr[..cut], repr.chars().count()),
        None => repr,
    }
}

fn non_negative<T: for<'a, 'py> FromPyObject<'a, 'py>>(
    ob: Borrowed<'_, '_, PyAny>,
    max: &str,
) -> PyResult<T> {
    // bool is an int subclass in Python, but `window=True` is a mistake, not 1.
    if !ob.is_instance_of::<PyInt>() || ob.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "expected an integer, got {}",
            ob.get_type().name()?
        )));
    }
    ob.extract::<T>().map_err(|_| {
        parameter_error(format!(
            "expected a non-negative integer (at most {max}), got {}",
            shown(ob)
        ))
    })
}

/// A count (steps, epochs, window, units): a Python int >= 0.
#[derive(Clone, Copy, Debug)]
pub struct Count(pub usize);

impl<'a, 'py> FromPyObject<'a, 'py> for Count {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        non_negative(ob, &usize::MAX.to_string()).map(Count)
    }
}

/// A random seed: a Python int from 0 to 2**64 - 1.
#[derive(Clone, Copy, Debug)]
pub struct Seed(pub u64);

impl<'a, 'py> FromPyObject<'a, 'py> for Seed {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        non_negative(ob, "2**64 - 1").map(Seed)
    }
}

/// A real number (a rate, a period, metres): any Python number but bool, as a float. One too
/// large for a float (`10**400`) is a `ParameterError`, not an `OverflowError`; the callee checks
/// the range.
#[derive(Clone, Copy, Debug)]
pub struct Real(pub f64);

impl<'a, 'py> FromPyObject<'a, 'py> for Real {
    type Error = PyErr;

    fn extract(ob: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        if ob.is_instance_of::<PyBool>() {
            return Err(PyTypeError::new_err("expected a real number, got bool"));
        }
        ob.extract::<f64>().map(Real).map_err(|e| {
            if e.is_instance_of::<PyOverflowError>(ob.py()) {
                parameter_error(format!(
                    "expected a real number, got {}: too large for a float",
                    shown(ob)
                ))
            } else {
                e
            }
        })
    }
}

/// The value of an optional [`Real`] keyword.
pub fn real(r: Option<Real>) -> Option<f64> {
    r.map(|r| r.0)
}
