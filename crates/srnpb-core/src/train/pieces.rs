//! The training data cut into pieces, and the forward and backward passes over them.

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::config::Config;
use crate::encoding::Codec;
use crate::net::lanes::{self, LANES, Lane, LaneWorkspace, Pass};
use crate::net::{Net, Shape, Workspace};

/// One training sequence, encoded: rows 0..n are inputs, rows 1..=n their targets.
pub(super) struct Item {
    pub(super) label: String,
    /// Index of the item's label, i.e. of the PB vector it trains.
    pub(super) slot: usize,
    pub(super) units: Vec<f64>,
    /// The skip path's keep(z) of each row (empty without a path): it depends on the data alone,
    /// so it is worked out once per encoding instead of in every step of every epoch.
    pub(super) keeps: Vec<f64>,
}

impl Item {
    /// Fills `keeps` from `units`.
    pub(super) fn refresh_keeps(&mut self, shape: &Shape) {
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
pub(super) struct Piece {
    pub(super) seq: usize,
    pub(super) start: usize,
    pub(super) n: usize,
    pub(super) skip: usize,
    pub(super) free: usize,
}

/// Pieces processed by one thread in a batch epoch, with their own buffers.
pub(super) struct Group {
    pub(super) first: usize,
    pub(super) ws: Workspace,
    /// For runs of pieces in vector lanes, where the shape allows and the buffers stay small.
    pub(super) lanes: Option<LaneWorkspace>,
    pub(super) grad: Vec<f64>,
    pub(super) tmp: Vec<f64>,
    pub(super) du: Vec<f64>,
    pub(super) sse: Vec<f64>,
}

/// Fresh noise on the training positions every epoch ([`Config::train_noise`]).
pub(super) struct Augment {
    /// Noise sd in data units: the configured share of the data's RMS step.
    pub(super) sd: f64,
    /// The recordings as given, one per item.
    pub(super) clean: Vec<Vec<f64>>,
    /// Per recording: its uniform draws (two per value), then its noisy copy in their place.
    pub(super) scratch: Vec<Vec<f64>>,
    pub(super) rng: ChaCha8Rng,
}

impl Augment {
    /// Re-encodes every item from its recording plus fresh noise, into the item's buffer.
    ///
    /// The draws come from the one stream in order (cheap); the Gaussians, the encoding and the
    /// keeps (a `ln`, `cos` and `hypot` per value) run per recording on all cores, with the same
    /// results.
    pub(super) fn refresh(&mut self, codec: &Codec, shape: &Shape, items: &mut [Item]) {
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

/// Cuts a sequence of `n` steps into pieces whose error stretches of `chunk` steps tile it, each
/// preceded by up to `burn_in` warm-up steps; `chunk == 0` keeps the whole sequence. The last
/// `closed_loop` share of each error stretch runs in closed loop.
pub(super) fn cut(seq: usize, n: usize, config: &Config, out: &mut Vec<Piece>) {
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

/// Forward and backward over consecutive `pieces`, whose ∂E/∂u and sums of squared errors go to
/// the group's slots `slots`: each piece's gradient is added to the group's in turn (in vector
/// lanes, several pieces at a time, where the group has lanes; the same bits either way).
pub(super) fn run_pieces(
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

/// Eq. 1: u += eta_l Σ_t δ_t, i.e. a descent step on the PB internal values.
pub(super) fn update_pb(net: &Net, eta: f64, u: &mut [f64], p: &mut [f64], du: &[f64]) {
    for (uk, dk) in u.iter_mut().zip(du) {
        *uk -= eta * dk;
    }
    net.squash(u, p);
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
