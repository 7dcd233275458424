//! The evidence readout: which trained pattern the movement seen so far is, from how its path
//! turns at the scale of a gait period, accumulated over the observations with forgetting.
//!
//! Why a readout beside the PB: the time network predicts one step ahead, and one noisy step
//! says next to nothing about the course (a 3 mm step under 2 mm of tracker noise has a heading
//! error of ~0.7 rad, a half circle turns 0.006 rad a step), and a straight stretch predicts the
//! same under the line's PB and under the start of a sine's (docs). The pattern shows at the
//! scale of a gait period and a few hundred steps: the path averaged over one period, compared
//! period by period, turns the way the pattern does whatever the noise, heading, place and unit.
//! So the readout sees the turns between consecutive chords of the smoothed path over the last
//! [`TURNS`] periods, and a small network trained on the training recordings (with noise of up
//! to twice their RMS step added) tells the labels apart from them; its log-probabilities are
//! averaged over about one period, so a switch to another movement shows within a few dozen
//! observations.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::metrics::rms_of;
use crate::sequence::Sequence;

/// Turns between consecutive chords the readout sees at each scale.
const TURNS: usize = 8;
/// Chord lengths in strides: one gait period sees a curve early (the last 225 observations at a
/// 25-sample gait), three average the noise over the last 675.
const SCALES: [usize; 2] = [1, 3];
/// Features of one observation: the turns at every scale.
const FEATURES: usize = TURNS * SCALES.len();
/// Hidden units of the readout.
const HIDDEN: usize = 16;
/// Noise added to the training recordings, in units of their RMS step: tracker noise of up to
/// about twice a step must not change the label.
const NOISE_LEVELS: [f64; 4] = [0.0, 0.5, 1.0, 2.0];
/// Full-batch Adam iterations of the readout's training.
pub(crate) const ITERATIONS: usize = 400;
/// Adam's rate.
const RATE: f64 = 0.01;
/// L2 weight decay per weight.
const DECAY: f64 = 1e-4;
/// Most training examples per noise level; longer data is sampled every few steps (consecutive
/// steps' features overlap almost wholly).
const MAX_EXAMPLES: usize = 4_000;
/// Examples per batch of the gradient, summed in order.
const BATCH: usize = 1024;
/// Observations the running evidence forgets over, in strides: the features already span
/// hundreds of observations, and a longer memory only delays the label (seed 0, gait 0.7 s: the
/// sine 94 % right at one stride, 96 % at a half; the clean circle 99 and 100 %; docs).
const MEMORY: f64 = 0.5;
/// Fewest samples a chord spans, when no gait period is found.
const MIN_STRIDE: usize = 2;
/// Chords per recording when no gait period is found: a recording's length over this.
const CHORDS_PER_RECORDING: usize = 16;
/// Largest smoothing span or chord a model file may ask for (samples).
const MAX_STRIDE: usize = 10_000;

/// The trained readout and the scales of its features.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct Evidence {
    /// Samples each path point is the trailing mean of (a gait period).
    pub span: usize,
    /// Samples each chord spans (a gait period).
    pub stride: usize,
    /// Observations the running evidence forgets over.
    pub memory: f64,
    /// The hidden biases, then hidden × FEATURES weights.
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
        if self.w1.len() != HIDDEN * (FEATURES + 1) || self.w2.len() != labels * (HIDDEN + 1) {
            return bad("weights of the wrong shape");
        }
        if !self.w1.iter().chain(&self.w2).all(|w| w.is_finite()) {
            return bad("weights must be finite");
        }
        Ok(())
    }

    /// Log-probability of each label given one feature vector; `hidden` is scratch.
    fn log_probs(&self, x: &[f64], hidden: &mut [f64], out: &mut [f64]) {
        forward(&self.w1, &self.w2, x, hidden, out);
    }
}

/// The hidden layer's tanh and the labels' log-softmax of feature vector `x`.
fn forward(w1: &[f64], w2: &[f64], x: &[f64], hidden: &mut [f64], out: &mut [f64]) {
    let (b1, w1) = w1.split_at(HIDDEN);
    for (j, h) in hidden.iter_mut().enumerate() {
        let row = &w1[j * FEATURES..(j + 1) * FEATURES];
        *h = (b1[j] + row.iter().zip(x).map(|(w, v)| w * v).sum::<f64>()).tanh();
    }
    let n = out.len();
    let (b2, w2) = w2.split_at(n);
    for (k, o) in out.iter_mut().enumerate() {
        let row = &w2[k * HIDDEN..(k + 1) * HIDDEN];
        *o = b2[k] + row.iter().zip(&*hidden).map(|(w, h)| w * h).sum::<f64>();
    }
    let max = out.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let log_sum = max + out.iter().map(|o| (o - max).exp()).sum::<f64>().ln();
    out.iter_mut().for_each(|o| *o -= log_sum);
}

/// The streaming feature state: the last observations and the smoothed points, in rings.
#[derive(Clone, Debug)]
pub(crate) struct Tracker {
    span: usize,
    stride: usize,
    /// The last `span` observations (x, y), a ring.
    raw: Vec<[f64; 2]>,

    /// The last `TURNS + 1` longest chords' worth of smoothed points, a ring.
    smooth: Vec<[f64; 2]>,
    seen: usize,
    features: [f64; FEATURES],
}

impl Tracker {
    pub fn new(span: usize, stride: usize) -> Tracker {
        Tracker {
            span,
            stride,
            raw: vec![[0.0; 2]; span],
            smooth: vec![[0.0; 2]; (TURNS + 1) * SCALES[SCALES.len() - 1] * stride + 1],
            seen: 0,
            features: [0.0; FEATURES],
        }
    }

    pub fn reset(&mut self) {
        self.seen = 0;
        self.features = [0.0; FEATURES];
    }

    /// Takes one observation (its first two coordinates) and returns the turns between the
    /// chords of the smoothed path at each scale, newest first; a turn not yet seen is 0
    /// (straight on).
    pub fn push(&mut self, obs: &[f64]) -> &[f64; FEATURES] {
        let t = self.seen;
        let at = t % self.span;
        self.raw[at] = [obs[0], obs.get(1).copied().unwrap_or(0.0)];
        let n = (t + 1).min(self.span);
        let ring = self.smooth.len();
        self.smooth[t % ring] = mean(&self.raw[..n], self.raw[at]);
        self.seen += 1;
        for (i, m) in SCALES.iter().enumerate() {
            let s = m * self.stride;
            let point = |k: usize| self.smooth[(t - k * s) % ring];
            for j in 0..TURNS {
                // Chords (j + 1) s .. j s (newer) and (j + 2) s .. (j + 1) s (older).
                self.features[i * TURNS + j] = if t >= (j + 2) * s {
                    let (a, b, c) = (point(j + 2), point(j + 1), point(j));
                    let old = [b[0] - a[0], b[1] - a[1]];
                    let new = [c[0] - b[0], c[1] - b[1]];
                    let cross = old[0] * new[1] - old[1] * new[0];
                    let dot = old[0] * new[0] + old[1] * new[1];
                    if cross == 0.0 && dot == 0.0 {
                        0.0
                    } else {
                        cross.atan2(dot)
                    }
                } else {
                    0.0
                };
            }
        }
        &self.features
    }
}

/// The mean of `rows`, summed relative to `near` (one of them): exact far from the origin too.
fn mean(rows: &[[f64; 2]], near: [f64; 2]) -> [f64; 2] {
    let mut sum = [0.0; 2];
    for r in rows {
        sum[0] += r[0] - near[0];
        sum[1] += r[1] - near[1];
    }
    let n = rows.len() as f64;
    [near[0] + sum[0] / n, near[1] + sum[1] / n]
}

/// The running evidence of one recognition: the readout, its feature state and the averaged
/// log-probabilities.
#[derive(Clone, Debug)]
pub(crate) struct Running {
    readout: Evidence,
    tracker: Tracker,
    hidden: [f64; HIDDEN],
    /// The newest observation's log-probability of each label.
    now: Vec<f64>,
    /// Exponentially averaged log-probabilities.
    mean: Vec<f64>,
    seen: usize,
}

impl Running {
    pub fn new(readout: &Evidence) -> Running {
        Running {
            tracker: Tracker::new(readout.span, readout.stride),
            readout: readout.clone(),
            hidden: [0.0; HIDDEN],
            now: vec![0.0; readout.labels],
            mean: vec![0.0; readout.labels],
            seen: 0,
        }
    }

    pub fn reset(&mut self) {
        self.tracker.reset();
        self.mean.fill(0.0);
        self.now.fill(0.0);
        self.seen = 0;
    }

    /// Takes one observation; allocates nothing.
    pub fn push(&mut self, obs: &[f64]) {
        let x = *self.tracker.push(obs);
        self.readout.log_probs(&x, &mut self.hidden, &mut self.now);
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

/// Trains the readout on labelled recordings (label indices into `n_labels`), chords of
/// `period` samples when a gait period was found in them; `stop(iteration, loss)` is asked
/// after every iteration and ends training without a readout. None for fewer than two labels
/// or rows that are not (x, y).
pub(crate) fn train_evidence(
    data: &[(usize, &Sequence)],
    n_labels: usize,
    period: Option<usize>,
    seed: u64,
    stop: &mut dyn FnMut(usize, f64) -> bool,
) -> Result<Option<Evidence>> {
    if n_labels < 2 || data.is_empty() || data.iter().any(|(_, s)| s.dim() != 2) {
        return Ok(None);
    }
    let stride = period.unwrap_or_else(|| {
        let mut lens: Vec<usize> = data.iter().map(|(_, s)| s.len()).collect();
        lens.sort_unstable();
        (lens[lens.len() / 2] / CHORDS_PER_RECORDING).max(MIN_STRIDE)
    });
    let stride = stride.min(MAX_STRIDE);
    let step = {
        let seqs: Vec<&[f64]> = data.iter().map(|(_, s)| s.as_slice()).collect();
        let dim = data[0].1.dim();
        rms_of(|f| {
            for s in &seqs {
                for (a, b) in s.chunks_exact(dim).zip(s.chunks_exact(dim).skip(1)) {
                    f(&[b[0] - a[0], b[1] - a[1]]);
                }
            }
        })
    };
    let step = if step > 0.0 && step.is_finite() {
        step
    } else {
        1.0
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6576_6964_656e_6365);
    let rows: usize = data.iter().map(|(_, s)| s.len()).sum();
    let every = rows.div_ceil(MAX_EXAMPLES).max(1);
    let mut xs: Vec<f64> = Vec::new();
    let mut ys: Vec<usize> = Vec::new();
    let span = stride;
    for level in NOISE_LEVELS {
        for (label, seq) in data {
            let mut tracker = Tracker::new(span, stride);
            for t in 0..seq.len() {
                let r = seq.row(t);
                let obs = if level > 0.0 {
                    [
                        r[0] + level * step * gauss(&mut rng),
                        r[1] + level * step * gauss(&mut rng),
                    ]
                } else {
                    [r[0], r[1]]
                };
                let x = tracker.push(&obs);
                if t % every == 0 {
                    xs.extend_from_slice(x);
                    ys.push(*label);
                }
            }
        }
    }
    // Each label weighs the same, however long its recordings.
    let mut count = vec![0usize; n_labels];
    ys.iter().for_each(|&y| count[y] += 1);
    let weight: Vec<f64> = count
        .iter()
        .map(|&c| {
            if c > 0 {
                1.0 / (c as f64 * n_labels as f64)
            } else {
                0.0
            }
        })
        .collect();
    let n1 = HIDDEN * (FEATURES + 1);
    let n2 = n_labels * (HIDDEN + 1);
    let mut w: Vec<f64> = (0..n1 + n2)
        .map(|i| {
            let fan = if i < n1 { FEATURES } else { HIDDEN };
            let bias = i < HIDDEN || (n1..n1 + n_labels).contains(&i);
            if bias {
                0.0
            } else {
                (rng.random::<f64>() * 2.0 - 1.0) / (fan as f64).sqrt()
            }
        })
        .collect();
    let mut grad = vec![0.0; w.len()];
    let (mut m, mut v) = (vec![0.0; w.len()], vec![0.0; w.len()]);
    let batches: Vec<(&[f64], &[usize])> =
        xs.chunks(BATCH * FEATURES).zip(ys.chunks(BATCH)).collect();
    for it in 1..=ITERATIONS {
        // Fixed batches summed in order: the same bits on any number of threads.
        let parts: Vec<(Vec<f64>, f64)> = batches
            .par_iter()
            .map(|(x, y)| gradient(&w, n1, n_labels, &weight, x, y))
            .collect();
        grad.fill(0.0);
        let mut loss = 0.0;
        for (g, l) in &parts {
            grad.iter_mut().zip(g).for_each(|(a, b)| *a += b);
            loss += l;
        }
        if stop(it, loss) {
            return Ok(None);
        }
        let (b1, b2) = (0.9f64, 0.999f64);
        let (c1, c2) = (1.0 - b1.powi(it as i32), 1.0 - b2.powi(it as i32));
        for i in 0..w.len() {
            let g = grad[i] + DECAY * w[i];
            m[i] = b1 * m[i] + (1.0 - b1) * g;
            v[i] = b2 * v[i] + (1.0 - b2) * g * g;
            w[i] -= RATE * (m[i] / c1) / ((v[i] / c2).sqrt() + 1e-8);
        }
    }
    let w2 = w.split_off(n1);
    Ok(Some(Evidence {
        span,
        stride,
        memory: (MEMORY * stride as f64).max(1.0),
        w1: w,
        w2,
        labels: n_labels,
    }))
}

/// The weighted cross-entropy of one batch of examples (`x`: FEATURES per label in `y`) and its
/// gradient with respect to the weights `w` (the hidden layer's `n1`, then the labels').
fn gradient(
    w: &[f64],
    n1: usize,
    n_labels: usize,
    weight: &[f64],
    x: &[f64],
    y: &[usize],
) -> (Vec<f64>, f64) {
    let (w1, w2) = w.split_at(n1);
    let mut grad = vec![0.0; w.len()];
    let (g1, g2) = grad.split_at_mut(n1);
    let (mut hidden, mut out) = ([0.0; HIDDEN], vec![0.0; n_labels]);
    let mut loss = 0.0;
    for (x, &y) in x.chunks_exact(FEATURES).zip(y) {
        forward(w1, w2, x, &mut hidden, &mut out);
        let c = weight[y];
        loss -= c * out[y];
        // d(-log p_y)/d logit_k = p_k - [k == y].
        let mut dh = [0.0; HIDDEN];
        for (k, o) in out.iter().enumerate() {
            let d = c * (o.exp() - if k == y { 1.0 } else { 0.0 });
            g2[k] += d;
            let row = n_labels + k * HIDDEN;
            for j in 0..HIDDEN {
                g2[row + j] += d * hidden[j];
                dh[j] += d * w2[row + j];
            }
        }
        for j in 0..HIDDEN {
            let d = dh[j] * (1.0 - hidden[j] * hidden[j]);
            g1[j] += d;
            let row = HIDDEN + j * FEATURES;
            for i in 0..FEATURES {
                g1[row + i] += d * x[i];
            }
        }
    }
    (grad, loss)
}

/// One standard normal draw (Box-Muller).
fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random::<f64>();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` rows 3 mm apart turning `turn(t)` radians at row t, from (x0, y0) heading `h0`,
    /// swaying 1 cm over a 25-row gait, with Gaussian noise of sd `noise` (m).
    fn walk(n: usize, h0: f64, turn: impl Fn(usize) -> f64, noise: f64, seed: u64) -> Sequence {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut p, mut h) = ([1.5, -2.0], h0);
        let rows: Vec<[f64; 2]> = (0..n)
            .map(|t| {
                let w = 0.01 * (std::f64::consts::TAU * t as f64 / 25.0).sin();
                let r = [
                    p[0] - h.sin() * w + noise * gauss(&mut rng),
                    p[1] + h.cos() * w + noise * gauss(&mut rng),
                ];
                p = [p[0] + 0.003 * h.cos(), p[1] + 0.003 * h.sin()];
                h += turn(t);
                r
            })
            .collect();
        Sequence::from_xy(&rows).unwrap()
    }

    /// Left arc (radius 0.5 m), straight line, and a straight start then right and left bends.
    fn families() -> [fn(usize) -> f64; 3] {
        [
            |_| 0.006,
            |_| 0.0,
            |t| match t {
                0..190 => 0.0,
                190..350 => -0.006,
                _ => 0.006,
            },
        ]
    }

    #[test]
    fn features_ignore_place_heading_and_unit() {
        let a = walk(300, 0.3, |t| 0.004 * (t as f64 / 40.0).sin(), 0.0, 1);
        let mut t1 = Tracker::new(25, 25);
        let mut t2 = Tracker::new(25, 25);
        let (c, s) = (2.0f64.cos(), 2.0f64.sin());
        for t in 0..a.len() {
            let r = a.row(t);
            // Turned by 2 rad, in millimetres, a kilometre away.
            let moved = [
                1e6 + 1e3 * (c * r[0] - s * r[1]),
                -3e6 + 1e3 * (s * r[0] + c * r[1]),
            ];
            let f1 = *t1.push(r);
            let f2 = *t2.push(&moved);
            for (x, y) in f1.iter().zip(&f2) {
                assert!((x - y).abs() < 1e-6, "row {t}: {f1:?} vs {f2:?}");
            }
        }
        // The turns are the path's: a gait's chords of a 0.5 m arc turn 25 * 0.006 rad, three
        // gaits' three times that.
        let arc = walk(900, 0.0, |_| 0.006, 0.0, 1);
        let mut tr = Tracker::new(25, 25);
        let last = (0..arc.len()).map(|t| *tr.push(arc.row(t))).last().unwrap();
        for (i, f) in last.iter().enumerate() {
            let want = 0.15 * SCALES[i / TURNS] as f64;
            assert!((f - want).abs() < 0.01, "{last:?}");
        }
    }

    #[test]
    fn the_readout_names_noisy_walks_at_other_headings() {
        let fams = families();
        let train: Vec<Sequence> = (0..3)
            .flat_map(|k| [0.0, 0.7].map(|h| walk(600, h, fams[k], 0.0, 0)))
            .collect();
        let data: Vec<(usize, &Sequence)> =
            train.iter().enumerate().map(|(i, s)| (i / 2, s)).collect();
        let ev = train_evidence(&data, 3, Some(25), 7, &mut |_, _| false)
            .unwrap()
            .unwrap();
        ev.validate(3).unwrap();
        // 0.5 to 1.5 mm of noise on 3 mm steps, at headings never trained.
        for (k, f) in fams.iter().enumerate() {
            for (i, noise) in [0.0005, 0.0015].into_iter().enumerate() {
                let test = walk(600, 2.5 + i as f64, f, noise, 10 + i as u64);
                let mut run = Running::new(&ev);
                // Curves count once a few gaits have bent; lines and the sine from step 250.
                let from = if k == 0 { 150 } else { 250 };
                let right = (0..test.len())
                    .filter(|&t| {
                        run.push(test.row(t));
                        t >= from && run.label().0 == k
                    })
                    .count();
                let share = right as f64 / (test.len() - from) as f64;
                assert!(share >= 0.9, "family {k}, noise {noise}: {share}");
            }
        }
        // The same data gives the same readout, to the bit; a stop gives none.
        let again = train_evidence(&data, 3, Some(25), 7, &mut |_, _| false).unwrap();
        assert_eq!(again.as_ref(), Some(&ev));
        let stopped = train_evidence(&data, 3, Some(25), 7, &mut |it, _| it == 3).unwrap();
        assert!(stopped.is_none());
        // One label or rows that are not (x, y): nothing to tell apart.
        assert!(
            train_evidence(&data[..1], 1, None, 7, &mut |_, _| false)
                .unwrap()
                .is_none()
        );
    }

    #[test]
    fn a_damaged_readout_is_refused() {
        let ok = Evidence {
            span: 25,
            stride: 25,
            memory: 25.0,
            w1: vec![0.0; HIDDEN * (FEATURES + 1)],
            w2: vec![0.0; 3 * (HIDDEN + 1)],
            labels: 3,
        };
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
                w2: vec![f64::INFINITY; 3 * (HIDDEN + 1)],
                ..ok.clone()
            },
        ];
        for e in bad {
            let msg = e.validate(3).unwrap_err().to_string();
            assert!(msg.contains("evidence readout"), "{msg}");
        }
    }
}
