//! The outline view's features, one observation at a time: everything seen since the start,
//! resampled to [`POINTS`] + 1 points equally spaced along its length, in a box of side one.

use super::OUTLINE_FEATURES;

/// Chords of the resampled outline: 16, as in the prefix study (G1 at 50 %: 0.78 with 16,
/// 0.72-0.75 with 32; docs).
pub(super) const POINTS: usize = 16;
/// Observations kept of the path: every 2^k-th, k growing as the movement goes on, so memory
/// and time per observation stay constant and the kept points stay 4 per resampled chord or
/// more.
const KEPT: usize = 4 * POINTS;

/// The streaming outline state: a thinned copy of the path seen so far.
#[derive(Clone, Debug)]
pub(crate) struct Outline {
    /// Observations 0, 2^k, 2 · 2^k, ... relative to the first (x, y).
    kept: Vec<[f64; 2]>,
    /// Observations between kept ones: 2^k.
    every: usize,
    origin: [f64; 2],
    seen: usize,
    /// The path's cumulative length at each kept point (scratch).
    length: Vec<f64>,
    features: [f64; OUTLINE_FEATURES],
}

impl Outline {
    pub fn new() -> Outline {
        Outline {
            kept: Vec::with_capacity(KEPT),
            every: 1,
            origin: [0.0; 2],
            seen: 0,
            length: Vec::with_capacity(KEPT + 1),
            features: [0.0; OUTLINE_FEATURES],
        }
    }

    pub fn reset(&mut self) {
        self.kept.clear();
        self.every = 1;
        self.seen = 0;
        self.features = [0.0; OUTLINE_FEATURES];
    }

    /// Takes one observation (its first two coordinates) and returns the outline so far: the
    /// resampled points centred and divided by their bounding box's larger side, then the unit
    /// direction of each chord. All zero while the path has no length.
    pub fn push(&mut self, obs: &[f64]) -> &[f64; OUTLINE_FEATURES] {
        let raw = [obs[0], obs.get(1).copied().unwrap_or(0.0)];
        if self.seen == 0 {
            self.origin = raw;
        }
        // Relative to the first observation: exact far from the origin too.
        let now = [raw[0] - self.origin[0], raw[1] - self.origin[1]];
        if self.seen.is_multiple_of(self.every) {
            self.kept.push(now);
            if self.kept.len() == KEPT {
                // Keep observations 0, 2 · 2^k, 4 · 2^k, ...: the newest is `now` anyway.
                let half = KEPT / 2;
                for i in 0..half {
                    self.kept[i] = self.kept[2 * i];
                }
                self.kept.truncate(half);
                self.every *= 2;
            }
        }
        self.seen += 1;
        self.resample(now);
        &self.features
    }

    /// The features of the kept points followed by `now`.
    fn resample(&mut self, now: [f64; 2]) {
        let point = |i: usize| {
            if i < self.kept.len() {
                self.kept[i]
            } else {
                now
            }
        };
        let n = self.kept.len() + 1;
        self.length.clear();
        let mut total = 0.0;
        self.length.push(0.0);
        for i in 1..n {
            let (a, b) = (point(i - 1), point(i));
            total += (b[0] - a[0]).hypot(b[1] - a[1]);
            self.length.push(total);
        }
        if !(total > 0.0 && total.is_finite()) {
            self.features = [0.0; OUTLINE_FEATURES];
            return;
        }
        let mut pts = [[0.0; 2]; POINTS + 1];
        let mut seg = 1;
        for (j, p) in pts.iter_mut().enumerate() {
            let at = total * j as f64 / POINTS as f64;
            while seg < n - 1 && self.length[seg] < at {
                seg += 1;
            }
            let (l0, l1) = (self.length[seg - 1], self.length[seg]);
            let f = if l1 > l0 {
                ((at - l0) / (l1 - l0)).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let (a, b) = (point(seg - 1), point(seg));
            *p = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
        }
        let mut mean = [0.0; 2];
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in &pts {
            for d in 0..2 {
                mean[d] += p[d] / (POINTS + 1) as f64;
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let side = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        let (xy, dirs) = self.features.split_at_mut(2 * (POINTS + 1));
        for (j, p) in pts.iter().enumerate() {
            xy[2 * j] = (p[0] - mean[0]) / side;
            xy[2 * j + 1] = (p[1] - mean[1]) / side;
        }
        for j in 0..POINTS {
            let d = [pts[j + 1][0] - pts[j][0], pts[j + 1][1] - pts[j][1]];
            let len = d[0].hypot(d[1]);
            let (c, s) = if len > 0.0 {
                (d[0] / len, d[1] / len)
            } else {
                (0.0, 0.0)
            };
            dirs[2 * j] = c;
            dirs[2 * j + 1] = s;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The features of a whole path fed one row at a time.
    fn outline_of(rows: &[[f64; 2]]) -> [f64; OUTLINE_FEATURES] {
        let mut o = Outline::new();
        rows.iter().map(|r| *o.push(r)).last().unwrap()
    }

    #[test]
    fn the_outline_ignores_place_unit_and_rate() {
        // A quarter circle and then a straight stretch, 1000 rows.
        let rows: Vec<[f64; 2]> = (0..1000usize)
            .map(|t| {
                let a = (t.min(600) as f64 / 600.0) * std::f64::consts::FRAC_PI_2;
                let on = t.saturating_sub(600) as f64 / 600.0;
                [a.sin(), 1.0 - a.cos() + on]
            })
            .collect();
        let f = outline_of(&rows);
        // Moved, in millimetres, and every third row: the same outline to the thinning.
        let moved: Vec<[f64; 2]> = rows
            .iter()
            .step_by(3)
            .map(|r| [1e6 + 1e3 * r[0], -4e5 + 1e3 * r[1]])
            .collect();
        let g = outline_of(&moved);
        for (a, b) in f.iter().zip(&g) {
            assert!((a - b).abs() < 0.01, "{f:?}\n{g:?}");
        }
        // The path ends going straight up (+y), and the first chord points along +x.
        let dirs = &f[2 * (POINTS + 1)..];
        assert!((dirs[2 * POINTS - 1] - 1.0).abs() < 1e-9, "{dirs:?}");
        assert!(dirs[0] > 0.95, "{dirs:?}");
        // Its box: one side of length one, centred.
        let xs: Vec<f64> = (0..=POINTS).map(|j| f[2 * j]).collect();
        let ys: Vec<f64> = (0..=POINTS).map(|j| f[2 * j + 1]).collect();
        let side = |v: &[f64]| {
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                - v.iter().copied().fold(f64::INFINITY, f64::min)
        };
        assert!((side(&xs).max(side(&ys)) - 1.0).abs() < 1e-12);
        assert!(xs.iter().sum::<f64>().abs() < 1e-9);
    }

    #[test]
    fn memory_stays_bounded_and_a_standstill_has_no_outline() {
        let mut o = Outline::new();
        for _ in 0..10 {
            assert!(o.push(&[2.0, 3.0]).iter().all(|&v| v == 0.0));
        }
        for t in 0..100_000 {
            o.push(&[t as f64, (t as f64 / 1000.0).sin()]);
        }
        assert!(o.kept.len() < KEPT && o.kept.capacity() <= KEPT);
        o.reset();
        assert!(o.push(&[5.0, 5.0]).iter().all(|&v| v == 0.0));
    }
}
