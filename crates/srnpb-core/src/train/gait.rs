//! The gait period of ground-plane recordings, found in the data: walkers sway at every step, and
//! the egocentric frame's smoothing ([`Config::heading_smoothing`] 0, the default) follows from it.

use crate::config::{Config, Encoding};

/// Fewest samples per gait cycle a sway can be followed with: a shorter "period" is the sampling
/// itself (position noise alone puts an autocorrelation peak at lag 2).
const MIN_PERIOD: usize = 4;
/// The autocorrelation a peak must reach to count as a gait, not noise or chance.
const MIN_PEAK: f64 = 0.3;
/// Heading smoothing times the gait period: a = SPAN_WEIGHT / period. 5 gives a = 0.2 at the
/// simulator's 25 samples per cycle, the value the sim walks were measured best with (README).
const SPAN_WEIGHT: f64 = 5.0;

/// The period, in samples, of the sway in the turn per step, pooled over `seqs` (row-major
/// (x, y) each): the lag of the first autocorrelation peak of at least [`MIN_PEAK`] after it has
/// gone negative, at least [`MIN_PERIOD`]; None when there is no such peak (no periodic sway, or
/// too few samples per cycle to see one). Invariant to the unit, position and direction.
pub(crate) fn sway_period(seqs: &[&[f64]]) -> Option<usize> {
    let turns: Vec<Vec<f64>> = seqs.iter().map(|s| turns(s)).collect();
    let longest = turns.iter().map(Vec::len).max().unwrap_or(0);
    let max_lag = longest / 2;
    if max_lag <= MIN_PERIOD {
        return None;
    }
    // Biased estimator (sums over the pairs there are, one denominator): long lags are damped.
    let lagged = |k: usize| -> f64 {
        turns
            .iter()
            .filter(|w| w.len() > k)
            .map(|w| w.iter().zip(&w[k..]).map(|(a, b)| a * b).sum::<f64>())
            .sum()
    };
    let energy = lagged(0);
    if !(energy > 0.0 && energy.is_finite()) {
        return None;
    }
    let r: Vec<f64> = (0..=max_lag).map(|k| lagged(k) / energy).collect();
    let first_negative = r.iter().position(|&v| v < 0.0)?;
    (first_negative.max(MIN_PERIOD)..max_lag)
        .find(|&k| r[k] >= MIN_PEAK && r[k] >= r[k - 1] && r[k] >= r[k + 1])
}

/// The heading smoothing a config gets from its training data: the config's own value if it
/// gives one (> 0); else, for the egocentric running-mean frame, [`SPAN_WEIGHT`] over the gait
/// period found in the data (at most 1), or 1 (the frame along the last step) when no gait is
/// found; 1 for every other encoding.
pub(crate) fn heading_smoothing(config: &Config, seqs: &[&[f64]]) -> f64 {
    if config.heading_smoothing > 0.0 {
        return config.heading_smoothing;
    }
    if config.encoding != Encoding::Egocentric || config.heading_span > 0 {
        return 1.0;
    }
    sway_period(seqs).map_or(1.0, |p| (SPAN_WEIGHT / p as f64).min(1.0))
}

/// The turn between consecutive moving steps (radians), mean removed: zero-length steps are
/// left out, so a walker standing still adds nothing.
fn turns(seq: &[f64]) -> Vec<f64> {
    let steps: Vec<(f64, f64)> = seq
        .chunks_exact(2)
        .zip(seq.chunks_exact(2).skip(1))
        .map(|(a, b)| (b[0] - a[0], b[1] - a[1]))
        .filter(|&(x, y)| x != 0.0 || y != 0.0)
        .collect();
    // Products of steps past 1e154 overflow: such steps are brought down by a power of two,
    // which is exact and changes no turn.
    let big = steps
        .iter()
        .fold(0.0f64, |m, &(x, y)| m.max(x.abs()).max(y.abs()));
    let down = if big > 1e150 {
        2f64.powi(-(big.log2().ceil() as i32))
    } else {
        1.0
    };
    let mut w: Vec<f64> = steps
        .windows(2)
        .map(|p| {
            let ((ax, ay), (bx, by)) = (p[0], p[1]);
            let (ax, ay, bx, by) = (ax * down, ay * down, bx * down, by * down);
            (ax * by - ay * bx).atan2(ax * bx + ay * by)
        })
        .filter(|v| v.is_finite())
        .collect();
    let mean = w.iter().sum::<f64>() / w.len().max(1) as f64;
    w.iter_mut().for_each(|v| *v -= mean);
    w
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    use super::*;

    /// A walk along `angle` at `speed` per sample, swaying `sway` sideways with `period` samples,
    /// plus position noise of sd-like size `noise`, turning by `bend` per sample.
    fn walk(n: usize, period: f64, sway: f64, noise: f64, bend: f64, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (mut x, mut y, mut heading) = (1.0, -2.0, 0.7);
        let mut out = Vec::new();
        for t in 0..n {
            heading += bend;
            x += 0.004 * heading.cos();
            y += 0.004 * heading.sin();
            let lateral = sway * (std::f64::consts::TAU * t as f64 / period).sin();
            out.push(x - heading.sin() * lateral + noise * rng.random_range(-1.0..1.0));
            out.push(y + heading.cos() * lateral + noise * rng.random_range(-1.0..1.0));
        }
        out
    }

    #[test]
    fn the_sway_period_is_found_in_any_unit() {
        for period in [6.0, 12.0, 25.0, 40.0] {
            let a = walk(400, period, 0.01, 0.0002, 0.003, 1);
            let b = walk(250, period, 0.015, 0.0002, -0.002, 2);
            let got = sway_period(&[&a, &b]).unwrap();
            // Within a sample or 6 %: the biased estimator pulls long periods a little short.
            assert!(
                (got as f64 - period).abs() <= 1.0f64.max(0.06 * period),
                "period {period}: found {got}"
            );
            let scaled: Vec<f64> = a.iter().map(|v| 350.0 * v).collect();
            assert_eq!(sway_period(&[&scaled]), sway_period(&[&a]));
        }
    }

    #[test]
    fn no_gait_in_noise_turns_or_short_recordings() {
        // Position noise alone: the second difference of white noise peaks at lag 2 (1/6).
        let noisy = walk(400, 25.0, 0.0, 0.001, 0.0, 3);
        assert_eq!(sway_period(&[&noisy]), None);
        let bending = walk(400, 25.0, 0.0, 0.0, 0.01, 4);
        assert_eq!(sway_period(&[&bending]), None);
        assert_eq!(sway_period(&[&walk(8, 4.0, 0.01, 0.0, 0.0, 5)]), None);
        let still = vec![0.5; 200];
        assert_eq!(sway_period(&[&still]), None);
        assert_eq!(sway_period(&[]), None);
    }

    #[test]
    fn the_smoothing_follows_the_gait_or_the_config() {
        let swaying = walk(400, 25.0, 0.01, 0.0, 0.0, 6);
        let auto = Config::default();
        assert_eq!(auto.heading_smoothing, 0.0);
        assert_eq!(heading_smoothing(&auto, &[&swaying]), 0.2);
        let noisy = walk(400, 25.0, 0.0, 0.001, 0.0, 7);
        assert_eq!(heading_smoothing(&auto, &[&noisy]), 1.0);
        let given = Config {
            heading_smoothing: 0.5,
            ..Config::default()
        };
        assert_eq!(heading_smoothing(&given, &[&swaying]), 0.5);
        let chord = Config {
            heading_span: 25,
            ..Config::default()
        };
        assert_eq!(heading_smoothing(&chord, &[&swaying]), 1.0);
    }
}
