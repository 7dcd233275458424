//! `train`: the Python keywords onto a core `Config`, with progress, callback and Ctrl-C.

use std::time::{Duration, Instant};

use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyBool, PyList, PyMapping, PyString, PyTuple};
use srnpb_core::{
    Config, Control, Encoding, Optimizer, Progress, Sequence, Stage, TimeUnit, Timed,
};

use crate::args::{Count, Real, Seed, real};
use crate::errors::{ToPy, data_error, parameter_error};
use crate::json;
use crate::model::Model;
use crate::resample::{timed, unit as time_unit_named};

/// How often training comes back for the GIL when nothing else is due: Ctrl-C and the progress
/// bar need no more, and two threads training at once hardly notice it.
const TICK: Duration = Duration::from_millis(100);

/// The base configuration: a name ("default" | "paper") or a dict of fields over the default.
fn base_config(config: Option<&Bound<'_, PyAny>>) -> PyResult<Config> {
    let Some(obj) = config else {
        return Ok(Config::default());
    };
    if let Ok(name) = obj.cast::<PyString>() {
        return Config::named(&name.to_cow()?).to_py();
    }
    let serde_json::Value::Object(fields) = json::value(obj, "config")? else {
        return Err(parameter_error(
            "config: expected \"default\", \"paper\" or a dict of config fields",
        ));
    };
    let mut merged = match serde_json::to_value(Config::default()) {
        Ok(serde_json::Value::Object(m)) => m,
        _ => {
            return Err(parameter_error(
                "config: the default config is not a JSON object",
            ));
        }
    };
    for (key, value) in fields {
        if !merged.contains_key(&key) {
            let known: Vec<&String> = merged.keys().collect();
            return Err(parameter_error(format!(
                "config: unknown field {key:?}; known fields: {known:?}"
            )));
        }
        merged.insert(key, value);
    }
    json::from_value(serde_json::Value::Object(merged), "config")
}

/// The optimizer for a name or a dict. A name of the config's own kind keeps its parameters.
fn optimizer(obj: &Bound<'_, PyAny>, current: Optimizer) -> PyResult<Optimizer> {
    let Ok(name) = obj.cast::<PyString>() else {
        return json::from_value(json::value(obj, "optimizer")?, "optimizer");
    };
    let name = name.to_cow()?;
    let current_kind = serde_json::to_value(current).ok();
    if current_kind
        .as_ref()
        .and_then(|v| v.get("kind"))
        .and_then(|k| k.as_str())
        == Some(&*name)
    {
        return Ok(current);
    }
    Optimizer::named(&name).to_py()
}

fn encoding(name: &str) -> PyResult<Encoding> {
    json::from_value(serde_json::Value::String(name.to_owned()), "encoding")
}

/// Labelled recordings from a mapping label -> (T, dim) array-like or a list of them, in the
/// mapping's order; a list of arrays labels each by its index ("0", "1", ...). `t`, when given,
/// holds the times of every recording in the same layout (in `unit`, default seconds).
fn training_data(
    data: &Bound<'_, PyAny>,
    t: Option<&Bound<'_, PyAny>>,
    unit: Option<TimeUnit>,
) -> PyResult<Vec<(String, Timed)>> {
    if let Some(recordings) = recordings(data) {
        // Unlabelled recordings: each is its own pattern, labelled by its index.
        if recordings.is_empty() {
            return Err(data_error("data: an empty list of recordings"));
        }
        return recordings
            .iter()
            .enumerate()
            .map(|(i, rec)| {
                let what = format!("data[{i}]");
                let times = times_item(t, i, &what)?;
                Ok((i.to_string(), timed(rec, times.as_ref(), unit, &what)?))
            })
            .collect();
    }
    let mapping = data.cast::<PyMapping>().map_err(|_| {
        data_error(
            "data: expected a dict label -> (T, dim) array of positions, or a list of arrays",
        )
    })?;
    let mut out = Vec::new();
    for item in mapping.items()?.iter() {
        let (label, xy): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
        let key = label.clone();
        let label: String = label
            .extract()
            .map_err(|_| data_error(format!("data: labels must be str, got {label:?}")))?;
        let what = format!("data[{label:?}]");
        let times = times_item(t, &key, &what)?;
        // A list of (T, dim) arrays is several recordings of one label, which share its PB.
        if let Some(recordings) = recordings(&xy) {
            if recordings.is_empty() {
                return Err(data_error(format!("{what}: an empty list of recordings")));
            }
            for (i, rec) in recordings.iter().enumerate() {
                let what = format!("{what}[{i}]");
                let t = times_item(times.as_ref(), i, &what)?;
                out.push((label.clone(), timed(rec, t.as_ref(), unit, &what)?));
            }
        } else {
            out.push((label, timed(&xy, times.as_ref(), unit, &what)?));
        }
    }
    Ok(out)
}

/// Item `key` (a label or an index) of the times `t`, or None without `t`.
fn times_item<'py, K: IntoPyObject<'py>>(
    t: Option<&Bound<'py, PyAny>>,
    key: K,
    what: &str,
) -> PyResult<Option<Bound<'py, PyAny>>> {
    t.map(|t| {
        t.get_item(key)
            .map_err(|_| data_error(format!("t: no times for {what}")))
    })
    .transpose()
}

/// The items of a list or tuple whose first item is itself 2-D (several recordings); None for
/// anything else, which is read as one recording.
fn recordings<'py>(obj: &Bound<'py, PyAny>) -> Option<Vec<Bound<'py, PyAny>>> {
    let items: Vec<Bound<'py, PyAny>> = if let Ok(list) = obj.cast::<PyList>() {
        list.iter().collect()
    } else if let Ok(tuple) = obj.cast::<PyTuple>() {
        tuple.iter().collect()
    } else {
        return None;
    };
    let two_d = |o: &Bound<'py, PyAny>| {
        o.is_instance_of::<crate::sim::Trajectory>()
            || o.getattr("ndim").and_then(|n| n.extract::<usize>()).ok() == Some(2)
            || o.cast::<PyList>().is_ok_and(|l| {
                l.get_item(0)
                    .is_ok_and(|r| r.cast::<PyList>().is_ok() || r.cast::<PyTuple>().is_ok())
            })
    };
    match items.first() {
        None => Some(items),
        Some(first) if two_d(first) => Some(items),
        Some(_) => None,
    }
}

/// What the observer hands back to Python every so often.
struct Reporter {
    bar: Option<Py<PyAny>>,
    callback: Option<Py<PyAny>>,
    every: usize,
    last: Instant,
    failure: Option<PyErr>,
    /// Epochs of the time network's last stage seen (what its bar ends on).
    epochs: usize,
}

impl Reporter {
    fn observe(&mut self, p: &Progress) -> Control {
        // A Ctrl-C (or a failing callback) stops every stage after it: the core goes on to the
        // next network when one stage stops, and the signal is already spent.
        if self.failure.is_some() {
            return Control::Stop;
        }
        let time_network = matches!(p.stage, Stage::Choose | Stage::Train);
        if time_network {
            self.epochs = p.epochs;
        }
        // The callback follows the time network; the shape and course networks only move the
        // bar and are still stopped by Ctrl-C.
        let due = self.callback.is_some()
            && time_network
            && (p.epoch.is_multiple_of(self.every) || p.epoch >= p.epochs);
        if !due && self.last.elapsed() < TICK {
            return Control::Continue;
        }
        self.last = Instant::now();
        let outcome = Python::attach(|py| -> PyResult<Control> {
            py.check_signals()?;
            if let Some(bar) = &self.bar {
                let stage = match p.stage {
                    Stage::Choose => "choose epochs (held-out)",
                    Stage::Train => "train",
                    Stage::Shape => "train the shape networks (classify)",
                    Stage::Course => "train the course networks (generate)",
                    Stage::Evidence => "train the evidence readout (recognise)",
                };
                bar.call_method1(py, "update", (p.epoch, p.loss, p.epochs, stage))?;
            }
            if let (true, Some(cb)) = (due, &self.callback) {
                let answer = cb.call1(py, (p.epoch, p.loss))?;
                if answer.bind(py).is(PyBool::new(py, false)) {
                    return Ok(Control::Stop);
                }
            }
            Ok(Control::Continue)
        });
        outcome.unwrap_or_else(|e| {
            self.failure = Some(e);
            Control::Stop
        })
    }
}

/// Train a network on labelled walks; each label gets its own parametric-bias (PB) vector.
///
/// `data` maps label -> positions, array-like of shape (T, dim) in any unit (T >= 2), or a list of
/// such arrays: several recordings of one pattern, which share the label's PB. A list of arrays
/// without labels trains one PB per recording, labelled "0", "1", ... `config` is
/// "default" (the library's measured settings), "paper" (the paper's settings exactly) or a dict
/// of config fields over the default. The other keywords replace single fields; None keeps the
/// config's value: `hidden` units, `pb` units, `encoding` ("position" | "displacement" |
/// "egocentric"), `optimizer` ("sgd" | "momentum" | "adam" or a dict), `epochs`, `eta_bp`,
/// `eta_pb`, `loss_target` (stop once the loss is at or below it), `closed_loop` (share of each
/// training piece fed the network's own output), `train_noise` (sd of fresh noise on the training
/// positions, a share of the data's RMS step, at most 100), `window` and `eta_r` (the recognition defaults stored in the model),
/// `seed`; the same options as `srnpb train`. `t`: the times of every recording, laid out as
/// `data` (a dict label -> (T,) times or a list of them; a list for a list), in `time_unit`
/// ("s", the default, or "ms"); a dict from `srnpb.from_frame(..., t=...)` brings its own (`.t`,
/// seconds). With times for every recording the model records the first one's sample period
/// and the other recordings are resampled to it, as `srnpb train` does. `unit` names the
/// positions' unit ("m", "px", ...; recorded as `model.unit`). `progress=True` draws a progress bar on stderr; `callback(epoch, loss)` is
/// called every `every` epochs and at the last, and returning False stops training early (the
/// model is returned as it is then). Releases the GIL; Ctrl-C stops within a second and raises
/// KeyboardInterrupt. Raises DataError / ParameterError (ValueErrors) for bad input and
/// DivergedError if the loss becomes NaN or infinite or grows over 1000 times the first epoch's.
#[pyfunction]
#[pyo3(signature = (data, *, t=None, time_unit=None, unit=None, config=None, hidden=None, pb=None, encoding=None, optimizer=None,
                    epochs=None, eta_bp=None, eta_pb=None, loss_target=None, closed_loop=None,
                    window=None, eta_r=None, train_noise=None, seed=Seed(0), progress=false,
                    callback=None, every=Count(1)),
          text_signature = "(data, *, t=None, time_unit=None, unit=None, config=None, hidden=None, pb=None, encoding=None, optimizer=None, \
                            epochs=None, eta_bp=None, eta_pb=None, loss_target=None, closed_loop=None, window=None, \
                            eta_r=None, train_noise=None, seed=0, progress=False, callback=None, every=1)")]
#[allow(clippy::too_many_arguments)]
pub fn train(
    py: Python<'_>,
    data: &Bound<'_, PyAny>,
    t: Option<&Bound<'_, PyAny>>,
    time_unit: Option<&str>,
    unit: Option<&str>,
    config: Option<&Bound<'_, PyAny>>,
    hidden: Option<Count>,
    pb: Option<Count>,
    encoding: Option<&str>,
    optimizer: Option<&Bound<'_, PyAny>>,
    epochs: Option<Count>,
    eta_bp: Option<Real>,
    eta_pb: Option<Real>,
    loss_target: Option<Real>,
    closed_loop: Option<Real>,
    window: Option<Count>,
    eta_r: Option<Real>,
    train_noise: Option<Real>,
    seed: Seed,
    progress: bool,
    callback: Option<Py<PyAny>>,
    every: Count,
) -> PyResult<Model> {
    let mut cfg = base_config(config)?;
    if let Some(Count(h)) = hidden {
        cfg.hidden = h;
    }
    if let Some(Count(n)) = pb {
        cfg.pb = n;
    }
    if let Some(name) = encoding {
        cfg.encoding = self::encoding(name)?;
    }
    if let Some(o) = optimizer {
        cfg.optimizer = self::optimizer(o, cfg.optimizer)?;
    }
    if let Some(Count(e)) = epochs {
        cfg.epochs = e;
    }
    cfg.eta_bp = real(eta_bp).unwrap_or(cfg.eta_bp);
    cfg.eta_pb = real(eta_pb).unwrap_or(cfg.eta_pb);
    cfg.loss_target = real(loss_target).or(cfg.loss_target);
    cfg.closed_loop = real(closed_loop).unwrap_or(cfg.closed_loop);
    if let Some(Count(w)) = window {
        cfg.window = w;
    }
    cfg.eta_r = real(eta_r).unwrap_or(cfg.eta_r);
    cfg.train_noise = real(train_noise).unwrap_or(cfg.train_noise);
    cfg.seed = seed.0;
    cfg.validate().to_py()?;
    if every.0 == 0 {
        return Err(parameter_error("every must be at least 1 epoch, got 0"));
    }
    if let Some(cb) = &callback
        && !cb.bind(py).is_callable()
    {
        return Err(parameter_error(
            "callback must be callable as callback(epoch, loss)",
        ));
    }
    srnpb_core::check_unit(unit).to_py()?;
    let given_unit = time_unit_named(time_unit)?;
    // A from_frame result carries its times (seconds) as `.t`.
    let frame_t = match (t, data.cast::<PyMapping>().is_ok() && data.hasattr("t")?) {
        (None, true) => Some(data.getattr("t")?).filter(|v| !v.is_none()),
        _ => None,
    };
    if frame_t.is_some() && given_unit.is_some_and(|u| u != TimeUnit::Seconds) {
        return Err(parameter_error(
            "time_unit: the times of a from_frame result are seconds already; give time_unit \
             to from_frame",
        ));
    }
    let mut data = training_data(data, t.or(frame_t.as_ref()), given_unit)?;
    // One period for the model: the first recording's, the others brought to it (the core's
    // rule, the same as the command line's).
    let period = srnpb_core::conform_training(data.iter_mut().map(|(_, r)| r))
        .to_py()?
        .period;
    let data: Vec<(String, Sequence)> = data.into_iter().map(|(l, r)| (l, r.seq)).collect();
    let bar = match progress {
        true => Some(
            py.import("srnpb._progress")?
                .getattr("ProgressBar")?
                .call((cfg.epochs,), Some(&[("desc", "train")].into_py_dict(py)?))?
                .unbind(),
        ),
        false => None,
    };
    let mut reporter = Reporter {
        bar,
        callback,
        every: every.0,
        last: Instant::now(),
        failure: None,
        epochs: cfg.epochs,
    };
    let result = py
        .detach(|| srnpb_core::train_with(&data, &cfg, 1, &mut |p: &Progress| reporter.observe(p)));
    if let Some(bar) = &reporter.bar {
        // The time network's result, not the shape network's that drew last.
        let meta = result.as_ref().ok().map(|m| m.meta());
        let note = meta
            .filter(|m| m.epochs == 0)
            .map(|_| "0 epochs: no epoch beat the untrained model on the held-out recordings");
        let kw = [("total", reporter.epochs)].into_py_dict(py)?;
        kw.set_item("desc", "train")?;
        kw.set_item("note", note)?;
        let last = meta.map(|m| (m.epochs, m.final_loss));
        bar.call_method(py, "close", (last,), Some(&kw))?;
    }
    if let Some(e) = reporter.failure {
        return Err(e);
    }
    let mut model = result.to_py()?;
    model.set_sample_period(period).to_py()?;
    model.set_unit(unit).to_py()?;
    Ok(Model::new(model))
}
