//! Recognition mode: weights frozen, the PB moves to explain a sliding window of observations.

mod solve;

use crate::cancel::Cancel;
use crate::config::{LabelRule, MAX_WINDOW, RecognitionRule};
use crate::encoding::{Codec, CodecState};
use crate::error::{Error, Result};
use crate::evidence::{Evidence, Running};
use crate::metrics::argmin;
use crate::net::{Net, Workspace};
use crate::sequence::Sequence;
use crate::srnpb::{Nearest, Srnpb, nearest, roll_out};
use solve::solve_spd;

/// [`LabelRule::WindowError`] weighs each window's errors into a running mean over about this
/// many observations: one window alone is too little evidence under noise.
const EVIDENCE: f64 = 30.0;

/// Overrides of the model's recognition settings; `None` keeps the config's.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RecogniserOptions {
    /// Window length l (observations).
    pub window: Option<usize>,
    /// Rate eta_r.
    pub eta: Option<f64>,
    /// Starting PB outputs (default: the neutral u = 0).
    pub start_pb: Option<Vec<f64>>,
    /// How the label is read (default: the config's [`crate::Config::label_rule`]).
    pub label: Option<LabelRule>,
}

/// What one observation gave.
#[derive(Clone, Debug, PartialEq)]
pub struct RecognitionStep {
    /// Predicted next position, metres.
    pub prediction: Vec<f64>,
    /// PB outputs after this observation.
    pub pb: Vec<f64>,
    /// Trained pattern nearest to the PB.
    pub nearest: Nearest,
}

/// The online recogniser over a whole sequence of T rows.
#[derive(Clone, Debug, PartialEq)]
pub struct Recognition {
    /// PB units per row of `pb`.
    pub n_pb: usize,
    /// PB outputs after each observation, T × n_pb row-major.
    pub pb: Vec<f64>,
    /// Row t predicts row t + 1 of the input (metres).
    pub prediction: Sequence,
    /// Nearest label index after each observation.
    pub labels: Vec<usize>,
    /// Distance to that label's PB.
    pub distance: Vec<f64>,
    /// Confidence per label after each observation, T × n_labels row-major.
    pub confidence: Vec<f64>,
}

impl Recognition {
    /// The online recogniser of `net` (and its evidence readout) with `opts`, run over a whole
    /// sequence.
    pub(crate) fn of(
        net: &Srnpb,
        evidence: Option<&Evidence>,
        seq: &Sequence,
        opts: &RecogniserOptions,
        cancel: &Cancel,
    ) -> Result<Recognition> {
        net.check_seq(seq, "sequence to recognise")?;
        let mut rec = Recogniser::new(net, evidence, opts)?;
        Recognition::run(&mut rec, seq, net.labels.len(), cancel)
    }

    fn run(
        rec: &mut Recogniser,
        seq: &Sequence,
        n_labels: usize,
        cancel: &Cancel,
    ) -> Result<Recognition> {
        let (n, dim, n_pb) = (seq.len(), seq.dim(), rec.u.len());
        let mut out = Recognition {
            n_pb,
            pb: Vec::with_capacity(n * n_pb),
            prediction: Sequence::from_parts(dim, Vec::new()),
            labels: Vec::with_capacity(n),
            distance: Vec::with_capacity(n),
            confidence: Vec::with_capacity(n * n_labels),
        };
        let mut pred = Vec::with_capacity(n * dim);
        for t in 0..n {
            cancel.check()?;
            rec.observe(seq.row(t))?;
            let near = rec.nearest();
            out.pb.extend_from_slice(&rec.p);
            pred.extend_from_slice(&rec.pred);
            out.labels.push(near.label);
            out.distance.push(near.distance);
            out.confidence.extend_from_slice(&near.confidence);
        }
        out.prediction = Sequence::from_parts(dim, pred);
        Ok(out)
    }
}

/// Online recognition: one observation at a time, BPTT (or Gauss-Newton) over the last l.
///
/// Each observation costs O(l · hidden²) and allocates nothing in [`Recogniser::observe`].
#[derive(Clone, Debug)]
pub struct Recogniser {
    net: Net,
    codec: Codec,
    trained: Vec<Vec<f64>>,
    start_steps: Vec<Vec<f64>>,
    rule: RecognitionRule,
    window: usize,
    /// Warm-up observations before the window (zero-context mode only).
    burn_in: usize,
    /// Carry the context into the window (whole-sequence training) instead of rerunning from zero.
    carry: bool,
    eta: f64,
    damping: f64,
    u_limit: f64,
    start_u: Vec<f64>,
    u: Vec<f64>,
    p: Vec<f64>,
    st: CodecState,
    /// Encoded observations of the window plus the newest, oldest first.
    inputs: Vec<f64>,
    /// The skip path's keep(z) of each row of `inputs`; empty without a skip path.
    keeps: Vec<f64>,
    rows: usize,
    c_start: Vec<f64>,
    next_c_start: Vec<f64>,
    pred_ctx: Vec<f64>,
    ws: Workspace,
    ws1: Workspace,
    grad: Vec<f64>,
    jtj: Vec<f64>,
    pred: Vec<f64>,
    seen: usize,
    label_rule: LabelRule,
    /// Workspace of the clamped-PB passes of [`LabelRule::WindowError`].
    ws_label: Workspace,
    /// Running mean of the window squared error of each trained PB clamped (once `scored`).
    errors: Vec<f64>,
    scored: bool,
    /// The running evidence of [`LabelRule::Evidence`] (None: the model has no readout).
    evidence: Option<Running>,
}

/// Most f64 values the recogniser's window buffers may hold.
const MAX_BUFFER: usize = 50_000_000;

/// Recognition keeps |u| below this (or 1.5 times the largest trained |u|): tanh'(3) = 0.01.
const U_LIMIT: f64 = 3.0;

/// Largest PB step (in u units) one observation may cause; keeps a badly conditioned window
/// from throwing the PB into saturation.
const MAX_STEP: f64 = 1.0;

impl Recogniser {
    /// The recogniser of `model`; [`LabelRule::Evidence`] names the pattern by `evidence`, or by
    /// the nearest PB without one.
    pub(crate) fn new(
        model: &Srnpb,
        evidence: Option<&Evidence>,
        opts: &RecogniserOptions,
    ) -> Result<Recogniser> {
        let window = opts.window.unwrap_or(model.config.window);
        if window == 0 {
            return Err(Error::param(
                "window",
                0,
                "the recognition window must be at least 1 step",
            ));
        }
        if window > MAX_WINDOW {
            return Err(Error::param(
                "window",
                window,
                &format!("must be at most {MAX_WINDOW} steps"),
            ));
        }
        // Recognition meets the conditions of training: whole sequences carry their context,
        // zero-context pieces are matched by rerunning the window (plus warm-up) from zero.
        let carry = model.config.chunk == 0;
        let burn_in = if carry { 0 } else { model.config.burn_in };
        let eta = opts.eta.unwrap_or(model.config.eta_r);
        if !(eta.is_finite() && eta > 0.0) {
            return Err(Error::param(
                "eta",
                eta,
                "the recognition rate must be finite and > 0",
            ));
        }
        let start_u = match &opts.start_pb {
            Some(p) => model.pb_internal(p)?,
            None => vec![0.0; model.config.pb],
        };
        let shape = model.net.shape;
        let (dim, n_pb, n_c) = (model.dim(), shape.n_pb, shape.n_c);
        let per_step = 2 * (shape.n_z() + shape.n_h + shape.n_ot());
        if (window + burn_in + 1).saturating_mul(per_step) > MAX_BUFFER {
            let (name, steps) = if burn_in > window {
                ("burn_in", burn_in)
            } else {
                ("window", window)
            };
            return Err(Error::param(
                name,
                steps,
                &format!(
                    "window {window} + burn_in {burn_in} steps are too long for this network: \
                     the window buffers would exceed 400 MB"
                ),
            ));
        }
        let mut rec = Recogniser {
            net: model.net.clone(),
            codec: model.codec.clone(),
            trained: model.pb_p.clone(),
            start_steps: model
                .start_rows
                .iter()
                .map(|rows| model.codec.first_step(rows))
                .collect(),
            rule: model.config.recognition,
            window,
            burn_in,
            carry,
            eta,
            damping: model.config.damping,
            u_limit: model
                .pb_u
                .iter()
                .flatten()
                .fold(U_LIMIT, |m, u| m.max(1.5 * u.abs())),
            u: start_u.clone(),
            p: vec![0.0; n_pb],
            start_u,
            st: model.codec.state(),
            inputs: vec![0.0; (window + burn_in + 1) * dim],
            keeps: if shape.skip.is_some() {
                vec![0.0; (window + burn_in + 1) * dim]
            } else {
                Vec::new()
            },
            rows: 0,
            c_start: vec![0.0; n_c],
            next_c_start: vec![0.0; n_c],
            pred_ctx: vec![0.0; n_c],
            ws: Workspace::new(&shape, window + burn_in),
            ws1: Workspace::new(&shape, 1),
            grad: vec![0.0; n_pb],
            jtj: vec![0.0; n_pb * n_pb],
            pred: vec![0.0; dim],
            seen: 0,
            label_rule: opts.label.unwrap_or(model.config.label_rule),
            ws_label: Workspace::new(&shape, window + burn_in),
            errors: vec![0.0; model.pb_p.len()],
            scored: false,
            evidence: None,
        };
        if rec.label_rule == LabelRule::Evidence {
            rec.evidence = evidence.map(Running::new);
        }
        rec.net.squash(&rec.u, &mut rec.p);
        Ok(rec)
    }

    /// Feeds one observed position (metres) and returns the prediction, PB and nearest pattern.
    pub fn push(&mut self, obs: &[f64]) -> Result<RecognitionStep> {
        self.observe(obs)?;
        Ok(RecognitionStep {
            prediction: self.pred.clone(),
            pb: self.p.clone(),
            nearest: self.nearest(),
        })
    }

    /// [`Recogniser::push`] without building the result (no allocation); read it with
    /// [`Recogniser::pb`], [`Recogniser::prediction`] and [`Recogniser::nearest`].
    pub fn observe(&mut self, obs: &[f64]) -> Result<()> {
        let dim = self.codec.dim;
        self.codec.check_observation(&self.st, obs)?;
        if let Some(ev) = &mut self.evidence {
            ev.push(obs);
        }
        if self.rows == self.window + self.burn_in + 1 {
            self.inputs.copy_within(dim.., 0);
            if !self.keeps.is_empty() {
                self.keeps.copy_within(dim.., 0);
            }
            self.rows -= 1;
            if self.carry {
                std::mem::swap(&mut self.c_start, &mut self.next_c_start);
            }
        }
        let r = self.rows;
        let row = r * dim..(r + 1) * dim;
        self.codec
            .encode(&mut self.st, obs, &mut self.inputs[row.clone()]);
        let shape = self.net.shape;
        if !self.keeps.is_empty() {
            shape
                .skip
                .keep(&self.inputs[row.clone()], &mut self.keeps[row]);
        }
        self.rows += 1;
        let n = self.rows - 1;
        if n > 0 {
            self.update(n, n.saturating_sub(self.window));
            if self.carry && n == self.window {
                self.next_c_start
                    .copy_from_slice(self.ws.ctx_out(&shape, 0));
            }
            if self.label_rule == LabelRule::WindowError {
                self.score_patterns(n, n.saturating_sub(self.window));
            }
            self.pred_ctx
                .copy_from_slice(self.ws.ctx_out(&shape, n - 1));
        } else {
            self.pred_ctx.copy_from_slice(&self.c_start);
        }
        let last = n * dim..(n + 1) * dim;
        self.net.forward_kept(
            &mut self.ws1,
            &self.inputs[last.clone()],
            self.keeps.get(last).unwrap_or(&[]),
            1,
            &self.p,
            &self.pred_ctx,
        );
        self.codec
            .decode(&self.st, self.ws1.out(&shape, 0), &mut self.pred);
        self.seen += 1;
        Ok(())
    }

    /// Runs the window's forward pass over `n` steps (the first `skip` of them burn-in) and moves
    /// u from its errors.
    fn update(&mut self, n: usize, skip: usize) {
        let dim = self.codec.dim;
        let targets = &self.inputs[dim..];
        let n_pb = self.u.len();
        match self.rule {
            RecognitionRule::Paper => {
                self.net.forward_kept(
                    &mut self.ws,
                    &self.inputs,
                    &self.keeps,
                    n,
                    &self.p,
                    &self.c_start,
                );
                // Eq. 3: the window sum of PB deltas is the gradient of the window's squared error.
                self.net.backward(
                    &mut self.ws,
                    targets,
                    n,
                    skip,
                    &self.p,
                    &mut self.grad,
                    None,
                );
                for (u, g) in self.u.iter_mut().zip(&self.grad) {
                    *u -= self.eta * g;
                }
            }
            RecognitionRule::GaussNewton => {
                self.net.forward_normal_equations(
                    &mut self.ws,
                    &self.inputs,
                    &self.keeps,
                    n,
                    skip,
                    &self.p,
                    &self.c_start,
                    targets,
                    &mut self.jtj,
                    &mut self.grad,
                );
                let mean_diag =
                    (0..n_pb).map(|k| self.jtj[k * n_pb + k]).sum::<f64>() / n_pb as f64;
                if !(mean_diag > 0.0 && mean_diag.is_finite()) {
                    return;
                }
                let lambda = self.damping * mean_diag + mean_diag * 1e-9;
                for k in 0..n_pb {
                    self.jtj[k * n_pb + k] += lambda;
                }
                if !solve_spd(&mut self.jtj, &mut self.grad, n_pb) {
                    return;
                }
                let norm = self.grad.iter().map(|g| g * g).sum::<f64>().sqrt() * self.eta;
                let f = if norm > MAX_STEP {
                    self.eta * MAX_STEP / norm
                } else {
                    self.eta
                };
                for (u, g) in self.u.iter_mut().zip(&self.grad) {
                    *u -= f * g;
                }
            }
        }
        // A saturated squash has no slope left to climb back with, so u stays where it can.
        for u in &mut self.u {
            *u = u.clamp(-self.u_limit, self.u_limit);
        }
        self.net.squash(&self.u, &mut self.p);
    }

    /// The window's squared error (after `skip` burn-in steps) with each trained PB clamped.
    fn score_patterns(&mut self, n: usize, skip: usize) {
        let (dim, shape) = (self.codec.dim, self.net.shape);
        for (k, q) in self.trained.iter().enumerate() {
            self.net.forward_kept(
                &mut self.ws_label,
                &self.inputs,
                &self.keeps,
                n,
                q,
                &self.c_start,
            );
            let mut e = 0.0;
            for t in skip..n {
                let target = &self.inputs[(t + 1) * dim..(t + 2) * dim];
                e += self
                    .ws_label
                    .out(&shape, t)
                    .iter()
                    .zip(target)
                    .map(|(o, y)| (o - y) * (o - y))
                    .sum::<f64>();
            }
            self.errors[k] = if self.scored {
                self.errors[k] + (e - self.errors[k]) / EVIDENCE
            } else {
                e
            };
        }
        self.scored = true;
    }

    /// Current PB outputs p.
    pub fn pb(&self) -> &[f64] {
        &self.p
    }

    /// The latest one-step-ahead prediction (metres); zeros before the first observation.
    pub fn prediction(&self) -> &[f64] {
        &self.pred
    }

    /// The trained pattern the label rule names now; `distance` is in PB space either way and
    /// `confidence` follows the rule (inverse squared PB distance or inverse window error).
    pub fn nearest(&self) -> Nearest {
        if let Some(ev) = &self.evidence {
            let (label, confidence) = ev.label();
            return Nearest {
                label,
                distance: self.pb_distance(label),
                confidence,
            };
        }
        if !(self.label_rule == LabelRule::WindowError && self.scored) {
            return nearest(&self.trained, &self.p);
        }
        let (label, best) = argmin(&self.errors);
        let confidence = if best > 0.0 && best.is_finite() {
            let inv: Vec<f64> = self.errors.iter().map(|e| best / e).collect();
            let sum: f64 = inv.iter().sum();
            inv.iter().map(|c| c / sum).collect()
        } else {
            (0..self.errors.len())
                .map(|k| if k == label { 1.0 } else { 0.0 })
                .collect()
        };
        Nearest {
            label,
            distance: self.pb_distance(label),
            confidence,
        }
    }

    /// Distance in PB output space from the PB to the trained PB of `label`.
    fn pb_distance(&self, label: usize) -> f64 {
        self.trained[label]
            .iter()
            .zip(&self.p)
            .map(|(a, b)| (a - b) * (a - b))
            .sum::<f64>()
            .sqrt()
    }

    /// Observations seen since the start or the last reset.
    pub fn observations(&self) -> usize {
        self.seen
    }

    /// Forgets every observation and returns to the starting PB.
    pub fn reset(&mut self) {
        self.u.copy_from_slice(&self.start_u);
        self.net.squash(&self.u, &mut self.p);
        self.st = self.codec.state();
        self.rows = 0;
        self.c_start.fill(0.0);
        self.next_c_start.fill(0.0);
        self.pred_ctx.fill(0.0);
        self.pred.fill(0.0);
        self.seen = 0;
        self.scored = false;
        if let Some(ev) = &mut self.evidence {
            ev.reset();
        }
    }

    /// The next `horizon` positions in closed loop from the current PB and context; the first row
    /// is the current one-step prediction.
    pub fn forecast(&self, horizon: usize) -> Result<Sequence> {
        self.forecast_with(horizon, &Cancel::NEVER)
    }

    /// [`Recogniser::forecast`] that stops with [`Error::Cancelled`] when `cancel` asks.
    pub fn forecast_with(&self, horizon: usize, cancel: &Cancel) -> Result<Sequence> {
        Srnpb::check_steps("horizon", horizon)?;
        if self.rows == 0 {
            return Err(Error::EmptySequence {
                label: String::new(),
            });
        }
        let dim = self.codec.dim;
        let r = self.rows - 1;
        let mut st = self.st.clone();
        st.assume_heading(&self.start_steps[self.nearest().label]);
        let mut ctx = self.pred_ctx.clone();
        let input = self.inputs[r * dim..(r + 1) * dim].to_vec();
        roll_out(
            &self.net,
            &self.codec,
            &mut st,
            &mut ctx,
            input,
            &self.p,
            horizon,
            cancel,
        )
    }
}
