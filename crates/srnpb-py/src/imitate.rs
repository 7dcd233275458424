//! `imitate` and the `Imitation` result: walker B recognises a walk and walks it itself.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use srnpb::imitate::{Enactment, Imitation as CoreImitation, ImitationOptions, Pose, Score};
use srnpb_core::{Sequence, Timed};

use crate::args::{Count, Real, Seed};
use crate::arrays::{array1, rows, vector};
use crate::cancel::detached;
use crate::errors::ToPy;
use crate::model::{Model, options};
use crate::recognition::{Recognition, RecognitionState};
use crate::state::{Reduced, reduced};

/// What a pickled `Imitation` holds: the recognition's state, pb, label, B's start pose, the
/// plan's and the walk's rows (x, y flat) and the score (mean_dist, end_error, length_ratio).
type ImitationState = (
    RecognitionState,
    Vec<f64>,
    String,
    (f64, f64, f64),
    Vec<f64>,
    Vec<f64>,
    (f64, f64, f64),
);
use crate::resample::conformed;
use crate::sim::walker_options;

/// What walker B recognised, planned and walked, and how close it came to walker A's walk.
#[pyclass(module = "srnpb._srnpb", frozen)]
pub struct Imitation {
    inner: CoreImitation,
    names: Vec<String>,
    observed: Timed,
}

#[pymethods]
impl Imitation {
    /// Online recognition of the observed walk.
    #[getter]
    fn recognition(&self) -> Recognition {
        Recognition::new(
            self.inner.recognition.clone(),
            self.names.clone(),
            self.observed.clone(),
        )
    }

    /// The trained label nearest to the PB walker B generated from.
    #[getter]
    fn label(&self) -> String {
        self.inner.label.clone()
    }

    /// The PB outputs walker B generated from (the last recognised), shape (n_pb,).
    #[getter]
    fn pb<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array1(py, self.inner.pb.clone())
    }

    /// Walker B's start pose (x, y, heading) in the observed walk's frame (m, m, radians).
    #[getter]
    fn start(&self) -> (f64, f64, f64) {
        let s = self.inner.act.start;
        (s.x, s.y, s.heading)
    }

    /// The generated plan, shape (T, 2), metres, in the observed walk's frame from B's pose.
    #[getter]
    fn plan<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, self.inner.act.plan.clone())
    }

    /// Walker B's walked trajectory, shape (T, 2), metres, in the observed walk's frame.
    #[getter]
    fn walked<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        rows(py, self.inner.act.walked.clone())
    }

    /// Mean distance from B's walk (start poses aligned) to A's, metres.
    #[getter]
    fn mean_dist(&self) -> f64 {
        self.inner.act.score.mean_dist
    }

    /// Distance between B's end (start poses aligned) and A's, metres.
    #[getter]
    fn end_error(&self) -> f64 {
        self.inner.act.score.end_error
    }

    /// B's course length over A's.
    #[getter]
    fn length_ratio(&self) -> f64 {
        self.inner.act.score.length_ratio
    }

    /// An imitation from the state `__reduce__` gives (pickling).
    #[staticmethod]
    fn _from_state(state: ImitationState) -> PyResult<Imitation> {
        let (recognition, pb, label, (x, y, heading), plan, walked, score) = state;
        let Recognition {
            inner: recognition,
            names,
            observed,
        } = Recognition::from_state(recognition)?;
        let act = Enactment {
            start: Pose { x, y, heading },
            plan: Sequence::new(2, plan).to_py()?,
            walked: Sequence::new(2, walked).to_py()?,
            score: Score {
                mean_dist: score.0,
                end_error: score.1,
                length_ratio: score.2,
            },
        };
        let inner = CoreImitation {
            recognition,
            pb,
            label,
            act,
        };
        Ok(Imitation {
            inner,
            names,
            observed,
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py, ImitationState>> {
        let me = slf.get();
        let (i, act) = (&me.inner, &me.inner.act);
        let score = (
            act.score.mean_dist,
            act.score.end_error,
            act.score.length_ratio,
        );
        let state = (
            me.recognition().state(),
            i.pb.clone(),
            i.label.clone(),
            (act.start.x, act.start.y, act.start.heading),
            act.plan.as_slice().to_vec(),
            act.walked.as_slice().to_vec(),
            score,
        );
        reduced(slf, state)
    }

    fn __repr__(&self) -> String {
        let s = self.inner.act.score;
        format!(
            "Imitation(label={:?}, mean_dist={:.4}, end_error={:.4}, length_ratio={:.3})",
            self.inner.label, s.mean_dist, s.end_error, s.length_ratio
        )
    }
}

/// Walker B watches `xy` (walker A's walk, (T, 2) metres; with its times `t` in `time_unit`,
/// resampled to the model's sample period as in `Model.recognise`), recognises it, generates the pattern from the recognised PB at its own `start` pose
/// (x, y, heading; default 1 m to A's right, turned 90 degrees left) and walks it in the
/// simulator. `window`/`eta`/`label_rule` are the recogniser's (as in `Model.recognise`); the
/// other keywords are walker B's options (as in `simulate`). Releases the GIL.
#[pyfunction]
#[pyo3(signature = (model, xy, *, t=None, time_unit=None, start=None, window=None, eta=None, label_rule=None, seed=None, sway=None, period=None, sample=None, physics_hz=None, noise=None))]
#[allow(clippy::too_many_arguments)]
pub fn imitate(
    py: Python<'_>,
    model: &Model,
    xy: &Bound<'_, PyAny>,
    t: Option<&Bound<'_, PyAny>>,
    time_unit: Option<&str>,
    start: Option<&Bound<'_, PyAny>>,
    window: Option<Count>,
    eta: Option<Real>,
    label_rule: Option<&str>,
    seed: Option<Seed>,
    sway: Option<Real>,
    period: Option<Real>,
    sample: Option<Real>,
    physics_hz: Option<Real>,
    noise: Option<Real>,
) -> PyResult<Imitation> {
    let m = &model.inner;
    let observed = conformed(m, xy, t, time_unit, "xy")?;
    let start = start
        .map(|v| vector(v, "start", Some(3)))
        .transpose()?
        .map(|v| Pose {
            x: v[0],
            y: v[1],
            heading: v[2],
        });
    let opts = ImitationOptions {
        start,
        walker: walker_options(seed, sway, period, sample, physics_hz, noise),
        recogniser: options(window, eta, None, label_rule, m.config().pb)?,
    };
    let inner = detached(py, |c| {
        srnpb::imitate::imitate_with(m, &observed.seq, &opts, c)
    })?;
    Ok(Imitation {
        inner,
        names: m.labels().to_vec(),
        observed,
    })
}
