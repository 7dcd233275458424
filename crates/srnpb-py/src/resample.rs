//! Sample periods and resampling: walks recorded at another rate brought to a model's period.

use numpy::PyArray2;
use pyo3::prelude::*;

use crate::arrays::{rows, sequence, vector};
use crate::errors::ToPy;

/// The positions `xy` (T, dim) at times `t` (T,) seconds, linearly interpolated at
/// t[0] + k * period for every such time up to t[-1]: shape (K, dim). Row 0 is kept exactly.
#[pyfunction]
pub fn resample<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    xy: &Bound<'py, PyAny>,
    period: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let times = vector(t, "t", None)?;
    let seq = sequence(xy, "xy")?;
    rows(py, srnpb_core::resample(&times, &seq, period).to_py()?)
}

/// The median step (s) of strictly increasing times `t` (at least two).
#[pyfunction]
pub fn sample_period(t: &Bound<'_, PyAny>) -> PyResult<f64> {
    srnpb_core::sample_period(&vector(t, "t", None)?).to_py()
}
