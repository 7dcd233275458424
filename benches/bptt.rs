//! Speed of training (forward + exact BPTT + update) and of online recognition.
//!
//! `cargo bench --bench bptt -- --warm-up-time 1 --measurement-time 3`; one of them:
//! `cargo bench --bench bptt -- bptt_train/10`.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use srnpb::{Config, LabelRule, RecogniserOptions, Schedule, Trainer};

#[path = "shared/walks.rs"]
mod walks;

use walks::{bench_config, data, default_config, paper_like, walk, walks};

/// The three walks of [`data`] without their sway: no gait, so the evidence readout sees the
/// outline of the path.
fn strokes() -> Vec<(String, srnpb::Sequence)> {
    (0..3)
        .map(|i| (format!("stroke{i}"), walk(300, 2.0 + 3.0 * i as f64, 0.0)))
        .collect()
}

fn bptt_train(c: &mut Criterion) {
    let data = data();
    let mut group = c.benchmark_group("bptt_train");
    for hidden in [10, 64, 256] {
        let mut trainer = Trainer::new(&data, &bench_config(hidden)).expect("valid setup");
        group.throughput(Throughput::Elements(trainer.steps_per_epoch() as u64));
        group.bench_function(hidden.to_string(), |b| {
            b.iter(|| black_box(trainer.epoch().expect("finite loss")))
        });
    }
    group.finish();
}

/// Many recordings at once: 32 walks of 300 steps, the batch schedule (one update per epoch),
/// at the paper's 10 hidden units; `bptt_train_batch` on one thread, `bptt_train_batch_mt` on
/// all cores.
fn bptt_train_batch(c: &mut Criterion) {
    let data = walks(32);
    let config = Config {
        schedule: Schedule::Batch,
        ..bench_config(10)
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    for (id, pool) in [
        ("bptt_train_batch", Some(&one)),
        ("bptt_train_batch_mt", None),
    ] {
        let mut trainer = Trainer::new(&data, &config).expect("valid setup");
        let mut group = c.benchmark_group(id);
        group.throughput(Throughput::Elements(trainer.steps_per_epoch() as u64));
        group.bench_function("10", |b| {
            b.iter(|| {
                let mut epoch = || black_box(trainer.epoch().expect("finite loss"));
                match pool {
                    Some(pool) => pool.install(epoch),
                    None => epoch(),
                }
            })
        });
        group.finish();
    }
}

/// Online recognition, one observation at a time over a 300-step walk.
///
/// `recognise_online/10` is the paper's algorithm, the one the reference figures ran:
/// eq. 3 with BPTT over the last l = 30 observations, at 10 hidden units.
/// `recognise_online_default/H` is the library default (Gauss-Newton over 10 warm-up + 30 window
/// steps, about 2.5x the work, and the evidence readout's label) at H hidden units: 10 compares
/// with the paper's, 20 is the default's own size. `recognise_online_nearest/20` is the default
/// named by the nearest PB instead, without the readout: the two differ by the readout's cost.
/// `recognise_online_outline/20` is the default on the same walks without their sway, whose
/// readout sees the outline of everything seen (no gait).
fn recognise_online(c: &mut Criterion) {
    let data = data();
    let strokes = strokes();
    let nearest = RecogniserOptions {
        label: Some(LabelRule::NearestPb),
        ..RecogniserOptions::default()
    };
    let plan = [
        (
            "recognise_online",
            &data,
            vec![paper_like()],
            RecogniserOptions::default(),
        ),
        (
            "recognise_online_default",
            &data,
            vec![default_config(10), default_config(20)],
            RecogniserOptions::default(),
        ),
        (
            "recognise_online_nearest",
            &data,
            vec![default_config(20)],
            nearest,
        ),
        (
            "recognise_online_outline",
            &strokes,
            vec![default_config(20)],
            RecogniserOptions::default(),
        ),
    ];
    for (id, data, configs, opts) in plan {
        let seq = &data[1].1;
        let mut group = c.benchmark_group(id);
        group.throughput(Throughput::Elements(seq.len() as u64));
        for config in configs {
            let model = srnpb::train(data, &config).expect("trains");
            let mut rec = model.recogniser(&opts).expect("valid options");
            group.bench_function(config.hidden.to_string(), |b| {
                b.iter(|| {
                    rec.reset();
                    for t in 0..seq.len() {
                        black_box(rec.push(seq.row(t)).expect("valid observation"));
                    }
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bptt_train, bptt_train_batch, recognise_online);
criterion_main!(benches);
