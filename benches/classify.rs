//! Speed of whole-recording classification (`Model::classify`) at the default size.
//!
//! `cargo bench --bench classify -- classify/100`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use srnpb::{Config, Sequence, train};

/// A stroke of `n` rows: shape `k` of 16 (Lissajous-like curves), drawn with a wobble `w`.
fn stroke(n: usize, k: usize, w: f64) -> Sequence {
    let rows: Vec<[f64; 2]> = (0..n)
        .map(|t| {
            let s = t as f64 / (n - 1) as f64;
            let a = (1 + k % 4) as f64 * 3.0 * s;
            let b = (1 + k / 4) as f64 * 2.0 * s + w;
            [100.0 * a.sin() + 3.0 * w, 80.0 * b.cos()]
        })
        .collect();
    Sequence::from_xy(&rows).expect("finite stroke")
}

fn classify(c: &mut Criterion) {
    // 16 labels of 3 recordings each, like the gesture protocol; the speed of classify does
    // not depend on how long the networks trained.
    let data: Vec<(String, Sequence)> = (0..16)
        .flat_map(|k| (0..3).map(move |r| (format!("shape{k}"), stroke(100, k, 0.1 * r as f64))))
        .collect();
    let model = train(
        &data,
        &Config {
            epochs: 20,
            ..Config::default()
        },
    )
    .expect("trains");
    let probe = stroke(100, 5, 0.05);
    let mut g = c.benchmark_group("classify");
    g.throughput(Throughput::Elements(1));
    g.bench_function("100", |b| {
        b.iter(|| black_box(model.classify(black_box(&probe)).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, classify);
criterion_main!(benches);
