//! Error measures and the two trivial predictors every result is compared with.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use srnpb_core::Sequence;

use crate::arrays::{array1, rows, sequence};
use crate::errors::ToPy;

type Measure = fn(&Sequence, &Sequence) -> srnpb_core::Result<Vec<f64>>;

fn compare<'py>(
    py: Python<'py>,
    (a, a_name): (&Bound<'py, PyAny>, &str),
    (b, b_name): (&Bound<'py, PyAny>, &str),
    measure: Measure,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let a = sequence(a, a_name)?;
    let b = sequence(b, b_name)?;
    Ok(array1(py, measure(&a, &b).to_py()?))
}

fn baseline<'py>(
    py: Python<'py>,
    xy: &Bound<'py, PyAny>,
    predictor: fn(&Sequence) -> Sequence,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    rows(py, predictor(&sequence(xy, "xy")?))
}

/// Per-coordinate RMSE between `actual` and `predicted` (both (T, dim), metres): shape (dim,).
#[pyfunction]
pub fn rmse<'py>(
    py: Python<'py>,
    actual: &Bound<'py, PyAny>,
    predicted: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    compare(
        py,
        (actual, "actual"),
        (predicted, "predicted"),
        srnpb_core::rmse,
    )
}

/// One-step RMSE per coordinate, shape (dim,): row t of `prediction` against row t + 1 of `xy`
/// (as `predict` and `recognise` return them); the last prediction is left out.
#[pyfunction]
pub fn one_step_rmse<'py>(
    py: Python<'py>,
    xy: &Bound<'py, PyAny>,
    prediction: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    compare(
        py,
        (xy, "xy"),
        (prediction, "prediction"),
        srnpb_core::one_step_rmse,
    )
}

/// The copy-last baseline: row t predicts xy[t + 1] = xy[t]. Shape (T, dim), metres.
#[pyfunction]
pub fn copy_last<'py>(
    py: Python<'py>,
    xy: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    baseline(py, xy, srnpb_core::copy_last)
}

/// The constant-velocity baseline: row t predicts 2 xy[t] - xy[t - 1] (row 0 copies xy[0]).
#[pyfunction]
pub fn constant_velocity<'py>(
    py: Python<'py>,
    xy: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    baseline(py, xy, srnpb_core::constant_velocity)
}
