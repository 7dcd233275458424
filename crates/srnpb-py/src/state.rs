//! Pickling (and so `copy.deepcopy`) of the classes: `__reduce__` gives
//! `(Class._from_state, (state,))`, the state plain Python values whose floats round-trip bit for
//! bit.

use pyo3::PyClass;
use pyo3::prelude::*;

/// What `__reduce__` returns: the class's `_from_state` and its one argument.
pub type Reduced<'py, S> = (Bound<'py, PyAny>, (S,));

/// `__reduce__` of `slf` with `state`.
pub fn reduced<'py, T: PyClass, S>(slf: &Bound<'py, T>, state: S) -> PyResult<Reduced<'py, S>> {
    Ok((slf.as_any().get_type().getattr("_from_state")?, (state,)))
}
