//! Learning mode: teacher-forced BPTT over each labelled sequence, eq. 1 for the PB values.

use rayon::prelude::*;

use crate::config::{Config, Schedule};
use crate::encoding::Codec;
use crate::error::{Error, Result};
use crate::model::{Model, TrainingMeta};
use crate::network::{Net, Shape, Workspace};
use crate::optimizer::OptState;
use crate::sequence::Sequence;

/// What the training observer sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Epochs done (1-based).
    pub epoch: usize,
    /// Epochs configured.
    pub epochs: usize,
    /// Loss of this epoch: mean squared one-step error in network units.
    pub loss: f64,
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
    units: Vec<f64>,
    n: usize,
}

/// Low-level trainer: owns the network, the PB values and one preallocated workspace per sequence.
pub struct Trainer {
    config: Config,
    net: Net,
    codec: Codec,
    items: Vec<Item>,
    u: Vec<Vec<f64>>,
    p: Vec<Vec<f64>>,
    du: Vec<Vec<f64>>,
    ws: Vec<Workspace>,
    grads: Vec<Vec<f64>>,
    grad_sum: Vec<f64>,
    sse: Vec<f64>,
    c0: Vec<f64>,
    opt: OptState,
    history: Vec<f64>,
    denominator: f64,
}

/// Validates labels and sequences of a training set; returns the common width.
fn check_data(data: &[(String, Sequence)]) -> Result<usize> {
    let Some(first) = data.first() else {
        return Err(Error::NoSequences);
    };
    let dim = first.1.dim();
    for (i, (label, seq)) in data.iter().enumerate() {
        if label.is_empty() {
            return Err(Error::EmptyLabel);
        }
        if data[..i].iter().any(|(l, _)| l == label) {
            return Err(Error::DuplicateLabel(label.clone()));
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
        let codec = Codec::fit(config.encoding, dim, config.output_activation, &raw)?;
        let shape = Shape::new(config, dim);
        let net = Net::init(shape, config.init_scale, config.seed);
        let items: Vec<Item> = data
            .iter()
            .map(|(label, seq)| Item {
                label: label.clone(),
                units: codec.encode_all(seq.as_slice()),
                n: seq.len() - 1,
            })
            .collect();
        let k = items.len();
        let max_n = items.iter().map(|it| it.n).max().unwrap_or(1);
        let (ws, grads) = match config.schedule {
            Schedule::Sequential => (
                vec![Workspace::new(&shape, max_n)],
                vec![vec![0.0; shape.n_params()]],
            ),
            Schedule::Batch => (
                items
                    .iter()
                    .map(|it| Workspace::new(&shape, it.n))
                    .collect(),
                vec![vec![0.0; shape.n_params()]; k],
            ),
        };
        let u = vec![vec![0.0; config.pb]; k];
        let mut p = vec![vec![0.0; config.pb]; k];
        for (pi, ui) in p.iter_mut().zip(&u) {
            net.squash(ui, pi);
        }
        let denominator = (items.iter().map(|it| it.n).sum::<usize>() * dim) as f64;
        Ok(Trainer {
            opt: OptState::new(
                config.optimizer,
                config.eta_bp,
                config.clip,
                shape.n_params(),
            ),
            config: config.clone(),
            c0: vec![0.0; shape.n_c],
            grad_sum: vec![0.0; shape.n_params()],
            sse: vec![0.0; k],
            du: vec![vec![0.0; config.pb]; k],
            net,
            codec,
            items,
            u,
            p,
            ws,
            grads,
            history: Vec::new(),
            denominator,
        })
    }

    /// Runs one epoch and returns its loss; a non-finite loss or weight is [`Error::Diverged`].
    pub fn epoch(&mut self) -> Result<f64> {
        let dim = self.codec.dim;
        let eta_pb = self.config.eta_pb;
        match self.config.schedule {
            Schedule::Sequential => {
                for i in 0..self.items.len() {
                    let it = &self.items[i];
                    let ws = &mut self.ws[0];
                    self.net.forward(ws, &it.units, it.n, &self.p[i], &self.c0);
                    let g = &mut self.grads[0];
                    self.sse[i] = self.net.backward(
                        ws,
                        &it.units[dim..],
                        it.n,
                        0,
                        &self.p[i],
                        &mut self.du[i],
                        Some(g),
                    );
                    self.opt.step(self.net.params_mut(), g);
                    self.net.sync();
                    update_pb(
                        &self.net,
                        eta_pb,
                        &mut self.u[i],
                        &mut self.p[i],
                        &self.du[i],
                    );
                }
            }
            Schedule::Batch => {
                let net = &self.net;
                let c0 = &self.c0;
                self.items
                    .par_iter()
                    .zip(self.ws.par_iter_mut())
                    .zip(self.grads.par_iter_mut())
                    .zip(self.du.par_iter_mut())
                    .zip(self.sse.par_iter_mut())
                    .zip(self.p.par_iter())
                    .for_each(|(((((it, ws), g), du), sse), p)| {
                        net.forward(ws, &it.units, it.n, p, c0);
                        *sse = net.backward(ws, &it.units[dim..], it.n, 0, p, du, Some(g));
                    });
                // Summed in a fixed order so the result does not depend on thread timing.
                self.grad_sum.copy_from_slice(&self.grads[0]);
                for g in &self.grads[1..] {
                    self.grad_sum.iter_mut().zip(g).for_each(|(s, x)| *s += x);
                }
                self.opt.step(self.net.params_mut(), &mut self.grad_sum);
                self.net.sync();
                for i in 0..self.items.len() {
                    update_pb(
                        &self.net,
                        eta_pb,
                        &mut self.u[i],
                        &mut self.p[i],
                        &self.du[i],
                    );
                }
            }
        }
        let loss = self.sse.iter().sum::<f64>() / self.denominator;
        let epoch = self.history.len() + 1;
        let finite = loss.is_finite()
            && self.net.params().iter().all(|w| w.is_finite())
            && self.u.iter().flatten().all(|u| u.is_finite());
        if !finite {
            return Err(Error::Diverged { epoch });
        }
        self.history.push(loss);
        Ok(loss)
    }

    /// Epochs run so far.
    pub fn epochs_done(&self) -> usize {
        self.history.len()
    }

    /// Time steps (input/target pairs) in one epoch.
    pub fn steps_per_epoch(&self) -> usize {
        self.items.iter().map(|it| it.n).sum()
    }

    /// The model as it stands.
    pub fn into_model(self) -> Model {
        let epochs = self.history.len();
        let meta = TrainingMeta {
            epochs,
            final_loss: self.history.last().copied().unwrap_or(f64::NAN),
            seed: self.config.seed,
            loss_history: self.history,
            stopped_early: epochs < self.config.epochs,
        };
        Model::from_parts(
            self.config,
            self.net,
            self.codec,
            self.items.into_iter().map(|it| it.label).collect(),
            self.u,
            meta,
        )
    }
}

/// Eq. 1: u += eta_l Σ_t δ_t, i.e. a descent step on the PB internal values.
fn update_pb(net: &Net, eta: f64, u: &mut [f64], p: &mut [f64], du: &[f64]) {
    for (uk, dk) in u.iter_mut().zip(du) {
        *uk -= eta * dk;
    }
    net.squash(u, p);
}

/// Train on labelled sequences (positions in metres); each label owns a PB vector.
pub fn train(data: &[(String, Sequence)], config: &Config) -> Result<Model> {
    train_with(data, config, usize::MAX, &mut |_| Control::Continue)
}

/// Same as [`train`], calling `observer` every `every` epochs and at the last one;
/// [`Control::Stop`] ends training early and returns the model as it is then.
pub fn train_with(
    data: &[(String, Sequence)],
    config: &Config,
    every: usize,
    observer: &mut dyn FnMut(&Progress) -> Control,
) -> Result<Model> {
    if every == 0 {
        return Err(Error::param(
            "every",
            0,
            "the observer interval must be at least 1 epoch",
        ));
    }
    let mut trainer = Trainer::new(data, config)?;
    for epoch in 1..=config.epochs {
        let loss = trainer.epoch()?;
        let reached = config.loss_target.is_some_and(|target| loss <= target);
        if epoch % every == 0 || epoch == config.epochs || reached {
            let progress = Progress {
                epoch,
                epochs: config.epochs,
                loss,
            };
            if observer(&progress) == Control::Stop {
                break;
            }
        }
        if reached {
            break;
        }
    }
    Ok(trainer.into_model())
}
