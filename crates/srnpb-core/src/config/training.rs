//! Settings of training: the weight update rule and when it runs.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Weight update rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Optimizer {
    /// Plain gradient descent (the paper).
    Sgd,
    /// Heavy-ball momentum: v = beta v + g, w -= eta v.
    Momentum {
        /// Momentum factor in [0, 1).
        beta: f64,
    },
    /// Adam with bias correction.
    Adam {
        /// First-moment decay in [0, 1).
        beta1: f64,
        /// Second-moment decay in [0, 1).
        beta2: f64,
        /// Denominator guard, > 0.
        eps: f64,
    },
}

impl Optimizer {
    /// An optimiser by name with the usual constants: `"sgd"`, `"momentum"` (beta 0.9) or
    /// `"adam"` (0.9, 0.999, 1e-8).
    pub fn named(name: &str) -> Result<Optimizer> {
        match name {
            "sgd" => Ok(Optimizer::Sgd),
            "momentum" => Ok(Optimizer::Momentum { beta: 0.9 }),
            "adam" => Ok(Optimizer::Adam {
                beta1: 0.9,
                beta2: 0.999,
                eps: 1e-8,
            }),
            _ => Err(Error::param(
                "optimizer",
                name,
                "known names are \"sgd\", \"momentum\" and \"adam\"",
            )),
        }
    }
}

/// When the weights are updated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Schedule {
    /// The paper: update after each sequence, in the order given.
    Sequential,
    /// Accumulate the gradient over the epoch (sequences in parallel with rayon), then update once.
    Batch,
}
