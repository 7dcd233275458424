//! One sample period per model: the unit of a recording's times, the period a training set
//! records, and every walk brought to a model's period before the model sees it. The command
//! line and the Python package both go through these, so a walk is treated the same in each.

use crate::error::{Error, Result};
use crate::model::Model;
use crate::resample::{resample, sample_period};
use crate::sequence::Sequence;

/// Relative difference of two sample periods above which a walk is resampled: below it the
/// model's per-step dynamics hardly change, and a recorder's clock may drift that much.
pub const PERIOD_TOLERANCE: f64 = 0.01;

/// The unit of a recording's times; periods are always stored in seconds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimeUnit {
    /// Seconds (`s`).
    Seconds,
    /// Milliseconds (`ms`), as mouse and pen logs usually write them.
    Milliseconds,
}

impl TimeUnit {
    /// The unit named `s` or `ms`.
    pub fn named(name: &str) -> Result<TimeUnit> {
        match name {
            "s" => Ok(TimeUnit::Seconds),
            "ms" => Ok(TimeUnit::Milliseconds),
            _ => Err(Error::param("time_unit", name, "must be \"s\" or \"ms\"")),
        }
    }

    /// The unit a time column's name says: `t_ms` / `time_ms` milliseconds, `t_s` / `time_s`
    /// seconds, anything else (`t`, `time`) none.
    pub fn of_column(name: &str) -> Option<TimeUnit> {
        let name = name.trim().to_ascii_lowercase();
        match name.as_str() {
            "t_ms" | "time_ms" => Some(TimeUnit::Milliseconds),
            "t_s" | "time_s" => Some(TimeUnit::Seconds),
            _ => None,
        }
    }

    /// The unit of a column named `column` read with `given` (an option or keyword, None when
    /// not given): the given one, else the name's, else seconds; a given unit the name
    /// contradicts (`t_ms` read as seconds) is an error.
    pub fn resolve(column: &str, given: Option<TimeUnit>) -> Result<TimeUnit> {
        match (TimeUnit::of_column(column), given) {
            (Some(named), Some(given)) if named != given => Err(Error::param(
                "time_unit",
                given.name(),
                &format!("contradicts the time column `{}`", column.trim()),
            )),
            (named, given) => Ok(given.or(named).unwrap_or(TimeUnit::Seconds)),
        }
    }

    /// `s` or `ms`.
    pub fn name(self) -> &'static str {
        match self {
            TimeUnit::Seconds => "s",
            TimeUnit::Milliseconds => "ms",
        }
    }

    /// Times in this unit converted to seconds in place (a division, so 10 ms is exactly the
    /// double nearest 0.01 s).
    pub fn to_seconds(self, times: &mut [f64]) {
        if self == TimeUnit::Milliseconds {
            for t in times {
                *t /= 1000.0;
            }
        }
    }
}

/// Whether a recording sampled every `own` seconds is resampled for `period`: they differ by
/// more than [`PERIOD_TOLERANCE`].
pub fn needs_resampling(own: f64, period: f64) -> bool {
    (own - period).abs() > PERIOD_TOLERANCE * period
}

/// A recording's rows and, when known, the time of each row in seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct Timed {
    /// Positions, one row per sample.
    pub seq: Sequence,
    /// Sample times (s), None for a recording without times.
    pub times: Option<Vec<f64>>,
}

impl Timed {
    /// Rows with their times (seconds; None: unknown); one time per row.
    pub fn new(seq: Sequence, times: Option<Vec<f64>>) -> Result<Timed> {
        if let Some(t) = &times
            && t.len() != seq.len()
        {
            return Err(Error::param(
                "t",
                t.len(),
                &format!("needs one time per row ({} rows)", seq.len()),
            ));
        }
        Ok(Timed { seq, times })
    }

    /// The median step of the times; None without times or with a single row.
    pub fn period(&self) -> Result<Option<f64>> {
        match &self.times {
            Some(t) if t.len() >= 2 => Ok(Some(sample_period(t)?)),
            _ => Ok(None),
        }
    }

    /// Resample to `period` when the recording's own period differs from it by more than
    /// [`PERIOD_TOLERANCE`]; returns the own period when it did. Without times: unchanged.
    pub fn conform(&mut self, period: f64) -> Result<Option<f64>> {
        let (Some(own), Some(times)) = (self.period()?, &self.times) else {
            return Ok(None);
        };
        if !needs_resampling(own, period) {
            return Ok(None);
        }
        let seq = resample(times, &self.seq, period)?;
        if seq.len() < 2 {
            return Err(Error::param(
                "t",
                own,
                &format!(
                    "steps of {own:e} s resampled to the model's {period:e} s leave {} of the \
                     walk's {} rows: are its times in another unit (--time-unit, time_unit=)?",
                    seq.len(),
                    self.seq.len()
                ),
            ));
        }
        let t0 = times[0];
        self.times = Some((0..seq.len()).map(|k| t0 + k as f64 * period).collect());
        self.seq = seq;
        Ok(Some(own))
    }

    /// [`Timed::conform`] to the model's sample period; unchanged when it has none.
    pub fn conform_to(&mut self, model: &Model) -> Result<Option<f64>> {
        match model.sample_period() {
            Some(p) => self.conform(p),
            None => Ok(None),
        }
    }
}

/// What [`conform_training`] settled.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainingPeriod {
    /// The sample period the model records (s), None when unknown.
    pub period: Option<f64>,
    /// Index and own period (s) of every recording resampled to it.
    pub resampled: Vec<(usize, f64)>,
}

/// The sample period a training set records, with every recording brought to it: the first
/// recording's period when every recording has times, else None (a guess would mislead
/// recognition).
pub fn conform_training<'a>(
    recordings: impl IntoIterator<Item = &'a mut Timed>,
) -> Result<TrainingPeriod> {
    let mut all: Vec<&mut Timed> = recordings.into_iter().collect();
    let period = match all.first() {
        Some(first) if all.iter().all(|r| r.times.is_some()) => first.period()?,
        _ => None,
    };
    let mut resampled = Vec::new();
    if let Some(p) = period {
        for (i, r) in all.iter_mut().enumerate().skip(1) {
            if let Some(own) = r.conform(p)? {
                resampled.push((i, own));
            }
        }
    }
    Ok(TrainingPeriod { period, resampled })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(n: usize, step: f64) -> Timed {
        let times: Vec<f64> = (0..n).map(|k| 0.5 + k as f64 * step).collect();
        let rows: Vec<[f64; 2]> = times.iter().map(|&t| [t.sin(), 2.0 * t]).collect();
        Timed::new(Sequence::from_xy(&rows).unwrap(), Some(times)).unwrap()
    }

    #[test]
    fn conform_resamples_only_beyond_the_tolerance() {
        let mut near = walk(50, 0.0323);
        let before = near.clone();
        assert_eq!(near.conform(0.032).unwrap(), None);
        assert_eq!(near, before);
        let mut slow = walk(50, 0.04);
        let own = slow.conform(0.032).unwrap().unwrap();
        assert!((own - 0.04).abs() < 1e-12);
        let t = slow.times.as_ref().unwrap();
        assert_eq!(slow.seq.len(), t.len());
        assert_eq!(
            t.len(),
            (49.0_f64 * 0.04 / 0.032 + 1e-9).floor() as usize + 1
        );
        assert!(t.windows(2).all(|w| (w[1] - w[0] - 0.032).abs() < 1e-12));
        assert_eq!(
            slow.period().unwrap().map(|p| (p - 0.032).abs() < 1e-12),
            Some(true)
        );
        // Without times nothing happens, whatever the period.
        let mut bare = Timed::new(walk(5, 1.0).seq, None).unwrap();
        assert_eq!(bare.conform(0.001).unwrap(), None);
        assert_eq!(bare.period().unwrap(), None);
    }

    #[test]
    fn training_takes_the_first_period_and_needs_every_time() {
        let mut set = [walk(40, 0.032), walk(40, 0.04), walk(40, 0.032)];
        let first = set[0].period().unwrap();
        let TrainingPeriod { period, resampled } = conform_training(set.iter_mut()).unwrap();
        assert_eq!(period, first);
        assert!((period.unwrap() - 0.032).abs() < 1e-12);
        assert_eq!(resampled.len(), 1);
        assert_eq!(resampled[0].0, 1);
        assert!((resampled[0].1 - 0.04).abs() < 1e-12);
        let mut mixed = vec![
            walk(40, 0.04),
            Timed::new(walk(40, 0.02).seq, None).unwrap(),
        ];
        let before = mixed.clone();
        let none = TrainingPeriod {
            period: None,
            resampled: vec![],
        };
        assert_eq!(conform_training(mixed.iter_mut()).unwrap(), none);
        assert_eq!(mixed, before);
        assert_eq!(conform_training(Vec::new()).unwrap(), none);
    }

    #[test]
    fn time_units_from_names_columns_and_options() {
        assert_eq!(TimeUnit::named("ms").unwrap(), TimeUnit::Milliseconds);
        assert_eq!(TimeUnit::named("s").unwrap(), TimeUnit::Seconds);
        assert!(matches!(
            TimeUnit::named("sec"),
            Err(Error::InvalidParameter {
                name: "time_unit",
                ..
            })
        ));
        let ms = Some(TimeUnit::Milliseconds);
        assert_eq!(TimeUnit::resolve("t", None).unwrap(), TimeUnit::Seconds);
        assert_eq!(TimeUnit::resolve("t", ms).unwrap(), TimeUnit::Milliseconds);
        assert_eq!(
            TimeUnit::resolve(" T_MS", None).unwrap(),
            TimeUnit::Milliseconds
        );
        assert_eq!(
            TimeUnit::resolve("t_ms", ms).unwrap(),
            TimeUnit::Milliseconds
        );
        assert_eq!(
            TimeUnit::resolve("time_s", None).unwrap(),
            TimeUnit::Seconds
        );
        let e = TimeUnit::resolve("t_ms", Some(TimeUnit::Seconds)).unwrap_err();
        assert!(
            e.to_string().contains("contradicts the time column `t_ms`"),
            "{e}"
        );
        assert!(TimeUnit::resolve("t_s", ms).is_err());
        let mut t = [0.0, 10.0, 20.0, 1234.5];
        TimeUnit::Milliseconds.to_seconds(&mut t);
        assert_eq!(t, [0.0, 0.01, 0.02, 1.2345]);
        TimeUnit::Seconds.to_seconds(&mut t);
        assert_eq!(t, [0.0, 0.01, 0.02, 1.2345]);
    }

    #[test]
    fn one_time_per_row() {
        let w = walk(5, 0.1);
        assert!(matches!(
            Timed::new(w.seq, Some(vec![0.0, 1.0])),
            Err(Error::InvalidParameter { name: "t", .. })
        ));
    }
}
