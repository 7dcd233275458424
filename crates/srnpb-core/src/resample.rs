//! Resampling to another sample period: a model learns dynamics per step, so a walk recorded at
//! another rate must be brought to the training period before the model sees it.

use crate::error::{Error, Result, check_finite};
use crate::sequence::Sequence;
use crate::srnpb::Srnpb;

/// Refuses fewer than two times, non-finite or not strictly increasing times.
fn check_times(times: &[f64]) -> Result<()> {
    if times.len() < 2 {
        return Err(Error::TooShort {
            label: String::new(),
            len: times.len(),
            min: 2,
        });
    }
    check_finite("sample times", times)?;
    if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(Error::param(
            "times",
            (times[i], times[i + 1]),
            &format!("must be strictly increasing (rows {i} and {})", i + 1),
        ));
    }
    Ok(())
}

/// The median step of strictly increasing finite times (at least two): robust to a dropped or
/// doubled sample.
pub fn sample_period(times: &[f64]) -> Result<f64> {
    check_times(times)?;
    let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let mid = steps.len() / 2;
    Ok(if steps.len() % 2 == 1 {
        steps[mid]
    } else {
        // Halves first: the sum of two steps near f64::MAX would overflow.
        steps[mid - 1] / 2.0 + steps[mid] / 2.0
    })
}

/// The rows linearly interpolated at `times[0] + k * period` for every k whose time is at most
/// the last time; row 0 is kept exactly and so is every row whose time is hit exactly.
pub fn resample(times: &[f64], seq: &Sequence, period: f64) -> Result<Sequence> {
    if times.len() != seq.len() {
        return Err(Error::param(
            "times",
            times.len(),
            &format!("needs one time per row ({} rows)", seq.len()),
        ));
    }
    check_times(times)?;
    if !(period.is_finite() && period > 0.0) {
        return Err(Error::param("period", period, "must be finite and > 0"));
    }
    let (t0, last) = (times[0], times[times.len() - 1]);
    // Saturating float-to-int cast: an infinite span becomes usize::MAX and is refused below.
    let mut n = ((last - t0) / period).floor() as usize;
    n = n.saturating_add(1);
    Srnpb::check_steps("rows at this sample period", n)?;
    // The floor of a rounded quotient can be one off; the definition is t0 + k*period <= last.
    while n > 1 && t0 + (n - 1) as f64 * period > last {
        n -= 1;
    }
    while t0 + n as f64 * period <= last {
        n += 1;
        Srnpb::check_steps("rows at this sample period", n)?;
    }
    let dim = seq.dim();
    let mut data = Vec::with_capacity(n * dim);
    let mut i = 0;
    for k in 0..n {
        let t = t0 + k as f64 * period;
        while i + 2 < times.len() && times[i + 1] <= t {
            i += 1;
        }
        // (1 - w) a + w b, not a + w (b - a): exact at both ends and no overflow of b - a.
        let w = (t - times[i]) / (times[i + 1] - times[i]);
        let (a, b) = (seq.row(i), seq.row(i + 1));
        data.extend(a.iter().zip(b).map(|(&a, &b)| (1.0 - w) * a + w * b));
    }
    Sequence::new(dim, data)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(times: &[f64]) -> Sequence {
        let rows: Vec<[f64; 2]> = times.iter().map(|&t| [0.5 + 2.0 * t, -3.0 * t]).collect();
        Sequence::from_xy(&rows).unwrap()
    }

    #[test]
    fn exact_on_a_line_at_any_period() {
        let times: Vec<f64> = (0..50).map(|k| 1.0 + 0.04 * k as f64).collect();
        let seq = line(&times);
        for period in [0.032, 0.04, 0.05, 0.013, 1.0, 5.0] {
            let out = resample(&times, &seq, period).unwrap();
            let n = ((times[49] - 1.0) / period + 1e-9).floor() as usize + 1;
            assert_eq!(out.len(), n, "period {period}");
            assert_eq!(out.row(0), seq.row(0));
            for k in 0..n {
                let t = 1.0 + k as f64 * period;
                let want = [0.5 + 2.0 * t, -3.0 * t];
                for (got, want) in out.row(k).iter().zip(want) {
                    assert!((got - want).abs() < 1e-12, "period {period} row {k}");
                }
            }
        }
    }

    #[test]
    fn same_period_is_bit_exact() {
        let times: Vec<f64> = (0..40).map(|k| 0.25 + k as f64 * 0.032).collect();
        let rows: Vec<[f64; 2]> = (0..40)
            .map(|k| [(k as f64 * 0.7).sin(), (k as f64 * 0.3).cos()])
            .collect();
        let seq = Sequence::from_xy(&rows).unwrap();
        assert_eq!(resample(&times, &seq, 0.032).unwrap(), seq);
    }

    #[test]
    fn interpolates_between_rows() {
        let seq = Sequence::from_xy(&[[0.0, 10.0], [4.0, 30.0], [4.0, 0.0]]).unwrap();
        let out = resample(&[0.0, 1.0, 3.0], &seq, 0.75).unwrap();
        // t = 0, 0.75, 1.5, 2.25, 3.0
        let want = [
            [0.0, 10.0],
            [3.0, 25.0],
            [4.0, 22.5],
            [4.0, 11.25],
            [4.0, 0.0],
        ];
        assert_eq!(out, Sequence::from_xy(&want).unwrap());
    }

    #[test]
    fn sample_period_is_the_median_step() {
        assert_eq!(sample_period(&[0.0, 0.5]).unwrap(), 0.5);
        // A dropped sample (step 2) does not move the median.
        assert_eq!(sample_period(&[0.0, 1.0, 2.0, 4.0, 5.0, 6.0]).unwrap(), 1.0);
        assert_eq!(sample_period(&[0.0, 1.0, 3.0, 6.0]).unwrap(), 2.0);
        assert_eq!(sample_period(&[0.0, 1.0, 3.0, 7.0, 8.0]).unwrap(), 1.5);
    }

    #[test]
    fn sample_period_refuses_bad_times() {
        assert!(matches!(
            sample_period(&[1.0]),
            Err(Error::TooShort { len: 1, min: 2, .. })
        ));
        assert!(matches!(
            sample_period(&[]),
            Err(Error::TooShort { len: 0, .. })
        ));
        assert!(matches!(
            sample_period(&[0.0, f64::NAN, 2.0]),
            Err(Error::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            sample_period(&[0.0, f64::INFINITY]),
            Err(Error::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            sample_period(&[0.0, 1.0, 1.0]),
            Err(Error::InvalidParameter { name: "times", .. })
        ));
        assert!(matches!(
            sample_period(&[0.0, 2.0, 1.0]),
            Err(Error::InvalidParameter { name: "times", .. })
        ));
    }

    #[test]
    fn resample_refuses_bad_input() {
        let times = [0.0, 1.0, 2.0];
        let seq = line(&times);
        assert!(matches!(
            resample(&times[..2], &seq, 0.5),
            Err(Error::InvalidParameter { name: "times", .. })
        ));
        assert!(matches!(
            resample(&[0.0, f64::NAN, 2.0], &seq, 0.5),
            Err(Error::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            resample(&[0.0, 2.0, 1.0], &seq, 0.5),
            Err(Error::InvalidParameter { name: "times", .. })
        ));
        for period in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                resample(&times, &seq, period),
                Err(Error::InvalidParameter { name: "period", .. })
            ));
        }
        let one = line(&[0.0]);
        assert!(matches!(
            resample(&[0.0], &one, 0.5),
            Err(Error::TooShort { len: 1, min: 2, .. })
        ));
        assert!(matches!(
            resample(&times, &seq, 1e-9),
            Err(Error::InvalidParameter {
                name: "rows at this sample period",
                ..
            })
        ));
        let wide = [-1e308, 0.0, 1e308];
        assert!(matches!(
            resample(&wide, &seq, 1.0),
            Err(Error::InvalidParameter {
                name: "rows at this sample period",
                ..
            })
        ));
    }
}
