//! Recognition results and the streaming `Recogniser`.

use std::path::PathBuf;
use std::sync::Arc;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use srnpb_core::{
    LabelRule, Model as CoreModel, Nearest, Recogniser as CoreRecogniser, RecogniserOptions,
    Recognition as CoreRecognition, RecognitionStep, Sequence, Timed,
};

use srnpb_sim::bag::{Origin, write_recognition};

use crate::args::Count;
use crate::arrays::{array1, matrix, rows, vector};
use crate::cancel::detached;
use crate::errors::{ToPy, format_error};
use crate::model::{confidences, label_of};
use crate::sim::Trajectory;
use crate::state::{Reduced, reduced};

/// What a pickled `Step` holds: prediction, pb, the nearest label's index, its distance, the
/// confidences and the model's labels.
type StepState = (Vec<f64>, Vec<f64>, usize, f64, Vec<f64>, Vec<String>);

/// What a pickled `Recognition` holds: n_pb, pb, dim, prediction, labels, distance, confidence,
/// names, the rows recognised and their times (plain lists, so the floats round-trip bit for
/// bit).
pub type RecognitionState = (
    usize,
    Vec<f64>,
    usize,
    Vec<f64>,
    Vec<usize>,
    Vec<f64>,
    Vec<f64>,
    Vec<String>,
    Vec<f64>,
    Option<Vec<f64>>,
);

/// Online recognition of a whole walk of T rows.
#[pyclass(module = "srnpb._srnpb", frozen)]
pub struct Recognition {
    pub(crate) inner: CoreRecognition,
    pub(crate) names: Vec<String>,
    pub(crate) observed: Timed,
}

impl Recognition {
    /// Wraps a core result with the model's label names and the rows it recognised.
    pub fn new(inner: CoreRecognition, names: Vec<String>, observed: Timed) -> Recognition {
        Recognition {
            inner,
            names,
            observed,
        }
    }

    fn steps(&self) -> usize {
        self.inner.labels.len()
    }

    /// What pickling keeps.
    pub fn state(&self) -> RecognitionState {
        let i = &self.inner;
        (
            i.n_pb,
            i.pb.clone(),
            i.prediction.dim(),
            i.prediction.as_slice().to_vec(),
            i.labels.clone(),
            i.distance.clone(),
            i.confidence.clone(),
            self.names.clone(),
            self.observed.seq.as_slice().to_vec(),
            self.observed.times.clone(),
        )
    }

    /// The recognition [`Recognition::state`] kept; FormatError for an inconsistent one.
    pub fn from_state(state: RecognitionState) -> PyResult<Recognition> {
        let (n_pb, pb, dim, prediction, labels, distance, confidence, names, xy, times) = state;
        let steps = labels.len();
        if pb.len() != steps * n_pb
            || distance.len() != steps
            || confidence.len() != steps * names.len()
            || labels.iter().any(|&l| l >= names.len())
            || xy.len() != prediction.len()
        {
            return Err(format_error("Recognition state: inconsistent lengths"));
        }
        let prediction = Sequence::new(dim, prediction).to_py()?;
        let observed = Timed::new(Sequence::new(dim, xy).to_py()?, times)
            .map_err(|_| format_error("Recognition state: inconsistent lengths"))?;
        let inner = CoreRecognition {
            n_pb,
            pb,
            prediction,
            labels,
            distance,
            confidence,
        };
        Ok(Recognition::new(inner, names, observed))
    }
}

#[pymethods]
impl Recognition {
    /// PB outputs over time, shape (T, n_pb).
    #[getter]
    fn pb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, self.steps(), self.inner.n_pb, self.inner.pb.clone())
    }

    /// One-step-ahead predictions, shape (T, dim), the data's units; row t predicts xy[t + 1].
    #[getter]
    fn prediction<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, self.inner.prediction.clone())
    }

    /// The rows recognised, shape (T, dim): the walk as given, or resampled to the model's
    /// sample period when it was given with times at another.
    #[getter]
    fn xy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, self.observed.seq.clone())
    }

    /// Write the recognition as a ROS 2 bag (MCAP) at `path`, atomically, as `srnpb recognise
    /// -o out.mcap` does: per step `/srnpb/observed` and `/srnpb/prediction`
    /// (geometry_msgs/msg/PoseStamped), `/srnpb/label` (std_msgs/msg/String),
    /// `/srnpb/confidence` (std_msgs/msg/Float64), `/srnpb/pb` (std_msgs/msg/Float64MultiArray).
    /// `walk`: the Trajectory recognised (from `read_bag`), whose frame and first stamp place
    /// the results; without it they are in "odom" from the epoch. Releases the GIL.
    #[pyo3(signature = (path, *, walk=None))]
    fn to_bag(
        &self,
        py: Python<'_>,
        path: PathBuf,
        walk: Option<PyRef<'_, Trajectory>>,
    ) -> PyResult<()> {
        let origin = match &walk {
            Some(w) => Origin::of(&w.0),
            None => Origin {
                frame: "odom".into(),
                start_ns: 0,
            },
        };
        detached(py, |_| {
            write_recognition(&path, origin, &self.observed, &self.inner, &self.names)
        })
    }

    /// The seconds of the rows recognised, shape (T,), or None for a walk given without times.
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.observed.times.clone().map(|t| array1(py, t))
    }

    /// The nearest trained label at each step (T names).
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.inner
            .labels
            .iter()
            .map(|&i| self.names.get(i).cloned().unwrap_or_default())
            .collect()
    }

    /// The label recognised at the last step.
    #[getter]
    fn label(&self) -> String {
        let last = self.inner.labels.last().copied().unwrap_or(usize::MAX);
        self.names.get(last).cloned().unwrap_or_default()
    }

    /// Distance from the PB to the nearest trained PB at each step, shape (T,).
    #[getter]
    fn distance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.distance.clone())
    }

    /// Confidence per label at the last step: dict label -> float, summing to 1.
    #[getter]
    fn confidence<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let n = self.names.len();
        let t = self.steps();
        let last = match t {
            0 => &[][..],
            _ => self.inner.confidence.get((t - 1) * n..t * n).unwrap_or(&[]),
        };
        confidences(py, &self.names, last)
    }

    /// Confidence per label over time, shape (T, n_labels), columns in `model.labels` order.
    #[getter]
    fn confidences<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(
            py,
            self.steps(),
            self.names.len(),
            self.inner.confidence.clone(),
        )
    }

    fn __len__(&self) -> usize {
        self.steps()
    }

    /// A recognition from the state `__reduce__` gives (pickling).
    #[staticmethod]
    fn _from_state(state: RecognitionState) -> PyResult<Recognition> {
        Recognition::from_state(state)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, RecognitionState>> {
        reduced(slf, slf.get().state())
    }

    fn __repr__(&self) -> String {
        format!(
            "Recognition({} steps, label={:?})",
            self.steps(),
            self.label()
        )
    }
}

/// One step of streaming recognition.
#[pyclass(module = "srnpb._srnpb", frozen)]
pub struct Step {
    inner: RecognitionStep,
    names: Arc<[String]>,
}

#[pymethods]
impl Step {
    /// The predicted next position, shape (dim,), the data's units.
    #[getter]
    fn prediction<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.prediction.clone())
    }

    /// The PB outputs after this step, shape (n_pb,).
    #[getter]
    fn pb<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.pb.clone())
    }

    /// The nearest trained label.
    #[getter]
    fn label(&self) -> String {
        label_of(&self.names, &self.inner.nearest)
    }

    /// Distance from the PB to the nearest trained PB.
    #[getter]
    fn distance(&self) -> f64 {
        self.inner.nearest.distance
    }

    /// Confidence per label: dict label -> float, summing to 1.
    #[getter]
    fn confidence<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        confidences(py, &self.names, &self.inner.nearest.confidence)
    }

    /// A step from the state `__reduce__` gives (pickling).
    #[staticmethod]
    fn _from_state(state: StepState) -> PyResult<Step> {
        let (prediction, pb, label, distance, confidence, names) = state;
        if label >= names.len() || confidence.len() != names.len() {
            return Err(format_error(
                "Step state: the label or confidences do not fit the labels",
            ));
        }
        let nearest = Nearest {
            label,
            distance,
            confidence,
        };
        Ok(Step {
            inner: RecognitionStep {
                prediction,
                pb,
                nearest,
            },
            names: names.into(),
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, StepState>> {
        let (i, names) = (&slf.get().inner, &slf.get().names);
        let state = (
            i.prediction.clone(),
            i.pb.clone(),
            i.nearest.label,
            i.nearest.distance,
            i.nearest.confidence.clone(),
            names.to_vec(),
        );
        reduced(slf, state)
    }

    fn __repr__(&self) -> String {
        format!(
            "Step(label={:?}, prediction={:?})",
            self.label(),
            self.inner.prediction
        )
    }
}

/// Streaming recognition: `push((x, y))` one observed position at a time.
///
/// Pickles as its model, options and the observations pushed since the last reset, which are
/// replayed on unpickling (recognition is deterministic, so the state comes back bit for bit).
#[pyclass(module = "srnpb._srnpb")]
pub struct Recogniser {
    inner: CoreRecogniser,
    names: Arc<[String]>,
    dim: usize,
    model: Arc<CoreModel>,
    opts: RecogniserOptions,
    /// Every observation since the start or the last reset, row-major (for pickling).
    history: Vec<f64>,
}

/// What a pickled `Recogniser` holds: the model (JSON), window, eta, start_pb, label rule,
/// observations.
type RecogniserState = (
    String,
    Option<usize>,
    Option<f64>,
    Option<Vec<f64>>,
    Option<String>,
    Vec<f64>,
);

impl Recogniser {
    /// A recogniser of `model` with `opts`.
    pub fn new(model: &Arc<CoreModel>, opts: RecogniserOptions) -> PyResult<Recogniser> {
        Ok(Recogniser {
            inner: model.recogniser(&opts).to_py()?,
            names: model.labels().to_vec().into(),
            dim: model.dim(),
            model: Arc::clone(model),
            opts,
            history: Vec::new(),
        })
    }
}

#[pymethods]
impl Recogniser {
    /// Feed one observed position (dim,), the data's units: the step's prediction, PB and label.
    fn push(&mut self, obs: &Bound<'_, PyAny>) -> PyResult<Step> {
        let obs = vector(obs, "obs", Some(self.dim))?;
        let step = self.inner.push(&obs).to_py()?;
        self.history.extend_from_slice(&obs);
        Ok(Step {
            inner: step,
            names: Arc::clone(&self.names),
        })
    }

    /// The current PB outputs, shape (n_pb,).
    #[getter]
    fn pb<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.pb().to_vec())
    }

    /// The trained labels the recogniser chooses from.
    #[getter]
    fn labels(&self) -> Vec<String> {
        self.names.to_vec()
    }

    /// The next `horizon` positions in closed loop from the current PB and context, shape
    /// (horizon, dim), the data's units; the first row is the current one-step prediction.
    #[pyo3(signature = (horizon=Count(30)), text_signature = "(self, /, horizon=30)")]
    fn forecast<'py>(
        &self,
        py: Python<'py>,
        horizon: Count,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let inner = &self.inner;
        rows(py, detached(py, |c| inner.forecast_with(horizon.0, c))?)
    }

    /// Observations pushed since the start or the last reset.
    #[getter]
    fn observations(&self) -> usize {
        self.inner.observations()
    }

    /// Forget the observed positions and start the PB afresh.
    fn reset(&mut self) {
        self.inner.reset();
        self.history.clear();
    }

    /// A recogniser from the state `__reduce__` gives (pickling): replays its observations.
    #[staticmethod]
    fn _from_state(state: RecogniserState) -> PyResult<Recogniser> {
        let (json, window, eta, start_pb, label, history) = state;
        let model = Arc::new(CoreModel::from_json(&json).to_py()?);
        let opts = RecogniserOptions {
            window,
            eta,
            start_pb,
            label: label.as_deref().map(LabelRule::named).transpose().to_py()?,
        };
        let mut r = Recogniser::new(&model, opts)?;
        if !history.len().is_multiple_of(r.dim) {
            return Err(format_error(
                "Recogniser state: observations are not whole rows",
            ));
        }
        for obs in history.chunks_exact(r.dim) {
            r.inner.observe(obs).to_py()?;
        }
        r.history = history;
        Ok(r)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, RecogniserState>> {
        let r = slf.borrow();
        let state = (
            r.model.to_json().to_py()?,
            r.opts.window,
            r.opts.eta,
            r.opts.start_pb.clone(),
            r.opts.label.map(|l| l.name().to_string()),
            r.history.clone(),
        );
        reduced(slf, state)
    }

    fn __repr__(&self) -> String {
        format!("Recogniser(labels={:?})", self.names)
    }
}
