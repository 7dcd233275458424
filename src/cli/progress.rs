//! Training progress: an indicatif bar (epoch, loss, time left) that also turns Ctrl-C into a
//! clean stop of the trainer.

use std::time::Duration;

use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use srnpb_core::{Control, Progress, Stage};

use super::interrupt;

/// A progress bar for one training run.
pub struct TrainBar {
    bar: ProgressBar,
}

impl TrainBar {
    /// A bar named `name` for `epochs` epochs, drawn on stderr (hidden when `quiet` or not a
    /// terminal), optionally as one line of a multi-bar display.
    pub fn new(name: &str, epochs: usize, quiet: bool, multi: Option<&MultiProgress>) -> TrainBar {
        let bar = ProgressBar::with_draw_target(Some(epochs as u64), ProgressDrawTarget::hidden());
        let bar = match multi {
            Some(m) if !quiet => m.add(bar),
            _ if !quiet => {
                bar.set_draw_target(ProgressDrawTarget::stderr());
                bar
            }
            _ => bar,
        };
        let style = ProgressStyle::with_template(
            "{prefix:>8} [{bar:28}] epoch {pos}/{len}  loss {msg}  {elapsed} elapsed, {eta} left",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ");
        bar.set_style(style);
        bar.set_prefix(name.to_string());
        bar.enable_steady_tick(Duration::from_millis(250));
        TrainBar { bar }
    }

    /// The observer for `train_with`: updates the bar, stops on Ctrl-C.
    pub fn observe(&self, p: &Progress) -> Control {
        // The step budget and the held-out choice decide the epochs only once training runs.
        self.bar.set_length(p.epochs as u64);
        self.bar.set_position(p.epoch as u64);
        let stage = match p.stage {
            Stage::Choose => "  (choosing the epochs on held-out recordings)",
            Stage::Train => "",
            Stage::Shape => "  (the shape networks that classify uses)",
            Stage::Course => "  (the course networks that generate uses)",
            Stage::Evidence => "  (the evidence readout that names the movement)",
        };
        self.bar.set_message(format!("{:.3e}{stage}", p.loss));
        if interrupt::requested() {
            Control::Stop
        } else {
            Control::Continue
        }
    }

    /// Leave the bar on screen in its final state.
    pub fn finish(&self) {
        self.bar.finish();
    }
}

/// How often to call the observer: every epoch, since an epoch may take anything from
/// microseconds to seconds and Ctrl-C must stop within one; the call itself costs ~100 ns.
pub const EVERY: usize = 1;
