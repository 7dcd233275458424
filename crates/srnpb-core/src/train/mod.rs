//! Learning mode: BPTT over each labelled sequence (teacher-forced, or partly closed-loop with
//! [`Config::closed_loop`]), eq. 1 for the PB values.

mod gait;
mod holdout;
mod optimizer;
mod pieces;
mod side_by_side;
mod trainer;

pub(crate) use gait::sway_period;
pub(crate) use side_by_side::train_side_by_side;

pub use trainer::{DIVERGENCE_GROWTH, Trainer};

use crate::config::Config;
use crate::error::Result;
use crate::metrics::rms_of;
use crate::sequence::Sequence;
use crate::srnpb::Srnpb;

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
    /// Training the course networks that [`crate::Model::generate`] runs for a label.
    Course,
    /// Training the readout that names the pattern in recognition (last).
    Evidence,
}

/// The observer's answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Control {
    /// Keep training.
    Continue,
    /// Stop now and return the model as it is.
    Stop,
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
