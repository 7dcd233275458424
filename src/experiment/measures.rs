//! Measures of the experiment beyond the core's metrics: pooled one-step error, multi-step
//! forecast scores, label fractions and switch delays over chained walks.

use srnpb_core::paper::family;
use srnpb_core::{
    Model, RecogniserOptions, Recognition, Sequence, constant_velocity, one_step_rmse, rmse,
};

use crate::cli::error::{Result, usage};

/// One RMSE over all coordinates from per-coordinate RMSEs (same number of rows each).
pub fn pooled(per_coordinate: &[f64]) -> f64 {
    let n = per_coordinate.len().max(1) as f64;
    (per_coordinate.iter().map(|e| e * e).sum::<f64>() / n).sqrt()
}

/// Fraction of the steps from `window` on whose nearest trained pattern is `label`
/// (NaN when the sequence is no longer than the window).
pub fn label_fraction(rec: &Recognition, label: &str, labels: &[String], window: usize) -> f64 {
    let steps = rec.labels.get(window..).unwrap_or(&[]);
    let hits = steps
        .iter()
        .filter(|&&i| labels.get(i).is_some_and(|l| l == label))
        .count();
    hits as f64 / steps.len() as f64
}

/// How online recognition did on one walk.
#[derive(Clone, Copy, Debug)]
pub struct Online {
    /// One-step RMSE (m, both coordinates pooled) of the prediction, PB adapted online.
    pub rmse1: f64,
    /// Same for constant velocity.
    pub cv1: f64,
    /// Fraction of steps after the first window labelled with the walk's family.
    pub recog_frac: f64,
}

/// Score `rec`, the online recognition by `model` of `seq`, a walk named `walk`.
pub fn online(model: &Model, walk: &str, seq: &Sequence, rec: &Recognition) -> Result<Online> {
    Ok(Online {
        rmse1: pooled(&one_step_rmse(seq, &rec.prediction)?),
        cv1: pooled(&one_step_rmse(seq, &constant_velocity(seq))?),
        recog_frac: label_fraction(rec, family(walk), model.labels(), model.config().window),
    })
}

/// Where multi-step forecasts are scored: after `first` observed rows, then every `stride`.
#[derive(Clone, Copy, Debug)]
pub struct ForecastPlan {
    /// Rows observed before the first forecast.
    pub first: usize,
    /// Rows forecast each time.
    pub horizon: usize,
    /// Rows between forecast starts.
    pub stride: usize,
}

/// The plan: 30 steps (about 1 s) after 60 observed, starts every 10 steps.
pub const FORECAST: ForecastPlan = ForecastPlan {
    first: 60,
    horizon: 30,
    stride: 10,
};

impl ForecastPlan {
    fn starts(self, len: usize) -> impl Iterator<Item = usize> {
        (self.first..)
            .step_by(self.stride.max(1))
            .take_while(move |s| s + self.horizon <= len)
    }

    /// Mean pooled RMSE (m) of `forecast(s)` (the rows predicted after observing `s` rows)
    /// against the rows that followed (NaN when the sequence is too short for one forecast).
    fn score(
        self,
        seq: &Sequence,
        mut forecast: impl FnMut(usize) -> Result<Sequence>,
    ) -> Result<f64> {
        let d = seq.dim();
        let (mut sum, mut n) = (0.0, 0usize);
        for s in self.starts(seq.len()) {
            let actual = Sequence::new(d, seq.as_slice()[s * d..(s + self.horizon) * d].to_vec())?;
            sum += pooled(&rmse(&actual, &forecast(s)?)?);
            n += 1;
        }
        Ok(if n == 0 { f64::NAN } else { sum / n as f64 })
    }

    /// The network's score: one online recogniser runs over the walk; at each start it
    /// forecasts in closed loop from its current PB and context.
    pub fn network(self, model: &Model, seq: &Sequence, opts: &RecogniserOptions) -> Result<f64> {
        let mut rec = model.recogniser(opts)?;
        let mut seen = 0;
        self.score(seq, |s| {
            while seen < s {
                rec.observe(seq.row(seen))?;
                seen += 1;
            }
            Ok(rec.forecast(self.horizon)?)
        })
    }

    /// The constant-velocity extrapolation's score: x_{s+k} = x_{s-1} + (k+1) (x_{s-1} - x_{s-2}).
    pub fn constant_velocity(self, seq: &Sequence) -> Result<f64> {
        self.score(seq, |s| extrapolate(seq, s, self.horizon))
    }
}

/// Constant-velocity extrapolation of the `horizon` rows after the first `observed` rows of `seq`:
/// x_{s+k} = x_{s-1} + (k+1) (x_{s-1} - x_{s-2}).
pub fn extrapolate(seq: &Sequence, observed: usize, horizon: usize) -> Result<Sequence> {
    if observed == 0 || observed > seq.len() {
        return Err(usage(format!(
            "cannot extrapolate after {observed} of {} rows",
            seq.len()
        )));
    }
    let d = seq.dim();
    let (last, before) = (seq.row(observed - 1), seq.row(observed.saturating_sub(2)));
    let rows = (1..=horizon)
        .flat_map(|k| (0..d).map(move |j| last[j] + k as f64 * (last[j] - before[j])))
        .collect();
    Ok(Sequence::new(d, rows)?)
}

/// Walks fed one after another, each translated to continue from where the last ended.
pub struct Chain {
    /// The whole stream.
    pub seq: Sequence,
    /// Row at which each walk starts in the stream.
    pub starts: Vec<usize>,
}

impl Chain {
    /// Chain `walks`; a walk's first row is dropped after the first walk, since it would repeat
    /// the previous walk's last position.
    pub fn new(walks: &[&Sequence]) -> Result<Chain> {
        let d = walks
            .first()
            .map(|w| w.dim())
            .ok_or_else(|| usage("no walks to chain"))?;
        let mut data: Vec<f64> = Vec::new();
        let mut starts = Vec::with_capacity(walks.len());
        for w in walks {
            if w.dim() != d || w.is_empty() {
                return Err(usage("chained walks must be non-empty and of one width"));
            }
            let (skip, offset): (usize, Vec<f64>) = if data.is_empty() {
                (0, vec![0.0; d])
            } else {
                let end = &data[data.len() - d..];
                (1, (0..d).map(|j| end[j] - w.row(0)[j]).collect())
            };
            starts.push(data.len() / d);
            for t in skip..w.len() {
                data.extend(w.row(t).iter().zip(&offset).map(|(v, o)| v + o));
            }
        }
        Ok(Chain {
            seq: Sequence::new(d, data)?,
            starts,
        })
    }

    /// The row range of walk `i` in the stream.
    pub fn segment(&self, i: usize) -> std::ops::Range<usize> {
        let end = self.starts.get(i + 1).copied().unwrap_or(self.seq.len());
        self.starts[i]..end
    }

    /// Steps after the start of walk `i` until the label is `label` and stays so for `hold`
    /// steps (or to the end of the walk); None if it never does.
    pub fn switch_steps(
        &self,
        i: usize,
        rec: &Recognition,
        label: &str,
        labels: &[String],
        hold: usize,
    ) -> Option<usize> {
        let seg = self.segment(i);
        let is = |t: usize| labels.get(rec.labels[t]).is_some_and(|l| l == label);
        seg.clone()
            .find(|&t| (t..(t + hold).min(seg.end)).all(is))
            .map(|t| t - seg.start)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seq(rows: &[[f64; 2]]) -> Sequence {
        Sequence::from_xy(rows).unwrap()
    }

    fn recognition(labels: Vec<usize>) -> Recognition {
        let n = labels.len();
        Recognition {
            n_pb: 1,
            pb: vec![0.0; n],
            prediction: Sequence::new(2, vec![0.0; 2 * n]).unwrap(),
            labels,
            distance: vec![0.0; n],
            confidence: vec![1.0; n],
        }
    }

    #[test]
    fn pooled_error_is_the_rms_over_coordinates() {
        assert!((pooled(&[3.0, 4.0]) - 12.5f64.sqrt()).abs() < 1e-12);
        assert_eq!(pooled(&[0.5]), 0.5);
    }

    #[test]
    fn constant_velocity_is_exact_on_a_straight_constant_speed_walk() {
        let rows: Vec<[f64; 2]> = (0..120)
            .map(|t| [0.01 * t as f64, 0.002 * t as f64])
            .collect();
        let s = seq(&rows);
        let score = FORECAST.constant_velocity(&s).unwrap();
        assert!(score < 1e-12, "{score}");
        // Starts 60, 70, 80, 90 fit in 120 rows; 100 does not (100 + 30 > 120).
        assert_eq!(
            FORECAST.starts(120).collect::<Vec<_>>(),
            vec![60, 70, 80, 90]
        );
        let short = seq(&rows[..80]);
        assert!(FORECAST.constant_velocity(&short).unwrap().is_nan());
        let ahead = extrapolate(&s, 10, 2).unwrap();
        assert_eq!(ahead.as_slice().len(), 4);
        assert!((ahead.row(1)[0] - 0.11).abs() < 1e-12 && (ahead.row(1)[1] - 0.022).abs() < 1e-12);
        assert!(extrapolate(&s, 0, 2).is_err() && extrapolate(&s, 121, 2).is_err());
    }

    #[test]
    fn constant_velocity_misses_a_turn_by_a_known_amount() {
        // Walk along x for 60 rows, then along y: the extrapolation keeps going along x.
        let mut rows: Vec<[f64; 2]> = (0..60).map(|t| [t as f64, 0.0]).collect();
        rows.extend((1..=30).map(|k| [59.0, k as f64]));
        let plan = ForecastPlan {
            first: 60,
            horizon: 30,
            stride: 10,
        };
        let got = plan.constant_velocity(&seq(&rows)).unwrap();
        // Error at step k: (k, -k) -> sqrt(2) k per row; pooled over 2 coordinates: k.
        let want = ((1..=30).map(|k| (k * k) as f64).sum::<f64>() / 30.0).sqrt();
        assert!((got - want).abs() < 1e-9, "{got} vs {want}");
    }

    #[test]
    fn chain_continues_each_walk_from_the_last_end() {
        let a = seq(&[[0.0, 0.0], [1.0, 0.0]]);
        let b = seq(&[[5.0, 5.0], [5.0, 6.0], [5.0, 7.0]]);
        let c = Chain::new(&[&a, &b]).unwrap();
        assert_eq!(c.starts, vec![0, 2]);
        assert_eq!(c.seq.as_slice(), &[0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 2.0]);
        assert_eq!(c.segment(1), 2..4);
    }

    #[test]
    fn switch_steps_and_label_fraction() {
        let a = seq(&[[0.0, 0.0]; 6]);
        let b = seq(&[[0.0, 0.0]; 7]);
        let chain = Chain::new(&[&a, &b]).unwrap();
        assert_eq!(chain.segment(1), 6..12);
        let labels = vec!["a".to_string(), "b".to_string()];
        // Segment 1: a a b a b b -> stays "b" for 2 steps from offset 4.
        let rec = recognition(vec![0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 1, 1]);
        assert_eq!(chain.switch_steps(1, &rec, "b", &labels, 2), Some(4));
        assert_eq!(chain.switch_steps(1, &rec, "b", &labels, 1), Some(2));
        assert_eq!(chain.switch_steps(0, &rec, "b", &labels, 1), None);
        assert_eq!(chain.switch_steps(0, &rec, "a", &labels, 3), Some(0));
        assert!((label_fraction(&rec, "b", &labels, 8) - 0.75).abs() < 1e-12);
        assert!(label_fraction(&rec, "b", &labels, 12).is_nan());
    }
}
