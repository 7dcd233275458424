//! Learning mode: BPTT over each labelled sequence (teacher-forced, or partly closed-loop with
//! [`Config::closed_loop`]), eq. 1 for the PB values.

mod gait;
mod holdout;
mod optimizer;
mod side_by_side;

pub(crate) use side_by_side::train_side_by_side;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::config::{Config, Schedule};
use crate::encoding::Codec;
use crate::error::{Error, Result, check_finite_rows};
use crate::metrics::rms_of;
use crate::net::lanes::{self, LANES, Lane, LaneWorkspace, Pass};
use crate::net::{Net, Shape, Workspace};
use crate::sequence::Sequence;
use crate::srnpb::{Srnpb, TrainingMeta};
use optimizer::OptState;

/// What the training observer sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Epochs done (1-based).
    pub epoch: usize,
    /// Epochs this training runs (the config's, capped by its step budget).
    pub epochs: usize,
    /// Loss of this epoch: mean squared error in network units (one-step, or compounded over
    /// the closed-loop steps of [`Config::closed_loop`]).
    pub loss: f64,
    /// What the epochs are for.
    pub stage: Stage,
}

/// Which run of a training an epoch belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// Choosing the epoch count on the recordings kept aside ([`Config::holdout`]).
    Choose,
    /// Training the model returned.
    Train,
    /// Training the shape networks that [`crate::Model::classify`] uses (after `Train`).
    Shape,
    /// Training the course networks that [`crate::Model::generate`] runs for a label (last).
    Course,
}

/// The observer's answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Keep training.
    Continue,
    /// Stop now and return the model as it is.
    Stop,
}

/// One training sequence, encoded: rows 0..n are inputs, rows 1..=n their targets.
struct Item {
    label: String,
    /// Index of the item's label, i.e. of the PB vector it trains.
    slot: usize,
    units: Vec<f64>,
    /// The skip path's keep(z) of each row (empty without a path): it depends on the data alone,
    /// so it is worked out once per encoding instead of in every step of every epoch.
    keeps: Vec<f64>,
}

impl Item {
    /// Fills `keeps` from `units`.
    fn refresh_keeps(&mut self, shape: &Shape) {
        if !shape.skip.is_some() {
            return;
        }
        let (n_in, n_out) = (shape.n_in, shape.n_out);
        self.keeps.resize(self.units.len() / n_in * n_out, 0.0);
        for (z, k) in self
            .units
            .chunks_exact(n_in)
            .zip(self.keeps.chunks_exact_mut(n_out))
        {
            shape.skip.keep(z, k);
        }
    }
}

/// A stretch of one sequence run from a zero context: `n` steps from row `start`, the first
/// `skip` of them only warming up the context, those from `free` on fed their previous output.
#[derive(Clone, Copy)]
struct Piece {
    seq: usize,
    start: usize,
    n: usize,
    skip: usize,
    free: usize,
}

/// Pieces processed by one thread in a batch epoch, with their own buffers.
struct Group {
    first: usize,
    ws: Workspace,
    /// For runs of pieces in vector lanes, where the shape allows and the buffers stay small.
    lanes: Option<LaneWorkspace>,
    grad: Vec<f64>,
    tmp: Vec<f64>,
    du: Vec<f64>,
    sse: Vec<f64>,
}

/// Fresh noise on the training positions every epoch ([`Config::train_noise`]).
struct Augment {
    /// Noise sd in data units: the configured share of the data's RMS step.
    sd: f64,
    /// The recordings as given, one per item.
    clean: Vec<Vec<f64>>,
    /// Per recording: its uniform draws (two per value), then its noisy copy in their place.
    scratch: Vec<Vec<f64>>,
    rng: ChaCha8Rng,
}

impl Augment {
    /// Re-encodes every item from its recording plus fresh noise, into the item's buffer.
    ///
    /// The draws come from the one stream in order (cheap); the Gaussians, the encoding and the
    /// keeps (a `ln`, `cos` and `hypot` per value) run per recording on all cores, with the same
    /// results.
    fn refresh(&mut self, codec: &Codec, shape: &Shape, items: &mut [Item]) {
        for (clean, draws) in self.clean.iter().zip(&mut self.scratch) {
            draws.clear();
            for _ in 0..clean.len() {
                let u1: f64 = 1.0 - self.rng.random::<f64>(); // in (0, 1], so ln is finite
                let u2: f64 = self.rng.random();
                draws.extend([u1, u2]);
            }
        }
        let sd = self.sd;
        let work = self.clean.par_iter().zip(&mut self.scratch).zip(items);
        work.for_each(|((clean, buf), item)| {
            for (i, c) in clean.iter().enumerate() {
                // Value i overwrites draw i, already used (draws 2i and 2i + 1 are read first).
                buf[i] = c + sd * gaussian(buf[2 * i], buf[2 * i + 1]);
            }
            codec.encode_into(&buf[..clean.len()], &mut item.units);
            item.refresh_keeps(shape);
        });
    }
}

/// A standard Gaussian sample by Box-Muller from uniforms u1 in (0, 1] and u2 in [0, 1)
/// (rand_distr is not a dependency).
fn gaussian(u1: f64, u2: f64) -> f64 {
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Batch epochs split the pieces into at most this many groups; fixed, so the summation order
/// (and the result) does not depend on the number of threads.
const GROUPS: usize = 8;

/// Largest lane workspace a group keeps (32 MB: a few thousand steps at 32 hidden units); longer
/// pieces run one at a time.
const MAX_LANE_BYTES: usize = 32 << 20;

/// A loss this many times the first epoch's (or 1, in network units, where targets are about 1)
/// is divergence. Sim walks, seed 0, 300 epochs of Adam: eta_bp 1 peaks at 267 times the first
/// epoch's loss and comes back below it; 100 reaches 8.4e5 times, 1e6 5.2e13 times.
pub const DIVERGENCE_GROWTH: f64 = 1e3;

/// Low-level trainer: owns the network, the PB values and preallocated workspaces.
pub struct Trainer {
    config: Config,
    net: Net,
    codec: Codec,
    labels: Vec<String>,
    items: Vec<Item>,
    pieces: Vec<Piece>,
    groups: Vec<Group>,
    u: Vec<Vec<f64>>,
    p: Vec<Vec<f64>>,
    du: Vec<Vec<f64>>,
    grad_sum: Vec<f64>,
    c0: Vec<f64>,
    opt: OptState,
    history: Vec<f64>,
    denominator: f64,
    start_rows: Vec<Vec<f64>>,
    augment: Option<Augment>,
    /// Epochs to train: `config.epochs`, or fewer within [`Config::step_budget`].
    epochs: usize,
}

/// Validates labels and sequences of a training set; returns the common width.
fn check_data(data: &[(String, Sequence)]) -> Result<usize> {
    let Some(first) = data.first() else {
        return Err(Error::NoSequences);
    };
    let dim = first.1.dim();
    for (label, seq) in data {
        if label.is_empty() {
            return Err(Error::EmptyLabel);
        }
        if seq.dim() != dim {
            return Err(Error::WidthMismatch {
                what: format!("sequence {label:?}"),
                expected: dim,
                got: seq.dim(),
            });
        }
        if seq.is_empty() {
            return Err(Error::EmptySequence {
                label: label.clone(),
            });
        }
        if seq.len() < 2 {
            return Err(Error::TooShort {
                label: label.clone(),
                len: seq.len(),
                min: 2,
            });
        }
    }
    Ok(dim)
}

/// Cuts a sequence of `n` steps into pieces whose error stretches of `chunk` steps tile it, each
/// preceded by up to `burn_in` warm-up steps; `chunk == 0` keeps the whole sequence. The last
/// `closed_loop` share of each error stretch runs in closed loop.
fn cut(seq: usize, n: usize, config: &Config, out: &mut Vec<Piece>) {
    let chunk = if config.chunk == 0 { n } else { config.chunk };
    let mut err_start = 0;
    while err_start < n {
        let err_end = (err_start + chunk).min(n);
        let start = if config.chunk == 0 {
            0
        } else {
            err_start.saturating_sub(config.burn_in)
        };
        let closed = (config.closed_loop * (err_end - err_start) as f64).round() as usize;
        out.push(Piece {
            seq,
            start,
            n: err_end - start,
            skip: err_start - start,
            free: err_end - start - closed,
        });
        err_start = err_end;
    }
}

impl Trainer {
    /// Validates config and data, fits the scaler, encodes the data and initialises the network.
    pub fn new(data: &[(String, Sequence)], config: &Config) -> Result<Trainer> {
        config.validate()?;
        let dim = check_data(data)?;
        let raw: Vec<&[f64]> = data.iter().map(|(_, s)| s.as_slice()).collect();
        // What the data decide is settled before anything uses the config, and stored with it.
        let resolved = Config {
            heading_smoothing: gait::heading_smoothing(config, &raw),
            ..config.clone()
        };
        let config = &resolved;
        let codec = Codec::fit(config, dim, &raw)?;
        let shape = Shape::new(config, dim);
        let net = Net::init(shape, config.init_scale, config.seed);
        // Sequences that share a label share its PB: several recordings of one pattern.
        let mut labels: Vec<String> = Vec::new();
        let mut start_rows = Vec::new();
        let mut items = Vec::with_capacity(data.len());
        for (label, seq) in data {
            let slot = match labels.iter().position(|l| l == label) {
                Some(slot) => slot,
                None => {
                    labels.push(label.clone());
                    start_rows.push(start_rows_of(seq, config.burn_in + config.window));
                    labels.len() - 1
                }
            };
            let mut item = Item {
                label: label.clone(),
                slot,
                units: codec.encode_all(seq.as_slice()),
                keeps: Vec::new(),
            };
            item.refresh_keeps(&shape);
            items.push(item);
        }
        for it in &items {
            check_finite_rows(
                &format!("sequence {:?} in network units (steps overflow)", it.label),
                &it.units,
                codec.dim,
            )?;
        }
        let mut pieces = Vec::new();
        for (i, (_, seq)) in data.iter().enumerate() {
            cut(i, seq.len() - 1, config, &mut pieces);
        }
        let n_groups = match config.schedule {
            Schedule::Sequential => 1,
            Schedule::Batch => pieces.len().min(GROUPS),
        };
        let groups = (0..n_groups)
            .map(|g| {
                let range = g * pieces.len() / n_groups..(g + 1) * pieces.len() / n_groups;
                let cap = pieces[range.clone()]
                    .iter()
                    .map(|pc| pc.n)
                    .max()
                    .unwrap_or(1);
                let count = match config.schedule {
                    Schedule::Sequential => pieces.len(),
                    Schedule::Batch => range.len(),
                };
                let lanes = (lanes::fits(&shape)
                    && lanes::workspace_bytes(&shape, cap) <= MAX_LANE_BYTES)
                    .then(|| LaneWorkspace::new(&shape, cap));
                Group {
                    first: range.start,
                    ws: Workspace::new(&shape, cap),
                    lanes,
                    grad: vec![0.0; shape.n_params()],
                    tmp: vec![0.0; shape.n_params()],
                    du: vec![0.0; count * config.pb],
                    sse: vec![0.0; count],
                }
            })
            .collect();
        let k = labels.len();
        // Distinct starting PBs break the symmetry that otherwise moves all PBs alike while the
        // weights learn; drawn after the weights from the same seeded stream.
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ 0x5eed_0f0b);
        let u: Vec<Vec<f64>> = (0..k)
            .map(|_| {
                (0..config.pb)
                    .map(|_| {
                        if config.pb_init > 0.0 {
                            rng.random_range(-config.pb_init..config.pb_init)
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect();
        let mut p = vec![vec![0.0; config.pb]; k];
        for (pi, ui) in p.iter_mut().zip(&u) {
            net.squash(ui, pi);
        }
        let denominator = (pieces.iter().map(|pc| pc.n - pc.skip).sum::<usize>() * dim) as f64;
        let augment = (config.train_noise > 0.0).then(|| Augment {
            sd: config.train_noise * rms_step(&raw, dim),
            clean: raw.iter().map(|r| r.to_vec()).collect(),
            scratch: raw
                .iter()
                .map(|r| Vec::with_capacity(2 * r.len()))
                .collect(),
            rng: ChaCha8Rng::seed_from_u64(config.seed ^ 0x0a11_5e0d),
        });
        let per_epoch = pieces.iter().map(|pc| pc.n).sum::<usize>().max(1);
        let epochs = match config.step_budget {
            0 => config.epochs,
            budget => config.epochs.min((budget / per_epoch).max(1)),
        };
        Ok(Trainer {
            epochs,
            opt: OptState::new(
                config.optimizer,
                config.eta_bp,
                config.clip,
                shape.n_params(),
            ),
            config: config.clone(),
            c0: vec![0.0; shape.n_c],
            grad_sum: vec![0.0; shape.n_params()],
            du: vec![vec![0.0; config.pb]; k],
            net,
            codec,
            labels,
            items,
            pieces,
            groups,
            u,
            p,
            history: Vec::new(),
            denominator,
            start_rows,
            augment,
        })
    }

    /// Runs one epoch and returns its loss; a non-finite loss or weight, or a loss over
    /// [`DIVERGENCE_GROWTH`] times the first epoch's (or 1), is [`Error::Diverged`].
    pub fn epoch(&mut self) -> Result<f64> {
        if let Some(a) = &mut self.augment {
            a.refresh(&self.codec, &self.net.shape, &mut self.items);
        }
        let n_pb = self.config.pb;
        let mut sse_total = 0.0;
        match self.config.schedule {
            Schedule::Sequential => {
                // The paper: the weights move after each sequence, in the order given.
                let mut next = 0;
                for s in 0..self.items.len() {
                    let slot = self.items[s].slot;
                    let g = &mut self.groups[0];
                    g.grad.fill(0.0);
                    self.du[slot].fill(0.0);
                    let first = next;
                    while next < self.pieces.len() && self.pieces[next].seq == s {
                        next += 1;
                    }
                    let run = first..next;
                    let pieces = &self.pieces[run.clone()];
                    let (net, items, p) = (&self.net, &self.items, &self.p);
                    run_pieces(net, items, p, pieces, &self.c0, g, run.clone());
                    for j in run {
                        self.du[slot]
                            .iter_mut()
                            .zip(&g.du[j * n_pb..(j + 1) * n_pb])
                            .for_each(|(a, b)| *a += b);
                        sse_total += g.sse[j];
                    }
                    self.opt.step(self.net.params_mut(), &mut g.grad);
                    self.net.sync();
                    update_pb(
                        &self.net,
                        self.config.eta_pb,
                        &mut self.u[slot],
                        &mut self.p[slot],
                        &self.du[slot],
                    );
                }
            }
            Schedule::Batch => {
                let (net, items, pieces, p, c0) =
                    (&self.net, &self.items, &self.pieces, &self.p, &self.c0);
                self.groups.par_iter_mut().for_each(|g| {
                    g.grad.fill(0.0);
                    let mine = &pieces[g.first..g.first + g.sse.len()];
                    run_pieces(net, items, p, mine, c0, g, 0..mine.len());
                });
                // Gathered in a fixed order so the result does not depend on thread timing.
                self.grad_sum.fill(0.0);
                self.du.iter_mut().for_each(|d| d.fill(0.0));
                for g in &self.groups {
                    self.grad_sum
                        .iter_mut()
                        .zip(&g.grad)
                        .for_each(|(a, b)| *a += b);
                    for (j, pc) in self.pieces[g.first..g.first + g.sse.len()]
                        .iter()
                        .enumerate()
                    {
                        let du = &g.du[j * n_pb..(j + 1) * n_pb];
                        self.du[self.items[pc.seq].slot]
                            .iter_mut()
                            .zip(du)
                            .for_each(|(a, b)| *a += b);
                        sse_total += g.sse[j];
                    }
                }
                self.opt.step(self.net.params_mut(), &mut self.grad_sum);
                self.net.sync();
                for s in 0..self.labels.len() {
                    update_pb(
                        &self.net,
                        self.config.eta_pb,
                        &mut self.u[s],
                        &mut self.p[s],
                        &self.du[s],
                    );
                }
            }
        }
        let loss = sse_total / self.denominator;
        self.check(loss, self.history.len() + 1, "")?;
        self.history.push(loss);
        Ok(loss)
    }

    /// [`Error::Diverged`] in `epoch` if `loss` (and the weights) are not finite, or the loss is
    /// over [`DIVERGENCE_GROWTH`] times the first epoch's (or 1); `what` names a loss other than
    /// the epoch's.
    fn check(&self, loss: f64, epoch: usize, what: &str) -> Result<()> {
        let finite = loss.is_finite()
            && self.net.params().iter().all(|w| w.is_finite())
            && self.u.iter().flatten().all(|u| u.is_finite());
        let first = self.history.first().copied().unwrap_or(loss);
        let reason = if !finite {
            format!("{what}loss or weights not finite")
        } else if loss > DIVERGENCE_GROWTH * first.max(1.0) {
            format!(
                "{what}loss {loss:.3e}, more than {DIVERGENCE_GROWTH:e} times the first epoch's \
                 {first:.3e} or 1 in network units"
            )
        } else {
            return Ok(());
        };
        Err(Error::Diverged {
            epoch,
            reason,
            eta_bp: self.config.eta_bp,
            eta_pb: self.config.eta_pb,
        })
    }

    /// Refuses the weights the last epoch's updates left, by the rule of [`Trainer::epoch`]: an
    /// epoch's loss is measured before its updates, so one epoch at eta_bp 1e308 returned a model
    /// with a modest loss that predicted NaN (found by scripts/fuzz_python.py). One pass over
    /// the pieces without updates, after the last epoch.
    fn check_settled(&mut self) -> Result<()> {
        let n_pb = self.config.pb;
        let dim = self.net.shape.n_in;
        let mut sse = 0.0;
        // Each group's workspace holds its own pieces (all of them, sequentially).
        for g in &mut self.groups {
            for pc in &self.pieces[g.first..g.first + g.sse.len()] {
                let units = &self.items[pc.seq].units[pc.start * dim..];
                let p = &self.p[self.items[pc.seq].slot];
                self.net
                    .forward_closed(&mut g.ws, units, pc.n, pc.free, p, &self.c0);
                sse += self.net.backward(
                    &mut g.ws,
                    &units[dim..],
                    pc.n,
                    pc.skip,
                    p,
                    &mut g.du[..n_pb],
                    None,
                );
            }
        }
        self.check(
            sse / self.denominator,
            self.history.len(),
            "after the last update: ",
        )
    }

    /// Epochs run so far.
    pub fn epochs_done(&self) -> usize {
        self.history.len()
    }

    /// Epochs this trainer runs: [`Config::epochs`], capped by [`Config::step_budget`].
    pub fn epochs(&self) -> usize {
        self.epochs
    }

    /// Time steps (input/target pairs, warm-up included) processed in one epoch.
    pub fn steps_per_epoch(&self) -> usize {
        self.pieces.iter().map(|pc| pc.n).sum()
    }

    /// A copy of the network as it stands, training can go on.
    pub(crate) fn network(&self) -> Srnpb {
        let epochs = self.history.len();
        let meta = TrainingMeta {
            epochs,
            final_loss: self.history.last().copied().unwrap_or(f64::NAN),
            seed: self.config.seed,
            loss_history: self.history.clone(),
            stopped_early: epochs < self.epochs,
            sample_period: None,
            unit: None,
        };
        Srnpb::from_parts(
            self.config.clone(),
            self.net.clone(),
            self.codec.clone(),
            self.labels.clone(),
            self.u.clone(),
            self.start_rows.clone(),
            meta,
        )
    }
}

/// Forward and backward over consecutive `pieces`, whose ∂E/∂u and sums of squared errors go to
/// the group's slots `slots`: each piece's gradient is added to the group's in turn (in vector
/// lanes, several pieces at a time, where the group has lanes; the same bits either way).
fn run_pieces(
    net: &Net,
    items: &[Item],
    p: &[Vec<f64>],
    pieces: &[Piece],
    c0: &[f64],
    g: &mut Group,
    slots: std::ops::Range<usize>,
) {
    let n_pb = net.shape.n_pb;
    let du = &mut g.du[slots.start * n_pb..slots.end * n_pb];
    let sse = &mut g.sse[slots];
    let dim = net.shape.n_in;
    let n_out = net.shape.n_out;
    match &mut g.lanes {
        Some(lws) if pieces.len() > 1 => {
            for (b, run) in pieces.chunks(LANES).enumerate() {
                // A fixed array, no allocation per pass; the lanes past the run repeat its last
                // piece and are not passed on.
                let lanes: [Lane; LANES] = std::array::from_fn(|l| {
                    let pc = &run[l.min(run.len() - 1)];
                    let it = &items[pc.seq];
                    Lane {
                        rows: &it.units[pc.start * dim..],
                        keeps: it.keeps.get(pc.start * n_out..).unwrap_or(&[]),
                        n: pc.n,
                        skip: pc.skip,
                        free: pc.free,
                        p: &p[it.slot],
                    }
                });
                let lanes = &lanes[..run.len()];
                let at = b * LANES;
                let du = &mut du[at * n_pb..(at + run.len()) * n_pb];
                let sse = &mut sse[at..at + run.len()];
                let grad = &mut g.grad;
                lanes::backprop(
                    net,
                    lws,
                    Pass {
                        lanes,
                        c0,
                        sse,
                        du,
                        grad,
                    },
                );
            }
        }
        _ => {
            for (j, pc) in pieces.iter().enumerate() {
                let du = &mut du[j * n_pb..(j + 1) * n_pb];
                let pp = &p[items[pc.seq].slot];
                sse[j] = run_piece(net, items, pc, pp, c0, &mut g.ws, &mut g.tmp, du);
                g.grad.iter_mut().zip(&g.tmp).for_each(|(a, b)| *a += b);
            }
        }
    }
}

/// Forward and backward over one piece; `grad` and `du` are overwritten. Returns the piece's
/// sum of squared errors.
#[allow(clippy::too_many_arguments)] // the piece, its PB and the buffers it fills
fn run_piece(
    net: &Net,
    items: &[Item],
    pc: &Piece,
    p: &[f64],
    c0: &[f64],
    ws: &mut Workspace,
    grad: &mut [f64],
    du: &mut [f64],
) -> f64 {
    let (dim, n_out) = (net.shape.n_in, net.shape.n_out);
    let it = &items[pc.seq];
    let units = &it.units[pc.start * dim..];
    let keeps = it.keeps.get(pc.start * n_out..).unwrap_or(&[]);
    net.forward_closed_kept(ws, units, keeps, pc.n, pc.free, p, c0);
    net.backward(ws, &units[dim..], pc.n, pc.skip, p, du, Some(grad))
}

/// Root mean square of the per-coordinate steps of all sequences (1 if nothing moves), the unit
/// of [`Config::train_noise`].
pub(crate) fn rms_step(seqs: &[&[f64]], dim: usize) -> f64 {
    let rms = rms_of(|f| {
        let mut step = vec![0.0; dim];
        for seq in seqs {
            for (a, b) in seq.chunks_exact(dim).zip(seq.chunks_exact(dim).skip(1)) {
                step.iter_mut()
                    .zip(a.iter().zip(b))
                    .for_each(|(d, (x, y))| *d = y - x);
                f(&step);
            }
        }
    });
    if rms > 0.0 && rms.is_finite() {
        rms
    } else {
        1.0
    }
}

/// The first `n` rows of `seq` (at least one), relative to its first row, row-major.
fn start_rows_of(seq: &Sequence, n: usize) -> Vec<f64> {
    let first = seq.row(0);
    (0..n.clamp(1, seq.len()))
        .flat_map(|t| seq.row(t).iter().zip(first).map(|(v, o)| v - o))
        .collect()
}

/// Eq. 1: u += eta_l Σ_t δ_t, i.e. a descent step on the PB internal values.
fn update_pb(net: &Net, eta: f64, u: &mut [f64], p: &mut [f64], du: &[f64]) {
    for (uk, dk) in u.iter_mut().zip(du) {
        *uk -= eta * dk;
    }
    net.squash(u, p);
}

/// The time network of [`crate::train_with`]: trained for the config's epochs, or for the count
/// the held-out recordings choose.
pub(crate) fn time_network(
    data: &[(String, Sequence)],
    config: &Config,
    every: usize,
    observer: &mut dyn FnMut(&Progress) -> Control,
) -> Result<Srnpb> {
    let (fit, held) = holdout::split(data, config);
    if held.is_empty() {
        return run(data, config, Stage::Train, &[], every, observer).map(|(m, _)| m);
    }
    // The epoch count is chosen on the recordings kept aside, then all of them train that long;
    // when no epoch beats the untrained model (constant velocity with `residual`), that is it.
    let (_, best) = run(&fit, config, Stage::Choose, &held, every, observer)?;
    let mut trainer = Trainer::new(data, config)?;
    trainer.epochs = best;
    if best == 0 {
        return Ok(trainer.network());
    }
    epochs_of(trainer, Stage::Train, &[], every, observer).map(|(m, _)| m)
}

/// Trains `data` for the config's epochs (within its budget); with `held` recordings, also
/// returns the checked epoch (0 = untrained) whose held-out score is lowest.
fn run(
    data: &[(String, Sequence)],
    config: &Config,
    stage: Stage,
    held: &[Sequence],
    every: usize,
    observer: &mut dyn FnMut(&Progress) -> Control,
) -> Result<(Srnpb, usize)> {
    epochs_of(Trainer::new(data, config)?, stage, held, every, observer)
}

/// [`run`] on a ready trainer, for its [`Trainer::epochs`].
fn epochs_of(
    mut trainer: Trainer,
    stage: Stage,
    held: &[Sequence],
    every: usize,
    observer: &mut dyn FnMut(&Progress) -> Control,
) -> Result<(Srnpb, usize)> {
    let epochs = trainer.epochs();
    let check = (epochs / holdout::CHECKS).max(1);
    let mut best = (0, f64::INFINITY);
    if !held.is_empty() {
        best.1 = holdout::score(&trainer.network(), held)?;
    }
    let target = trainer.config.loss_target;
    for epoch in 1..=epochs {
        let loss = trainer.epoch()?;
        let reached = target.is_some_and(|target| loss <= target);
        if !held.is_empty() && (epoch % check == 0 || epoch == epochs || reached) {
            let score = holdout::score(&trainer.network(), held)?;
            if score < best.1 {
                best = (epoch, score);
            }
        }
        if epoch % every == 0 || epoch == epochs || reached {
            let progress = Progress {
                epoch,
                epochs,
                loss,
                stage,
            };
            if observer(&progress) == Control::Stop {
                break;
            }
        }
        if reached {
            break;
        }
    }
    if trainer.epochs_done() > 0 {
        trainer.check_settled()?;
    }
    Ok((trainer.network(), best.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Optimizer;

    /// The time network trained on `data`, without its shape and course networks.
    fn train(data: &[(String, Sequence)], config: &Config) -> Result<Srnpb> {
        time_network(data, config, usize::MAX, &mut |_| Control::Continue)
    }

    /// 40 steps along x, weaving across y at angular frequency `freq` per step.
    fn weave(freq: f64) -> Sequence {
        let walk: Vec<[f64; 2]> = (0..40)
            .map(|t| {
                let t = t as f64;
                [0.01 * t, 0.02 * (freq * t).sin()]
            })
            .collect();
        Sequence::from_xy(&walk).unwrap()
    }

    #[test]
    fn recordings_with_one_label_train_one_pb_with_their_summed_deltas() {
        let seq = weave(0.3);
        // Whole sequences and one SGD epoch from PB 0: each PB moves by -eta times the deltas of
        // its sequences, and the weights see the same gradient either way (without noise, which
        // differs between the copies; and with output weights that do not start at zero, which
        // would leave the PBs where they are in the first epoch).
        let config = Config {
            residual: false,
            optimizer: Optimizer::Sgd,
            chunk: 0,
            epochs: 1,
            train_noise: 0.0,
            ..Config::default()
        };
        let model = |labels: [&str; 2]| {
            let data: Vec<(String, Sequence)> = labels
                .iter()
                .map(|l| (l.to_string(), seq.clone()))
                .collect();
            train(&data, &config).unwrap()
        };
        let (shared, apart) = (model(["a", "a"]), model(["a", "b"]));
        assert_eq!(shared.labels, ["a"]);
        assert_eq!(apart.labels, ["a", "b"]);
        assert_eq!(shared.pb_u.len(), 1);
        assert!(apart.pb_u[0].iter().all(|u| *u != 0.0));
        for (s, a) in shared.pb_u[0].iter().zip(&apart.pb_u[0]) {
            assert_eq!(*s, 2.0 * a);
        }
        assert_eq!(shared.net.params(), apart.net.params());
    }

    #[test]
    fn training_noise_is_seeded_and_changes_the_weights() {
        // Away from 0 so that a noise far below one ulp leaves every position as it is.
        let walk: Vec<[f64; 2]> = (0..60)
            .map(|t| {
                let t = t as f64;
                [1.0 + 0.01 * t, 1.0 + 0.02 * (0.3 * t).sin()]
            })
            .collect();
        let data = vec![("a".to_string(), Sequence::from_xy(&walk).unwrap())];
        let model = |train_noise: f64| {
            let config = Config {
                epochs: 20,
                train_noise,
                ..Config::default()
            };
            train(&data, &config).unwrap()
        };
        let clean = model(0.0);
        // The re-encoding path itself reproduces the clean encoding bit for bit.
        assert_eq!(model(1e-300).net.params(), clean.net.params());
        let noisy = model(1e-3);
        assert_eq!(noisy.net.params(), model(1e-3).net.params());
        assert_eq!(noisy.pb_u, model(1e-3).pb_u);
        assert_ne!(noisy.net.params(), clean.net.params());
    }

    #[test]
    fn closed_loop_runs_the_last_share_of_each_error_stretch_free() {
        let config = Config {
            closed_loop: 0.5,
            ..Config::default()
        };
        let mut pieces = Vec::new();
        cut(0, 65, &config, &mut pieces);
        let got: Vec<_> = pieces
            .iter()
            .map(|pc| (pc.start, pc.n, pc.skip, pc.free))
            .collect();
        assert_eq!(got, [(0, 30, 0, 15), (20, 40, 10, 25), (50, 15, 10, 12)]);
        pieces.clear();
        cut(0, 65, &Config::default(), &mut pieces);
        assert!(pieces.iter().all(|pc| pc.free == pc.n));
    }

    #[test]
    fn closed_loop_training_is_deterministic_and_differs_from_teacher_forcing() {
        let data = vec![("a".to_string(), weave(0.3)), ("b".to_string(), weave(0.1))];
        let run = |closed_loop: f64| {
            let config = Config {
                closed_loop,
                epochs: 5,
                ..Config::default()
            };
            train(&data, &config).unwrap().net.params().to_vec()
        };
        let closed = run(0.5);
        assert_eq!(closed, run(0.5));
        assert_ne!(closed, run(0.0));
    }
}
