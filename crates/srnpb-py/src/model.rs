//! The `Model` class: a trained network, its PB vectors, and its recognition and generation modes.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use srnpb_core::{LabelRule, Model as CoreModel, Nearest, PbChoice, RecogniserOptions};

use crate::args::{Count, Real, real};
use crate::arrays::{Pbs, array1, pbs, primer, rows, sequence, vector};
use crate::cancel::detached;
use crate::classification::Classification;
use crate::course::CourseFit;
use crate::errors::{ToPy, parameter_error, warn};
use crate::json;
use crate::recognition::{Recogniser, Recognition};
use crate::resample::conformed;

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
        Ok(match pbs(pb, "pb", self.inner.config().pb)? {
            Pbs::One(p) => PbChoice::Vector(p),
            Pbs::Each(p) => PbChoice::Course(p),
        })
    }
}

/// The model, after a UserWarning when it came from a file without a checksum (`source`).
fn checked(py: Python<'_>, model: CoreModel, source: &str) -> PyResult<Model> {
    if model.unchecked() {
        warn(
            py,
            format!(
                "{source}: a version 2 model file, without a checksum: loaded unchecked, so \
                 damage or an edit went unnoticed; save it again to seal it with one"
            ),
        )?;
    }
    Ok(Model::new(model))
}

/// Recognition settings; None keeps the model config's value.
pub fn options(
    window: Option<Count>,
    eta: Option<Real>,
    start_pb: Option<&Bound<'_, PyAny>>,
    label_rule: Option<&str>,
    n_pb: usize,
) -> PyResult<RecogniserOptions> {
    Ok(RecogniserOptions {
        window: window.map(|w| w.0),
        eta: real(eta),
        start_pb: start_pb
            .map(|v| vector(v, "start_pb", Some(n_pb)))
            .transpose()?,
        label: label_rule.map(LabelRule::named).transpose().to_py()?,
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
    fn py_new(py: Python<'_>, text: &str) -> PyResult<Model> {
        Self::from_json(py, text)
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

    /// Seconds between the rows the model was trained on, or None if unknown; `recognise`,
    /// `forecast`, `generate` and `imitate` given a walk's times (`t=`) resample it to this.
    #[getter]
    fn sample_period(&self) -> Option<f64> {
        self.inner.sample_period()
    }

    /// Unit of the training positions as `train(unit=...)` named it ("m", "px", ...), or None.
    #[getter]
    fn unit(&self) -> Option<String> {
        self.inner.unit().map(str::to_string)
    }

    /// A copy of the model that records `period` (s, finite and > 0; None: unknown) as the
    /// sample period of its training walks. Models are immutable, so this returns a new one.
    fn with_sample_period(&self, period: Option<Real>) -> PyResult<Model> {
        let mut inner = CoreModel::clone(&self.inner);
        inner.set_sample_period(real(period)).to_py()?;
        Ok(Model::new(inner))
    }

    /// Recognise a walk online: the PB adapts step by step over a sliding window.
    ///
    /// `xy`: positions, shape (T, dim), the training data's units. `t` (T,): the rows' times in
    /// `time_unit` ("s", the default, or "ms"); given, a walk whose period differs from the
    /// model's `sample_period` by more than 1 % is resampled to it first, as `srnpb recognise`
    /// does (`rec.xy`, `rec.t` hold the rows recognised). `window` (steps) and `eta` (PB rate)
    /// default to the model config's; `start_pb` (n_pb,) is where the PB starts; `label_rule` how
    /// the label is read, "evidence" (the evidence readout over everything seen so far),
    /// "nearest_pb" (the trained PB nearest the adapted one) or "window_error" (the trained PB
    /// that, clamped, predicts the window best), default the config's. Releases the GIL.
    #[pyo3(signature = (xy, *, t=None, time_unit=None, window=None, eta=None, start_pb=None, label_rule=None))]
    #[allow(clippy::too_many_arguments)]
    fn recognise(
        &self,
        py: Python<'_>,
        xy: &Bound<'_, PyAny>,
        t: Option<&Bound<'_, PyAny>>,
        time_unit: Option<&str>,
        window: Option<Count>,
        eta: Option<Real>,
        start_pb: Option<&Bound<'_, PyAny>>,
        label_rule: Option<&str>,
    ) -> PyResult<Recognition> {
        let walk = conformed(&self.inner, xy, t, time_unit, "xy")?;
        let opts = options(window, eta, start_pb, label_rule, self.inner.config().pb)?;
        let model = &self.inner;
        let rec = detached(py, |c| model.recognise_with(&walk.seq, &opts, c))?;
        Ok(Recognition::new(rec, self.inner.labels().to_vec(), walk))
    }

    /// The trained label of a whole recording, by the shape network (and, for recordings
    /// without a gait such as pen strokes, the evidence readout's outline of the whole): any
    /// scale, position, sampling rate and drawing speed give the same label. `xy`: shape
    /// (T, dim), T >= 2. Needs a model trained on two or more labels. For a movement still
    /// going on, `recognise(xy).label` is the call. Releases the GIL.
    fn classify(&self, py: Python<'_>, xy: &Bound<'_, PyAny>) -> PyResult<Classification> {
        let seq = sequence(xy, "xy")?;
        let model = &self.inner;
        let c = detached(py, |c| model.classify_with(&seq, c))?;
        Ok(Classification::new(c, self.inner.labels().to_vec()))
    }

    /// A streaming recogniser: feed it one position at a time with `push((x, y))`; options as
    /// for `recognise`.
    #[pyo3(signature = (*, window=None, eta=None, start_pb=None, label_rule=None))]
    fn recogniser(
        &self,
        window: Option<Count>,
        eta: Option<Real>,
        start_pb: Option<&Bound<'_, PyAny>>,
        label_rule: Option<&str>,
    ) -> PyResult<Recogniser> {
        let opts = options(window, eta, start_pb, label_rule, self.inner.config().pb)?;
        Recogniser::new(&self.inner, opts)
    }

    /// One-step-ahead predictions, shape (T, dim), the data's units; row t predicts xy[t + 1].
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

    /// The course networks' PBs fitted to a walk `xy` (T, dim): the course generated with them
    /// (`generate(fit.pbs, ...)`) after the walk's first `primer` rows (default: the model's
    /// window) follows the rest as closely as the course networks can. Releases the GIL.
    #[pyo3(signature = (xy, primer=None))]
    fn fit_course(
        &self,
        py: Python<'_>,
        xy: &Bound<'_, PyAny>,
        primer: Option<Count>,
    ) -> PyResult<CourseFit> {
        let seq = sequence(xy, "xy")?;
        let model = &self.inner;
        let rows = primer.map_or_else(|| model.primer_rows(seq.len()), |c| c.0);
        let fit = detached(py, |c| model.fit_course_with(&seq, rows, c))?;
        Ok(CourseFit::new(fit))
    }

    /// Closed-loop generation from a PB (a label, a vector (n_pb,), or course PBs
    /// (course networks, n_pb) from `fit_course`): shape (steps, dim), the data's units.
    ///
    /// `start` is the start position (dim,) or several primer rows (k, dim) that warm the
    /// context; the result holds the `steps` rows after it. `t` (k,) with `time_unit`: the
    /// primer rows' times, resampled to the model's period as in `recognise`. Releases the GIL.
    #[pyo3(
        signature = (pb, steps=Count(300), start=None, *, t=None, time_unit=None),
        text_signature = "(self, /, pb, steps=300, start=None, *, t=None, time_unit=None)"
    )]
    fn generate<'py>(
        &self,
        py: Python<'py>,
        pb: &Bound<'py, PyAny>,
        steps: Count,
        start: Option<&Bound<'py, PyAny>>,
        t: Option<&Bound<'py, PyAny>>,
        time_unit: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let choice = self.choice(pb)?;
        if time_unit.is_some() && t.is_none() {
            return Err(parameter_error(
                "time_unit is the unit of t, but no t was given for start",
            ));
        }
        let primer = match (start, t) {
            (Some(s), Some(_)) => conformed(&self.inner, s, t, time_unit, "start")?.seq,
            (Some(s), None) => primer(s, "start")?,
            (None, Some(_)) => {
                return Err(parameter_error(
                    "t gives the times of the start rows, but no start was given",
                ));
            }
            (None, None) => {
                srnpb_core::Sequence::new(self.inner.dim(), vec![0.0; self.inner.dim()]).to_py()?
            }
        };
        let model = &self.inner;
        let out = detached(py, |c| model.generate_with(&choice, steps.0, &primer, c))?;
        rows(py, out)
    }

    /// Recognise `prefix` (T, dim) online, then continue closed-loop: shape (horizon, dim), the
    /// data's units, one row per model `sample_period`. `t` (T,) with `time_unit`: the prefix
    /// rows' times, resampled to the model's period as in `recognise`; the recogniser's keywords
    /// as in `recognise`.
    #[pyo3(
        signature = (prefix, horizon=Count(30), *, t=None, time_unit=None, window=None, eta=None, start_pb=None, label_rule=None),
        text_signature = "(self, /, prefix, horizon=30, *, t=None, time_unit=None, window=None, eta=None, start_pb=None, label_rule=None)"
    )]
    #[allow(clippy::too_many_arguments)]
    fn forecast<'py>(
        &self,
        py: Python<'py>,
        prefix: &Bound<'py, PyAny>,
        horizon: Count,
        t: Option<&Bound<'py, PyAny>>,
        time_unit: Option<&str>,
        window: Option<Count>,
        eta: Option<Real>,
        start_pb: Option<&Bound<'py, PyAny>>,
        label_rule: Option<&str>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let seq = conformed(&self.inner, prefix, t, time_unit, "prefix")?.seq;
        let opts = options(window, eta, start_pb, label_rule, self.inner.config().pb)?;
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

    /// A model from JSON text; FormatError (a ValueError) names what is wrong with it. A version
    /// 2 text (no checksum) loads with a UserWarning that it is unchecked.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Model> {
        checked(py, CoreModel::from_json(text).to_py()?, "the model text")
    }

    /// Write the model file (JSON) atomically: a temporary file, then a rename.
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let model = &self.inner;
        py.detach(|| model.save(&path)).to_py()
    }

    /// Read a model file; FileNotFoundError if missing, FormatError if broken or foreign. A
    /// version 2 file (no checksum) loads with a UserWarning that it is unchecked.
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
        let model = py.detach(|| CoreModel::load(&path)).to_py()?;
        checked(py, model, &path.display().to_string())
    }

    fn __getstate__(&self) -> PyResult<String> {
        self.to_json()
    }

    fn __setstate__(&mut self, py: Python<'_>, state: &str) -> PyResult<()> {
        self.inner = Model::from_json(py, state)?.inner;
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
            "Model(labels={:?}, hidden={}, pb={}, epochs={}, final_loss={:.4e}, unit={:?})",
            self.inner.labels(),
            c.hidden,
            c.pb,
            self.inner.meta().epochs,
            self.inner.meta().final_loss,
            self.inner.unit_or_default()
        )
    }
}

/// Read a model file written by `Model.save`.
#[pyfunction]
pub fn load(py: Python<'_>, path: PathBuf) -> PyResult<Model> {
    Model::load(py, path)
}
