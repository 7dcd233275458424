//! The readout's features, one observation at a time: the turns between consecutive chords of
//! the path smoothed over a gait period, and how much of them has been seen.

use super::{FEATURES, SCALES, TURNS, View};

/// The streaming feature state: the last observations and the smoothed points, in rings.
#[derive(Clone, Debug)]
pub(crate) struct Tracker {
    span: usize,
    stride: usize,
    /// The last `span` observations (x, y), a ring.
    raw: Vec<[f64; 2]>,

    /// The last `TURNS + 1` longest chords' worth of smoothed points, a ring.
    smooth: Vec<[f64; 2]>,
    seen: usize,
    /// Which turns view's features it makes.
    view: View,
    features: [f64; FEATURES + 1],
}

impl Tracker {
    /// A tracker smoothing over `span` samples with chords of `stride`, making the features of
    /// `view` (one of the turns views).
    pub fn new(span: usize, stride: usize, view: View) -> Tracker {
        debug_assert_ne!(view, View::Outline, "the outline view has no tracker");
        Tracker {
            span,
            stride,
            raw: vec![[0.0; 2]; span],
            smooth: vec![[0.0; 2]; (TURNS + 1) * SCALES[SCALES.len() - 1] * stride + 1],
            seen: 0,
            view,
            features: [0.0; FEATURES + 1],
        }
    }

    pub fn reset(&mut self) {
        self.seen = 0;
        self.features = [0.0; FEATURES + 1];
    }

    /// Takes one observation (its first two coordinates) and returns the turns between the
    /// chords of the smoothed path at each scale, newest first, a turn not yet seen 0 (straight
    /// on); then, with the share, how much of the first scale's turns has been seen (0 to 1).
    /// Weighed, a turn whose oldest point is the mean of fewer rows than `span` is scaled by
    /// their share: that mean does not yet average out a sway or the noise, so the turn is
    /// trusted as far as its point is (docs).
    pub fn push(&mut self, obs: &[f64]) -> &[f64] {
        let t = self.seen;
        let at = t % self.span;
        self.raw[at] = [obs[0], obs.get(1).copied().unwrap_or(0.0)];
        let n = (t + 1).min(self.span);
        let ring = self.smooth.len();
        self.smooth[t % ring] = mean(&self.raw[..n], self.raw[at]);
        self.seen += 1;
        for (i, m) in SCALES.iter().enumerate() {
            let s = m * self.stride;
            let point = |k: usize| self.smooth[(t - k * s) % ring];
            for j in 0..TURNS {
                // Chords (j + 1) s .. j s (newer) and (j + 2) s .. (j + 1) s (older).
                self.features[i * TURNS + j] = if t >= (j + 2) * s {
                    let (a, b, c) = (point(j + 2), point(j + 1), point(j));
                    let old = [b[0] - a[0], b[1] - a[1]];
                    let new = [c[0] - b[0], c[1] - b[1]];
                    let cross = old[0] * new[1] - old[1] * new[0];
                    let dot = old[0] * new[0] + old[1] * new[1];
                    let turn = if cross == 0.0 && dot == 0.0 {
                        0.0
                    } else {
                        cross.atan2(dot)
                    };
                    // The oldest point is row t - (j + 2) s, the mean of the rows up to it.
                    let rows = t - (j + 2) * s + 1;
                    if self.view == View::TurnsWeighed && rows < self.span {
                        turn * rows as f64 / self.span as f64
                    } else {
                        turn
                    }
                } else {
                    0.0
                };
            }
        }
        // Only the first scale's: a share of the longest chords' span (675 samples at a
        // 25-sample gait) tells a line by how long the training lines were (docs).
        let whole = (TURNS + 1) * self.stride;
        self.features[FEATURES] = (t + 1).min(whole) as f64 / whole as f64;
        &self.features[..self.view.features()]
    }
}

/// The mean of `rows`, summed relative to `near` (one of them): exact far from the origin too.
fn mean(rows: &[[f64; 2]], near: [f64; 2]) -> [f64; 2] {
    let mut sum = [0.0; 2];
    for r in rows {
        sum[0] += r[0] - near[0];
        sum[1] += r[1] - near[1];
    }
    let n = rows.len() as f64;
    [near[0] + sum[0] / n, near[1] + sum[1] / n]
}

#[cfg(test)]
mod tests {
    use super::super::walks::{swaying, walk};
    use super::*;

    #[test]
    fn features_ignore_place_heading_and_unit() {
        let a = walk(300, 0.3, |t| 0.004 * (t as f64 / 40.0).sin(), 0.0, 1);
        let mut t1 = Tracker::new(25, 25, View::TurnsWeighed);
        let mut t2 = Tracker::new(25, 25, View::TurnsWeighed);
        let (c, s) = (2.0f64.cos(), 2.0f64.sin());
        for t in 0..a.len() {
            let r = a.row(t);
            // Turned by 2 rad, in millimetres, a kilometre away.
            let moved = [
                1e6 + 1e3 * (c * r[0] - s * r[1]),
                -3e6 + 1e3 * (s * r[0] + c * r[1]),
            ];
            let f1 = t1.push(r).to_vec();
            let f2 = t2.push(&moved).to_vec();
            for (x, y) in f1.iter().zip(&f2) {
                assert!((x - y).abs() < 1e-6, "row {t}: {f1:?} vs {f2:?}");
            }
        }
        // The turns are the path's: a gait's chords of a 0.5 m arc turn 25 * 0.006 rad, three
        // gaits' three times that.
        let arc = walk(900, 0.0, |_| 0.006, 0.0, 1);
        let mut tr = Tracker::new(25, 25, View::Turns);
        let last = (0..arc.len())
            .map(|t| tr.push(arc.row(t)).to_vec())
            .last()
            .unwrap();
        assert_eq!(last.len(), FEATURES);
        for (i, f) in last.iter().enumerate() {
            let want = 0.15 * SCALES[i / TURNS] as f64;
            assert!((f - want).abs() < 0.01, "{last:?}");
        }
    }

    #[test]
    fn a_turn_is_weighed_by_how_whole_its_oldest_point_is() {
        // Swaying 3 cm from its first row, so the first rows' means are off the course.
        let arc = swaying(700, 0.4, |_| 0.006, 0.0, 0, 0.03);
        let (mut seen, mut weighed) = (
            Tracker::new(25, 25, View::TurnsSeen),
            Tracker::new(25, 25, View::TurnsWeighed),
        );
        let mut partial = 0;
        for t in 0..arc.len() {
            let (a, b) = (seen.push(arc.row(t)).to_vec(), weighed.push(arc.row(t)));
            assert_eq!(a[FEATURES], b[FEATURES]);
            for (k, (x, y)) in a.iter().zip(b).take(FEATURES).enumerate() {
                let oldest = (k % TURNS + 2) * SCALES[k / TURNS] * 25;
                let rows = (t + 1).saturating_sub(oldest).min(25);
                let want = if t < oldest {
                    0.0
                } else {
                    x * rows as f64 / 25.0
                };
                assert!((y - want).abs() < 1e-12, "row {t} turn {k}: {y} vs {want}");
                partial += usize::from(t >= oldest && rows < 25);
            }
        }
        assert_eq!(partial, FEATURES * 24);
    }
}
