//! Settings of the network: its architecture, activations and how a trajectory is presented.

use serde::{Deserialize, Serialize};

/// A unit's activation function.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// 1 / (1 + e^-x), range (0, 1).
    Logistic,
    /// tanh x, range (-1, 1).
    Tanh,
    /// The identity.
    Linear,
}

/// Where the recurrence comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Architecture {
    /// Elman network with PB (the paper's Fig. 1b): the context is the previous hidden state.
    Srnpb,
    /// Tani's RNNPB (Fig. 1a): `context` extra output units are fed back as the next context input.
    Rnnpb {
        /// Number of context units on the output layer.
        context: usize,
    },
}

/// How a trajectory is presented to the network; callers always give and get metres.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Encoding {
    /// Scaled absolute positions in, next position out (the paper).
    Position,
    /// Per-step displacement in and out; invariant to where a pattern is walked.
    Displacement,
    /// Displacement in the frame of the current heading; invariant to where and in which direction.
    Egocentric,
}
