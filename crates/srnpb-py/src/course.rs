//! Course PBs fitted to a walk (`Model.fit_course`).

use numpy::PyArray2;
use pyo3::prelude::*;
use srnpb_core::CourseFit as CoreCourseFit;

use crate::arrays::matrix;
use crate::errors::format_error;
use crate::state::{Reduced, reduced};

/// What a pickled `CourseFit` holds: label, label_rmse, pbs (one list per network), rmse.
type CourseFitState = (String, f64, Vec<Vec<f64>>, f64);

/// The course networks' PBs fitted to a walk; generate from them with `Model.generate(fit.pbs)`.
#[pyclass(module = "srnpb._srnpb", frozen)]
pub struct CourseFit {
    inner: CoreCourseFit,
}

impl CourseFit {
    /// Wraps a core fit.
    pub fn new(inner: CoreCourseFit) -> CourseFit {
        CourseFit { inner }
    }
}

#[pymethods]
impl CourseFit {
    /// The trained label whose course followed the walk best: where the search started.
    #[getter]
    fn label(&self) -> String {
        self.inner.label.clone()
    }

    /// PB outputs of each course network, shape (course networks, n_pb).
    #[getter]
    fn pbs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n_pb = self.inner.pbs.first().map_or(0, Vec::len);
        let data = self.inner.pbs.concat();
        matrix(py, self.inner.pbs.len(), n_pb, data)
    }

    /// RMS distance of the fitted course to the walk, the data's units.
    #[getter]
    fn rmse(&self) -> f64 {
        self.inner.rmse
    }

    /// RMS distance of the starting label's own course to the walk.
    #[getter]
    fn label_rmse(&self) -> f64 {
        self.inner.label_rmse
    }

    /// A fit from the state `__reduce__` gives (pickling).
    #[staticmethod]
    fn _from_state(state: CourseFitState) -> PyResult<CourseFit> {
        let (label, label_rmse, pbs, rmse) = state;
        if pbs.iter().any(|p| p.len() != pbs[0].len()) {
            return Err(format_error(
                "CourseFit state: PB vectors of different lengths",
            ));
        }
        Ok(CourseFit::new(CoreCourseFit {
            label,
            label_rmse,
            pbs,
            rmse,
        }))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, CourseFitState>> {
        let f = &slf.get().inner;
        reduced(slf, (f.label.clone(), f.label_rmse, f.pbs.clone(), f.rmse))
    }

    fn __repr__(&self) -> String {
        format!(
            "CourseFit(label={:?}, rmse={:.3e}, label_rmse={:.3e})",
            self.inner.label, self.inner.rmse, self.inner.label_rmse
        )
    }
}
