//! Training the readout: examples of every recording alone and (turns view) continued from one
//! of another label, at several noise levels, and full-batch Adam on a weighted cross-entropy.

use nalgebra::DMatrixView;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::{Evidence, FEATURES, MAX_STRIDE, OUTLINE_FEATURES, Outline, Tracker, View, ViewState};
use crate::error::Result;
use crate::metrics::rms_of;
use crate::sequence::Sequence;

/// Noise added to the training recordings, in units of their RMS step: tracker noise of up to
/// about twice a step must not change the label.
const NOISE_LEVELS: [f64; 4] = [0.0, 0.5, 1.0, 2.0];
/// Full-batch Adam iterations of the readout's training.
pub(crate) const ITERATIONS: usize = 400;
/// Adam's rate.
const RATE: f64 = 0.01;
/// L2 weight decay per weight.
const DECAY: f64 = 1e-4;
/// The outline view's: ten times as much for its 6,000 weights learnt from a few recordings
/// per label (G1 at 50 %: 0.79 at 1e-4, 0.81 at 1e-3, 0.78 at 3e-3; docs).
const OUTLINE_DECAY: f64 = 1e-3;
/// Most training examples per noise level; longer data is sampled every few steps (consecutive
/// steps' features overlap almost wholly).
const MAX_EXAMPLES: usize = 4_000;
/// Examples per batch of the gradient, summed in order.
const BATCH: usize = 1024;
/// Strides after the junction a continued recording's examples start: before, the chords mix
/// both movements and a label there only teaches the readout to guess (seed 0: switches on the
/// continuous chain 0-13 steps; from the junction 0-8 but circle2 under the sway 94 %; docs).
const CHAIN_SKIP: usize = 2;
/// Turn (radians) by which a recording's clean features must differ from every other label's
/// at the same row to stand apart: before that row its movement looks like another's start (a
/// line like a sine's straight start), so on its own it teaches nothing there and, continued
/// after another movement, it is taught as that one (seed 0: `sine3`, whose last 65 steps run
/// straight after its bend, 88 -> 100 %; at 0.05 rad lines wait for the sine's bend and the
/// chain's switches to a line come 62-70 steps late; docs).
const DISTINCT_TURN: f64 = 0.02;
/// Largest factor the movement before a junction is sped up by (drawn from 1 to it): it then
/// turns more per row than the training walks do, as a smaller circle's path does (without it
/// the switch from `circle2` to `line2` waits 31-82 steps on one of seeds 0-3; docs).
const BEFORE_PACE: f64 = 1.6;
/// Outline view: the sd of the turn (radians) and the largest stretch of either axis (a share)
/// each noisy copy of a recording is drawn with, as people draw a shape a little turned and
/// squashed (G1 at 50 %: 0.777 without, 0.784 with; docs).
const OUTLINE_TURN: f64 = 0.15;
const OUTLINE_STRETCH: f64 = 0.15;

/// Trains the readout on labelled recordings (label indices into `n_labels`): the turns view
/// with chords of `period` samples when a gait period was found in them, else the outline view
/// (no gait, no time scale for chords); `stop(iteration, loss)` is asked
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
    let (view, stride) = match period {
        Some(p) => (View::TurnsWeighed, p.min(MAX_STRIDE)),
        // No gait: no time scale to cut chords by.
        None => (View::Outline, 1),
    };
    // The noise is in units of the recordings' RMS step.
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
    let (xs, ys) = match view {
        View::Outline => outline_examples(data, step, &mut rng),
        turns => examples(data, stride, turns, step, &mut rng),
    };
    let (nf, nh) = (view.features(), view.hidden());
    let decay = match view {
        View::Outline => OUTLINE_DECAY,
        _ => DECAY,
    };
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
    let n1 = nh * (nf + 1);
    let n2 = n_labels * (nh + 1);
    let mut w: Vec<f64> = (0..n1 + n2)
        .map(|i| {
            let fan = if i < n1 { nf } else { nh };
            let bias = i < nh || (n1..n1 + n_labels).contains(&i);
            if bias {
                0.0
            } else {
                (rng.random::<f64>() * 2.0 - 1.0) / (fan as f64).sqrt()
            }
        })
        .collect();
    let mut grad = vec![0.0; w.len()];
    let (mut m, mut v) = (vec![0.0; w.len()], vec![0.0; w.len()]);
    let batches: Vec<(&[f64], &[usize])> = xs.chunks(BATCH * nf).zip(ys.chunks(BATCH)).collect();
    for it in 1..=ITERATIONS {
        // Fixed batches summed in order: the same bits on any number of threads.
        let parts: Vec<(Vec<f64>, f64)> = batches
            .par_iter()
            .map(|(x, y)| gradient(&w, (nf, nh), n_labels, &weight, x, y))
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
            let g = grad[i] + decay * w[i];
            m[i] = b1 * m[i] + (1.0 - b1) * g;
            v[i] = b2 * v[i] + (1.0 - b2) * g * g;
            w[i] -= RATE * (m[i] / c1) / ((v[i] / c2).sqrt() + 1e-8);
        }
    }
    let w2 = w.split_off(n1);
    Ok(Some(Evidence {
        view,
        span: stride,
        stride,
        // The label is the newest observation's: the outline holds everything seen, the turns
        // the last hundreds of observations, each weighed by how far its points are averaged,
        // and a memory on top only delays the label (seed 0, weighed: `circle2` at 40 ms, not
        // resampled, 98.8 % with an eighth of a stride, 100 % without; docs).
        memory: 1.0,
        w1: w,
        w2,
        labels: n_labels,
    }))
}

/// Training examples as they are gathered: each one's features in turn, and its label.
struct Examples {
    xs: Vec<f64>,
    ys: Vec<usize>,
    /// Rows between two examples of a recording: about [`MAX_EXAMPLES`] per noise level.
    every: usize,
}

impl Examples {
    fn of(data: &[(usize, &Sequence)]) -> Examples {
        let rows: usize = data.iter().map(|(_, s)| s.len()).sum();
        let every = rows.div_ceil(MAX_EXAMPLES).max(1);
        Examples {
            xs: Vec::new(),
            ys: Vec::new(),
            every,
        }
    }

    fn take(&mut self, label: usize, x: &[f64]) {
        self.xs.extend_from_slice(x);
        self.ys.push(label);
    }
}

/// The training examples' features and labels, at each noise level (`step`: the recordings'
/// RMS step): every recording alone from the row where it stands apart from the other labels
/// ([`distinct_rows`]), then every recording continued from one of another label drawn at
/// random and sped up (see [`BEFORE_PACE`]), from [`CHAIN_SKIP`] strides after the junction on,
/// so that the label follows a switch instead of the chords' memory of the movement before it;
/// until the recording stands apart, those rows are taught as the movement before.
fn examples(
    data: &[(usize, &Sequence)],
    stride: usize,
    view: View,
    step: f64,
    rng: &mut ChaCha8Rng,
) -> (Vec<f64>, Vec<usize>) {
    let mut ex = Examples::of(data);
    let every = ex.every;
    let distinct = distinct_rows(data, stride, view);
    for level in NOISE_LEVELS {
        let sd = level * step;
        for (&(label, seq), &from) in data.iter().zip(&distinct) {
            let mut state = ViewState::Turns(Box::new(Tracker::new(stride, stride, view)));
            feed(&mut state, rows_of(seq), sd, rng, &mut |t, x| {
                if t >= from && t % every == 0 {
                    ex.take(label, x);
                }
            });
        }
        for (&(label, seq), &from) in data.iter().zip(&distinct) {
            let others: Vec<&(usize, &Sequence)> =
                data.iter().filter(|(l, _)| *l != label).collect();
            if others.is_empty() {
                continue;
            }
            let &(before, prev) = others[rng.random_range(0..others.len())];
            let mut state = ViewState::Turns(Box::new(Tracker::new(stride, stride, view)));
            let pace = 1.0 + (BEFORE_PACE - 1.0) * rng.random::<f64>();
            feed(&mut state, paced(prev, pace), sd, rng, &mut |_, _| {});
            let next = continued(prev, seq, stride);
            // Row t of `next` is row t + 1 of the recording.
            feed(&mut state, next.into_iter(), sd, rng, &mut |t, x| {
                if t + 1 >= CHAIN_SKIP * stride && (t + 1) % every == 0 {
                    ex.take(if t + 1 >= from { label } else { before }, x);
                }
            });
        }
    }
    (ex.xs, ex.ys)
}

/// `seq`'s (x, y) path `pace` times as fast: linearly interpolated every `pace` rows.
fn paced(seq: &Sequence, pace: f64) -> impl Iterator<Item = [f64; 2]> + '_ {
    let last = seq.len().saturating_sub(1);
    (0..)
        .map(move |k| k as f64 * pace)
        .take_while(move |&u| u <= last as f64)
        .map(move |u| {
            let i = (u as usize).min(last);
            let (a, b, w) = (seq.row(i), seq.row((i + 1).min(last)), u - i as f64);
            [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])]
        })
}

/// The first row at which each recording's clean turns (as `view` sees them) differ by
/// [`DISTINCT_TURN`] from those of every recording of another label at the same row (one that
/// has ended differs); 0 where that never happens. All recordings are fed side by side, so
/// memory stays one tracker each.
fn distinct_rows(data: &[(usize, &Sequence)], stride: usize, view: View) -> Vec<usize> {
    let mut trackers: Vec<Tracker> = data
        .iter()
        .map(|_| Tracker::new(stride, stride, view))
        .collect();
    let mut found: Vec<Option<usize>> = vec![None; data.len()];
    let longest = data.iter().map(|(_, s)| s.len()).max().unwrap_or(0);
    let mut now: Vec<Option<[f64; FEATURES]>> = vec![None; data.len()];
    for t in 0..longest {
        // A recording that has ended unfound can no longer be.
        if (0..data.len()).all(|i| found[i].is_some() || t >= data[i].1.len()) {
            break;
        }
        for ((tr, f), (_, s)) in trackers.iter_mut().zip(&mut now).zip(data) {
            *f = (t < s.len()).then(|| {
                let mut turns = [0.0; FEATURES];
                turns.copy_from_slice(&tr.push(s.row(t))[..FEATURES]);
                turns
            });
        }
        for (i, (label, _)) in data.iter().enumerate() {
            if found[i].is_some() {
                continue;
            }
            let Some(mine) = now[i] else { continue };
            let apart = data.iter().zip(&now).all(|((l, _), theirs)| {
                *l == *label
                    || theirs.is_none_or(|g| {
                        g.iter()
                            .zip(&mine)
                            .any(|(a, b)| (a - b).abs() > DISTINCT_TURN)
                    })
            });
            if apart {
                found[i] = Some(t);
            }
        }
    }
    found.into_iter().map(|f| f.unwrap_or(0)).collect()
}

/// The outline view's training examples at each noise level (`step`: the recordings' RMS
/// step): every prefix of every recording (every few rows, and always the whole), the noisy
/// copies also a little turned and stretched about their first row. The whole recording counts
/// once: more of its end (the last few rows each) names whole strokes better and half strokes
/// worse (G1 whole 0.929 -> 0.941, at 50 % 0.803 -> 0.783; docs).
fn outline_examples(
    data: &[(usize, &Sequence)],
    step: f64,
    rng: &mut ChaCha8Rng,
) -> (Vec<f64>, Vec<usize>) {
    let mut ex = Examples::of(data);
    let every = ex.every;
    for level in NOISE_LEVELS {
        for &(label, seq) in data {
            let (o, last) = (seq.row(0), seq.len());
            let (mut c, mut s, mut sx, mut sy) = (1.0, 0.0, 1.0, 1.0);
            if level > 0.0 {
                let turn = OUTLINE_TURN * gauss(rng);
                (c, s) = (turn.cos(), turn.sin());
                sx = 1.0 + OUTLINE_STRETCH * (2.0 * rng.random::<f64>() - 1.0);
                sy = 1.0 + OUTLINE_STRETCH * (2.0 * rng.random::<f64>() - 1.0);
            }
            let drawn = rows_of(seq).map(|r| {
                let (dx, dy) = (sx * (r[0] - o[0]), sy * (r[1] - o[1]));
                [o[0] + c * dx - s * dy, o[1] + s * dx + c * dy]
            });
            feed(
                &mut ViewState::Outline(Box::new(Outline::new())),
                drawn,
                level * step,
                rng,
                &mut |t, x| {
                    if t >= 1 && (t % every == 0 || t + 1 == last) {
                        ex.take(label, x);
                    }
                },
            );
        }
    }
    debug_assert_eq!(ex.xs.len(), ex.ys.len() * OUTLINE_FEATURES);
    (ex.xs, ex.ys)
}

/// The (x, y) rows of `seq`.
fn rows_of(seq: &Sequence) -> impl Iterator<Item = [f64; 2]> + '_ {
    (0..seq.len()).map(|t| {
        let r = seq.row(t);
        [r[0], r[1]]
    })
}

/// Feeds `rows` with Gaussian noise of sd `sd` to `state`, handing `take` each row's index and
/// features.
fn feed(
    state: &mut ViewState,
    rows: impl Iterator<Item = [f64; 2]>,
    sd: f64,
    rng: &mut ChaCha8Rng,
    take: &mut dyn FnMut(usize, &[f64]),
) {
    for (t, r) in rows.enumerate() {
        let obs = if sd > 0.0 {
            [r[0] + sd * gauss(rng), r[1] + sd * gauss(rng)]
        } else {
            r
        };
        take(t, state.features(&obs));
    }
}

/// `next`'s rows after its first, turned and moved to go on from `prev`'s last row along
/// `prev`'s final heading (each heading between the means of two strides of rows).
fn continued(prev: &Sequence, next: &Sequence, stride: usize) -> Vec<[f64; 2]> {
    let turn = heading(prev, stride, true) - heading(next, stride, false);
    let (c, s) = (turn.cos(), turn.sin());
    let o = next.row(0);
    let e = prev.row(prev.len() - 1);
    rows_of(next)
        .skip(1)
        .map(|r| {
            let (dx, dy) = (r[0] - o[0], r[1] - o[1]);
            [e[0] + c * dx - s * dy, e[1] + s * dx + c * dy]
        })
        .collect()
}

/// The heading of `seq` at its end (or start): from the mean of a stride of rows to the mean
/// of the next stride (fewer rows in a short recording; 0 for one row).
fn heading(seq: &Sequence, stride: usize, at_end: bool) -> f64 {
    let n = seq.len();
    if n < 2 {
        return 0.0;
    }
    let k = stride.min(n / 2).max(1);
    let mean = |from: usize| {
        let mut p = [0.0; 2];
        for t in from..from + k {
            p[0] += seq.row(t)[0] / k as f64;
            p[1] += seq.row(t)[1] / k as f64;
        }
        p
    };
    let (a, b) = if at_end {
        (mean(n - 2 * k), mean(n - k))
    } else {
        (mean(0), mean(k))
    };
    (b[1] - a[1]).atan2(b[0] - a[0])
}

/// The weighted cross-entropy of one batch of examples (`x`: `nf` features per label in `y`) and
/// its gradient with respect to the weights `w` of a readout with `nh` hidden units (the hidden
/// layer's, then the labels'), a matrix product per layer: the outline view's 6,000 weights
/// over thousands of examples train in seconds, not tens of them.
fn gradient(
    w: &[f64],
    (nf, nh): (usize, usize),
    n_labels: usize,
    weight: &[f64],
    x: &[f64],
    y: &[usize],
) -> (Vec<f64>, f64) {
    let n1 = nh * (nf + 1);
    let (w1, w2) = w.split_at(n1);
    let (b1, w1) = w1.split_at(nh);
    let (b2, w2) = w2.split_at(n_labels);
    // Column-major: a column per example, per hidden unit's weights, per label's weights.
    let xs = DMatrixView::from_slice(x, nf, y.len());
    let w1 = DMatrixView::from_slice(w1, nf, nh);
    let w2 = DMatrixView::from_slice(w2, nh, n_labels);
    let mut hidden = w1.tr_mul(&xs);
    for mut col in hidden.column_iter_mut() {
        col.iter_mut()
            .zip(b1)
            .for_each(|(h, b)| *h = (*h + b).tanh());
    }
    let mut d = w2.tr_mul(&hidden);
    let mut loss = 0.0;
    for (mut col, &y) in d.column_iter_mut().zip(y) {
        col.iter_mut().zip(b2).for_each(|(o, b)| *o += b);
        let max = col.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let log_sum = max + col.iter().map(|o| (o - max).exp()).sum::<f64>().ln();
        let c = weight[y];
        loss -= c * (col[y] - log_sum);
        // d(-log p_y)/d logit_k = p_k - [k == y].
        for (k, o) in col.iter_mut().enumerate() {
            *o = c * ((*o - log_sum).exp() - if k == y { 1.0 } else { 0.0 });
        }
    }
    let mut dh = w2 * &d;
    dh.zip_apply(&hidden, |g, h| *g *= 1.0 - h * h);
    let mut grad = Vec::with_capacity(w.len());
    grad.extend(dh.column_sum().iter());
    grad.extend((xs * dh.transpose()).iter());
    grad.extend(d.column_sum().iter());
    grad.extend((hidden * d.transpose()).iter());
    (grad, loss)
}

/// One standard normal draw (Box-Muller).
pub(super) fn gauss(rng: &mut ChaCha8Rng) -> f64 {
    let u: f64 = 1.0 - rng.random::<f64>();
    let v: f64 = rng.random::<f64>();
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
}

#[cfg(test)]
mod tests {
    use super::super::Running;
    use super::super::walks::{families, walk};
    use super::*;

    /// Two clean walks of `rows` rows of each family, at headings 0 and 0.7.
    fn family_walks(rows: usize) -> Vec<Sequence> {
        let fams = families();
        (0..3)
            .flat_map(|k| [0.0, 0.7].map(|h| walk(rows, h, fams[k], 0.0, 0)))
            .collect()
    }

    /// The label the readout names after each row of `seq`.
    fn labels_of(ev: &Evidence, seq: &Sequence) -> Vec<usize> {
        let mut run = Running::new(ev);
        (0..seq.len())
            .map(|t| {
                run.push(seq.row(t));
                run.label().0
            })
            .collect()
    }

    /// The walks labelled by family, and the readout trained on them.
    fn trained(train: &[Sequence]) -> (Vec<(usize, &Sequence)>, Evidence) {
        let data: Vec<(usize, &Sequence)> =
            train.iter().enumerate().map(|(i, s)| (i / 2, s)).collect();
        let ev = train_evidence(&data, 3, Some(25), 7, &mut |_, _| false)
            .unwrap()
            .unwrap();
        (data, ev)
    }

    #[test]
    fn the_gradient_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (nf, nh, labels) = (3, 4, 3);
        let n = nh * (nf + 1) + labels * (nh + 1);
        let w: Vec<f64> = (0..n).map(|_| gauss(&mut rng)).collect();
        let x: Vec<f64> = (0..5 * nf).map(|_| gauss(&mut rng)).collect();
        let (y, weight) = ([0, 2, 1, 2, 2], [0.5, 1.0, 0.25]);
        let (grad, loss) = gradient(&w, (nf, nh), labels, &weight, &x, &y);
        // The loss is the per-example forward pass's.
        let (mut hidden, mut out) = (vec![0.0; nh], vec![0.0; labels]);
        let (w1, w2) = w.split_at(nh * (nf + 1));
        let direct: f64 = x
            .chunks(nf)
            .zip(&y)
            .map(|(x, &y)| {
                super::super::forward(w1, w2, x, &mut hidden, &mut out);
                -weight[y] * out[y]
            })
            .sum();
        assert!((loss - direct).abs() < 1e-12, "{loss} {direct}");
        for i in 0..n {
            let h = 1e-6;
            let at = |d: f64| {
                let mut v = w.clone();
                v[i] += d;
                gradient(&v, (nf, nh), labels, &weight, &x, &y).1
            };
            let fd = (at(h) - at(-h)) / (2.0 * h);
            assert!(
                (grad[i] - fd).abs() < 1e-7,
                "weight {i}: {} vs {fd}",
                grad[i]
            );
        }
    }

    #[test]
    fn the_readout_names_noisy_walks_at_other_headings() {
        let fams = families();
        let train = family_walks(600);
        let (data, ev) = trained(&train);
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
    fn an_arc_is_named_from_its_first_turns() {
        // A sine whose first bend turns the arc's way: without the share seen, an arc's first
        // turns (the older ones not yet seen, read straight on) are the sine's bend after its
        // straight start.
        let fams: [fn(usize) -> f64; 3] = [
            |_| 0.006,
            |_| 0.0,
            |t| match t {
                0..190 => 0.0,
                190..350 => 0.006,
                _ => -0.006,
            },
        ];
        let train: Vec<Sequence> = (0..3)
            .flat_map(|k| [0.0, 0.7].map(|h| walk(600, h, fams[k], 0.0, 0)))
            .collect();
        let (_, ev) = trained(&train);
        assert_eq!(ev.view, View::TurnsWeighed);
        // The first turn is whole at row 50, two strides in: named within 5 rows of it (at 61
        // without the share and with the memory of half a stride).
        for (i, noise) in [0.0, 0.001].into_iter().enumerate() {
            let test = walk(400, 2.0 + i as f64, fams[0], noise, 20 + i as u64);
            let labels = labels_of(&ev, &test);
            assert!(
                labels[55..].iter().all(|&l| l == 0),
                "noise {noise}: {:?}",
                &labels[40..120]
            );
        }
    }

    #[test]
    fn a_recording_stands_apart_where_its_turns_leave_the_other_labels() {
        let train = family_walks(600);
        let data: Vec<(usize, &Sequence)> =
            train.iter().enumerate().map(|(i, s)| (i / 2, s)).collect();
        // The arcs at their first turn (two strides in), weighed a few rows later, once 4 of
        // the 25 rows of its oldest point's mean make its 0.15 rad more than 0.02; the line
        // and the sine, straight for 190 rows, once the sine has turned away.
        for (view, arcs) in [(View::TurnsSeen, 50), (View::TurnsWeighed, 54)] {
            let rows = distinct_rows(&data, 25, view);
            assert_eq!(&rows[..2], &[arcs, arcs], "{view:?}: {rows:?}");
            assert!(rows[2..].iter().all(|r| (190..240).contains(r)), "{rows:?}");
        }
        // The same walk under two labels never stands apart; one that has ended differs.
        let same = [(0, &train[0]), (1, &train[0])];
        assert_eq!(distinct_rows(&same, 25, View::TurnsWeighed), [0, 0]);
        let short = Sequence::from_xy(&[[0.0, 0.0], [0.003, 0.0]]).unwrap();
        assert_eq!(
            distinct_rows(&[(0, &train[0]), (1, &short)], 25, View::TurnsWeighed),
            [2, 0]
        );
    }

    #[test]
    fn a_path_sped_up_keeps_its_course() {
        let seq = Sequence::from_xy(&[[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]).unwrap();
        let rows: Vec<[f64; 2]> = paced(&seq, 1.5).collect();
        assert_eq!(rows, [[0.0, 0.0], [1.0, 1.0]]);
        assert_eq!(paced(&seq, 1.0).count(), 3);
    }

    #[test]
    fn the_label_follows_a_switch() {
        // Longer than the features' 9 chords of 3 strides (675 rows): without the continued
        // recordings, a line after an arc is never named.
        let train = family_walks(1200);
        let (_, ev) = trained(&train);
        // An arc, then straight on from row 600: a line once it has gone straight longer than
        // the sine's 190-row straight start (its turns leave the sine's at row 214; before, a
        // line after an arc is taught as the arc); then an arc again from row 1000.
        let turn = |t: usize| if (600..1000).contains(&t) { 0.0 } else { 0.006 };
        let test = walk(1400, 1.0, turn, 0.001, 3);
        let labels = labels_of(&ev, &test);
        let share = |from: usize, to: usize, k: usize| {
            labels[from..to].iter().filter(|&&l| l == k).count() as f64 / (to - from) as f64
        };
        assert!(share(150, 600, 0) >= 0.95, "the first arc: {labels:?}");
        // Within 30 rows of the line's row 214, and within 100 of the second arc's start.
        assert!(
            share(845, 1000, 1) >= 0.95,
            "the line: {:?}",
            &labels[600..1000]
        );
        assert!(
            share(1100, 1400, 0) >= 0.95,
            "the second arc: {:?}",
            &labels[1000..]
        );
    }

    /// A pen stroke of `n` rows around a closed shape (`corners` 0: a circle), `size` across,
    /// from (x0, y0), with noise of sd `noise`, clockwise from the top going right.
    fn stroke(
        n: usize,
        corners: usize,
        size: f64,
        at: [f64; 2],
        noise: f64,
        seed: u64,
    ) -> Sequence {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let point = |f: f64| -> [f64; 2] {
            let tau = std::f64::consts::TAU;
            if corners == 0 {
                let a = f * tau;
                return [a.sin(), a.cos() - 1.0];
            }
            // Along the polygon's edges: corner k at angle k tau / corners, the first at the top.
            let e = f * corners as f64;
            let k = (e.floor() as usize).min(corners - 1);
            let c = |k: usize| {
                let a = k as f64 * tau / corners as f64;
                [a.sin(), a.cos() - 1.0]
            };
            let (a, b, w) = (c(k), c(k + 1), e - k as f64);
            [a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1])]
        };
        let rows: Vec<[f64; 2]> = (0..n)
            .map(|t| {
                let p = point(t as f64 / (n - 1) as f64);
                [
                    at[0] + size * p[0] + noise * gauss(&mut rng),
                    at[1] + size * p[1] + noise * gauss(&mut rng),
                ]
            })
            .collect();
        Sequence::from_xy(&rows).unwrap()
    }

    #[test]
    fn without_a_gait_the_outline_names_a_shape_half_drawn() {
        // Circles, triangles and squares of about 100 px drawn in 40 to 80 rows.
        let train: Vec<(usize, Sequence)> = (0..15)
            .map(|i| {
                let label = i % 3;
                let size = 80.0 + 5.0 * i as f64;
                let s = stroke(
                    40 + 3 * i,
                    [0, 3, 4][label],
                    size,
                    [200.0, 300.0],
                    0.5,
                    i as u64,
                );
                (label, s)
            })
            .collect();
        let data: Vec<(usize, &Sequence)> = train.iter().map(|(l, s)| (*l, s)).collect();
        let ev = train_evidence(&data, 3, None, 7, &mut |_, _| false)
            .unwrap()
            .unwrap();
        ev.validate(3).unwrap();
        assert_eq!(ev.view, View::Outline);
        // New drawings 20 times as large, far away, at three times the rate, noisier: each
        // named within the first half and at its end.
        for (label, corners) in [0, 3, 4].into_iter().enumerate() {
            for k in 0..3 {
                let test = stroke(
                    180 + 20 * k,
                    corners,
                    2000.0,
                    [-5e4, 1e5],
                    10.0,
                    100 + k as u64,
                );
                let labels = labels_of(&ev, &test);
                let half = test.len() / 2;
                assert_eq!(labels[half], label, "shape {label}: {labels:?}");
                assert_eq!(labels[test.len() - 1], label, "shape {label}: {labels:?}");
            }
        }
    }
}
