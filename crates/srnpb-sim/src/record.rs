//! The supervisor: samples the torso's ground-plane pose at fixed times, interpolating between
//! physics steps, with optional seeded Gaussian noise on the recorded positions.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// A Gaussian sample by Box-Muller (rand_distr is not a dependency; two uniforms per draw).
pub(crate) fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // in (0, 1], so ln is finite
    let u2: f64 = rng.random();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A pose at a time: t, x, y, unwrapped heading.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Stamp {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub heading: f64,
}

/// Collects samples at t = k * sample.
pub(crate) struct Recorder {
    sample: f64,
    next: u64,
    prev: Option<Stamp>,
    noise: f64,
    rng: ChaCha8Rng,
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub heading: Vec<f64>,
}

impl Recorder {
    /// `capacity`: expected number of samples, reserved up front so recording never
    /// reallocates in the loop.
    pub(crate) fn new(sample: f64, noise: f64, rng: ChaCha8Rng, capacity: usize) -> Recorder {
        Recorder {
            sample,
            next: 0,
            prev: None,
            noise,
            rng,
            t: Vec::with_capacity(capacity),
            x: Vec::with_capacity(capacity),
            y: Vec::with_capacity(capacity),
            heading: Vec::with_capacity(capacity),
        }
    }

    /// Feed the pose after a physics step; records every sample time up to `s.t`.
    pub(crate) fn push(&mut self, s: Stamp) {
        let prev = self.prev.unwrap_or(s);
        loop {
            let ts = self.next as f64 * self.sample;
            if ts > s.t + 1e-12 {
                break;
            }
            let span = s.t - prev.t;
            let f = if span > 0.0 {
                ((ts - prev.t) / span).clamp(0.0, 1.0)
            } else {
                1.0
            };
            let lerp = |a: f64, b: f64| a + f * (b - a);
            let (mut x, mut y) = (lerp(prev.x, s.x), lerp(prev.y, s.y));
            if self.noise > 0.0 {
                x += self.noise * gaussian(&mut self.rng);
                y += self.noise * gaussian(&mut self.rng);
            }
            self.t.push(ts);
            self.x.push(x);
            self.y.push(y);
            self.heading.push(lerp(prev.heading, s.heading));
            self.next += 1;
        }
        self.prev = Some(s);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn samples_are_interpolated_at_exact_times() {
        let rng = ChaCha8Rng::seed_from_u64(1);
        let mut r = Recorder::new(0.032, 0.0, rng, 4);
        for n in 0..=6 {
            let t = n as f64 / 60.0;
            r.push(Stamp {
                t,
                x: 2.0 * t,
                y: -t,
                heading: 10.0 * t,
            });
        }
        // 0.1 s covers samples at 0, 0.032, 0.064, 0.096.
        assert_eq!(r.t, vec![0.0, 0.032, 0.064, 0.096]);
        for k in 0..4 {
            let t = r.t[k];
            assert!((r.x[k] - 2.0 * t).abs() < 1e-12 && (r.y[k] + t).abs() < 1e-12);
            assert!((r.heading[k] - 10.0 * t).abs() < 1e-12);
        }
    }

    #[test]
    fn gaussian_has_unit_spread() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let v: Vec<f64> = (0..20000).map(|_| gaussian(&mut rng)).collect();
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / v.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.03,
            "{mean} {var}"
        );
    }
}
