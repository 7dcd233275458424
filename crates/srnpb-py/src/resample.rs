//! Sample periods and resampling: walks recorded at another rate brought to a model's period,
//! and the `t=` / `time_unit=` keywords that give a walk its times.

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use srnpb_core::{Model as CoreModel, Sequence, TimeUnit, Timed};

use crate::args::Real;
use crate::arrays::{array1, rows, sequence, vector};
use crate::errors::{ToPy, parameter_error, warn};
use crate::sim::Trajectory;

/// The positions `xy` (T, dim) at times `t` (T,) seconds, linearly interpolated at
/// t[0] + k * period for every such time up to t[-1]: shape (K, dim). Row 0 is kept exactly.
#[pyfunction]
pub fn resample<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    xy: &Bound<'py, PyAny>,
    period: Real,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let times = vector(t, "t", None)?;
    let seq = sequence(xy, "xy")?;
    rows(py, srnpb_core::resample(&times, &seq, period.0).to_py()?)
}

/// The median step (s) of strictly increasing times `t` (at least two).
#[pyfunction]
pub fn sample_period(t: &Bound<'_, PyAny>) -> PyResult<f64> {
    srnpb_core::sample_period(&vector(t, "t", None)?).to_py()
}

/// Times `t` of a column named `column` in seconds, by the command line's rule: `time_unit`
/// ("s" | "ms") if given, else the name's (`t_ms` milliseconds), else seconds. For `from_frame`.
#[pyfunction]
#[pyo3(name = "_to_seconds", signature = (t, column, time_unit=None))]
pub fn to_seconds<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    column: &str,
    time_unit: Option<&str>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let mut times = vector(t, "t", None)?;
    TimeUnit::resolve(column, unit(time_unit)?)
        .to_py()?
        .to_seconds(&mut times);
    Ok(array1(py, times))
}

/// The `time_unit` keyword: "s", "ms" or None (not given).
pub fn unit(name: Option<&str>) -> PyResult<Option<TimeUnit>> {
    name.map(|n| TimeUnit::named(n).to_py()).transpose()
}

/// Positions `xy` (T, dim) with their times `t` (T,) in `unit` (default seconds), or without;
/// a `Trajectory` (from `read_bag`, `read_csv`, `simulate_walk`) brings its own times.
pub fn timed(
    xy: &Bound<'_, PyAny>,
    t: Option<&Bound<'_, PyAny>>,
    unit: Option<TimeUnit>,
    what: &str,
) -> PyResult<Timed> {
    let (seq, times) = match (xy.cast::<Trajectory>(), t, unit) {
        (Ok(traj), None, None) => {
            let traj = &traj.get().0;
            let seq = Sequence::from_xy(&traj.xy()).to_py()?;
            (seq, (!traj.meta.untimed).then(|| traj.t.clone()))
        }
        (Ok(_), _, _) => {
            return Err(parameter_error(format!(
                "{what}: a Trajectory brings its own times (seconds); give no t or time_unit"
            )));
        }
        _ => (sequence(xy, what)?, given_times(t, unit, what)?),
    };
    let timed = Timed::new(seq, times).to_py();
    // Bad times (too few, not increasing, NaN) are found here, where the recording has a name.
    timed
        .and_then(|t| t.period().to_py().map(|_| t))
        .map_err(|e| {
            let py = xy.py();
            PyErr::from_type(e.get_type(py), format!("t of {what}: {}", e.value(py)))
        })
}

/// The times `t` of `what` in `unit`, in seconds.
fn given_times(
    t: Option<&Bound<'_, PyAny>>,
    unit: Option<TimeUnit>,
    what: &str,
) -> PyResult<Option<Vec<f64>>> {
    Ok(match t {
        Some(t) => {
            let mut times = vector(t, &format!("t of {what}"), None)?;
            unit.unwrap_or(TimeUnit::Seconds).to_seconds(&mut times);
            Some(times)
        }
        None if unit.is_some() => {
            return Err(parameter_error(format!(
                "time_unit is the unit of t, but no t was given for {what}"
            )));
        }
        None => None,
    })
}

/// [`timed`] brought to the model's sample period, as the command line does (a walk whose own
/// period is within 1 % of it, or without times, is left as it is).
pub fn conformed(
    model: &CoreModel,
    xy: &Bound<'_, PyAny>,
    t: Option<&Bound<'_, PyAny>>,
    time_unit: Option<&str>,
    what: &str,
) -> PyResult<Timed> {
    let mut walk = timed(xy, t, unit(time_unit)?, what)?;
    walk.conform_to(model).to_py()?;
    if let Some(ratio) = model.foreign_steps(&walk.seq) {
        let msg = format!(
            "{what}: its steps are {ratio:.2e} times as long as the model's training steps: is \
             it in another unit than the model's ({})? The results will mean nothing",
            model.unit_or_default()
        );
        warn(xy.py(), msg)?;
    }
    Ok(walk)
}
