//! The evidence readout: which trained pattern the movement seen so far is, from how its path
//! turns at the scale of a gait period over the last few hundred observations; or,
//! for movements with no gait (a pen stroke, an arm's gesture), from the outline of everything
//! seen since the movement began.
//!
//! Why a readout beside the PB: the time network predicts one step ahead, and one noisy step
//! says next to nothing about the course (a 3 mm step under 2 mm of tracker noise has a heading
//! error of ~0.7 rad, a half circle turns 0.006 rad a step), and a straight stretch predicts the
//! same under the line's PB and under the start of a sine's (docs). The pattern shows at the
//! scale of a gait period and a few hundred steps: the path averaged over one period, compared
//! period by period, turns the way the pattern does whatever the noise, heading, place and unit.
//! So the readout sees the turns between consecutive chords of the smoothed path over the last
//! [`TURNS`] periods and how much of them it has seen (a circle's first turn and a sine's bend
//! after its straight start differ only there), each turn weighed by how whole the mean of its
//! oldest point is (the first rows' means do not yet average out a sway or the noise), and a
//! small network trained on the training recordings (with noise of up to twice their RMS step
//! added, each also continued from a recording of another label) tells the labels apart from
//! them, observation by observation: a curve is named within a few observations of its first
//! turn and a switch to another movement shows within a few dozen. Files from before keep the
//! running average they were written with (`memory`).
//!
//! Without a gait there is no time scale to cut chords by, and a gesture is told by its whole
//! course from its start: the outline view resamples everything seen so far by its length, so a
//! movement half done is compared with the training recordings' beginnings, whatever their
//! size, place and speed (the readout is trained on every prefix of them).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::sequence::Sequence;

mod outline;
mod tracker;
mod train;
#[cfg(test)]
mod walks;

use outline::Outline;
use tracker::Tracker;
pub(crate) use train::{ITERATIONS, train_evidence};

/// Turns between consecutive chords the readout sees at each scale.
pub(super) const TURNS: usize = 8;
/// Chord lengths in strides: one gait period sees a curve early (the last 225 observations at a
/// 25-sample gait), three average the noise over the last 675.
pub(super) const SCALES: [usize; 2] = [1, 3];
/// The turns of one observation at every scale.
pub(super) const FEATURES: usize = TURNS * SCALES.len();
/// Hidden units of the readout.
pub(super) const HIDDEN: usize = 16;
/// Features of the outline view: the resampled points, then the chords' unit directions.
pub(super) const OUTLINE_FEATURES: usize = 2 * (outline::POINTS + 1) + 2 * outline::POINTS;
/// Hidden units of the outline view's readout: more features, more to tell apart (G1 at 50 %:
/// 0.795 with 64, 0.807 with 96; docs).
pub(super) const OUTLINE_HIDDEN: usize = 96;
/// Largest smoothing span or chord a model file may ask for (samples).
pub(super) const MAX_STRIDE: usize = 10_000;

/// What the readout sees of the movement.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub(crate) enum View {
    /// The turns alone, as files written before the share seen read (not written).
    #[default]
    Turns,
    /// The turns of the smoothed path over the last gait periods and the share of the first
    /// [`TURNS`] + 1 strides seen: a turn not yet seen reads 0, straight on, so without the
    /// share a circle's first turn looks like a sine's bend after its straight start (not
    /// written since the turns were weighed).
    TurnsSeen,
    /// As [`View::TurnsSeen`], each turn weighed by how whole its oldest point's mean is
    /// (walks): a mean of the first few rows does not average out a sway (seeds 1-3: `circle2`
    /// under a 3 cm sway named `line` for 1-4 rows at its second turn; docs).
    TurnsWeighed,
    /// The outline of everything seen since the start (movements without a gait).
    Outline,
}

impl View {
    fn is_turns_alone(&self) -> bool {
        *self == View::Turns
    }

    /// Features of one observation.
    pub fn features(self) -> usize {
        match self {
            View::Turns => FEATURES,
            View::TurnsSeen | View::TurnsWeighed => FEATURES + 1,
            View::Outline => OUTLINE_FEATURES,
        }
    }

    /// Hidden units of the readout.
    pub fn hidden(self) -> usize {
        match self {
            View::Turns | View::TurnsSeen | View::TurnsWeighed => HIDDEN,
            View::Outline => OUTLINE_HIDDEN,
        }
    }
}

/// The trained readout and the scales of its features.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Evidence {
    /// What the readout sees; the turns alone are not written, so files from before the outline
    /// view read (and keep their checksum) as they were.
    #[serde(default, skip_serializing_if = "View::is_turns_alone")]
    pub view: View,
    /// Samples each path point is the trailing mean of (a gait period; turns view).
    pub span: usize,
    /// Samples each chord spans (a gait period; turns view).
    pub stride: usize,
    /// Observations the running evidence forgets over.
    pub memory: f64,
    /// The hidden biases, then hidden × features weights.
    pub w1: Vec<f64>,
    /// The label biases, then labels × hidden weights.
    pub w2: Vec<f64>,
    /// Labels told apart.
    pub labels: usize,
}

impl Evidence {
    /// Checks what a model file cannot guarantee.
    pub fn validate(&self, labels: usize) -> Result<()> {
        let bad = |what: &str| Err(Error::ModelFormat(format!("evidence readout: {what}")));
        if self.labels != labels {
            return bad("its labels are not the model's");
        }
        if !(1..=MAX_STRIDE).contains(&self.span) || !(1..=MAX_STRIDE).contains(&self.stride) {
            return bad(&format!(
                "span and stride must be 1 to {MAX_STRIDE} samples"
            ));
        }
        if !(self.memory.is_finite() && self.memory >= 1.0) {
            return bad("memory must be finite and at least 1");
        }
        let (features, hidden) = (self.view.features(), self.view.hidden());
        if self.w1.len() != hidden * (features + 1) || self.w2.len() != labels * (hidden + 1) {
            return bad("weights of the wrong shape");
        }
        if !self.w1.iter().chain(&self.w2).all(|w| w.is_finite()) {
            return bad("weights must be finite");
        }
        Ok(())
    }

    /// The outline view's confidence over the labels after all of `seq`; None for the turns
    /// view, which names the latest stretch of a movement, not its whole.
    pub fn after_whole(&self, seq: &Sequence) -> Option<Vec<f64>> {
        if self.view != View::Outline {
            return None;
        }
        let mut run = Running::new(self);
        (0..seq.len()).for_each(|t| run.push(seq.row(t)));
        Some(run.label().1)
    }
}

/// The hidden layer's tanh and the labels' log-softmax of feature vector `x` (as many hidden
/// units as `hidden` holds, as many labels as `out`).
pub(super) fn forward(w1: &[f64], w2: &[f64], x: &[f64], hidden: &mut [f64], out: &mut [f64]) {
    let (nf, nh) = (x.len(), hidden.len());
    let (b1, w1) = w1.split_at(nh);
    for (j, h) in hidden.iter_mut().enumerate() {
        let row = &w1[j * nf..(j + 1) * nf];
        *h = (b1[j] + row.iter().zip(x).map(|(w, v)| w * v).sum::<f64>()).tanh();
    }
    let n = out.len();
    let (b2, w2) = w2.split_at(n);
    for (k, o) in out.iter_mut().enumerate() {
        let row = &w2[k * nh..(k + 1) * nh];
        *o = b2[k] + row.iter().zip(&*hidden).map(|(w, h)| w * h).sum::<f64>();
    }
    let max = out.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let log_sum = max + out.iter().map(|o| (o - max).exp()).sum::<f64>().ln();
    out.iter_mut().for_each(|o| *o -= log_sum);
}

/// The streaming feature state of a readout's view.
#[derive(Clone, Debug)]
pub(super) enum ViewState {
    Turns(Box<Tracker>),
    Outline(Box<Outline>),
}

impl ViewState {
    fn new(readout: &Evidence) -> ViewState {
        match readout.view {
            View::Turns | View::TurnsSeen | View::TurnsWeighed => ViewState::Turns(Box::new(
                Tracker::new(readout.span, readout.stride, readout.view),
            )),
            View::Outline => ViewState::Outline(Box::new(Outline::new())),
        }
    }

    fn reset(&mut self) {
        match self {
            ViewState::Turns(t) => t.reset(),
            ViewState::Outline(o) => o.reset(),
        }
    }

    /// Takes one observation (its first two coordinates) and returns the features so far.
    pub(super) fn features(&mut self, obs: &[f64]) -> &[f64] {
        match self {
            ViewState::Turns(t) => t.push(obs),
            ViewState::Outline(o) => o.push(obs),
        }
    }
}

/// The running evidence of one recognition: the readout, its feature state and the averaged
/// log-probabilities.
#[derive(Clone, Debug)]
pub(crate) struct Running {
    readout: Evidence,
    state: ViewState,
    hidden: Vec<f64>,
    /// The newest observation's log-probability of each label.
    now: Vec<f64>,
    /// Exponentially averaged log-probabilities.
    mean: Vec<f64>,
    seen: usize,
}

impl Running {
    pub fn new(readout: &Evidence) -> Running {
        Running {
            state: ViewState::new(readout),
            readout: readout.clone(),
            hidden: vec![0.0; readout.view.hidden()],
            now: vec![0.0; readout.labels],
            mean: vec![0.0; readout.labels],
            seen: 0,
        }
    }

    pub fn reset(&mut self) {
        self.state.reset();
        self.mean.fill(0.0);
        self.now.fill(0.0);
        self.seen = 0;
    }

    /// Takes one observation; allocates nothing.
    pub fn push(&mut self, obs: &[f64]) {
        let x = self.state.features(obs);
        forward(
            &self.readout.w1,
            &self.readout.w2,
            x,
            &mut self.hidden,
            &mut self.now,
        );
        self.seen += 1;
        // The first observations average over what there is.
        let a = 1.0 / self.readout.memory.min(self.seen as f64);
        self.mean
            .iter_mut()
            .zip(&self.now)
            .for_each(|(m, v)| *m += a * (v - *m));
    }

    /// The label with the most evidence and the confidence over labels (the normalised
    /// geometric mean of the averaged probabilities).
    pub fn label(&self) -> (usize, Vec<f64>) {
        let (best, max) =
            self.mean
                .iter()
                .copied()
                .enumerate()
                .fold(
                    (0, f64::NEG_INFINITY),
                    |b, (k, v)| if v > b.1 { (k, v) } else { b },
                );
        let weights: Vec<f64> = self.mean.iter().map(|v| (v - max).exp()).collect();
        let sum: f64 = weights.iter().sum();
        (best, weights.iter().map(|w| w / sum).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A readout of `labels` labels seeing `view`, its weights all `w`.
    fn readout(view: View, labels: usize, w: f64) -> Evidence {
        let (features, hidden) = (view.features(), view.hidden());
        Evidence {
            view,
            span: 25,
            stride: 25,
            memory: 12.5,
            w1: vec![w; hidden * (features + 1)],
            w2: vec![w; labels * (hidden + 1)],
            labels,
        }
    }

    #[test]
    fn a_damaged_readout_is_refused() {
        let ok = readout(View::Turns, 3, 0.0);
        ok.validate(3).unwrap();
        assert!(ok.validate(2).is_err());
        let bad = [
            Evidence {
                span: 0,
                ..ok.clone()
            },
            Evidence {
                stride: MAX_STRIDE + 1,
                ..ok.clone()
            },
            Evidence {
                memory: f64::NAN,
                ..ok.clone()
            },
            Evidence {
                w1: vec![0.0; 3],
                ..ok.clone()
            },
            Evidence {
                view: View::Outline,
                ..ok.clone()
            },
            Evidence {
                view: View::TurnsSeen,
                ..ok.clone()
            },
            Evidence {
                view: View::TurnsWeighed,
                ..ok.clone()
            },
            Evidence {
                w2: vec![f64::INFINITY; 3 * (HIDDEN + 1)],
                ..ok.clone()
            },
        ];
        for e in bad {
            let msg = e.validate(3).unwrap_err().to_string();
            assert!(msg.contains("evidence readout"), "{msg}");
        }
    }

    #[test]
    fn the_turns_alone_are_written_as_before_the_other_views() {
        let turns = readout(View::Turns, 2, 0.5);
        let json = serde_json::to_string(&turns).unwrap();
        assert!(!json.contains("view"), "{json}");
        assert_eq!(serde_json::from_str::<Evidence>(&json).unwrap(), turns);
        // The turns with the share seen, weighed or not, are named, and need its weight.
        for (view, name) in [
            (View::TurnsSeen, "turns_seen"),
            (View::TurnsWeighed, "turns_weighed"),
        ] {
            let seen = readout(view, 2, 0.5);
            let json = serde_json::to_string(&seen).unwrap();
            assert!(json.contains(&format!(r#""view":"{name}""#)), "{json}");
            assert_eq!(serde_json::from_str::<Evidence>(&json).unwrap(), seen);
            seen.validate(2).unwrap();
            assert_eq!(seen.w1.len(), HIDDEN * (FEATURES + 2));
        }
        let outline = readout(View::Outline, 2, 0.25);
        let json = serde_json::to_string(&outline).unwrap();
        assert!(json.contains(r#""view":"outline""#), "{json}");
        let back: Evidence = serde_json::from_str(&json).unwrap();
        assert_eq!(back, outline);
        back.validate(2).unwrap();
        let foreign = json.replace(r#""view":"outline""#, r#""view":"sideways""#);
        let msg = serde_json::from_str::<Evidence>(&foreign)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("sideways"), "{msg}");
    }
}
