//! A trained model: weights, scaler, PB per label; prediction, generation and nearest pattern.

use serde::{Deserialize, Serialize};

use crate::cancel::Cancel;
use crate::config::{Activation, Config, Encoding};
use crate::course::{CourseFit, CourseNet};
use crate::encoding::{Codec, CodecState};
use crate::error::{Error, Result, check_finite, check_network_rows};
use crate::network::{Net, Workspace};
use crate::recognise::{Recogniser, RecogniserOptions, Recognition};
use crate::sequence::Sequence;
use crate::shape::ShapeNet;

/// Most rows generation and forecasting produce in one call.
pub const MAX_STEPS: usize = 10_000_000;

/// Which PB to run the network with.
#[derive(Clone, Debug, PartialEq)]
pub enum PbChoice {
    /// The PB a label was trained with.
    Label(String),
    /// PB outputs p (one per PB unit).
    Vector(Vec<f64>),
    /// PB outputs of each course network, e.g. [`CourseFit::pbs`] from [`Model::fit_course`]:
    /// generation runs the course networks with them.
    Course(Vec<Vec<f64>>),
}

/// How training went.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainingMeta {
    /// Epochs run.
    pub epochs: usize,
    /// Loss of the last epoch (mean squared error, network units); NaN before any epoch
    /// (written as null in JSON).
    #[serde(deserialize_with = "null_as_nan")]
    pub final_loss: f64,
    /// Initialisation seed.
    pub seed: u64,
    /// Loss of every epoch.
    pub loss_history: Vec<f64>,
    /// Training ended before the configured epochs (observer stop or loss target reached).
    pub stopped_early: bool,
    /// Seconds between the rows the model was trained on, when known: walks at another period
    /// must be resampled to it, the model learned dynamics per step.
    #[serde(default)]
    pub sample_period: Option<f64>,
    /// Unit of the positions (`m`, `mm`, `px`, ...), when the trainer named one: summaries say
    /// it, and "data units" without it.
    #[serde(default)]
    pub unit: Option<String>,
}

/// Longest unit name a model records.
pub const MAX_UNIT_CHARS: usize = 32;

/// Refuses a unit name that is empty, too long, or holds control characters or commas (it is
/// printed in summaries and CSV headers).
pub fn check_unit(unit: Option<&str>) -> Result<()> {
    match unit {
        Some(u)
            if u.trim().is_empty()
                || u.trim() != u
                || u.chars().count() > MAX_UNIT_CHARS
                || u.chars().any(|c| c.is_control() || c == ',') =>
        {
            Err(Error::param(
                "unit",
                u,
                &format!(
                    "must be 1 to {MAX_UNIT_CHARS} characters without surrounding spaces, \
                     commas or control characters"
                ),
            ))
        }
        _ => Ok(()),
    }
}

/// Refuses a sample period that is not finite and positive.
pub(crate) fn check_sample_period(period: Option<f64>) -> Result<()> {
    match period {
        Some(p) if !(p.is_finite() && p > 0.0) => {
            Err(Error::param("sample_period", p, "must be finite and > 0"))
        }
        _ => Ok(()),
    }
}

/// Reads a number, or null (how serde_json writes NaN) as NaN.
fn null_as_nan<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// The trained pattern nearest to a PB vector.
#[derive(Clone, Debug, PartialEq)]
pub struct Nearest {
    /// Index into [`Model::labels`].
    pub label: usize,
    /// Euclidean distance in PB output space.
    pub distance: f64,
    /// Inverse-square-distance weights over labels, summing to one.
    pub confidence: Vec<f64>,
}

/// A trained SRNPB/RNNPB model.
#[derive(Clone, Debug)]
pub struct Model {
    pub(crate) config: Config,
    pub(crate) net: Net,
    pub(crate) codec: Codec,
    pub(crate) labels: Vec<String>,
    pub(crate) pb_u: Vec<Vec<f64>>,
    pub(crate) pb_p: Vec<Vec<f64>>,
    /// The first rows of each label's first training sequence, relative to its first row
    /// (metres, row-major): how the pattern sets off, for a closed loop from one start position.
    pub(crate) start_rows: Vec<Vec<f64>>,
    pub(crate) meta: TrainingMeta,
    /// The network whole-recording classification runs ([`Model::classify`]); None with fewer
    /// than two labels.
    pub(crate) shape: Option<Box<ShapeNet>>,
    /// The networks generation from a label runs ([`Model::generate`]); None when trained with
    /// `course_networks` 0 or by an older srnpb.
    pub(crate) course: Option<Box<CourseNet>>,
}

impl Model {
    pub(crate) fn from_parts(
        config: Config,
        net: Net,
        codec: Codec,
        labels: Vec<String>,
        pb_u: Vec<Vec<f64>>,
        start_rows: Vec<Vec<f64>>,
        meta: TrainingMeta,
    ) -> Model {
        let pb_p = pb_u
            .iter()
            .map(|u| {
                let mut p = vec![0.0; u.len()];
                net.squash(u, &mut p);
                p
            })
            .collect();
        Model {
            config,
            net,
            codec,
            labels,
            pb_u,
            pb_p,
            start_rows,
            meta,
            shape: None,
            course: None,
        }
    }

    /// The configuration it was trained with.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// Trained labels, in training order.
    pub fn labels(&self) -> &[String] {
        &self.labels
    }

    /// Width of a position row (2 for walks).
    pub fn dim(&self) -> usize {
        self.codec.dim
    }

    /// The trained PB outputs p of `label`.
    pub fn pb(&self, label: &str) -> Result<Vec<f64>> {
        Ok(self.pb_p[self.label_index(label)?].clone())
    }

    /// Whether generation from a label runs the course networks (see [`Model::generate`]).
    pub fn has_course_networks(&self) -> bool {
        self.course.is_some()
    }

    /// Training metadata.
    pub fn meta(&self) -> &TrainingMeta {
        &self.meta
    }

    /// Seconds between the rows the model was trained on, if known.
    pub fn sample_period(&self) -> Option<f64> {
        self.meta.sample_period
    }

    /// Records the sample period of the training data (None: unknown); finite and > 0.
    pub fn set_sample_period(&mut self, period: Option<f64>) -> Result<()> {
        check_sample_period(period)?;
        self.meta.sample_period = period;
        Ok(())
    }

    /// Unit of the positions the model was trained on, if named.
    pub fn unit(&self) -> Option<&str> {
        self.meta.unit.as_deref()
    }

    /// What summaries call the positions' unit: the recorded one, else "data units".
    pub fn unit_or_default(&self) -> &str {
        self.unit().unwrap_or("data units")
    }

    /// Records the unit of the training positions (None: unnamed); see [`TrainingMeta::unit`].
    pub fn set_unit(&mut self, unit: Option<&str>) -> Result<()> {
        check_unit(unit)?;
        self.meta.unit = unit.map(str::to_string);
        Ok(())
    }

    pub(crate) fn label_index(&self, label: &str) -> Result<usize> {
        self.labels
            .iter()
            .position(|l| l == label)
            .ok_or_else(|| Error::UnknownLabel(label.to_string()))
    }

    /// Validates a PB choice and returns PB outputs p.
    pub(crate) fn resolve_pb(&self, pb: &PbChoice) -> Result<Vec<f64>> {
        match pb {
            PbChoice::Label(label) => self.pb(label),
            PbChoice::Vector(p) => {
                self.check_pb(p, "pb")?;
                Ok(p.clone())
            }
            PbChoice::Course(_) => Err(Error::param(
                "pb",
                "course PBs",
                "course PBs drive only generation with the course networks; give a label or a \
                 PB vector",
            )),
        }
    }

    /// The one rule for PB vectors given from outside (`generate`, `predict`, `nearest`,
    /// `start_pb`): as many values as PB units, each inside the open range of the PB squash
    /// ((-1, 1) for tanh, (0, 1) for logistic, any finite value for linear), the values a
    /// PB output can take. Nothing is clipped.
    pub(crate) fn check_pb(&self, p: &[f64], name: &'static str) -> Result<()> {
        if p.len() != self.config.pb {
            return Err(Error::PbLength {
                expected: self.config.pb,
                got: p.len(),
            });
        }
        check_finite("PB vector", p)?;
        let (inside, range): (fn(f64) -> bool, &str) = match self.config.pb_squash {
            Activation::Linear => return Ok(()),
            Activation::Tanh => (|v| v.abs() < 1.0, "(-1, 1) of the tanh"),
            Activation::Logistic => (|v| v > 0.0 && v < 1.0, "(0, 1) of the logistic"),
        };
        match p.iter().position(|&v| !inside(v)) {
            Some(k) => Err(Error::param(
                name,
                p[k],
                &format!("value {k} lies outside the open range {range} PB squash"),
            )),
            None => Ok(()),
        }
    }

    /// PB internal values u for outputs p (the inverse squash); p must pass [`Model::check_pb`].
    pub(crate) fn pb_internal(&self, p: &[f64]) -> Result<Vec<f64>> {
        self.check_pb(p, "start_pb")?;
        Ok(p.iter()
            .map(|&v| match self.config.pb_squash {
                Activation::Linear => v,
                Activation::Tanh => v.atanh(),
                Activation::Logistic => (v / (1.0 - v)).ln(),
            })
            .collect())
    }

    pub(crate) fn check_seq(&self, seq: &Sequence, what: &str) -> Result<()> {
        if seq.dim() != self.dim() {
            return Err(Error::WidthMismatch {
                what: what.to_string(),
                expected: self.dim(),
                got: seq.dim(),
            });
        }
        if seq.is_empty() {
            return Err(Error::EmptySequence {
                label: String::new(),
            });
        }
        Ok(())
    }

    /// One-step-ahead prediction with a fixed PB; row t predicts `seq[t + 1]` (metres).
    pub fn predict(&self, seq: &Sequence, pb: &PbChoice) -> Result<Sequence> {
        self.check_seq(seq, "sequence to predict")?;
        let p = self.resolve_pb(pb)?;
        let (dim, n) = (self.dim(), seq.len());
        let units = self.codec.encode_all(seq.as_slice());
        check_network_rows("sequence in network units (steps overflow)", &units, dim)?;
        let mut ws = Workspace::new(&self.net.shape, n);
        self.net
            .forward(&mut ws, &units, n, &p, &vec![0.0; self.net.shape.n_c]);
        let mut st = self.codec.state();
        let mut scratch = vec![0.0; dim];
        let mut out = vec![0.0; n * dim];
        for t in 0..n {
            self.codec.encode(&mut st, seq.row(t), &mut scratch);
            self.codec.decode(
                &st,
                ws.out(&self.net.shape, t),
                &mut out[t * dim..(t + 1) * dim],
            );
        }
        Ok(Sequence::from_parts(dim, out))
    }

    /// Refuses step counts that could not be allocated.
    pub(crate) fn check_steps(name: &'static str, steps: usize) -> Result<()> {
        if steps > MAX_STEPS {
            return Err(Error::param(
                name,
                steps,
                &format!("must be at most {MAX_STEPS} rows"),
            ));
        }
        Ok(())
    }

    /// Closed-loop generation: the primer (>= 1 row, its first row the start position) warms the
    /// context; returns the `steps` rows after it. When the primer shows no direction of travel
    /// (egocentric encoding, one row or standing still), the walk sets off as the trained sequence
    /// of the label did (or of the label nearest to a PB vector): its first rows, shifted to the
    /// primer's last position, are the first rows returned and prime the closed loop.
    pub fn generate(&self, pb: &PbChoice, steps: usize, primer: &Sequence) -> Result<Sequence> {
        self.generate_with(pb, steps, primer, &Cancel::NEVER)
    }

    /// [`Model::generate`] that stops with [`Error::Cancelled`] when `cancel` asks.
    pub fn generate_with(
        &self,
        pb: &PbChoice,
        steps: usize,
        primer: &Sequence,
        cancel: &Cancel,
    ) -> Result<Sequence> {
        self.check_seq(primer, "primer")?;
        Model::check_steps("steps", steps)?;
        match (pb, &self.course) {
            (PbChoice::Label(label), Some(course)) => {
                let pbs = course.label_pbs(self.label_index(label)?);
                return course.generate(&pbs, primer, steps, cancel);
            }
            (PbChoice::Course(pbs), _) => {
                let course = self.course_networks("pb", "course PBs")?;
                course.check_pbs(pbs)?;
                return course.generate(pbs, primer, steps, cancel);
            }
            _ => {}
        }
        let p = self.resolve_pb(pb)?;
        let like = match pb {
            PbChoice::Label(label) => self.label_index(label)?,
            _ => nearest(&self.pb_p, &p).label,
        };
        let dim = self.dim();
        let still = self
            .codec
            .first_step(primer.as_slice())
            .iter()
            .all(|v| *v == 0.0);
        if self.config.encoding != Encoding::Egocentric || !still {
            return self.roll_from(&p, like, primer, steps, cancel);
        }
        // A walk from rest sways before it moves; a heading guessed from one step sets off the
        // wrong way, so the pattern's own start is replayed until the closed loop takes over.
        let origin = primer.row(primer.len() - 1);
        let lead: Vec<f64> = self.start_rows[like]
            .chunks_exact(dim)
            .skip(1)
            .take(steps)
            .flat_map(|r| r.iter().zip(origin).map(|(a, o)| a + o))
            .collect();
        let mut primed = primer.as_slice().to_vec();
        primed.extend_from_slice(&lead);
        let rest = self.roll_from(
            &p,
            like,
            &Sequence::new(dim, primed)?,
            steps - lead.len() / dim,
            cancel,
        )?;
        let mut out = lead;
        out.extend_from_slice(rest.as_slice());
        Sequence::new(dim, out)
    }

    /// Closed loop for `steps` rows after `primer`, which warms the context.
    fn roll_from(
        &self,
        p: &[f64],
        like: usize,
        primer: &Sequence,
        steps: usize,
        cancel: &Cancel,
    ) -> Result<Sequence> {
        let (dim, n) = (self.dim(), primer.len());
        let shape = self.net.shape;
        let units = self.codec.encode_all(primer.as_slice());
        check_network_rows("primer in network units (steps overflow)", &units, dim)?;
        let mut st = self.codec.state();
        let mut scratch = vec![0.0; dim];
        for t in 0..n {
            self.codec.encode(&mut st, primer.row(t), &mut scratch);
        }
        st.assume_heading(&self.codec.first_step(&self.start_rows[like]));
        let mut ctx = vec![0.0; shape.n_c];
        if n > 1 {
            let mut ws = Workspace::new(&shape, n - 1);
            self.net.forward(&mut ws, &units, n - 1, p, &ctx);
            ctx.copy_from_slice(ws.ctx_out(&shape, n - 2));
        }
        let input = units[(n - 1) * dim..].to_vec();
        roll_out(
            &self.net,
            &self.codec,
            &mut st,
            &mut ctx,
            input,
            p,
            steps,
            cancel,
        )
    }

    /// Recognise `prefix` online, then predict `horizon` rows in closed loop from the recognised
    /// PB and the current context ("where is it heading").
    pub fn forecast(
        &self,
        prefix: &Sequence,
        horizon: usize,
        opts: &RecogniserOptions,
    ) -> Result<Sequence> {
        self.forecast_with(prefix, horizon, opts, &Cancel::NEVER)
    }

    /// [`Model::forecast`] that stops with [`Error::Cancelled`] when `cancel` asks.
    pub fn forecast_with(
        &self,
        prefix: &Sequence,
        horizon: usize,
        opts: &RecogniserOptions,
        cancel: &Cancel,
    ) -> Result<Sequence> {
        self.check_seq(prefix, "forecast prefix")?;
        Model::check_steps("horizon", horizon)?;
        let mut rec = self.recogniser(opts)?;
        for t in 0..prefix.len() {
            cancel.check()?;
            rec.observe(prefix.row(t))?;
        }
        rec.forecast_with(horizon, cancel)
    }

    /// An online recogniser (weights frozen, PB moving) with the model's or the given settings.
    pub fn recogniser(&self, opts: &RecogniserOptions) -> Result<Recogniser> {
        Recogniser::new(self, opts)
    }

    /// Runs the online recogniser over a whole sequence.
    pub fn recognise(&self, seq: &Sequence, opts: &RecogniserOptions) -> Result<Recognition> {
        self.recognise_with(seq, opts, &Cancel::NEVER)
    }

    /// [`Model::recognise`] that stops with [`Error::Cancelled`] when `cancel` asks (checked
    /// before every observation).
    pub fn recognise_with(
        &self,
        seq: &Sequence,
        opts: &RecogniserOptions,
        cancel: &Cancel,
    ) -> Result<Recognition> {
        self.check_seq(seq, "sequence to recognise")?;
        let mut rec = self.recogniser(opts)?;
        Recognition::run(&mut rec, seq, self.labels.len(), cancel)
    }

    /// The course networks, or an error on `name` (shown as `value`) saying the model has none.
    fn course_networks(&self, name: &'static str, value: &str) -> Result<&CourseNet> {
        self.course.as_deref().ok_or_else(|| {
            Error::param(
                name,
                value,
                "this model has no course networks (trained with course_networks 0)",
            )
        })
    }

    /// Rows of a walk of `rows` rows that prime a course generated to follow it: the
    /// recognition window, at least one, and one row left to generate.
    pub fn primer_rows(&self, rows: usize) -> usize {
        self.config.window.clamp(1, rows.max(2) - 1)
    }

    /// The course networks' PBs fitted to an observed walk: the course generated from
    /// [`PbChoice::Course`] with them after the walk's first `primer` rows follows the rest of
    /// it as closely as the course networks can (see [`CourseFit`]). For imitation: a walk
    /// between the trained patterns is reproduced, not replaced by the nearest pattern.
    pub fn fit_course(&self, observed: &Sequence, primer: usize) -> Result<CourseFit> {
        self.fit_course_with(observed, primer, &Cancel::NEVER)
    }

    /// [`Model::fit_course`] that stops with [`Error::Cancelled`] when `cancel` asks.
    pub fn fit_course_with(
        &self,
        observed: &Sequence,
        primer: usize,
        cancel: &Cancel,
    ) -> Result<CourseFit> {
        self.check_seq(observed, "observed walk")?;
        let course = self.course_networks("observed walk", "a walk")?;
        if primer == 0 || primer >= observed.len() {
            return Err(Error::param(
                "primer",
                primer,
                &format!(
                    "at least 1 primer row and one row after it: the walk has {}",
                    observed.len()
                ),
            ));
        }
        course.fit(observed, primer, &self.labels, cancel)
    }

    /// The trained pattern nearest to PB outputs `pb`.
    pub fn nearest(&self, pb: &[f64]) -> Result<Nearest> {
        self.check_pb(pb, "pb")?;
        Ok(nearest(&self.pb_p, pb))
    }
}

/// Nearest trained PB and inverse-square-distance confidences (scale-free, sum to one).
pub(crate) fn nearest(trained: &[Vec<f64>], p: &[f64]) -> Nearest {
    let mut confidence: Vec<f64> = trained
        .iter()
        .map(|q| q.iter().zip(p).map(|(a, b)| (a - b) * (a - b)).sum::<f64>())
        .collect();
    let (label, d2) =
        confidence
            .iter()
            .copied()
            .enumerate()
            .fold(
                (0, f64::INFINITY),
                |best, (i, d)| if d < best.1 { (i, d) } else { best },
            );
    if d2 == 0.0 {
        confidence
            .iter_mut()
            .enumerate()
            .for_each(|(i, c)| *c = if i == label { 1.0 } else { 0.0 });
    } else {
        confidence.iter_mut().for_each(|c| *c = 1.0 / *c);
        let sum: f64 = confidence.iter().sum();
        confidence.iter_mut().for_each(|c| *c /= sum);
    }
    Nearest {
        label,
        distance: d2.sqrt(),
        confidence,
    }
}

/// Closed loop from `input` (the encoded current observation) and the context entering it:
/// each output is decoded to a position, which is encoded as the next input.
#[allow(clippy::too_many_arguments)]
pub(crate) fn roll_out(
    net: &Net,
    codec: &Codec,
    st: &mut CodecState,
    ctx: &mut [f64],
    mut input: Vec<f64>,
    p: &[f64],
    steps: usize,
    cancel: &Cancel,
) -> Result<Sequence> {
    let dim = codec.dim;
    let shape = net.shape;
    let mut ws = Workspace::new(&shape, 1);
    let mut out = vec![0.0; steps * dim];
    for t in 0..steps {
        cancel.check_at(t)?;
        net.forward(&mut ws, &input, 1, p, ctx);
        let row = &mut out[t * dim..(t + 1) * dim];
        codec.decode(st, ws.out(&shape, 0), row);
        ctx.copy_from_slice(ws.ctx_out(&shape, 0));
        codec.encode(st, row, &mut input);
    }
    Ok(Sequence::from_parts(dim, out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_confidence_sums_to_one() {
        let trained = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![0.0, 2.0]];
        let n = nearest(&trained, &[0.9, 0.1]);
        assert_eq!(n.label, 1);
        assert!((n.distance - 0.02f64.sqrt()).abs() < 1e-15);
        assert!((n.confidence.iter().sum::<f64>() - 1.0).abs() < 1e-12);
        assert!(n.confidence[1] > 0.9);
        let exact = nearest(&trained, &[0.0, 2.0]);
        assert_eq!(
            (exact.label, exact.distance, exact.confidence.clone()),
            (2, 0.0, vec![0.0, 0.0, 1.0])
        );
    }
}
