//! Ctrl-C: the first press asks the running work to stop at the next safe point; the second quits.

use std::sync::atomic::{AtomicBool, Ordering};

use srnpb_core::Cancel;

use super::error::{CliError, Result};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Install the handler once at start-up.
pub fn install() -> Result<()> {
    ctrlc::set_handler(|| {
        if REQUESTED.swap(true, Ordering::SeqCst) {
            // Every file is written through a temp file and a rename, so quitting now is safe;
            // the next write to the same target removes the temp file left behind.
            eprintln!("srnpb: interrupted twice, quitting");
            std::process::exit(130);
        }
        eprintln!("srnpb: stopping at the next safe point (Ctrl-C again to quit now)");
    })
    .map_err(|e| CliError::Usage(format!("cannot install the Ctrl-C handler: {e}")))
}

/// Whether Ctrl-C has been pressed.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}

/// An `Interrupted` error carrying `what` if Ctrl-C has been pressed.
pub fn check(what: &str) -> Result<()> {
    if requested() {
        Err(CliError::Interrupted(what.to_string()))
    } else {
        Ok(())
    }
}

/// The core's cancellation for long calls: stops them once Ctrl-C has been pressed.
pub fn cancel() -> Cancel<'static> {
    Cancel::new(&requested)
}
