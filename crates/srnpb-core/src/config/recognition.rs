//! Settings of recognition: how the PB moves and how the pattern is named.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// How recognition moves the PB internal values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecognitionRule {
    /// Eq. 3 as printed: u += eta_r * (window sum of PB deltas). Its step scales with the errors.
    Paper,
    /// Scale-free: eta_r times the damped Gauss-Newton step that fits the PB to the window.
    ///
    /// The step solves (JᵀJ + λ·mean(diag JᵀJ)·I) Δu = -Jᵀe over the window, so it is unchanged when
    /// errors and sensitivities are scaled alike (metres or pixels); eta_r = 0.5 moves half-way to
    /// the window's best PB at each observation. λ is [`crate::Config::damping`].
    GaussNewton,
}

/// How the recogniser names the pattern after each observation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LabelRule {
    /// The trained pattern whose PB is nearest (Euclidean, PB output space) to the adapted PB.
    #[default]
    NearestPb,
    /// The trained pattern whose PB, clamped, predicts the recognition window with the least
    /// squared error: distances in PB space need not say how differently two PBs predict.
    WindowError,
    /// The trained pattern the model's evidence readout finds in everything seen so far: how
    /// the path, averaged over a gait period, turns over the last few hundred observations
    /// (robust to tracker noise, heading, place and unit; see `docs/design.md`). Models without
    /// a readout (one label, older files) name the nearest PB.
    Evidence,
}

impl LabelRule {
    /// Every rule.
    pub const ALL: [LabelRule; 3] = [
        LabelRule::NearestPb,
        LabelRule::WindowError,
        LabelRule::Evidence,
    ];

    pub(super) fn is_default(&self) -> bool {
        *self == LabelRule::default()
    }

    /// The rule's name in model files: `"nearest_pb"` or `"window_error"`.
    pub fn name(self) -> &'static str {
        match self {
            LabelRule::NearestPb => "nearest_pb",
            LabelRule::WindowError => "window_error",
            LabelRule::Evidence => "evidence",
        }
    }

    /// The rule of that [`LabelRule::name`].
    pub fn named(name: &str) -> Result<LabelRule> {
        match LabelRule::ALL.into_iter().find(|r| r.name() == name) {
            Some(rule) => Ok(rule),
            None => Err(Error::param(
                "label_rule",
                name,
                "known rules are \"nearest_pb\", \"window_error\" and \"evidence\"",
            )),
        }
    }
}
