//! Error measures and the two trivial predictors every result is compared with.

use crate::error::{Error, Result};
use crate::sequence::Sequence;

/// RMSE per coordinate between two sequences of the same length and width (metres).
pub fn rmse(actual: &Sequence, predicted: &Sequence) -> Result<Vec<f64>> {
    if actual.dim() != predicted.dim() {
        return Err(Error::WidthMismatch {
            what: "predicted sequence".into(),
            expected: actual.dim(),
            got: predicted.dim(),
        });
    }
    if actual.len() != predicted.len() {
        return Err(Error::LengthMismatch {
            what: "predicted sequence".into(),
            expected: actual.len(),
            got: predicted.len(),
        });
    }
    if actual.is_empty() {
        return Err(Error::EmptySequence {
            label: String::new(),
        });
    }
    let dim = actual.dim();
    let rows = || {
        actual
            .as_slice()
            .chunks_exact(dim)
            .zip(predicted.as_slice().chunks_exact(dim))
    };
    Ok((0..dim)
        .map(|k| rms_of(|f| rows().for_each(|(a, p)| f(&[a[k] - p[k]]))))
        .collect())
}

/// Root mean square of the values `each` hands to its callback, a group at a time (0 for none):
/// the sum of each group's squares, summed. Squares of values past 1e154 overflow: then `each`
/// is called again and the mean is taken in units of the largest value.
pub(crate) fn rms_of(each: impl Fn(&mut dyn FnMut(&[f64]))) -> f64 {
    let (mut max_abs, mut sum, mut count) = (0.0f64, 0.0, 0usize);
    each(&mut |group| {
        max_abs = group.iter().fold(max_abs, |m, v| m.max(v.abs()));
        sum += group.iter().map(|v| v * v).sum::<f64>();
        count += group.len();
    });
    let n = count.max(1) as f64;
    if sum.is_finite() || !max_abs.is_finite() {
        return (sum / n).sqrt();
    }
    let mut scaled = 0.0;
    each(&mut |group| scaled += group.iter().map(|v| (v / max_abs).powi(2)).sum::<f64>());
    max_abs * (scaled / n).sqrt()
}

/// The index and value of the first smallest of `values` (NaN never wins); (0, inf) when
/// none is below infinity.
pub(crate) fn argmin(values: &[f64]) -> (usize, f64) {
    values.iter().copied().enumerate().fold(
        (0, f64::INFINITY),
        |b, (i, v)| if v < b.1 { (i, v) } else { b },
    )
}

/// RMSE per coordinate of one-step-ahead predictions, where row t of `predicted` is the
/// prediction of row t + 1 of `actual` (as [`crate::Model::predict`] returns them); the last
/// prediction has nothing to compare with and is ignored.
pub fn one_step_rmse(actual: &Sequence, predicted: &Sequence) -> Result<Vec<f64>> {
    if actual.len() < 2 {
        return Err(Error::TooShort {
            label: String::new(),
            len: actual.len(),
            min: 2,
        });
    }
    if predicted.len() != actual.len() {
        return Err(Error::LengthMismatch {
            what: "one-step predictions".into(),
            expected: actual.len(),
            got: predicted.len(),
        });
    }
    let dim = actual.dim();
    let n = actual.len() - 1;
    let truth = Sequence::from_parts(dim, actual.as_slice()[dim..].to_vec());
    let pred = Sequence::from_parts(
        predicted.dim(),
        predicted.as_slice()[..n * predicted.dim()].to_vec(),
    );
    rmse(&truth, &pred)
}

/// The copy predictor x̂_{t+1} = x_t (row t predicts t + 1).
pub fn copy_last(seq: &Sequence) -> Sequence {
    seq.clone()
}

/// The constant-velocity predictor x̂_{t+1} = 2 x_t - x_{t-1} (row 0 copies x_0).
pub fn constant_velocity(seq: &Sequence) -> Sequence {
    let dim = seq.dim();
    let x = seq.as_slice();
    let out = (0..x.len())
        .map(|i| {
            if i < dim {
                x[i]
            } else {
                2.0 * x[i] - x[i - dim]
            }
        })
        .collect();
    Sequence::from_parts(dim, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn baselines_and_rmse() {
        let s = Sequence::new(1, vec![0.0, 1.0, 3.0, 6.0]).unwrap();
        assert_eq!(constant_velocity(&s).as_slice(), &[0.0, 2.0, 5.0, 9.0]);
        // copy: errors 1, 2, 3 -> sqrt(14/3); constant velocity: 1, 1, 1 -> 1.
        assert!(
            (one_step_rmse(&s, &copy_last(&s)).unwrap()[0] - (14.0f64 / 3.0).sqrt()).abs() < 1e-15
        );
        assert_eq!(
            one_step_rmse(&s, &constant_velocity(&s)).unwrap(),
            vec![1.0]
        );
        let xy = Sequence::from_xy(&[[0.0, 0.0], [3.0, 4.0]]).unwrap();
        let zero = Sequence::from_xy(&[[0.0, 0.0], [0.0, 0.0]]).unwrap();
        assert_eq!(rmse(&xy, &zero).unwrap(), vec![4.5f64.sqrt(), 8f64.sqrt()]);
        assert!(matches!(rmse(&s, &xy), Err(Error::WidthMismatch { .. })));
        assert!(
            rmse(
                &Sequence::new(1, vec![]).unwrap(),
                &Sequence::new(1, vec![]).unwrap()
            )
            .is_err()
        );
    }
}
