//! The result of whole-recording classification.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srnpb_core::Classification as CoreClassification;

use crate::arrays::array1;
use crate::model::confidences;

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

    fn __repr__(&self) -> String {
        format!(
            "Classification(label={:?}, error={:.3e})",
            self.inner.label, self.inner.error
        )
    }
}
