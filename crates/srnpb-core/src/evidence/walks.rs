//! Synthetic walks for the readout's tests.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::train::gauss;
use crate::sequence::Sequence;

/// `n` rows 3 mm apart turning `turn(t)` radians at row t, from (x0, y0) heading `h0`,
/// swaying 1 cm over a 25-row gait, with Gaussian noise of sd `noise` (m).
pub fn walk(n: usize, h0: f64, turn: impl Fn(usize) -> f64, noise: f64, seed: u64) -> Sequence {
    swaying(n, h0, turn, noise, seed, 0.01)
}

/// [`walk`] swaying `sway` metres either side.
pub fn swaying(
    n: usize,
    h0: f64,
    turn: impl Fn(usize) -> f64,
    noise: f64,
    seed: u64,
    sway: f64,
) -> Sequence {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut p, mut h) = ([1.5, -2.0], h0);
    let rows: Vec<[f64; 2]> = (0..n)
        .map(|t| {
            let w = sway * (std::f64::consts::TAU * t as f64 / 25.0).sin();
            let r = [
                p[0] - h.sin() * w + noise * gauss(&mut rng),
                p[1] + h.cos() * w + noise * gauss(&mut rng),
            ];
            p = [p[0] + 0.003 * h.cos(), p[1] + 0.003 * h.sin()];
            h += turn(t);
            r
        })
        .collect();
    Sequence::from_xy(&rows).unwrap()
}

/// Left arc (radius 0.5 m), straight line, and a straight start then right and left bends.
pub fn families() -> [fn(usize) -> f64; 3] {
    [
        |_| 0.006,
        |_| 0.0,
        |t| match t {
            0..190 => 0.0,
            190..350 => -0.006,
            _ => 0.006,
        },
    ]
}
