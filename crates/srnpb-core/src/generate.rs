//! The course networks: SRNPBs inside a model that generation from a label runs, trained on
//! positions in closed loop so the generated walk holds the pattern's course.
//!
//! Why: the time network steps in its own frame (egocentric) and its small turn-rate errors add
//! up in closed loop, 2-14 cm off the walk (README). On positions the network learns a field over
//! the floor (where it is gives the next step), with a skip path (out = where it is + the step)
//! so it never has to reproduce the position itself; trained on closed-loop pieces, it holds a
//! walk's shape within 1-5 cm, and one network alone sometimes stalls or drifts on one walk.
//! Several, from consecutive seeds, run in lockstep: every step each is fed the mean of their
//! outputs, so no single network's fixed point holds the walk (three held every walk of three
//! seed sets within 3 cm; crates/srnpb-core/README.md). Each recording is moved to start at the
//! origin: the course depends on where the walk is relative to its start, not on the floor.

use serde::{Deserialize, Serialize};

use crate::cancel::Cancel;
use crate::config::{Config, Encoding, MAX_MEMBERS};
use crate::error::{Error, Result, check_finite_rows, check_network_rows};
use crate::net::Workspace;
use crate::sequence::Sequence;
use crate::srnpb::Srnpb;
use crate::train::train_side_by_side;
use crate::train::{Control, Progress, Stage};

/// Step evaluations (epochs x steps per epoch) each course network trains for at most.
const STEP_BUDGET: usize = 64_000_000;
/// Hidden units of a course network: the paper's 10 (sim walks, 21 recordings, 6000 epochs:
/// 9-14 mm from the walks against 11-21 mm with 20).
const HIDDEN: usize = 10;
/// Fewest course epochs, whatever the data size (still capped by [`Config::epochs`]).
const MIN_EPOCHS: usize = 300;
/// Most courses (lockstep generations as long as the walk) one [`CourseNet::fit`] runs.
const FIT_COURSES: usize = 960;
/// The fit's PB internal values stay within this (or the largest trained one): a tanh PB
/// output within 0.9993 of its limit.
const FIT_BOUND: f64 = 4.0;
/// First and last step of the fit's compass search, in PB internal values.
const FIT_STEP: (f64, f64) = (0.5, 0.01);

/// The trained course networks (at least one), each with the parent model's labels.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct CourseNet {
    /// The networks, trained from consecutive seeds on the recordings moved to the origin.
    pub members: Vec<Srnpb>,
}

impl CourseNet {
    /// Checks what a model file cannot guarantee: every member with the parent's labels in the
    /// same order and width, on positions with a skip path.
    pub fn validate(&self, labels: &[String], dim: usize) -> Result<()> {
        let bad = |what: String| Err(Error::ModelFormat(what));
        if !(1..=MAX_MEMBERS).contains(&self.members.len()) {
            return bad(format!("1 to {MAX_MEMBERS} course networks expected"));
        }
        for (i, m) in self.members.iter().enumerate() {
            if m.labels != labels || m.dim() != dim {
                return bad(format!(
                    "member {i}: labels or width differ from the model's"
                ));
            }
            if m.config.encoding != Encoding::Position || m.config.course_networks != 0 {
                return bad(format!(
                    "member {i}: a course network uses the position encoding and has none itself"
                ));
            }
        }
        Ok(())
    }

    /// Each member's PB outputs for label index `label`.
    pub fn label_pbs(&self, label: usize) -> Vec<Vec<f64>> {
        self.members.iter().map(|m| m.pb_p[label].clone()).collect()
    }

    /// Refuses PB outputs that are not one valid PB vector per member.
    pub fn check_pbs(&self, pbs: &[Vec<f64>]) -> Result<()> {
        if pbs.len() != self.members.len() {
            return Err(Error::param(
                "pb",
                format!("{} PB vectors", pbs.len()),
                &format!(
                    "course PBs come one per course network: {} expected",
                    self.members.len()
                ),
            ));
        }
        for (m, p) in self.members.iter().zip(pbs) {
            m.check_pb(p, "pb")?;
        }
        Ok(())
    }

    /// `steps` rows generated in closed loop after `primer` (at least one row; its first row is
    /// the start the course is drawn from), member k with PB outputs `pbs[k]`, every member fed
    /// the mean of the members' outputs.
    pub fn generate(
        &self,
        pbs: &[Vec<f64>],
        primer: &Sequence,
        steps: usize,
        cancel: &Cancel,
    ) -> Result<Sequence> {
        let (dim, n) = (primer.dim(), primer.len());
        let origin = primer.row(0).to_vec();
        let moved: Vec<f64> = primer
            .as_slice()
            .chunks_exact(dim)
            .flat_map(|r| r.iter().zip(&origin).map(|(v, o)| v - o))
            .collect();
        let mut runs = Vec::with_capacity(self.members.len());
        for (m, p) in self.members.iter().zip(pbs) {
            let shape = m.net.shape;
            let units = m.codec.encode_all(&moved);
            check_network_rows("primer in network units", &units, dim)?;
            let mut st = m.codec.state();
            let mut scratch = vec![0.0; dim];
            for row in moved.chunks_exact(dim) {
                m.codec.encode(&mut st, row, &mut scratch);
            }
            let mut ctx = vec![0.0; shape.n_c];
            if n > 1 {
                let mut ws = Workspace::new(&shape, n - 1);
                m.net.forward(&mut ws, &units, n - 1, p, &ctx);
                ctx.copy_from_slice(ws.ctx_out(&shape, n - 2));
            }
            runs.push(Run {
                ws: Workspace::new(&shape, 1),
                st,
                ctx,
                input: units[(n - 1) * dim..].to_vec(),
                decoded: vec![0.0; dim],
            });
        }
        let share = 1.0 / self.members.len() as f64;
        let mut mean = vec![0.0; dim];
        let mut out = vec![0.0; steps * dim];
        for t in 0..steps {
            cancel.check_at(t)?;
            mean.fill(0.0);
            for ((m, run), p) in self.members.iter().zip(&mut runs).zip(pbs) {
                let shape = m.net.shape;
                m.net.forward(&mut run.ws, &run.input, 1, p, &run.ctx);
                m.codec
                    .decode(&run.st, run.ws.out(&shape, 0), &mut run.decoded);
                run.ctx.copy_from_slice(run.ws.ctx_out(&shape, 0));
                mean.iter_mut()
                    .zip(&run.decoded)
                    .for_each(|(a, v)| *a += share * v);
            }
            for (m, run) in self.members.iter().zip(&mut runs) {
                m.codec.encode(&mut run.st, &mean, &mut run.input);
            }
            out[t * dim..(t + 1) * dim]
                .iter_mut()
                .zip(mean.iter().zip(&origin))
                .for_each(|(o, (v, s))| *o = v + s);
        }
        check_finite_rows("generated course (the networks diverged)", &out, dim)?;
        Ok(Sequence::from_parts(dim, out))
    }

    /// The course PBs whose course best follows `observed` after its first `primer` rows (the
    /// course is primed with them; 1 <= primer < rows): the trained label whose course fits
    /// best, then a compass search on every member's PB internal values, at most [`FIT_COURSES`]
    /// courses. A walk between the trained patterns is then generated as itself, not as the
    /// nearest pattern (the PB space between the patterns is what the course networks learned).
    pub fn fit(
        &self,
        observed: &Sequence,
        primer: usize,
        labels: &[String],
        cancel: &Cancel,
    ) -> Result<CourseFit> {
        let (dim, n) = (observed.dim(), observed.len());
        let head = Sequence::new(dim, observed.as_slice()[..primer * dim].to_vec())?;
        let rest = &observed.as_slice()[primer * dim..];
        let squash = |u: &[Vec<f64>]| -> Vec<Vec<f64>> {
            self.members
                .iter()
                .zip(u)
                .map(|(m, u)| {
                    let mut p = vec![0.0; u.len()];
                    m.net.squash(u, &mut p);
                    p
                })
                .collect()
        };
        // RMS distance to the observed rows; a course that diverges is infinitely far.
        let distance = |pbs: &[Vec<f64>]| -> Result<f64> {
            match self.generate(pbs, &head, n - primer, cancel) {
                Ok(g) => {
                    let sum: f64 = g
                        .as_slice()
                        .chunks_exact(dim)
                        .zip(rest.chunks_exact(dim))
                        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>())
                        .sum();
                    Ok((sum / (n - primer) as f64).sqrt())
                }
                Err(Error::NonFinite { .. }) => Ok(f64::INFINITY),
                Err(e) => Err(e),
            }
        };
        let mut start = (0, f64::INFINITY);
        for label in 0..labels.len() {
            let d = distance(&self.label_pbs(label))?;
            if d < start.1 {
                start = (label, d);
            }
        }
        let mut u: Vec<Vec<f64>> = self
            .members
            .iter()
            .map(|m| m.pb_u[start.0].clone())
            .collect();
        // PB outputs stay inside the squash's open range, near where training put them.
        let bound = self
            .members
            .iter()
            .flat_map(|m| m.pb_u.iter().flatten())
            .fold(FIT_BOUND, |b, v| b.max(v.abs()));
        let mut best = start.1;
        let mut step = FIT_STEP.0;
        let mut courses = labels.len();
        'search: while step >= FIT_STEP.1 {
            let mut moved = false;
            for k in 0..u.len() {
                for j in 0..u[k].len() {
                    for sign in [1.0, -1.0] {
                        if courses >= FIT_COURSES {
                            break 'search;
                        }
                        let mut trial = u.clone();
                        trial[k][j] = (u[k][j] + sign * step).clamp(-bound, bound);
                        if trial[k][j] == u[k][j] {
                            continue;
                        }
                        courses += 1;
                        let d = distance(&squash(&trial))?;
                        if d < best {
                            (u, best, moved) = (trial, d, true);
                            break;
                        }
                    }
                }
            }
            if !moved {
                step /= 2.0;
            }
        }
        // Unmoved: the label's own PB outputs, exactly as generation from the label uses them.
        let pbs = if best < start.1 {
            squash(&u)
        } else {
            self.label_pbs(start.0)
        };
        Ok(CourseFit {
            label: labels[start.0].clone(),
            label_rmse: start.1,
            pbs,
            rmse: best,
        })
    }
}

/// Course PBs fitted to an observed walk ([`crate::Model::fit_course`]); generate from them
/// with [`crate::PbChoice::Course`].
#[derive(Clone, Debug, PartialEq)]
pub struct CourseFit {
    /// The trained label whose course followed the walk best: where the search started.
    pub label: String,
    /// RMS distance of that label's course to the walk (data units).
    pub label_rmse: f64,
    /// PB outputs p of each course network, in order.
    pub pbs: Vec<Vec<f64>>,
    /// RMS distance of the course generated from `pbs` to the walk (data units): at most
    /// `label_rmse`.
    pub rmse: f64,
}

/// One member's closed-loop state during generation.
struct Run {
    ws: Workspace,
    st: crate::encoding::CodecState,
    ctx: Vec<f64>,
    input: Vec<f64>,
    decoded: Vec<f64>,
}

/// A course network's settings: the library's training defaults (not the time network's own
/// rates, which a user may tune for another purpose) on positions with a skip path, every
/// training piece in closed loop after its warm-up, epochs from the data size within the
/// config's, nothing held out; the config's PB count and seed.
fn course_config(config: &Config, steps_per_epoch: usize, seed: u64) -> Config {
    let epochs = (STEP_BUDGET / steps_per_epoch.max(1))
        .max(MIN_EPOCHS)
        .min(config.epochs);
    Config {
        hidden: HIDDEN,
        pb: config.pb,
        encoding: Encoding::Position,
        residual: true,
        closed_loop: 1.0,
        epochs,
        step_budget: 0,
        holdout: 0.0,
        shape_networks: 0,
        course_networks: 0,
        seed,
        ..Config::default()
    }
}

/// Trains the course networks on labelled recordings, each moved to start at the origin; None
/// when the config asks for none.
pub(crate) fn train_course(
    data: &[(String, Sequence)],
    config: &Config,
    every: usize,
    observer: &mut dyn FnMut(&Progress) -> Control,
) -> Result<Option<CourseNet>> {
    if config.course_networks == 0 {
        return Ok(None);
    }
    let moved: Vec<(String, Sequence)> = data
        .iter()
        .map(|(label, seq)| {
            let origin = seq.row(0).to_vec();
            let rows = seq
                .as_slice()
                .chunks_exact(seq.dim())
                .flat_map(|r| r.iter().zip(&origin).map(|(v, o)| v - o))
                .collect();
            (label.clone(), Sequence::from_parts(seq.dim(), rows))
        })
        .collect();
    // Pieces of `chunk` steps after up to `burn_in` warm-up steps each: about this many step
    // evaluations an epoch.
    let rows: usize = moved.iter().map(|(_, s)| s.len() - 1).sum();
    let defaults = Config::default();
    let steps = match defaults.chunk {
        0 => rows,
        k => rows + rows / k * defaults.burn_in,
    };
    let configs: Vec<Config> = (0..config.course_networks)
        .map(|m| course_config(config, steps, config.seed.wrapping_add(m as u64)))
        .collect();
    let members = train_side_by_side(&moved, &configs, Stage::Course, every, observer)?;
    Ok(Some(CourseNet { members }))
}
