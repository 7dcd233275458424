//! Network, training and recognition settings, the paper's and the library default.

mod network;
mod recognition;
#[cfg(test)]
mod tests;
mod training;

pub use network::{Activation, Architecture, Encoding};
pub use recognition::{LabelRule, RecognitionRule};
pub use training::{Optimizer, Schedule};

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Every setting of a model: network shape, encoding, training and recognition defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// SRNPB or RNNPB.
    pub architecture: Architecture,
    /// Hidden units (the paper: 10; the context of the SRNPB has as many).
    pub hidden: usize,
    /// PB units (the paper: 3).
    pub pb: usize,
    /// Hidden (and RNNPB context) activation.
    pub hidden_activation: Activation,
    /// PB squashing p = squash(u).
    pub pb_squash: Activation,
    /// Output activation.
    pub output_activation: Activation,
    /// How trajectories are presented.
    pub encoding: Encoding,
    /// Weight update rule.
    pub optimizer: Optimizer,
    /// Weight learning rate eta_BP.
    pub eta_bp: f64,
    /// PB learning rate eta_l of eq. 1.
    pub eta_pb: f64,
    /// Clip the weight gradient to this Euclidean norm.
    pub clip: Option<f64>,
    /// Maximum training epochs.
    pub epochs: usize,
    /// Stop once the epoch loss (mean squared error in network units) is at or below this.
    pub loss_target: Option<f64>,
    /// When weights are updated.
    pub schedule: Schedule,
    /// Recognition window l.
    pub window: usize,
    /// Recognition rate eta_r.
    pub eta_r: f64,
    /// Recognition update rule.
    pub recognition: RecognitionRule,
    /// How recognition names the pattern (the PB moves by `recognition` either way).
    // Left out of files at its default: a model file's checksum is checked on the fields as
    // re-serialized, so files written before the field existed still match.
    #[serde(default, skip_serializing_if = "LabelRule::is_default")]
    pub label_rule: LabelRule,
    /// Relative damping λ of [`RecognitionRule::GaussNewton`].
    pub damping: f64,
    /// Warm-up steps of the zero-context pieces (`chunk > 0`): each training piece and each
    /// recognition window is preceded by up to this many steps that set up the context but
    /// carry no error. With `chunk == 0` recognition carries the context instead.
    pub burn_in: usize,
    /// Egocentric encoding: the frame follows a running mean of the steps, the newest weighted
    /// by this (1 = the last step's direction). Walking robots sway at every step, so the last
    /// step's direction swings with the gait. 0 (the default) takes it from the training data:
    /// 5 over the gait period in samples found in the turn per step (0.2 at the simulator's 25
    /// samples per cycle), or 1 when the data show no gait (pedestrian tracks at 2.5 Hz); the
    /// model stores the value it trained with.
    pub heading_smoothing: f64,
    /// Egocentric encoding: when > 0, the frame follows the chord from the position this many
    /// steps back to the current one instead of the running mean. A chord one gait cycle long
    /// cancels a periodic sway exactly, where a running mean only damps it.
    #[serde(default)]
    pub heading_span: usize,
    /// Training pieces: 0 trains on whole sequences (the paper); k > 0 cuts each sequence into
    /// stretches of k steps, each run from a zero context after up to `burn_in` warm-up steps,
    /// the very condition the recogniser meets, so the network cannot lean on memory longer than
    /// a window and the PB has to carry what the pattern is.
    pub chunk: usize,
    /// Training augmentation: sd of fresh Gaussian noise added to the training positions every
    /// epoch (seeded by `seed`), as a share of the training data's RMS step per coordinate (so
    /// it means the same in metres or pixels, at 2.5 Hz or 200 Hz), so the network learns the
    /// walks rather than one recording of them; 0 trains on the recordings as given.
    #[serde(default)]
    pub train_noise: f64,
    /// Closed-loop training: the share, in [0, 1], of each training piece's error steps (the last
    /// ones) whose input is the network's own previous output instead of the recorded step, with
    /// the exact gradient flowing back through the fed-back outputs (0 = teacher forcing, the
    /// paper). The loss then weighs the error the network compounds over up to that many steps,
    /// which teacher forcing never shows it.
    ///
    /// The loop is closed in network units, where it is exact for every encoding: decoding an
    /// output and encoding the position it gives returns that output (the egocentric frame is
    /// the same heading in both, and one gain serves both coordinates), which is what
    /// [`crate::Model::generate`] does. It differs only while an egocentric walk has no heading
    /// yet (standing still), where generation replays the pattern's own start instead.
    /// A fixed split (teacher-forced first, closed after) rather than a random mix per step keeps
    /// training deterministic and every step's gradient exact.
    ///
    /// Off by default: it does not cure the drift of generation, which comes from integrating the
    /// heading outside the network, where a loss in network units cannot see it. Measured on the
    /// sim walks, seeds 0..3 (`examples/tune.rs`; generation RMSE over each walk after a 30-row
    /// primer, one-step RMSE with online recognition, share of steps labelled with the family):
    /// - default (hidden 10, 2000 epochs): generation sine 117-442, circle 252-785, line 3-137 mm;
    ///   one-step 0.25-0.38 mm (circle2 0.50-0.68). With 0.5: sine 49-197, circle 36-586, line
    ///   27-106 mm, one-step 0.39-0.78 mm, circle's label share down to 42 %.
    /// - 6000 epochs, 0.5: sine 51-190, circle 48-192, line 6-27 mm; one-step 0.29-0.40 mm;
    ///   line2 labelled 20-100 %, sine2 39-78 %.
    /// - hidden 20, 6000 epochs: sine 62-169, circle 56-259, line 25-102 mm, one-step
    ///   0.17-0.26 mm; with 0.5: sine 40-70, circle 22-118, line 25-31 mm, one-step 0.18-0.28 mm
    ///   (one seed's sine2 0.52), 30-step forecasts 1.3-2.3 mm instead of 1.6-3.1 (circle2 2.8-4.3
    ///   instead of 2.9-4.8), but sine labelled 52-96 % instead of 70-93 %, line2 33-71 % instead
    ///   of 49-96 %. The best generation measured, still above 0.1 m on the circle for two seeds.
    #[serde(default)]
    pub closed_loop: f64,
    /// A fixed input -> output path: out = keep(z) + V h + b, so a silent network predicts
    /// constant velocity (displacement: the same step again; egocentric: the last step turned
    /// back by the frame's turn, i.e. the same step again at any `heading_smoothing`; with a
    /// `heading_span` chord frame a step as long as the last along the chord) and training
    /// learns only the correction the data support. With the position encoding the path is the
    /// same place again: the network sees where it is and outputs only the step from there.
    /// The output weights start at zero, so an untrained model is exactly that extrapolation.
    /// Needs a linear output; the gradient flows through the path in closed loop too.
    #[serde(default)]
    pub residual: bool,
    /// Training budget in time steps (input/target pairs, warm-up included): the epochs trained
    /// are at most `step_budget / steps per epoch` (at least one), so training time stays bounded
    /// however many recordings there are; 0 = no budget, `epochs` alone.
    #[serde(default)]
    pub step_budget: usize,
    /// Share of the recordings (every 1/holdout-th) kept aside to choose how long to train, when
    /// there are at least 50: a first run on the others scores online one-step recognition on
    /// them every twentieth of its epochs and at epoch 0 (the untrained model), then all
    /// recordings train for the best of those counts (0: the untrained model is returned).
    /// 0 = train the configured epochs on everything.
    #[serde(default)]
    pub holdout: f64,
    /// Shape networks trained for [`crate::Model::classify`] (from seeds `seed`, `seed + 1`,
    /// ...; their errors are averaged), when the data has two or more labels; 0 = none, and the
    /// model cannot classify. Each costs about as much training as the time network.
    #[serde(default = "default_shape_networks")]
    pub shape_networks: usize,
    /// Course networks trained for generation from a label ([`crate::Model::generate`]; seeds
    /// `seed`, `seed + 1`, ...; they run in lockstep on their mean output): SRNPBs on positions
    /// in closed loop with a skip path, so the generated walk holds the pattern's course where
    /// the time network's steps drift (see `generate.rs`); 0 = none, generation runs the time
    /// network. The paper's configuration has none.
    #[serde(default = "default_course_networks")]
    pub course_networks: usize,
    /// PB internal values start uniform in ±pb_init (seeded; 0 = all at the neutral u = 0).
    pub pb_init: f64,
    /// Weights start uniform in ±init_scale/sqrt(fan-in).
    pub init_scale: f64,
    /// Seed of the weight initialisation.
    pub seed: u64,
}

/// Largest layer size accepted, so a typo cannot ask for gigabytes.
const MAX_UNITS: usize = 1024;
/// Longest recognition window (and burn-in) accepted.
pub(crate) const MAX_WINDOW: usize = 100_000;

impl Config {
    /// The paper's setting, exactly as printed (p. 5), plus choices for what it leaves open.
    ///
    /// Printed: 2-10-2 SRNPB with 10 context and 3 PB units, eta_BP = eta_l = 0.01, l = 30,
    /// eta_r = 0.5, eq. 3, plain gradient descent after each sequence, absolute positions.
    /// Not printed, chosen by measuring Table 1 (one-step RMSE, PB adapted online by eq. 3) on the
    /// simulator's walks, seeds 0-3 (`examples/paper_table1.rs`):
    /// - tanh hidden units: with logistic ones SGD 0.01 was still at line 8.4/7.3 mm, circle
    ///   7.7/8.8 mm after 60 000 epochs (paper 5.2/6.6 and 7.7/10.8); tanh reaches that in
    ///   10 000 and keeps improving.
    /// - a logistic PB squash, eq. 2 as printed: the trained PBs stay within about 0.1 of the
    ///   neutral p = 0.5 the recogniser starts from, so eq. 3's small steps suffice. With tanh
    ///   (Fig. 3's [-1, 1] range) the line's PB ends 0.4 from neutral, and its online error stays
    ///   at 6.1-6.4 / 6.8-6.9 mm however long it trains.
    /// - logistic output units with positions min-max scaled per coordinate into (0.1, 0.9)
    ///   (the classic Elman setting): tanh or linear outputs diverge at eta_BP = 0.01, whose
    ///   gradient is a sum over each sequence's steps.
    /// - weights uniform in ±1/sqrt(fan-in), PBs starting at the neutral u = 0.
    /// - 60 000 epochs (`srnpb experiment` in about 40 s): seeds 0, 1, 3, 5, 6 and 7 meet the
    ///   paper on every trained walk (seed 0: sine 5.4/5.0, line 4.6/5.0, circle 5.4/3.9 mm).
    ///   Seeds 2 and 4 miss on the line (5.1/7.6 and 5.7/7.4 mm against 5.2/6.6), and more
    ///   epochs do not help (seed 2: 5.3/8.3 mm at 90 000): eq. 3 takes about 100 steps to carry
    ///   the PB from neutral to the line's, and the error of those steps dominates the 293-step
    ///   walk; with the line's trained PB held fixed the same models give 4.1/2.1 and 3.8/2.7 mm.
    /// - the label is the trained PB that, clamped, predicts the window best
    ///   ([`LabelRule::WindowError`]): eq. 3 moves the PB too slowly for the nearest trained PB
    ///   to name the walk (the line walk ends nearest the circle's PB), while the clamped PBs'
    ///   window errors tell the three trained walks apart, alone and fed one after another
    ///   (Fig. 3; README).
    pub fn paper() -> Config {
        Config {
            architecture: Architecture::Srnpb,
            hidden: 10,
            pb: 3,
            hidden_activation: Activation::Tanh,
            pb_squash: Activation::Logistic,
            output_activation: Activation::Logistic,
            encoding: Encoding::Position,
            optimizer: Optimizer::Sgd,
            eta_bp: 0.01,
            eta_pb: 0.01,
            clip: None,
            epochs: 60_000,
            loss_target: None,
            schedule: Schedule::Sequential,
            window: 30,
            eta_r: 0.5,
            recognition: RecognitionRule::Paper,
            label_rule: LabelRule::WindowError,
            damping: 0.1,
            burn_in: 0,
            chunk: 0,
            closed_loop: 0.0,
            heading_smoothing: 1.0,
            heading_span: 0,
            train_noise: 0.0,
            residual: false,
            step_budget: 0,
            holdout: 0.0,
            shape_networks: DEFAULT_SHAPE_NETWORKS,
            course_networks: 0,
            pb_init: 0.0,
            init_scale: 1.0,
            seed: 0,
        }
    }

    /// A named configuration: `"paper"` or `"default"`.
    pub fn named(name: &str) -> Result<Config> {
        match name {
            "paper" => Ok(Config::paper()),
            "default" => Ok(Config::default()),
            _ => Err(Error::param(
                "config",
                name,
                "known names are \"paper\" and \"default\"",
            )),
        }
    }

    /// Checks every field; training and recognition call it before any work.
    pub fn validate(&self) -> Result<()> {
        units("hidden", self.hidden)?;
        units("pb", self.pb)?;
        if let Architecture::Rnnpb { context } = self.architecture {
            units("context", context)?;
        }
        positive("eta_bp", self.eta_bp)?;
        for (name, n) in [
            ("shape_networks", self.shape_networks),
            ("course_networks", self.course_networks),
        ] {
            if n > MAX_MEMBERS {
                return Err(Error::param(
                    name,
                    n,
                    &format!("must be between 0 and {MAX_MEMBERS}"),
                ));
            }
        }
        positive("eta_pb", self.eta_pb)?;
        positive("eta_r", self.eta_r)?;
        positive("init_scale", self.init_scale)?;
        if !(self.pb_init.is_finite() && self.pb_init >= 0.0) {
            return Err(Error::param(
                "pb_init",
                self.pb_init,
                "must be finite and >= 0",
            ));
        }
        if !(0.0..=1.0).contains(&self.heading_smoothing) {
            return Err(Error::param(
                "heading_smoothing",
                self.heading_smoothing,
                "must be in [0, 1] (0: from the training data's gait)",
            ));
        }
        for (name, steps) in [
            ("heading_span", self.heading_span),
            ("window", self.window),
            ("burn_in", self.burn_in),
        ] {
            if steps > MAX_WINDOW {
                return Err(Error::param(
                    name,
                    steps,
                    &format!("must be at most {MAX_WINDOW} steps"),
                ));
            }
        }
        // Past a hundred steps of noise the walks are buried and training diverges, which
        // would blame the learning rates.
        if !(0.0..=100.0).contains(&self.train_noise) {
            return Err(Error::param(
                "train_noise",
                self.train_noise,
                "must be in [0, 100] (a share of the data's RMS step)",
            ));
        }
        if !(0.0..=0.5).contains(&self.holdout) {
            return Err(Error::param("holdout", self.holdout, "must be in [0, 0.5]"));
        }
        if !(0.0..=1.0).contains(&self.closed_loop) {
            return Err(Error::param(
                "closed_loop",
                self.closed_loop,
                "must be in [0, 1]",
            ));
        }
        if self.residual && self.output_activation != Activation::Linear {
            return Err(Error::param(
                "residual",
                true,
                "needs output_activation \"linear\"",
            ));
        }
        if !(self.damping.is_finite() && self.damping >= 0.0) {
            return Err(Error::param(
                "damping",
                self.damping,
                "must be finite and >= 0",
            ));
        }
        if let Some(clip) = self.clip {
            positive("clip", clip)?;
        }
        if let Some(target) = self.loss_target
            && !(target.is_finite() && target >= 0.0)
        {
            return Err(Error::param(
                "loss_target",
                target,
                "must be finite and >= 0",
            ));
        }
        if self.epochs == 0 {
            return Err(Error::param("epochs", 0, "must be at least 1"));
        }
        if self.window == 0 {
            return Err(Error::param(
                "window",
                0,
                "the recognition window must be at least 1 step",
            ));
        }
        match self.optimizer {
            Optimizer::Sgd => {}
            Optimizer::Momentum { beta } => unit_interval("beta", beta)?,
            Optimizer::Adam { beta1, beta2, eps } => {
                unit_interval("beta1", beta1)?;
                unit_interval("beta2", beta2)?;
                positive("eps", eps)?;
            }
        }
        Ok(())
    }

    /// Width of the context: the hidden layer (SRNPB) or the fed-back output units (RNNPB).
    pub fn context_units(&self) -> usize {
        match self.architecture {
            Architecture::Srnpb => self.hidden,
            Architecture::Rnnpb { context } => context,
        }
    }
}

impl Default for Config {
    /// The library default: egocentric steps with a skip path (`residual`: the untrained model
    /// is constant velocity, training learns the correction), 20 tanh hidden units, tanh PB,
    /// linear output, Adam (eta 0.003, clip 10) on the whole epoch, 30-step pieces with 10
    /// warm-up steps, fresh noise of 6 % of the data's RMS step on the positions, at most 6000
    /// epochs within a budget of 5·10⁷ time steps, every tenth of 50 or more recordings kept
    /// aside to choose the epochs, Gauss-Newton recognition (l = 30, eta_r = 0.5).
    ///
    /// What depends on the data is derived from it and stored in the model: the scaler (RMS
    /// step), the noise (a share of it), the epochs (budget / steps per epoch, the held-out
    /// choice), so the same call fits pixels or metres, 2.5 Hz or 200 Hz, 3 or 1000 recordings.
    ///
    /// Real recordings (issue 11; `examples/pedestrians.rs`, P1 of `shared/data`, seed 0):
    /// - Without the skip path the network has to relearn "keep going" through its tanh units:
    ///   one-step 0.96-0.98x constant velocity (CV) on hotel, but 8 -> 12 ADE 1.24x. With it
    ///   (measured with the frame along the last step; the skip path then kept "the same step"
    ///   only there, and a 0.2 running mean gave hotel ADE 1.27x against 1.02x) eth and hotel
    ///   reach one-step
    ///   0.94-1.01x, ADE 1.02-1.11x, and univ, trained on the 166 tracks of eth and hotel,
    ///   1.5x (300 epochs) to 3.5x (6000): the correction learnt on one scene's walking speeds
    ///   does not transfer. Scaling the correction by the step length and feeding the network
    ///   directions only (speed-free) did not help (univ 1.17-1.61x) and compounds in closed
    ///   loop (eth ADE 1.52x); fewer hidden units (5: 1.2x), displacement (2.3x) or more noise
    ///   (0.3: 2.5x) neither. Even on its own training tracks, one PB per track and online
    ///   recognition stay 1.05-1.09x CV (0.86x with the PB held at 0): the per-track PBs fit
    ///   each track and the recogniser cannot find them from a window.
    /// - Hence `holdout`: on every P1 fold the held-out tracks choose epoch 0, the model is
    ///   constant velocity (1.000x one-step, ADE and FDE), the bar of issue 11 but not its goal.
    /// - On the sim walks (`srnpb experiment`, seed 0, 4382 epochs within the budget, heading
    ///   smoothing 0.2 from the 25-sample gait) the same default gives one-step 0.31-0.56 mm
    ///   against CV 1.05-1.11 mm and 30-step forecasts 2.2-5.0 mm against 39-44 mm, and labels
    ///   the decidable steps of sine, circle, line, sine2 and circle2 100 % right, line2 64 %
    ///   (with the frame along the last step, smoothing 1: one-step 0.29-0.53 mm, 30-step
    ///   2.4-4.8 mm, line2 12 %; line2's share swings over seeds and smoothings, README).
    ///
    /// The measurements below were made with the previous default (no skip path, heading
    /// smoothing 0.2, noise 0.2 mm, 6000 epochs); they say why the rest is as it is.
    ///
    /// Why it differs from [`Config::paper`], by what each change measured:
    /// - Egocentric steps instead of absolute positions: a walk is recognised wherever and in
    ///   whichever direction it is walked (`line2`, the same line at 45°, is a "line" in 97 % of
    ///   the steps; with displacements 0 %, with positions it leaves the trained range). The frame
    ///   follows the smoothed heading (`heading_smoothing` 0.2), not the swaying last step: that
    ///   alone halved the one-step error.
    /// - Linear output, Adam and the batch schedule: one-step RMSE 0.15-0.35 mm against 0.85-1.05 mm
    ///   for constant velocity and 3.2-3.5 mm for copying the last position (the paper setting
    ///   stays at 4-6 mm, behind both trivial predictors, after 60 000 epochs).
    /// - Zero-context pieces (`chunk`, `burn_in`) so the network cannot recite a whole walk from
    ///   memory and the PB must say which walk it is; the recogniser reruns each window from the
    ///   same zero context. Carrying the context instead got trapped in wrong PBs (a synthetic
    ///   circle was labelled right in 53 % of its steps).
    /// - Gauss-Newton instead of eq. 3: the printed rule's step scales with the errors (mm in
    ///   scaled units) and barely moves the PB; the Gauss-Newton step means the same at any scale.
    /// - 20 hidden units, 6000 epochs and `train_noise` 0.2 mm, for walks that differ from the
    ///   training walks as real recordings will. Trained as `srnpb experiment` trains it, on each
    ///   walk plus six recordings of it with the sway, gait period or sampling changed (sway
    ///   1.5/2.5 cm, period 0.75/0.9 s, sampling 28/36 ms), and tested on walks with changes
    ///   it never saw (noise 0.5 mm, sway 3 cm, period 0.7 s, sampling 40 ms; all six presets),
    ///   the share labelled right over those 24 walks is 72 % (seeds 0-3: 69-75 %) against 44 %
    ///   (31-53 %) for 10 hidden units, 2000 epochs, no noise and one recording each, while the
    ///   clean walks gain too (89 % against 85 %; `examples/robust.rs`). No part does it alone:
    ///   the extra recordings at 10 hidden units give 52 %, with 6000 epochs 53 %; 20 hidden
    ///   units and 6000 epochs on one recording 43 %, with the noise 51 %; the noise alone at
    ///   10 hidden units 56 %; 2000 or 4000 epochs of the whole recipe 66 % and 68 %. Window
    ///   (45, 60), eta_r (0.2) and damping (1, 10) moved the perturbed share by under 2 points.
    ///   The price: the label settles on a circle later in a chain of walks (30-97 steps,
    ///   before 16-26), and recognition runs at about half the speed (40-75 k observations/s
    ///   against 100-120 k, `examples/tune.rs`).
    ///
    /// Measured on the sim walks (sway 0.02 m, seeds 0..3; share of steps after the first window
    /// labelled with the walk's family), trained as the experiment trains it: sine 80-95 %,
    /// circle 99-100 %, line 89-100 %, sine2 61-85 %, circle2 100 %, line2 51-100 %. On one
    /// recording of each walk line2 falls to 1-49 % (the others: sine 84-99 %, circle 99-100 %,
    /// line 84-100 %, sine2 75-99 %, circle2 99-100 %), so train on several recordings of each
    /// pattern. What limits it is in the data:
    /// - Rotated onto a common start heading, the sine walk stays within 6 mm of the line walk for
    ///   its first 90 steps and sine2 for its first 165 (the sway is ±20 mm), so a windowed
    ///   recogniser calls them "line" there: at most about 84 % (sine) and 70 % (sine2) are
    ///   reachable without guessing. A longer window raises sine to 80-95 % (l = 45) but slows
    ///   the label switches (up to 60-100 steps).
    /// - Every walk starts from rest: its first 25 steps agree with every other walk's to within
    ///   2-4 mm, so in a chain of walks the switch clock runs ~25 steps before any evidence does.
    /// - The trained PBs lie almost on one line (a curvature axis: circle, line, sine), so a
    ///   gently curving stretch lands nearer "line" than "sine".
    /// - Closed-loop generation drifts (0.1-1 m RMSE over a whole walk) because heading is
    ///   integrated with no restoring force: a turn-rate error of 1e-4 rad per step already
    ///   misses by ~5 cm after 500 steps, and the turn rate is a ~0.1 mm lateral bias under a
    ///   0.25 mm one-step error. Chunk 0 does not cure it, nor do 6000 epochs at hidden 10;
    ///   hidden 20 with 6000 epochs cuts it: in the experiment (seeds 0-3) the generated sine
    ///   is 43-247 mm off, circle 75-398 mm, line 25-73 mm (10 hidden units, 2000 epochs:
    ///   117-442, 252-785 and 3-137 mm).
    /// - [`Config::heading_span`] 25 (a gait-cycle chord) helps the trained walks a little (sine
    ///   85-94 %, worst generation 0.45-0.74 m instead of 0.66-1.08 m) but lags heading changes
    ///   by half a cycle, so labels switch later (the synthetic chain of the tests: 39-40 steps
    ///   instead of <= 30); it stays off.
    fn default() -> Config {
        Config {
            architecture: Architecture::Srnpb,
            hidden: 20,
            pb: 3,
            hidden_activation: Activation::Tanh,
            pb_squash: Activation::Tanh,
            output_activation: Activation::Linear,
            encoding: Encoding::Egocentric,
            optimizer: Optimizer::Adam {
                beta1: 0.9,
                beta2: 0.999,
                eps: 1e-8,
            },
            eta_bp: 0.003,
            eta_pb: 0.001,
            clip: Some(10.0),
            epochs: 6000,
            loss_target: None,
            schedule: Schedule::Batch,
            window: 30,
            eta_r: 0.5,
            recognition: RecognitionRule::GaussNewton,
            label_rule: LabelRule::Evidence,
            damping: 0.1,
            burn_in: 10,
            chunk: 30,
            closed_loop: 0.0,
            heading_smoothing: 0.0,
            heading_span: 0,
            train_noise: 0.06,
            residual: true,
            step_budget: 50_000_000,
            holdout: 0.1,
            shape_networks: DEFAULT_SHAPE_NETWORKS,
            course_networks: DEFAULT_COURSE_NETWORKS,
            pb_init: 0.0,
            init_scale: 1.0,
            seed: 0,
        }
    }
}

/// Shape networks by default. Measured on G1 (`crates/srnpb-core/README.md`): one 0.943-0.948
/// over seeds, two 0.961-0.963, three 0.966.
const DEFAULT_SHAPE_NETWORKS: usize = 3;
/// Course networks by default (`crates/srnpb-core/README.md`, generation): one stalls or
/// drifts on some seeds, three in lockstep held every walk of three seed sets within 3 cm.
const DEFAULT_COURSE_NETWORKS: usize = 3;
/// Most shape or course networks a config or model file may ask for.
pub(crate) const MAX_MEMBERS: usize = 64;

fn default_shape_networks() -> usize {
    DEFAULT_SHAPE_NETWORKS
}

fn default_course_networks() -> usize {
    DEFAULT_COURSE_NETWORKS
}

fn units(name: &'static str, n: usize) -> Result<()> {
    if n == 0 || n > MAX_UNITS {
        return Err(Error::param(
            name,
            n,
            &format!("must be between 1 and {MAX_UNITS}"),
        ));
    }
    Ok(())
}

fn positive(name: &'static str, v: f64) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        return Err(Error::param(name, v, "must be finite and > 0"));
    }
    Ok(())
}

fn unit_interval(name: &'static str, v: f64) -> Result<()> {
    if !(v.is_finite() && (0.0..1.0).contains(&v)) {
        return Err(Error::param(name, v, "must be in [0, 1)"));
    }
    Ok(())
}
