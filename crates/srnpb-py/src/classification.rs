//! The result of whole-recording classification.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srnpb_core::Classification as CoreClassification;

use crate::arrays::array1;
use crate::errors::format_error;
use crate::model::confidences;
use crate::state::{Reduced, reduced};

/// What a pickled `Classification` holds: label, confidence, pb, error, the model's labels.
type ClassificationState = (String, Vec<f64>, Vec<f64>, f64, Vec<String>);

/// Which trained pattern a whole recording is (`Model.classify`).
#[pyclass(module = "srnpb._srnpb", frozen)]
pub struct Classification {
    inner: CoreClassification,
    names: Vec<String>,
}

impl Classification {
    /// Wraps a core result with the model's label names.
    pub fn new(inner: CoreClassification, names: Vec<String>) -> Classification {
        Classification { inner, names }
    }
}

#[pymethods]
impl Classification {
    /// The label whose pattern regenerates the recording best.
    #[getter]
    fn label(&self) -> String {
        self.inner.label.clone()
    }

    /// Confidence per label: dict label -> float, summing to 1.
    #[getter]
    fn confidence<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        confidences(py, &self.names, &self.inner.confidence)
    }

    /// The shape network's PB outputs that regenerate the recording best, shape (n_pb,).
    #[getter]
    fn pb<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.pb.clone())
    }

    /// Mean squared regeneration error, in normalised units (the recording scaled to a unit box).
    #[getter]
    fn error(&self) -> f64 {
        self.inner.error
    }

    /// A classification from the state `__reduce__` gives (pickling).
    #[staticmethod]
    fn _from_state(state: ClassificationState) -> PyResult<Classification> {
        let (label, confidence, pb, error, names) = state;
        if confidence.len() != names.len() || !names.contains(&label) {
            return Err(format_error(
                "Classification state: the label or confidences do not fit the labels",
            ));
        }
        let inner = CoreClassification {
            label,
            confidence,
            pb,
            error,
        };
        Ok(Classification::new(inner, names))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, ClassificationState>> {
        let (c, names) = (&slf.get().inner, slf.get().names.clone());
        let state = (
            c.label.clone(),
            c.confidence.clone(),
            c.pb.clone(),
            c.error,
            names,
        );
        reduced(slf, state)
    }

    fn __repr__(&self) -> String {
        format!(
            "Classification(label={:?}, error={:.3e})",
            self.inner.label, self.inner.error
        )
    }
}
