//! Integer arguments that raise `ParameterError` (a `ValueError`) rather than `OverflowError`
//! when they are negative or too large: a negative step count is a value problem.

use pyo3::prelude::*;
use pyo3::types::{PyBool, PyInt};

use crate::errors::parameter_error;

fn non_negative<T: for<'a, 'py> FromPyObject<'a, 'py>>(
    ob: Borrowed<'_, '_, PyAny>,
    max: &str,
) -> PyResult<T> {
    // bool is an int subclass in Python, but `window=True` is a mistake, not 1.
    if !ob.is_instance_of::<PyInt>() || ob.is_instance_of::<PyBool>() {
        return Err(pyo3::exceptions::PyTypeError::new_err(format!(
            "expected an integer, got {}",
            ob.get_type().name()?
        )));
    }
    ob.extract::<T>().map_err(|_| {
        parameter_error(format!(
            "expected a non-negative integer (at most {max}), got {}",
            ob.repr().map(|r| r.to_string()).unwrap_or_default()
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
