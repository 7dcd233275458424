//! Multi-step forecast scores: a network's closed-loop forecasts against constant-velocity
//! extrapolation, both coordinates pooled.

use crate::error::{Error, Result};
use crate::metrics::rmse;
use crate::model::Model;
use crate::recognise::RecogniserOptions;
use crate::sequence::Sequence;

/// One RMSE over all coordinates from per-coordinate RMSEs (same number of rows each).
pub fn pooled(per_coordinate: &[f64]) -> f64 {
    let n = per_coordinate.len().max(1) as f64;
    (per_coordinate.iter().map(|e| e * e).sum::<f64>() / n).sqrt()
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

/// The experiment's plan: 30 steps (about 1 s) after 60 observed, starts every 10 steps.
pub const FORECAST: ForecastPlan = ForecastPlan {
    first: 60,
    horizon: 30,
    stride: 10,
};

impl ForecastPlan {
    /// Rows observed before each forecast of a sequence of `len` rows.
    pub fn starts(self, len: usize) -> impl Iterator<Item = usize> {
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
            rec.forecast(self.horizon)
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
        return Err(Error::param(
            "observed",
            observed,
            &format!(
                "must be between 1 and the {} rows of the sequence",
                seq.len()
            ),
        ));
    }
    let d = seq.dim();
    let (last, before) = (seq.row(observed - 1), seq.row(observed.saturating_sub(2)));
    let rows = (1..=horizon)
        .flat_map(|k| (0..d).map(move |j| last[j] + k as f64 * (last[j] - before[j])))
        .collect();
    Sequence::new(d, rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seq(rows: &[[f64; 2]]) -> Sequence {
        Sequence::from_xy(rows).unwrap()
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
}
