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
use crate::ensemble::train_side_by_side;
use crate::error::{Error, Result, check_finite_rows, check_network_rows};
use crate::model::Model;
use crate::network::Workspace;
use crate::sequence::Sequence;
use crate::train::{Control, Progress, Stage};

/// Step evaluations (epochs x steps per epoch) each course network trains for at most.
const STEP_BUDGET: usize = 64_000_000;
/// Hidden units of a course network: the paper's 10 (sim walks, 21 recordings, 6000 epochs:
/// 9-14 mm from the walks against 11-21 mm with 20).
const HIDDEN: usize = 10;
/// Fewest course epochs, whatever the data size (still capped by [`Config::epochs`]).
const MIN_EPOCHS: usize = 300;

/// The trained course networks (at least one), each with the parent model's labels.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct CourseNet {
    /// The networks, trained from consecutive seeds on the recordings moved to the origin.
    pub members: Vec<Model>,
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

    /// `steps` rows generated in closed loop with label index `label`'s PB after `primer`
    /// (at least one row; its first row is the start the course is drawn from), every member fed
    /// the mean of the members' outputs.
    pub fn generate(
        &self,
        label: usize,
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
        for m in &self.members {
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
                m.net.forward(&mut ws, &units, n - 1, &m.pb_p[label], &ctx);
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
            for (m, run) in self.members.iter().zip(&mut runs) {
                let shape = m.net.shape;
                m.net
                    .forward(&mut run.ws, &run.input, 1, &m.pb_p[label], &run.ctx);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::PbChoice;
    use crate::train::train;

    /// 120 rows along an arc turning `turn` radians per row, 1 cm apart, from (x0, y0).
    fn arc(turn: f64, x0: f64, y0: f64) -> Sequence {
        let (mut p, mut h) = ([x0, y0], 0.0f64);
        let rows: Vec<[f64; 2]> = (0..120)
            .map(|_| {
                let r = p;
                p = [p[0] + 0.01 * h.cos(), p[1] + 0.01 * h.sin()];
                h += turn;
                r
            })
            .collect();
        Sequence::from_xy(&rows).unwrap()
    }

    fn trained() -> (Model, Vec<(String, Sequence)>) {
        let data = vec![
            ("left".to_string(), arc(0.02, 0.0, 0.0)),
            ("right".to_string(), arc(-0.02, 5.0, 1.0)),
        ];
        let config = Config {
            epochs: 800,
            shape_networks: 0,
            course_networks: 2,
            ..Config::default()
        };
        (train(&data, &config).unwrap(), data)
    }

    fn mean_dist(a: &Sequence, b: &Sequence) -> f64 {
        let d = |p: &[f64], q: &[f64]| (p[0] - q[0]).hypot(p[1] - q[1]);
        (0..a.len())
            .map(|t| {
                (0..b.len())
                    .map(|u| d(a.row(t), b.row(u)))
                    .fold(f64::INFINITY, f64::min)
            })
            .sum::<f64>()
            / a.len() as f64
    }

    #[test]
    fn courses_follow_each_label_from_anywhere_it_starts() {
        let (model, data) = trained();
        let course = model.course.as_ref().unwrap();
        assert_eq!(course.members.len(), 2);
        assert!(course.validate(model.labels(), 2).is_ok());
        for (label, walk) in &data {
            let primer = Sequence::new(2, walk.as_slice()[..20].to_vec()).unwrap();
            let g = model
                .generate(&PbChoice::Label(label.clone()), 100, &primer)
                .unwrap();
            let off = mean_dist(&g, walk);
            // Each arc's own course, not the other label's bend from the same start.
            let (x0, y0) = (walk.row(0)[0], walk.row(0)[1]);
            let other = if label == "left" { -0.02 } else { 0.02 };
            let mirrored = mean_dist(&g, &arc(other, x0, y0));
            // Measured: 18 and 7 mm; the other bend is 400 mm away.
            assert!(off < 0.03, "{label}: {off} m off its arc");
            assert!(off < mirrored, "{label}: {off} vs {mirrored}");
            // Moved to another start, the course moves with it, to the last bits of rounding.
            let shift = [-3.25, 7.5];
            let moved: Vec<f64> = primer
                .as_slice()
                .chunks_exact(2)
                .flat_map(|r| [r[0] + shift[0], r[1] + shift[1]])
                .collect();
            let h = model
                .generate(
                    &PbChoice::Label(label.clone()),
                    100,
                    &Sequence::new(2, moved).unwrap(),
                )
                .unwrap();
            for (p, q) in g
                .as_slice()
                .chunks_exact(2)
                .zip(h.as_slice().chunks_exact(2))
            {
                assert!((q[0] - p[0] - shift[0]).abs() < 1e-9);
                assert!((q[1] - p[1] - shift[1]).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn course_networks_survive_the_model_file_and_foreign_ones_are_refused() {
        let (model, _) = trained();
        let text = model.to_json().unwrap();
        let back = Model::from_json(&text).unwrap();
        let primer = Sequence::from_xy(&[[0.0, 0.0]]).unwrap();
        let run = |m: &Model| {
            m.generate(&PbChoice::Label("left".into()), 50, &primer)
                .unwrap()
        };
        assert_eq!(run(&model).as_slice(), run(&back).as_slice());
        // A course network for other labels is not this model's.
        let mut foreign = model.clone();
        let mut member = foreign.course.as_ref().unwrap().members[0].clone();
        member.labels.reverse();
        foreign.course.as_mut().unwrap().members[0] = member;
        assert!(matches!(
            foreign
                .course
                .as_ref()
                .unwrap()
                .validate(foreign.labels(), 2),
            Err(Error::ModelFormat(_))
        ));
        // None asked for: generation runs the time network.
        let plain = train(
            &[("a".into(), arc(0.02, 0.0, 0.0))],
            &Config {
                epochs: 5,
                course_networks: 0,
                ..Config::default()
            },
        )
        .unwrap();
        assert!(!plain.has_course_networks());
    }
}
