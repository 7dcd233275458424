//! A trained model: weights, scaler, PB per label; prediction, generation and nearest pattern.

#[cfg(test)]
mod generation_tests;
mod train;

pub use train::{train, train_with};

use crate::cancel::Cancel;
use crate::classify::Classification;
use crate::classify::ShapeNet;
use crate::config::{Config, Encoding};
use crate::error::{Error, Result, check_network_rows};
use crate::evidence::Evidence;
use crate::generate::{CourseFit, CourseNet};
use crate::net::Workspace;
use crate::recognise::{Recogniser, RecogniserOptions, Recognition};
use crate::sequence::Sequence;
use crate::srnpb::{
    Nearest, Srnpb, TrainingMeta, check_sample_period, check_unit, nearest, roll_out,
};
use crate::train::rms_step;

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

/// A trained SRNPB/RNNPB model: the time network that predicts and recognises, the shape
/// networks that classify whole recordings and the course networks that generate from a label.
#[derive(Clone, Debug)]
pub struct Model {
    /// The time network, trained one step ahead on the recordings as given.
    pub(crate) time: Srnpb,
    /// The network whole-recording classification runs ([`Model::classify`]); None with fewer
    /// than two labels.
    pub(crate) shape: Option<Box<ShapeNet>>,
    /// The networks generation from a label runs ([`Model::generate`]); None when trained with
    /// `course_networks` 0 or by an older srnpb.
    pub(crate) course: Option<Box<CourseNet>>,
    /// The readout that names the pattern in recognition ([`crate::LabelRule::Evidence`]); None
    /// with fewer than two labels or from an older srnpb.
    pub(crate) evidence: Option<Box<Evidence>>,
    /// Read from a version 2 file, which has no checksum: damage or an edit went unnoticed.
    pub(crate) unchecked: bool,
}

impl Model {
    /// A model of the time network alone, before its shape and course networks are trained.
    pub(crate) fn of(time: Srnpb) -> Model {
        Model {
            time,
            shape: None,
            course: None,
            evidence: None,
            unchecked: false,
        }
    }

    /// Whether the model was read from a file without a checksum (version 2), so that a damaged
    /// or edited file went unnoticed: callers should warn. Saving it writes a sealed file.
    pub fn unchecked(&self) -> bool {
        self.unchecked
    }

    /// The configuration it was trained with.
    pub fn config(&self) -> &Config {
        &self.time.config
    }

    /// Trained labels, in training order.
    pub fn labels(&self) -> &[String] {
        &self.time.labels
    }

    /// Width of a position row (2 for walks).
    pub fn dim(&self) -> usize {
        self.time.codec.dim
    }

    /// The trained PB outputs p of `label`.
    pub fn pb(&self, label: &str) -> Result<Vec<f64>> {
        Ok(self.time.pb_p[self.time.label_index(label)?].clone())
    }

    /// Whether generation from a label runs the course networks (see [`Model::generate`]).
    pub fn has_course_networks(&self) -> bool {
        self.course.is_some()
    }

    /// Training metadata.
    pub fn meta(&self) -> &TrainingMeta {
        &self.time.meta
    }

    /// Seconds between the rows the model was trained on, if known.
    pub fn sample_period(&self) -> Option<f64> {
        self.time.meta.sample_period
    }

    /// Records the sample period of the training data (None: unknown); finite and > 0.
    pub fn set_sample_period(&mut self, period: Option<f64>) -> Result<()> {
        check_sample_period(period)?;
        self.time.meta.sample_period = period;
        Ok(())
    }

    /// Unit of the positions the model was trained on, if named.
    pub fn unit(&self) -> Option<&str> {
        self.time.meta.unit.as_deref()
    }

    /// What summaries call the positions' unit: the recorded one, else "data units".
    pub fn unit_or_default(&self) -> &str {
        self.unit().unwrap_or("data units")
    }

    /// Records the unit of the training positions (None: unnamed); see [`TrainingMeta::unit`].
    pub fn set_unit(&mut self, unit: Option<&str>) -> Result<()> {
        check_unit(unit)?;
        self.time.meta.unit = unit.map(str::to_string);
        Ok(())
    }

    /// Validates a PB choice and returns PB outputs p.
    pub(crate) fn resolve_pb(&self, pb: &PbChoice) -> Result<Vec<f64>> {
        match pb {
            PbChoice::Label(label) => self.pb(label),
            PbChoice::Vector(p) => {
                self.time.check_pb(p, "pb")?;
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

    /// One-step-ahead prediction with a fixed PB; row t predicts `seq[t + 1]` (metres).
    pub fn predict(&self, seq: &Sequence, pb: &PbChoice) -> Result<Sequence> {
        self.time.check_seq(seq, "sequence to predict")?;
        let p = self.resolve_pb(pb)?;
        let (dim, n) = (self.dim(), seq.len());
        let units = self.time.codec.encode_all(seq.as_slice());
        check_network_rows("sequence in network units (steps overflow)", &units, dim)?;
        let mut ws = Workspace::new(&self.time.net.shape, n);
        self.time
            .net
            .forward(&mut ws, &units, n, &p, &vec![0.0; self.time.net.shape.n_c]);
        let mut st = self.time.codec.state();
        let mut scratch = vec![0.0; dim];
        let mut out = vec![0.0; n * dim];
        for t in 0..n {
            self.time.codec.encode(&mut st, seq.row(t), &mut scratch);
            self.time.codec.decode(
                &st,
                ws.out(&self.time.net.shape, t),
                &mut out[t * dim..(t + 1) * dim],
            );
        }
        Ok(Sequence::from_parts(dim, out))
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
        self.time.check_seq(primer, "primer")?;
        Srnpb::check_steps("steps", steps)?;
        match (pb, &self.course) {
            (PbChoice::Label(label), Some(course)) => {
                let pbs = course.label_pbs(self.time.label_index(label)?);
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
            PbChoice::Label(label) => self.time.label_index(label)?,
            _ => nearest(&self.time.pb_p, &p).label,
        };
        let dim = self.dim();
        let still = self
            .time
            .codec
            .first_step(primer.as_slice())
            .iter()
            .all(|v| *v == 0.0);
        if self.time.config.encoding != Encoding::Egocentric || !still {
            return self.roll_from(&p, like, primer, steps, cancel);
        }
        // A walk from rest sways before it moves; a heading guessed from one step sets off the
        // wrong way, so the pattern's own start is replayed until the closed loop takes over.
        let origin = primer.row(primer.len() - 1);
        let lead: Vec<f64> = self.time.start_rows[like]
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
        let shape = self.time.net.shape;
        let units = self.time.codec.encode_all(primer.as_slice());
        check_network_rows("primer in network units (steps overflow)", &units, dim)?;
        let mut st = self.time.codec.state();
        let mut scratch = vec![0.0; dim];
        for t in 0..n {
            self.time.codec.encode(&mut st, primer.row(t), &mut scratch);
        }
        st.assume_heading(&self.time.codec.first_step(&self.time.start_rows[like]));
        let mut ctx = vec![0.0; shape.n_c];
        if n > 1 {
            let mut ws = Workspace::new(&shape, n - 1);
            self.time.net.forward(&mut ws, &units, n - 1, p, &ctx);
            ctx.copy_from_slice(ws.ctx_out(&shape, n - 2));
        }
        let input = units[(n - 1) * dim..].to_vec();
        roll_out(
            &self.time.net,
            &self.time.codec,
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
        self.time.check_seq(prefix, "forecast prefix")?;
        Srnpb::check_steps("horizon", horizon)?;
        let mut rec = self.recogniser(opts)?;
        for t in 0..prefix.len() {
            cancel.check()?;
            rec.observe(prefix.row(t))?;
        }
        rec.forecast_with(horizon, cancel)
    }

    /// An online recogniser (weights frozen, PB moving) with the model's or the given settings.
    pub fn recogniser(&self, opts: &RecogniserOptions) -> Result<Recogniser> {
        Recogniser::new(&self.time, self.evidence.as_deref(), opts)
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
        Recognition::of(&self.time, self.evidence.as_deref(), seq, opts, cancel)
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
        self.time.config.window.clamp(1, rows.max(2) - 1)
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
        self.time.check_seq(observed, "observed walk")?;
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
        course.fit(observed, primer, &self.time.labels, cancel)
    }

    /// How many times longer the steps of `seq` are than the model's training steps (RMS, over
    /// the first rows of each label's recording the model keeps), when that is beyond 100 times
    /// either way: a walk in another unit than the model's (metres for pixels), whose results
    /// mean nothing. None within that, or for a walk that does not move.
    pub fn foreign_steps(&self, seq: &Sequence) -> Option<f64> {
        let dim = self.dim();
        let moves = |s: &[f64]| {
            s.chunks_exact(dim)
                .zip(s.chunks_exact(dim).skip(1))
                .any(|(a, b)| a != b)
        };
        let trained: Vec<&[f64]> = self
            .time
            .start_rows
            .iter()
            .map(Vec::as_slice)
            .filter(|s| moves(s))
            .collect();
        if trained.is_empty() || seq.dim() != dim || !moves(seq.as_slice()) {
            return None;
        }
        let ratio = rms_step(&[seq.as_slice()], dim) / rms_step(&trained, dim);
        (ratio.is_finite() && !(1e-2..=1e2).contains(&ratio)).then_some(ratio)
    }

    /// The trained pattern nearest to PB outputs `pb`.
    pub fn nearest(&self, pb: &[f64]) -> Result<Nearest> {
        self.time.check_pb(pb, "pb")?;
        Ok(nearest(&self.time.pb_p, pb))
    }
}

impl Model {
    /// The trained label a whole recording is, by the shape network (`classify/shape.rs`): the
    /// recording is resampled by arc length, centred and scaled, then regenerated in closed loop
    /// from its first point with each label's trained PB clamped, by each of the shape networks;
    /// the label is the one that regenerates it best on average, every network's errors divided
    /// by its training fit (the median error of a training recording under its own label), the
    /// confidences a softmax of the negative averaged errors.
    /// The same label for any scale, position, sampling rate or drawing speed.
    ///
    /// For recordings without a gait (pen strokes), whose evidence readout sees the outline of
    /// everything seen, the readout's confidence after the whole recording multiplies the shape
    /// networks' (G1: 0.968 by the shape networks alone, 0.929 by the readout, 0.976 both).
    ///
    /// For a movement still going on, read [`Model::recognise`]'s last label instead: the shape
    /// networks compare whole shapes (G1 on the first half of each stroke: 0.07 here, 0.80 by
    /// the recogniser's evidence readout).
    ///
    /// Fitting the PB to the recording by Gauss-Newton instead (weights frozen, from each of the
    /// three best labels' PBs) and labelling by the error reached was measured worse on G1
    /// (0.63-0.67 against 0.87-0.89): the PB space is flexible enough that a wrong label's
    /// region fits nearly as well, so the fitted error stops telling shapes apart.
    pub fn classify(&self, seq: &Sequence) -> Result<Classification> {
        self.classify_with(seq, &Cancel::NEVER)
    }

    /// [`Model::classify`] that stops with [`Error::Cancelled`] when `cancel` asks (checked
    /// before each label's regeneration).
    pub fn classify_with(&self, seq: &Sequence, cancel: &Cancel) -> Result<Classification> {
        self.time.check_seq(seq, "sequence to classify")?;
        let shape = self.shape.as_ref().ok_or_else(|| {
            Error::ModelFormat(
                "this model has no shape network (trained with fewer than two labels, with \
                 shape_networks 0, or by an older srnpb): retrain it with two or more labels to \
                 classify"
                    .into(),
            )
        })?;
        let whole = self.evidence.as_ref().and_then(|e| e.after_whole(seq));
        shape.classify(&self.time.labels, seq, whole.as_deref(), cancel)
    }
}
