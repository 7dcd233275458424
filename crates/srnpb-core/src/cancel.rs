//! Cancellation of long calls (recognition, generation, forecasting, simulation, classification):
//! the caller hands in a [`Cancel`] whose check the call asks between chunks of work.

use crate::error::{Error, Result};

/// Steps of a closed-loop roll-out between two checks: a step costs about a microsecond, so a
/// check (an atomic load, or a Python signal poll) every 1024 keeps the answer well under 0.1 s.
pub const CHECK_EVERY: usize = 1024;

/// A request to stop a long call, asked between chunks of work; [`Cancel::NEVER`] never stops.
///
/// The check must be cheap (it runs every few hundred microseconds at most); a long call that
/// finds it true returns [`Error::Cancelled`] and no partial result. A binding that polls
/// something slow (Python's signals) should rate-limit itself by time inside the closure.
///
/// ```
/// use std::sync::atomic::{AtomicBool, Ordering};
/// use srnpb_core::{Cancel, Error};
/// let stop = AtomicBool::new(true);
/// let check = || stop.load(Ordering::Relaxed);
/// let cancel = Cancel::new(&check);
/// assert!(matches!(cancel.check(), Err(Error::Cancelled)));
/// assert!(Cancel::NEVER.check().is_ok());
/// ```
#[derive(Clone, Copy)]
pub struct Cancel<'a> {
    requested: Option<&'a (dyn Fn() -> bool + Sync)>,
}

impl<'a> Cancel<'a> {
    /// Never cancels.
    pub const NEVER: Cancel<'static> = Cancel { requested: None };

    /// Cancels once `requested()` returns true.
    pub fn new(requested: &'a (dyn Fn() -> bool + Sync)) -> Cancel<'a> {
        Cancel {
            requested: Some(requested),
        }
    }

    /// Whether a stop was requested.
    pub fn requested(&self) -> bool {
        self.requested.is_some_and(|f| f())
    }

    /// `Err(Error::Cancelled)` once a stop was requested.
    pub fn check(&self) -> Result<()> {
        if self.requested() {
            Err(Error::Cancelled)
        } else {
            Ok(())
        }
    }

    /// [`Cancel::check`] on every [`CHECK_EVERY`]-th step `t` only.
    pub fn check_at(&self, t: usize) -> Result<()> {
        if t.is_multiple_of(CHECK_EVERY) {
            self.check()
        } else {
            Ok(())
        }
    }
}

impl std::fmt::Debug for Cancel<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Cancel")
            .field("can_cancel", &self.requested.is_some())
            .finish()
    }
}
