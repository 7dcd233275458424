//! Synthetic walks for the tests: a reference path walked at ~0.1 m/s, sampled every 25 ms, with
//! a lateral sway of a biped's gait.
#![allow(dead_code)] // each test binary uses a different part

use srnpb_core::Sequence;

/// Metres per sample: 0.1 m/s at 25 ms.
pub const STEP: f64 = 0.0025;
/// Sway amplitude, metres.
pub const SWAY: f64 = 0.005;
/// Samples per gait cycle.
pub const GAIT: f64 = 24.0;

/// The shapes of the paper's walks (sized down so tests stay fast).
#[derive(Clone, Copy, Debug)]
pub enum Shape {
    /// y = a sin(k x) over `length` metres of x.
    Sine { a: f64, k: f64, length: f64 },
    /// A half circle of radius r, turning left (r > 0) or right (r < 0).
    Circle { r: f64 },
    /// A straight line.
    Line { length: f64 },
}

fn curve(shape: Shape, tau: f64) -> (f64, f64) {
    match shape {
        Shape::Sine { a, k, length } => (tau * length, a * (k * tau * length).sin()),
        Shape::Circle { r } => {
            let phi = tau * std::f64::consts::PI;
            (r.abs() * phi.sin(), r * (1.0 - phi.cos()))
        }
        Shape::Line { length } => (tau * length, 0.0),
    }
}

/// The path resampled every `STEP` metres of arc with sway, then rotated by `angle` and moved to
/// start at `start`.
pub fn walk(shape: Shape, start: [f64; 2], angle: f64) -> Sequence {
    let fine = 20_000;
    let pts: Vec<(f64, f64)> = (0..=fine)
        .map(|i| curve(shape, i as f64 / fine as f64))
        .collect();
    let mut rows = Vec::new();
    let (mut acc, mut next) = (0.0, 0.0);
    for w in pts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let seg = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        while next <= acc + seg {
            let f = (next - acc) / seg;
            let (x, y) = (a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1));
            let (nx, ny) = (-(b.1 - a.1) / seg, (b.0 - a.0) / seg);
            let i = rows.len() as f64;
            let s = SWAY * (2.0 * std::f64::consts::PI * i / GAIT).sin();
            rows.push((x + s * nx, y + s * ny));
            next += STEP;
        }
        acc += seg;
    }
    let (x0, y0) = rows[0];
    let (c, s) = (angle.cos(), angle.sin());
    let out: Vec<[f64; 2]> = rows
        .iter()
        .map(|(x, y)| {
            let (x, y) = (x - x0, y - y0);
            [start[0] + c * x - s * y, start[1] + s * x + c * y]
        })
        .collect();
    Sequence::from_xy(&out).unwrap()
}

/// Three simple walks that differ along their whole length: straight, turning left, turning right.
pub fn three() -> Vec<(String, Sequence)> {
    vec![
        ("line".to_string(), walk(LINE, [0.0, 0.0], 0.0)),
        ("left".to_string(), walk(LEFT, [0.0, 0.0], 0.0)),
        ("right".to_string(), walk(RIGHT, [0.0, 0.0], 0.0)),
    ]
}

pub const SINE: Shape = Shape::Sine {
    a: 0.1,
    k: 2.0 * std::f64::consts::PI / 0.8,
    length: 0.8,
};
pub const LEFT: Shape = Shape::Circle { r: 0.15 };
pub const RIGHT: Shape = Shape::Circle { r: -0.15 };
pub const LINE: Shape = Shape::Line { length: 0.5 };

/// The last row of a sequence.
pub fn last(seq: &Sequence) -> [f64; 2] {
    let r = seq.row(seq.len() - 1);
    [r[0], r[1]]
}

/// Heading (radians) of the last step.
pub fn end_heading(seq: &Sequence) -> f64 {
    let (a, b) = (
        seq.row(seq.len() - 2 - GAIT as usize),
        seq.row(seq.len() - 1),
    );
    (b[1] - a[1]).atan2(b[0] - a[0])
}

/// An edited model file as a version 2 file (no checksum), so that the checks of its fields
/// run rather than the checksum's.
pub fn edited(value: &serde_json::Value) -> String {
    let mut value = value.clone();
    let file = value.as_object_mut().unwrap();
    file.remove("checksum");
    file.insert("version".into(), srnpb_core::MODEL_VERSION_UNSEALED.into());
    value.to_string()
}
