//! The `Model` class: a trained network, its PB vectors, and its recognition and generation modes.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use srnpb_core::{Model as CoreModel, Nearest, PbChoice, RecogniserOptions};

use crate::args::Count;
use crate::arrays::{array1, primer, rows, sequence, vector};
use crate::cancel::detached;
use crate::classification::Classification;
use crate::errors::ToPy;
use crate::json;
use crate::recognition::{Recogniser, Recognition};

/// A trained SRNPB network. Pickles, copies and saves as its JSON model file.
#[pyclass(module = "srnpb._srnpb")]
pub struct Model {
    pub(crate) inner: Arc<CoreModel>,
}

impl Model {
    /// Wraps a core model.
    pub fn new(inner: CoreModel) -> Model {
        Model {
            inner: Arc::new(inner),
        }
    }

    fn choice(&self, pb: &Bound<'_, PyAny>) -> PyResult<PbChoice> {
        if let Ok(label) = pb.cast::<PyString>() {
            return Ok(PbChoice::Label(label.to_cow()?.into_owned()));
        }
        Ok(PbChoice::Vector(vector(
            pb,
            "pb",
            Some(self.inner.config().pb),
        )?))
    }
}

/// Recognition settings; None keeps the model config's value.
pub fn options(
    window: Option<Count>,
    eta: Option<f64>,
    start_pb: Option<&Bound<'_, PyAny>>,
    n_pb: usize,
) -> PyResult<RecogniserOptions> {
    Ok(RecogniserOptions {
        window: window.map(|w| w.0),
        eta,
        start_pb: start_pb
            .map(|v| vector(v, "start_pb", Some(n_pb)))
            .transpose()?,
        ..RecogniserOptions::default()
    })
}

/// `{label: confidence}` of a nearest-PB result.
pub fn confidences<'py>(
    py: Python<'py>,
    labels: &[String],
    confidence: &[f64],
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (label, c) in labels.iter().zip(confidence) {
        d.set_item(label, c)?;
    }
    Ok(d)
}

/// The label name of a nearest-PB result.
pub fn label_of(labels: &[String], nearest: &Nearest) -> String {
    labels.get(nearest.label).cloned().unwrap_or_default()
}

#[pymethods]
impl Model {
    /// A model from its JSON text (as `to_json` writes); same as `Model.from_json(text)`.
    #[new]
    fn py_new(text: &str) -> PyResult<Model> {
        Self::from_json(text)
    }

    /// The trained labels, in training order.
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.inner.labels().to_vec()
    }

    /// The trained PB outputs: dict label -> array of shape (n_pb,).
    #[getter]
    fn pb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for label in self.inner.labels() {
            d.set_item(label, array1(py, self.inner.pb(label).to_py()?))?;
        }
        Ok(d)
    }

    /// Width of an input row (2 for walks on the ground plane).
    #[getter]
    fn dim(&self) -> usize {
        self.inner.dim()
    }

    /// The training configuration as a dict (the JSON field names).
    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_python(py, self.inner.config())
    }

    /// Training facts: epochs, final_loss, seed, loss_history, stopped_early, sample_period
    /// (a dict).
    #[getter]
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        json::to_python(py, self.inner.meta())
    }

    /// Seconds between the rows the model was trained on, or None if unknown; walks at another
    /// period should be brought to it with `srnpb.resample`.
    #[getter]
    fn sample_period(&self) -> Option<f64> {
        self.inner.sample_period()
    }

    /// A copy of the model that records `period` (s, finite and > 0; None: unknown) as the
    /// sample period of its training walks. Models are immutable, so this returns a new one.
    fn with_sample_period(&self, period: Option<f64>) -> PyResult<Model> {
        let mut inner = CoreModel::clone(&self.inner);
        inner.set_sample_period(period).to_py()?;
        Ok(Model::new(inner))
    }

    /// Recognise a walk online: the PB adapts step by step over a sliding window.
    ///
    /// `xy`: positions, shape (T, dim), metres. `window` (steps) and `eta` (PB rate) default to
    /// the model config's; `start_pb` (n_pb,) is where the PB starts. Releases the GIL.
    #[pyo3(signature = (xy, *, window=None, eta=None, start_pb=None))]
    fn recognise(
        &self,
        py: Python<'_>,
        xy: &Bound<'_, PyAny>,
        window: Option<Count>,
        eta: Option<f64>,
        start_pb: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Recognition> {
        let seq = sequence(xy, "xy")?;
        let opts = options(window, eta, start_pb, self.inner.config().pb)?;
        let model = &self.inner;
        let rec = detached(py, |c| model.recognise_with(&seq, &opts, c))?;
        Ok(Recognition::new(rec, self.inner.labels().to_vec()))
    }

    /// The trained label of a whole recording, by the shape network: any scale, position,
    /// sampling rate and drawing speed give the same label. `xy`: shape (T, dim), T >= 2.
    /// Needs a model trained on two or more labels. Releases the GIL.
    fn classify(&self, py: Python<'_>, xy: &Bound<'_, PyAny>) -> PyResult<Classification> {
        let seq = sequence(xy, "xy")?;
        let model = &self.inner;
        let c = detached(py, |c| model.classify_with(&seq, c))?;
        Ok(Classification::new(c, self.inner.labels().to_vec()))
    }

    /// A streaming recogniser: feed it one position at a time with `push((x, y))`.
    #[pyo3(signature = (*, window=None, eta=None, start_pb=None))]
    fn recogniser(
        &self,
        window: Option<Count>,
        eta: Option<f64>,
        start_pb: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Recogniser> {
        let opts = options(window, eta, start_pb, self.inner.config().pb)?;
        Recogniser::new(&self.inner, opts)
    }

    /// One-step-ahead predictions, shape (T, dim), metres; row t predicts xy[t + 1].
    ///
    /// `pb`: a label or a PB vector (n_pb,) held fixed, or None to adapt the PB online exactly
    /// as `recognise` does. Releases the GIL.
    #[pyo3(signature = (xy, pb=None))]
    fn predict<'py>(
        &self,
        py: Python<'py>,
        xy: &Bound<'py, PyAny>,
        pb: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let seq = sequence(xy, "xy")?;
        let model = &self.inner;
        let out = match pb {
            Some(pb) => {
                let choice = self.choice(pb)?;
                py.detach(|| model.predict(&seq, &choice)).to_py()?
            }
            None => {
                let opts = RecogniserOptions::default();
                detached(py, |c| model.recognise_with(&seq, &opts, c))?.prediction
            }
        };
        rows(py, out)
    }

    /// Closed-loop generation from a PB (a label or a vector (n_pb,)): shape (steps, dim), metres.
    ///
    /// `start` is the start position (dim,) or several primer rows (k, dim) that warm the
    /// context; the result holds the `steps` rows after it. Releases the GIL.
    #[pyo3(signature = (pb, steps=Count(300), start=None), text_signature = "(self, /, pb, steps=300, start=None)")]
    fn generate<'py>(
        &self,
        py: Python<'py>,
        pb: &Bound<'py, PyAny>,
        steps: Count,
        start: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let choice = self.choice(pb)?;
        let primer = match start {
            Some(s) => primer(s, "start")?,
            None => {
                srnpb_core::Sequence::new(self.inner.dim(), vec![0.0; self.inner.dim()]).to_py()?
            }
        };
        let model = &self.inner;
        let out = detached(py, |c| model.generate_with(&choice, steps.0, &primer, c))?;
        rows(py, out)
    }

    /// Recognise `prefix` (T, dim) online, then continue closed-loop: shape (horizon, dim), metres.
    #[pyo3(
        signature = (prefix, horizon=Count(30), *, window=None, eta=None, start_pb=None),
        text_signature = "(self, /, prefix, horizon=30, *, window=None, eta=None, start_pb=None)"
    )]
    fn forecast<'py>(
        &self,
        py: Python<'py>,
        prefix: &Bound<'py, PyAny>,
        horizon: Count,
        window: Option<Count>,
        eta: Option<f64>,
        start_pb: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let seq = sequence(prefix, "prefix")?;
        let opts = options(window, eta, start_pb, self.inner.config().pb)?;
        let model = &self.inner;
        let out = detached(py, |c| model.forecast_with(&seq, horizon.0, &opts, c))?;
        rows(py, out)
    }

    /// The trained label nearest to a PB vector (n_pb,): (label, distance, {label: confidence}).
    fn nearest<'py>(
        &self,
        py: Python<'py>,
        pb: &Bound<'py, PyAny>,
    ) -> PyResult<(String, f64, Bound<'py, PyDict>)> {
        let v = vector(pb, "pb", Some(self.inner.config().pb))?;
        let n = self.inner.nearest(&v).to_py()?;
        let labels = self.inner.labels();
        Ok((
            label_of(labels, &n),
            n.distance,
            confidences(py, labels, &n.confidence)?,
        ))
    }

    /// The model file's JSON text (with its format version).
    fn to_json(&self) -> PyResult<String> {
        self.inner.to_json().to_py()
    }

    /// A model from JSON text; FormatError (a ValueError) names what is wrong with it.
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Model> {
        CoreModel::from_json(text).to_py().map(Model::new)
    }

    /// Write the model file (JSON) atomically: a temporary file, then a rename.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let model = &self.inner;
        py.detach(|| model.save(&path)).to_py()
    }

    /// Read a model file; FileNotFoundError if missing, FormatError if broken or foreign.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
        py.detach(|| CoreModel::load(&path)).to_py().map(Model::new)
    }

    fn __getstate__(&self) -> PyResult<String> {
        self.to_json()
    }

    fn __setstate__(&mut self, state: &str) -> PyResult<()> {
        self.inner = Model::from_json(state)?.inner;
        Ok(())
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((slf.get_type().into_any(), (slf.borrow().to_json()?,)))
    }

    fn __copy__(&self) -> Model {
        Model {
            inner: Arc::clone(&self.inner),
        }
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Model {
        self.__copy__()
    }

    fn __repr__(&self) -> String {
        let c = self.inner.config();
        format!(
            "Model(labels={:?}, hidden={}, pb={}, epochs={}, final_loss={:.4e})",
            self.inner.labels(),
            c.hidden,
            c.pb,
            self.inner.meta().epochs,
            self.inner.meta().final_loss
        )
    }
}

/// Read a model file written by `Model.save`.
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
    Model::load(py, path)
}
