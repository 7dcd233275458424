//! Measures of the experiment beyond the core's metrics: online recognition scores, label
//! fractions and switch delays over chained walks.

use srnpb_core::paper::family;
use srnpb_core::{Model, Recognition, Sequence, constant_velocity, one_step_rmse, pooled};

use super::decidable::{decidable_start, share_from, switch_after};
use crate::cli::error::{Result, usage};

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
    /// Fraction of the decidable steps ([`decidable_start`] on) labelled with the walk's family.
    pub recog_decidable: f64,
    /// Same for the template-matching baseline.
    pub base_decidable: f64,
}

/// Score `rec`, the online recognition by `model` of `seq`, a walk named `walk` with a gait
/// period of `gait` samples, beside `base`, the baseline's label indices for each step; a line
/// is scored from step `line_from` ([`super::decidable::line_start`]) on.
pub fn online(
    model: &Model,
    walk: &str,
    seq: &Sequence,
    rec: &Recognition,
    base: &[usize],
    gait: usize,
    line_from: usize,
) -> Result<Online> {
    let (fam, window) = (family(walk), model.config().window);
    let want = model.labels().iter().position(|l| l == fam);
    let from = decidable_start(seq, fam != "line", gait, window, line_from);
    Ok(Online {
        rmse1: pooled(&one_step_rmse(seq, &rec.prediction)?),
        cv1: pooled(&one_step_rmse(seq, &constant_velocity(seq))?),
        recog_frac: label_fraction(rec, fam, model.labels(), window),
        recog_decidable: share_from(&rec.labels, want, from),
        base_decidable: share_from(base, want, from),
    })
}

/// Walks fed one after another, each translated to continue from where the last ended, or as
/// recorded (each from its own start).
pub struct Chain {
    /// The whole stream.
    pub seq: Sequence,
    /// Row at which each walk starts in the stream.
    pub starts: Vec<usize>,
}

impl Chain {
    /// Chain `walks`, each continued from the last one's end (`continued`; a walk's first row is
    /// then dropped after the first walk, since it would repeat the previous walk's last
    /// position) or as recorded.
    pub fn new(walks: &[&Sequence], continued: bool) -> Result<Chain> {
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
            let (skip, offset): (usize, Vec<f64>) = if data.is_empty() || !continued {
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

    /// Steps after row `from` (of walk `i`) until the label is `label` and stays so for `hold`
    /// steps (or to the end of the walk); None if it never does.
    pub fn switch_steps(
        &self,
        i: usize,
        from: usize,
        rec: &Recognition,
        label: &str,
        labels: &[String],
        hold: usize,
    ) -> Option<usize> {
        let seg = self.segment(i);
        let want = labels.iter().position(|l| l == label)?;
        let start = from.max(seg.start);
        switch_after(&rec.labels, want, start, seg.end, hold).map(|t| t + start - from)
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
    fn chain_continues_each_walk_from_the_last_end_or_not() {
        let a = seq(&[[0.0, 0.0], [1.0, 0.0]]);
        let b = seq(&[[5.0, 5.0], [5.0, 6.0], [5.0, 7.0]]);
        let c = Chain::new(&[&a, &b], true).unwrap();
        assert_eq!(c.starts, vec![0, 2]);
        assert_eq!(c.seq.as_slice(), &[0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 2.0]);
        assert_eq!(c.segment(1), 2..4);
        let r = Chain::new(&[&a, &b], false).unwrap();
        assert_eq!(r.starts, vec![0, 2]);
        assert_eq!(
            r.seq.as_slice(),
            &[0.0, 0.0, 1.0, 0.0, 5.0, 5.0, 5.0, 6.0, 5.0, 7.0]
        );
        assert_eq!(r.segment(1), 2..5);
    }

    #[test]
    fn switch_steps_and_label_fraction() {
        let a = seq(&[[0.0, 0.0]; 6]);
        let b = seq(&[[0.0, 0.0]; 7]);
        let chain = Chain::new(&[&a, &b], true).unwrap();
        assert_eq!(chain.segment(1), 6..12);
        let labels = vec!["a".to_string(), "b".to_string()];
        // Segment 1: a a b a b b -> stays "b" for 2 steps from offset 4.
        let rec = recognition(vec![0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 1, 1]);
        assert_eq!(chain.switch_steps(1, 6, &rec, "b", &labels, 2), Some(4));
        assert_eq!(chain.switch_steps(1, 6, &rec, "b", &labels, 1), Some(2));
        assert_eq!(chain.switch_steps(1, 9, &rec, "b", &labels, 1), Some(1));
        assert_eq!(chain.switch_steps(0, 0, &rec, "b", &labels, 1), None);
        assert_eq!(chain.switch_steps(0, 0, &rec, "a", &labels, 3), Some(0));
        assert!((label_fraction(&rec, "b", &labels, 8) - 0.75).abs() < 1e-12);
        assert!(label_fraction(&rec, "b", &labels, 12).is_nan());
    }
}
