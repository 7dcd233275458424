//! Walker speed: one whole `sine` walk at 60 Hz physics. Throughput is physics steps, so
//! steps/s divided by 60 is the real-time factor.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use srnpb::sim::{SETTLE_TIME, WalkerOptions, simulate_preset};
use std::hint::black_box;

fn walk(c: &mut Criterion) {
    let opts = WalkerOptions {
        physics_hz: 60.0,
        ..WalkerOptions::default()
    };
    let tr = simulate_preset("sine", &opts).expect("the sine preset walks");
    // Settling steps plus one step per 1/60 s of the recorded walk (it ends on the step that
    // passes the path's end).
    let walked = tr.t.last().copied().unwrap_or(0.0);
    let steps = ((SETTLE_TIME + walked) * opts.physics_hz).round() as u64 + 1;
    let mut group = c.benchmark_group("walk");
    group.throughput(Throughput::Elements(steps));
    group.bench_function("sine", |b| {
        b.iter(|| simulate_preset(black_box("sine"), black_box(&opts)).expect("walks"))
    });
    group.finish();
}

criterion_group!(benches, walk);
criterion_main!(benches);
