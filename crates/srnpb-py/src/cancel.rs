//! Ctrl-C in long calls: the core's `Cancel`, polling Python's signal handlers while the GIL is
//! released, so `KeyboardInterrupt` arrives within a poll interval instead of at the end.

use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use pyo3::exceptions::PyKeyboardInterrupt;
use pyo3::prelude::*;
use srnpb_core::Cancel;

use crate::errors::Failure;

/// How often a long call takes the GIL to run Python's signal handlers.
const POLL: Duration = Duration::from_millis(20);

/// Runs `work` without the GIL, handing it a `Cancel` that polls Python's signals every 20 ms;
/// an exception a handler raised (KeyboardInterrupt on Ctrl-C) is raised instead of the core's
/// `Cancelled`.
pub fn detached<T: Send, E: Into<Failure> + Send>(
    py: Python<'_>,
    work: impl FnOnce(&Cancel) -> Result<T, E> + Send,
) -> PyResult<T> {
    let raised: Mutex<Option<PyErr>> = Mutex::new(None);
    let start = Instant::now();
    let next = AtomicU64::new(0);
    let requested = || {
        let now = start.elapsed().as_nanos() as u64;
        if now < next.load(Ordering::Relaxed) {
            return false;
        }
        next.store(now + POLL.as_nanos() as u64, Ordering::Relaxed);
        match Python::attach(|py| py.check_signals()) {
            Ok(()) => false,
            Err(e) => {
                if let Ok(mut slot) = raised.lock() {
                    *slot = Some(e);
                }
                true
            }
        }
    };
    let result = py.detach(|| work(&Cancel::new(&requested)));
    if let Some(e) = raised.lock().ok().and_then(|mut slot| slot.take()) {
        return Err(e);
    }
    match result.map_err(Into::into) {
        Err(Failure::Core(srnpb_core::Error::Cancelled))
        | Err(Failure::Sim(srnpb_sim::Error::Cancelled)) => {
            Err(PyKeyboardInterrupt::new_err("cancelled"))
        }
        other => other.map_err(PyErr::from),
    }
}
