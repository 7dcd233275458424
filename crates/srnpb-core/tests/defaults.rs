//! The library default on data it was not tuned for: constant velocity as the untrained
//! answer, invariance to the unit of length, short prefixes, bounded training.

use srnpb_core::{Config, PbChoice, RecogniserOptions, Sequence, Trainer, extrapolate, train};

/// A walk of `n` rows at `speed` per step along `angle`, weaving by `weave` per step sideways.
fn walk(n: usize, speed: f64, angle: f64, weave: f64, origin: [f64; 2]) -> Sequence {
    let (c, s) = (angle.cos(), angle.sin());
    let rows: Vec<[f64; 2]> = (0..n)
        .map(|t| {
            let (a, b) = (speed * t as f64, weave * (0.4 * t as f64).sin());
            [origin[0] + c * a - s * b, origin[1] + s * a + c * b]
        })
        .collect();
    Sequence::from_xy(&rows).unwrap()
}

fn scaled(seq: &Sequence, k: f64) -> Sequence {
    Sequence::new(2, seq.as_slice().iter().map(|v| v * k).collect()).unwrap()
}

fn data(k: f64) -> Vec<(String, Sequence)> {
    (0..6)
        .map(|i| {
            let seq = walk(
                40 + 5 * i,
                0.3 + 0.05 * i as f64,
                i as f64,
                0.05,
                [1.0, -2.0],
            );
            (format!("w{i}"), scaled(&seq, k))
        })
        .collect()
}

#[test]
fn the_untrained_default_is_constant_velocity_in_any_direction_unit_and_frame() {
    // A weaving walk turns the egocentric frame at every step; the skip path turns the last
    // step back by the frame's turn, so "the same step again" holds for any heading smoothing.
    for smoothing in [Config::default().heading_smoothing, 1.0, 0.05] {
        for k in [1.0, 1e-3, 500.0] {
            let config = Config {
                heading_smoothing: smoothing,
                ..Config::default()
            };
            let model = Trainer::new(&data(k), &config).unwrap().into_model();
            if smoothing == 0.0 {
                // From the data: the walks weave with a period of 2π / 0.4 = 15.7 samples, so
                // 5 / 16 (or / 15), stored in the model and kept by its file.
                let a = model.config().heading_smoothing;
                assert!((0.3..=0.34).contains(&a), "heading smoothing {a}");
                let back = srnpb_core::Model::from_json(&model.to_json().unwrap()).unwrap();
                assert_eq!(back.config().heading_smoothing, a);
            }
            let weaving = scaled(&walk(30, 0.7, 2.5, 0.3, [3.0, 4.0]), k);
            let pred = model
                .predict(&weaving, &PbChoice::Label("w0".into()))
                .unwrap();
            for t in 1..29 {
                for j in 0..2 {
                    let cv = 2.0 * weaving.row(t)[j] - weaving.row(t - 1)[j];
                    let err = (pred.row(t)[j] - cv).abs();
                    assert!(
                        err < 1e-9 * k,
                        "smoothing {smoothing}, unit {k}, row {t}: off by {err}"
                    );
                }
            }
            // Forecasts from 8 rows, fewer than the recognition window, extrapolate it too.
            let prefix = Sequence::new(2, weaving.as_slice()[..16].to_vec()).unwrap();
            let got = model
                .forecast(&prefix, 12, &RecogniserOptions::default())
                .unwrap();
            let cv = extrapolate(&prefix, 8, 12).unwrap();
            assert_eq!(got.len(), 12);
            for (a, b) in got.as_slice().iter().zip(cv.as_slice()) {
                assert!(
                    (a - b).abs() < 1e-9 * k,
                    "smoothing {smoothing}, unit {k}: forecast {a} against {b}"
                );
            }
        }
    }
}

#[test]
fn a_short_training_on_weaving_walks_keeps_a_straight_walk_near_constant_velocity() {
    let config = Config {
        epochs: 50,
        ..Config::default()
    };
    let straight = walk(30, 0.4, -1.0, 0.0, [0.0, 0.0]);
    let worst = |config: &Config| {
        let model = train(&data(1.0), config).unwrap();
        let rec = model
            .recognise(&straight, &RecogniserOptions::default())
            .unwrap();
        (1..29)
            .map(|t| {
                let (p, a) = (rec.prediction.row(t), straight.row(t + 1));
                (p[0] - a[0]).hypot(p[1] - a[1])
            })
            .fold(0.0f64, f64::max)
    };
    let residual = worst(&config);
    let plain = worst(&Config {
        residual: false,
        ..config
    });
    // A quarter of the 0.4 step at most, and well below the same network without the path.
    assert!(residual < 0.1, "worst one-step error {residual}");
    assert!(
        residual < 0.5 * plain,
        "{residual} with the path, {plain} without"
    );
}

#[test]
fn the_default_forecasts_scale_with_the_data() {
    let config = Config {
        epochs: 40,
        ..Config::default()
    };
    let (small, big) = (
        train(&data(1.0), &config).unwrap(),
        train(&data(1000.0), &config).unwrap(),
    );
    let probe = walk(25, 0.35, 0.3, 0.05, [0.5, 0.5]);
    let opts = RecogniserOptions::default();
    let prefix = Sequence::new(2, probe.as_slice()[..16].to_vec()).unwrap();
    let a = small.forecast(&prefix, 12, &opts).unwrap();
    let b = big.forecast(&scaled(&prefix, 1000.0), 12, &opts).unwrap();
    for (x, y) in a.as_slice().iter().zip(b.as_slice()) {
        assert!(
            (x * 1000.0 - y).abs() < 1e-6 * y.abs().max(1.0),
            "{x} x 1000 vs {y}"
        );
    }
    let (ra, rb) = (
        small.recognise(&probe, &opts).unwrap(),
        big.recognise(&scaled(&probe, 1000.0), &opts).unwrap(),
    );
    assert_eq!(ra.labels, rb.labels);
}

#[test]
fn the_step_budget_bounds_the_epochs() {
    let config = Config {
        step_budget: 10_000,
        ..Config::default()
    };
    let trainer = Trainer::new(&data(1.0), &config).unwrap();
    let epochs = trainer.epochs();
    assert!(epochs * trainer.steps_per_epoch() <= 10_000 && epochs >= 1);
    assert!((epochs + 1) * trainer.steps_per_epoch() > 10_000);
    let unbounded = Config {
        step_budget: 0,
        ..config
    };
    assert_eq!(Trainer::new(&data(1.0), &unbounded).unwrap().epochs(), 6000);
}

#[test]
fn held_out_recordings_choose_the_epochs_and_every_recording_keeps_its_pb() {
    // 60 unlabelled weaving walks: enough to keep every tenth aside.
    let data: Vec<(String, Sequence)> = (0..60)
        .map(|i| {
            let w = walk(25, 0.3 + 0.002 * i as f64, 0.1 * i as f64, 0.03, [0.0, 0.0]);
            (i.to_string(), w)
        })
        .collect();
    let config = Config {
        epochs: 40,
        ..Config::default()
    };
    let model = train(&data, &config).unwrap();
    assert_eq!(model.labels().len(), 60);
    let chosen = model.meta().epochs;
    assert!(chosen <= 40);
    // The model is all 60 recordings trained for the chosen epochs, as if asked for them.
    let again = train(
        &data,
        &Config {
            epochs: chosen.max(1),
            holdout: 0.0,
            ..config
        },
    )
    .unwrap();
    let probe = &data[7].1;
    let pb = PbChoice::Label("7".into());
    let reference = if chosen == 0 {
        Trainer::new(&data, &config).unwrap().into_model()
    } else {
        again
    };
    assert_eq!(
        model.predict(probe, &pb).unwrap(),
        reference.predict(probe, &pb).unwrap()
    );
}
