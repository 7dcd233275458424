//! The trainer of one network: its data in pieces, its PBs, and one epoch of updates at a time.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::optimizer::OptState;
use super::pieces::{Augment, Group, Item, Piece, cut, run_pieces, update_pb};
use super::rms_step;
use crate::config::{Config, Schedule};
use crate::encoding::Codec;
use crate::error::{Error, Result, check_finite_rows};
use crate::net::lanes::{self, LaneWorkspace};
use crate::net::{Net, Shape, Workspace};
use crate::sequence::Sequence;
use crate::srnpb::{Srnpb, TrainingMeta};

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
    pub(super) config: Config,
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
    pub(super) epochs: usize,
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

impl Trainer {
    /// Validates config and data, fits the scaler, encodes the data and initialises the network.
    pub fn new(data: &[(String, Sequence)], config: &Config) -> Result<Trainer> {
        config.validate()?;
        let dim = check_data(data)?;
        let raw: Vec<&[f64]> = data.iter().map(|(_, s)| s.as_slice()).collect();
        // What the data decide is settled before anything uses the config, and stored with it.
        let resolved = Config {
            heading_smoothing: super::gait::heading_smoothing(config, &raw),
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
    pub(super) fn check_settled(&mut self) -> Result<()> {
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

/// The first `n` rows of `seq` (at least one), relative to its first row, row-major.
fn start_rows_of(seq: &Sequence, n: usize) -> Vec<f64> {
    let first = seq.row(0);
    (0..n.clamp(1, seq.len()))
        .flat_map(|t| seq.row(t).iter().zip(first).map(|(v, o)| v - o))
        .collect()
}
