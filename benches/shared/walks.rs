//! The BPTT benches' walks and configs, shared with `examples/bench_overhead.rs` so the Python
//! overhead script times the very work the criterion benches do.

use srnpb::{Activation, Config, Encoding, Optimizer, RecognitionRule, Schedule, Sequence};

/// A walk of `n` rows swaying `sway` (m) over a 24-row gait; `f` varies the shape between
/// sequences.
pub fn walk(n: usize, f: f64, sway: f64) -> Sequence {
    let rows: Vec<[f64; 2]> = (0..n)
        .map(|t| {
            let s = 0.0025 * t as f64;
            [s, 0.2 * (f * s).sin() + sway * (t as f64 * 0.26).sin()]
        })
        .collect();
    Sequence::from_xy(&rows).expect("finite walk")
}

/// `n` swaying walks of 300 rows, each its own label.
pub fn walks(n: usize) -> Vec<(String, Sequence)> {
    (0..n)
        .map(|i| (format!("walk{i}"), walk(300, 2.0 + 3.0 * i as f64, 0.02)))
        .collect()
}

/// The three walks the training and recognition benches use; recognition runs on the second.
pub fn data() -> Vec<(String, Sequence)> {
    walks(3)
}

/// The paper's schedule (update after each sequence) at a given hidden size.
pub fn bench_config(hidden: usize) -> Config {
    Config {
        hidden,
        hidden_activation: Activation::Tanh,
        output_activation: Activation::Linear,
        encoding: Encoding::Displacement,
        optimizer: Optimizer::Sgd,
        eta_bp: 1e-4,
        schedule: Schedule::Sequential,
        chunk: 0,
        // BPTT alone: no re-encoding of noisy positions between epochs.
        train_noise: 0.0,
        ..Config::default()
    }
}

/// The paper's recognition (eq. 3, BPTT over the last l = 30 observations) at 10 hidden units,
/// trained for 30 epochs.
pub fn paper_like() -> Config {
    Config {
        epochs: 30,
        hidden: 10,
        recognition: RecognitionRule::Paper,
        chunk: 0,
        ..Config::default()
    }
}

/// The library default trained for 30 epochs at `hidden` units.
pub fn default_config(hidden: usize) -> Config {
    Config {
        epochs: 30,
        hidden,
        ..Config::default()
    }
}
