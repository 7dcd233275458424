//! The recogniser's options on the command line, shared by every subcommand that recognises.

use clap::Args;

use srnpb_core::{LabelRule, RecogniserOptions};

use super::error::Result;

/// How online recognition runs; each unset option keeps the model's.
#[derive(Args, Debug, Clone, Default)]
pub struct RecogniserArgs {
    /// Recognition window l in steps (default: the model's).
    #[arg(long)]
    pub window: Option<usize>,
    /// Recognition rate eta_r (default: the model's).
    #[arg(long)]
    pub eta: Option<f64>,
    /// How the label is read: evidence (the model's evidence readout over everything seen so
    /// far, the default config's), nearest_pb (the trained PB nearest the adapted one) or
    /// window_error (the trained PB that, clamped, predicts the window best); default: the
    /// model's.
    #[arg(long)]
    pub label_rule: Option<String>,
}

impl RecogniserArgs {
    /// The core's options; an unknown label rule is an error naming the known ones.
    pub fn options(&self) -> Result<RecogniserOptions> {
        Ok(RecogniserOptions {
            window: self.window,
            eta: self.eta,
            start_pb: None,
            label: self
                .label_rule
                .as_deref()
                .map(LabelRule::named)
                .transpose()?,
        })
    }
}
