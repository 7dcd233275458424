//! Model files, determinism and the refusal of bad input (never a panic).

mod common;

use common::*;
use srnpb_core::*;

fn quick() -> Config {
    Config {
        epochs: 40,
        ..Config::default()
    }
}

fn model() -> (Model, Vec<(String, Sequence)>) {
    let data = three();
    (train(&data, &quick()).unwrap(), data)
}

#[test]
fn json_round_trip_is_bit_exact() {
    let (m, data) = model();
    let back = Model::from_json(&m.to_json().unwrap()).unwrap();
    assert_eq!(back.labels(), m.labels());
    assert_eq!(back.meta(), m.meta());
    assert_eq!(back.config(), m.config());
    for (label, seq) in &data {
        let pb = PbChoice::Label(label.clone());
        let (a, b) = (
            m.predict(seq, &pb).unwrap(),
            back.predict(seq, &pb).unwrap(),
        );
        assert!(
            a.as_slice()
                .iter()
                .zip(b.as_slice())
                .all(|(x, y)| x.to_bits() == y.to_bits())
        );
        assert_eq!(m.pb(label).unwrap(), back.pb(label).unwrap());
        let (ra, rb) = (
            m.recognise(seq, &Default::default()).unwrap(),
            back.recognise(seq, &Default::default()).unwrap(),
        );
        assert_eq!(ra, rb);
    }
    // Through a file, and through serde directly.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("m.json");
    m.save(&path).unwrap();
    assert_eq!(
        Model::load(&path).unwrap().to_json().unwrap(),
        m.to_json().unwrap()
    );
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(
        left,
        vec![std::ffi::OsString::from("m.json")],
        "no temporary file left behind"
    );
    let via_serde: Model = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
    assert_eq!(via_serde.to_json().unwrap(), m.to_json().unwrap());
}

#[test]
fn broken_foreign_and_other_version_files_are_refused() {
    let (m, _) = model();
    let json = m.to_json().unwrap();
    assert!(matches!(
        Model::from_json(&json[..json.len() / 2]),
        Err(Error::ModelFormat(_))
    ));
    assert!(matches!(
        Model::from_json(r#"{"format":"other","version":1}"#),
        Err(Error::ModelFormat(_))
    ));
    assert!(matches!(
        Model::from_json("[1, 2]"),
        Err(Error::ModelFormat(_))
    ));
    let v4 = json.replacen("\"version\": 3", "\"version\": 4", 1);
    assert!(matches!(
        Model::from_json(&v4),
        Err(Error::ModelVersion {
            found: 4,
            expected: 3
        })
    ));
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["patterns"][0]["start"] = serde_json::json!([0.0, 0.0, 0.1]);
    assert!(
        matches!(Model::from_json(&edited(&value)), Err(Error::ModelFormat(m)) if m.contains("start of"))
    );
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["weights"]["w"]["rows"] = serde_json::json!(11);
    assert!(
        matches!(Model::from_json(&edited(&value)), Err(Error::ModelFormat(m)) if m.contains("weights.w"))
    );
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["patterns"][1]["label"] = value["patterns"][0]["label"].clone();
    assert!(matches!(
        Model::from_json(&edited(&value)),
        Err(Error::ModelFormat(_))
    ));
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["config"]["eta_bp"] = serde_json::json!(-1.0);
    assert!(matches!(
        Model::from_json(&edited(&value)),
        Err(Error::ModelFormat(_))
    ));
    let dir = tempfile::tempdir().unwrap();
    match Model::load(dir.path().join("missing.json")) {
        Err(Error::Io { source, .. }) => assert_eq!(source.kind(), std::io::ErrorKind::NotFound),
        other => panic!("expected Io, got {other:?}"),
    }
    assert!(matches!(
        m.save(dir.path().join("no/such/dir/m.json")),
        Err(Error::Io { .. })
    ));
}

#[test]
fn a_flipped_digit_fails_the_checksum_and_version_2_files_load_unchecked() {
    let (m, _) = model();
    let json = m.to_json().unwrap();
    assert!(json.contains("\"checksum\": \"fnv1a64:"), "{json}");
    // The first weight with its last digit changed: a valid model, but not the one written.
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    let w0 = value["weights"]["w"]["data"][0].to_string();
    let digit = w0.chars().last().unwrap();
    let flipped_digit = if digit == '1' { '2' } else { '1' };
    let flipped = format!("{}{flipped_digit}", &w0[..w0.len() - 1]);
    let damaged = json.replacen(&w0, &flipped, 1);
    assert_ne!(damaged, json);
    match Model::from_json(&damaged) {
        Err(Error::ModelFormat(e)) => assert!(e.contains("checksum mismatch"), "{e}"),
        other => panic!("expected a checksum mismatch, got {other:?}"),
    }
    let mut no_sum = value.clone();
    no_sum.as_object_mut().unwrap().remove("checksum");
    assert!(
        matches!(Model::from_json(&no_sum.to_string()), Err(Error::ModelFormat(e)) if e.contains("no checksum"))
    );
    // Layout does not count: compact JSON with the keys in another order still loads.
    let compact = Model::from_json(&value.to_string()).unwrap();
    assert_eq!(compact.to_json().unwrap(), json);
    // A version 2 file (no checksum) loads unchecked, and is written again as version 3.
    let old = Model::from_json(&edited(&value)).unwrap();
    assert_eq!(old.to_json().unwrap(), json);
    let old_damaged = edited(&serde_json::from_str(&damaged).unwrap());
    assert!(Model::from_json(&old_damaged).is_ok());
    // Through serde too.
    let via_serde: serde_json::Value = serde_json::to_value(&m).unwrap();
    assert_eq!(via_serde["checksum"], value["checksum"]);
    let mut bad = via_serde.clone();
    bad["weights"]["b_h"][0] = serde_json::json!(0.5);
    assert!(serde_json::from_value::<Model>(bad).is_err());
}

#[test]
fn models_and_recognisers_cross_threads() {
    fn check<T: Send + Sync + Clone + 'static>() {}
    check::<Model>();
    check::<Recogniser>();
    check::<Config>();
    let (m, data) = model();
    let seq = data[0].1.clone();
    let handle = std::thread::spawn(move || {
        m.recognise(&seq, &Default::default())
            .map(|r| r.labels.len())
    });
    assert_eq!(handle.join().unwrap().unwrap(), data[0].1.len());
}

#[test]
fn an_untrained_model_round_trips_too() {
    let trainer = Trainer::new(&three(), &quick()).unwrap();
    let m = trainer.into_model();
    assert!(m.meta().final_loss.is_nan() && m.meta().epochs == 0);
    let back = Model::from_json(&m.to_json().unwrap()).unwrap();
    assert!(back.meta().final_loss.is_nan());
}

#[test]
fn closed_loop_survives_the_model_file_and_files_without_it_load() {
    let config = Config {
        closed_loop: 0.5,
        ..quick()
    };
    let json = train(&three(), &config).unwrap().to_json().unwrap();
    assert_eq!(Model::from_json(&json).unwrap().config().closed_loop, 0.5);
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["config"]
        .as_object_mut()
        .unwrap()
        .remove("closed_loop");
    let older = Model::from_json(&edited(&value)).unwrap();
    assert_eq!(older.config().closed_loop, 0.0);
}

#[test]
fn the_sample_period_survives_the_model_file_and_files_without_it_load() {
    let (mut m, _) = model();
    assert_eq!(m.sample_period(), None);
    let period = 0.1 + 0.2; // not a short decimal: the round trip must keep every bit
    m.set_sample_period(Some(period)).unwrap();
    let json = m.to_json().unwrap();
    let back = Model::from_json(&json).unwrap();
    assert_eq!(
        back.sample_period().map(f64::to_bits),
        Some(period.to_bits())
    );
    assert_eq!(back.meta(), m.meta());
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["meta"]
        .as_object_mut()
        .unwrap()
        .remove("sample_period");
    assert_eq!(
        Model::from_json(&edited(&value)).unwrap().sample_period(),
        None
    );
    for corrupt in [serde_json::json!(0.0), serde_json::json!(-0.032)] {
        value["meta"]["sample_period"] = corrupt;
        assert!(
            matches!(Model::from_json(&edited(&value)), Err(Error::ModelFormat(e)) if e.contains("sample_period"))
        );
    }
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            m.set_sample_period(Some(bad)),
            Err(Error::InvalidParameter {
                name: "sample_period",
                ..
            })
        ));
    }
    assert_eq!(
        m.sample_period(),
        Some(period),
        "a refused value changes nothing"
    );
    m.set_sample_period(None).unwrap();
    assert_eq!(m.sample_period(), None);
}

#[test]
fn same_seed_same_model_for_both_schedules() {
    let data = three();
    for schedule in [Schedule::Batch, Schedule::Sequential] {
        let c = Config {
            schedule,
            ..quick()
        };
        let (a, b) = (train(&data, &c).unwrap(), train(&data, &c).unwrap());
        assert_eq!(a.to_json().unwrap(), b.to_json().unwrap(), "{schedule:?}");
        let other = train(&data, &Config { seed: 7, ..c }).unwrap();
        assert_ne!(a.to_json().unwrap(), other.to_json().unwrap());
    }
}

#[test]
fn observer_sees_progress_and_can_stop() {
    let data = three();
    let mut seen = Vec::new();
    let m = train_with(&data, &quick(), 10, &mut |p| {
        seen.push(p.epoch);
        if p.epoch == 20 {
            Control::Stop
        } else {
            Control::Continue
        }
    })
    .unwrap();
    assert_eq!(seen, vec![10, 20]);
    assert_eq!((m.meta().epochs, m.meta().stopped_early), (20, true));
    let full = train_with(&data, &quick(), 15, &mut |_| Control::Continue).unwrap();
    assert_eq!((full.meta().epochs, full.meta().stopped_early), (40, false));
    let target = train(
        &data,
        &Config {
            loss_target: Some(1e9),
            ..quick()
        },
    )
    .unwrap();
    assert_eq!(target.meta().epochs, 1);
    assert!(matches!(
        train_with(&data, &quick(), 0, &mut |_| Control::Continue),
        Err(Error::InvalidParameter { name: "every", .. })
    ));
}

#[test]
fn divergence_is_an_error_not_a_model() {
    let data = three();
    let wild = Config {
        optimizer: Optimizer::Sgd,
        eta_bp: 1e6,
        clip: None,
        epochs: 50,
        ..Config::default()
    };
    assert!(matches!(train(&data, &wild), Err(Error::Diverged { epoch, .. }) if epoch <= 50));
    // Adam with clipping keeps every number finite; the loss growth gives it away.
    let adam = Config {
        eta_bp: 1e6,
        epochs: 300,
        ..Config::default()
    };
    match train(&data, &adam) {
        Err(e @ Error::Diverged { epoch, .. }) => {
            assert!(epoch < 300, "{e}");
            let msg = e.to_string();
            assert!(msg.contains("eta_bp") && msg.contains("1000000.0"), "{msg}");
            assert!(msg.contains("times the first epoch's"), "{msg}");
        }
        other => panic!(
            "expected divergence, got {:?}",
            other.map(|m| m.meta().final_loss)
        ),
    }
    // One epoch of one Adam update (one sequence, the paper's schedule) at an absurd rate:
    // finite weights of 1e308, a loss measured before the update, and a model that predicted NaN
    // (found by scripts/fuzz_python.py); the weights the last update left are checked by the
    // same rule.
    let once = Config {
        optimizer: Config::default().optimizer,
        eta_bp: 1e308,
        epochs: 1,
        ..Config::paper()
    };
    match train(&data[..1], &once) {
        Err(e @ Error::Diverged { epoch: 1, .. }) => {
            assert!(
                e.to_string().contains("(after the last update: loss"),
                "{e}"
            )
        }
        other => panic!(
            "expected divergence, got {:?}",
            other.map(|m| m.meta().final_loss)
        ),
    }
    // A rate too high to train well but not divergent (its loss peaks at 267 times the first
    // epoch's and comes back) still trains.
    let high = Config {
        eta_bp: 1.0,
        epochs: 300,
        ..Config::default()
    };
    assert!(train(&data, &high).is_ok());
}

#[test]
fn bad_training_input_is_refused() {
    let s = |n: usize| Sequence::new(2, (0..2 * n).map(|i| i as f64 * 0.01).collect()).unwrap();
    let c = quick();
    assert!(matches!(train(&[], &c), Err(Error::NoSequences)));
    assert!(matches!(
        train(&[("".into(), s(5))], &c),
        Err(Error::EmptyLabel)
    ));
    assert!(matches!(
        train(&[("a".into(), s(1))], &c),
        Err(Error::TooShort { len: 1, min: 2, .. })
    ));
    assert!(matches!(
        train(&[("a".into(), s(0))], &c),
        Err(Error::EmptySequence { .. })
    ));
    let wide = Sequence::new(3, vec![0.0; 30]).unwrap();
    assert!(matches!(
        train(&[("a".into(), s(5)), ("b".into(), wide.clone())], &c),
        Err(Error::WidthMismatch {
            expected: 2,
            got: 3,
            ..
        })
    ));
    assert!(matches!(
        train(&[("a".into(), wide)], &c),
        Err(Error::WidthMismatch {
            expected: 2,
            got: 3,
            ..
        })
    ));
    for bad in [
        Config {
            eta_bp: 0.0,
            ..quick()
        },
        Config {
            window: 0,
            ..quick()
        },
        Config {
            eta_pb: f64::NAN,
            ..quick()
        },
    ] {
        assert!(matches!(
            train(&[("a".into(), s(5))], &bad),
            Err(Error::InvalidParameter { .. })
        ));
    }
    let huge = Config {
        eta_bp: -1e300,
        ..quick()
    };
    let e = train(&[("a".into(), s(5))], &huge).unwrap_err().to_string();
    assert_eq!(
        e,
        "invalid parameter eta_bp = -1e300: must be finite and > 0"
    );
}

#[test]
fn bad_calls_on_a_model_are_refused() {
    let (m, data) = model();
    let seq = &data[0].1;
    let wide = Sequence::new(3, vec![0.0; 9]).unwrap();
    let empty = Sequence::new(2, vec![]).unwrap();
    assert!(matches!(m.pb("nope"), Err(Error::UnknownLabel(l)) if l == "nope"));
    assert!(matches!(
        m.predict(seq, &PbChoice::Label("nope".into())),
        Err(Error::UnknownLabel(_))
    ));
    assert!(matches!(
        m.predict(seq, &PbChoice::Vector(vec![0.0; 2])),
        Err(Error::PbLength {
            expected: 3,
            got: 2
        })
    ));
    assert!(matches!(
        m.predict(seq, &PbChoice::Vector(vec![0.0, f64::NAN, 0.0])),
        Err(Error::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        m.predict(&wide, &PbChoice::Label("line".into())),
        Err(Error::WidthMismatch { .. })
    ));
    assert!(matches!(
        m.predict(&empty, &PbChoice::Label("line".into())),
        Err(Error::EmptySequence { .. })
    ));
    assert!(matches!(
        m.generate(&PbChoice::Label("line".into()), 5, &empty),
        Err(Error::EmptySequence { .. })
    ));
    assert!(matches!(
        m.generate(&PbChoice::Label("line".into()), usize::MAX, seq),
        Err(Error::InvalidParameter { name: "steps", .. })
    ));
    assert!(matches!(
        m.forecast(seq, 1 << 60, &Default::default()),
        Err(Error::InvalidParameter {
            name: "horizon",
            ..
        })
    ));
    assert!(matches!(m.nearest(&[0.0]), Err(Error::PbLength { .. })));
    let opts = |window, eta, start_pb| RecogniserOptions {
        window,
        eta,
        start_pb,
        ..RecogniserOptions::default()
    };
    assert!(matches!(
        m.recogniser(&opts(Some(0), None, None)),
        Err(Error::InvalidParameter { name: "window", .. })
    ));
    assert!(matches!(
        m.recogniser(&opts(Some(usize::MAX), None, None)),
        Err(Error::InvalidParameter { name: "window", .. })
    ));
    assert!(matches!(
        m.recogniser(&opts(None, Some(-0.5), None)),
        Err(Error::InvalidParameter { name: "eta", .. })
    ));
    assert!(matches!(
        m.recogniser(&opts(None, None, Some(vec![0.0]))),
        Err(Error::PbLength { .. })
    ));
    assert!(matches!(
        m.recogniser(&opts(None, None, Some(vec![2.0, 0.0, 0.0]))),
        Err(Error::InvalidParameter { .. })
    ));
    let base = |data: &[(String, Sequence)], window, metric| {
        TemplateRecogniser::new(&m, data, window, metric)
    };
    let e = TemplateMetric::Euclidean;
    assert!(matches!(
        base(&data, Some(0), e),
        Err(Error::InvalidParameter { name: "window", .. })
    ));
    assert!(matches!(
        base(&data, Some(3), TemplateMetric::Dtw { band: 3 }),
        Err(Error::InvalidParameter { name: "band", .. })
    ));
    assert!(matches!(
        base(&data, Some(usize::MAX), e),
        Err(Error::InvalidParameter { name: "window", .. })
    ));
    let renamed = vec![("nope".to_string(), seq.clone())];
    assert!(matches!(
        base(&renamed, None, e),
        Err(Error::UnknownLabel(_))
    ));
    let widened = vec![(data[0].0.clone(), wide.clone())];
    assert!(matches!(
        base(&widened, None, e),
        Err(Error::WidthMismatch { .. })
    ));
    let mut b = base(&data, Some(5), e).unwrap();
    assert!(matches!(
        b.observe(&[0.0]),
        Err(Error::WidthMismatch { .. })
    ));
    assert!(matches!(
        b.observe(&[f64::NAN, 0.0]),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        b.recognise(&wide),
        Err(Error::WidthMismatch { .. })
    ));
    let mut rec = m
        .recogniser(&opts(Some(5), Some(0.1), Some(vec![0.5, -0.5, 0.0])))
        .unwrap();
    assert!((rec.pb()[0] - 0.5).abs() < 1e-12);
    assert!(matches!(rec.forecast(3), Err(Error::EmptySequence { .. })));
    assert!(matches!(
        rec.push(&[0.0]),
        Err(Error::WidthMismatch {
            expected: 2,
            got: 1,
            ..
        })
    ));
    assert!(matches!(
        rec.push(&[f64::INFINITY, 0.0]),
        Err(Error::NonFinite { index: 0, .. })
    ));
    let step = rec.push(&[0.0, 0.0]).unwrap();
    assert!(matches!(
        rec.push(&[f64::MAX, -f64::MAX]),
        Err(Error::NonFinite { .. })
    ));
    let far = Sequence::from_xy(&[[f64::MAX, 0.0], [-f64::MAX, 0.0]]).unwrap();
    let r = m.predict(&far, &PbChoice::Label("line".into()));
    assert!(matches!(r, Err(Error::NonFinite { .. })), "{r:?}");
    assert!(matches!(
        train(&[("a".into(), far)], &quick()),
        Err(Error::NonFinite { .. })
    ));
    assert_eq!(
        (
            step.prediction.len(),
            step.pb.len(),
            step.nearest.confidence.len()
        ),
        (2, 3, 3)
    );
    assert!((step.nearest.confidence.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    rec.reset();
    assert_eq!(rec.observations(), 0);
    assert!(matches!(rmse(seq, &wide), Err(Error::WidthMismatch { .. })));
}

#[test]
fn every_layer_size_trains_recognises_and_generates() {
    // The kernels work in blocks of four rows; sizes around the block edges once sliced past
    // the end of a weight matrix (hidden 4 panicked).
    let data = three();
    for hidden in 1..=13 {
        for architecture in [Architecture::Srnpb, Architecture::Rnnpb { context: hidden }] {
            let config = Config {
                hidden,
                pb: 1 + hidden % 4,
                epochs: 3,
                architecture,
                ..Config::default()
            };
            let model = train(&data, &config).unwrap();
            assert!(model.meta().final_loss.is_finite(), "hidden {hidden}");
            let rec = model
                .recognise(&data[0].1, &RecogniserOptions::default())
                .unwrap();
            assert_eq!(rec.prediction.len(), data[0].1.len());
            let generated = model
                .generate(&PbChoice::Label(data[1].0.clone()), 20, &data[1].1)
                .unwrap();
            assert_eq!(generated.len(), 20, "hidden {hidden}");
        }
    }
}

#[test]
fn a_snapshot_mid_training_is_the_model_of_that_epoch() {
    let data = three();
    let c = Config {
        epochs: 6,
        ..quick()
    };
    let mut trainer = Trainer::new(&data, &c).unwrap();
    for _ in 0..3 {
        trainer.epoch().unwrap();
    }
    let snap = trainer.model();
    let early = train(
        &data,
        &Config {
            epochs: 3,
            ..c.clone()
        },
    )
    .unwrap();
    let pb = PbChoice::Label(data[0].0.clone());
    let (a, b) = (
        snap.predict(&data[0].1, &pb).unwrap(),
        early.predict(&data[0].1, &pb).unwrap(),
    );
    assert_eq!(a.as_slice(), b.as_slice());
    assert_eq!(snap.meta().loss_history, early.meta().loss_history);
    assert!(snap.meta().stopped_early && snap.meta().epochs == 3);
    // Training goes on after the snapshot, and the snapshot stays as it was.
    trainer.epoch().unwrap();
    let later = trainer.into_model();
    assert_eq!(later.meta().epochs, 4);
    assert_ne!(
        later.predict(&data[0].1, &pb).unwrap().as_slice(),
        a.as_slice()
    );
    assert_eq!(
        snap.predict(&data[0].1, &pb).unwrap().as_slice(),
        a.as_slice()
    );
}

#[test]
fn the_unit_survives_the_model_file_and_files_without_it_load() {
    let (mut m, _) = model();
    assert_eq!((m.unit(), m.unit_or_default()), (None, "data units"));
    m.set_unit(Some("px")).unwrap();
    let json = m.to_json().unwrap();
    let back = Model::from_json(&json).unwrap();
    assert_eq!((back.unit(), back.unit_or_default()), (Some("px"), "px"));
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["meta"].as_object_mut().unwrap().remove("unit");
    assert_eq!(Model::from_json(&edited(&value)).unwrap().unit(), None);
    for bad in ["", " mm", "m,s", "a\nb", &"u".repeat(33)] {
        assert!(
            matches!(
                m.set_unit(Some(bad)),
                Err(Error::InvalidParameter { name: "unit", .. })
            ),
            "{bad:?}"
        );
        value["meta"]["unit"] = serde_json::json!(bad);
        assert!(
            matches!(Model::from_json(&edited(&value)), Err(Error::ModelFormat(e)) if e.contains("unit")),
            "{bad:?}"
        );
    }
    assert_eq!(m.unit(), Some("px"), "a refused value changes nothing");
    m.set_unit(Some("µm")).unwrap();
    m.set_unit(None).unwrap();
    assert_eq!(m.unit(), None);
}

#[test]
fn pb_vectors_out_of_the_squash_range_are_refused_everywhere_alike() {
    let (m, data) = model();
    let seq = &data[0].1;
    let start = Sequence::from_xy(&[[0.0, 0.0]]).unwrap();
    // The default PB squash is tanh: outputs in (-1, 1). Nothing is clipped.
    for bad in [1.0, -1.5, 5.0] {
        let p = vec![0.0, bad, 0.0];
        let made = m
            .generate(&PbChoice::Vector(p.clone()), 5, &start)
            .unwrap_err();
        let opts = RecogniserOptions {
            start_pb: Some(p.clone()),
            ..Default::default()
        };
        let rec = m.recognise(seq, &opts).unwrap_err();
        for e in [&made, &rec] {
            let msg = e.to_string();
            assert!(
                msg.contains("value 1 lies outside the open range (-1, 1)"),
                "{msg}"
            );
        }
        assert!(matches!(made, Error::InvalidParameter { name: "pb", .. }));
        assert!(matches!(
            rec,
            Error::InvalidParameter {
                name: "start_pb",
                ..
            }
        ));
        assert!(m.predict(seq, &PbChoice::Vector(p.clone())).is_err());
        assert!(m.nearest(&p).is_err());
    }
    let inside = vec![0.0, 0.99, -0.5];
    assert_eq!(
        m.generate(&PbChoice::Vector(inside.clone()), 5, &start)
            .unwrap()
            .len(),
        5
    );
    let opts = RecogniserOptions {
        start_pb: Some(inside),
        ..Default::default()
    };
    assert!(m.recognise(seq, &opts).is_ok());
}

#[test]
fn a_huge_burn_in_is_named_not_the_window() {
    let config = Config {
        burn_in: 1_000_000_000_000,
        ..quick()
    };
    match train(&three(), &config) {
        Err(Error::InvalidParameter { name, .. }) => assert_eq!(name, "burn_in"),
        other => panic!("expected burn_in to be refused, got {:?}", other.err()),
    }
}

#[test]
fn messages_name_rows_columns_and_row_counts() {
    let mut data = vec![0.0; 40];
    data[21] = f64::NAN;
    let e = Sequence::new(2, data).unwrap_err().to_string();
    assert!(e.contains("row 10, column 1"), "{e}");
    let a = Sequence::from_xy(&[[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]).unwrap();
    let b = Sequence::from_xy(&[[0.0, 0.0], [1.0, 1.0]]).unwrap();
    let e = one_step_rmse(&a, &b).unwrap_err().to_string();
    assert!(e.contains("expected 3 rows, got 2"), "{e}");
    assert!(!e.contains("width"), "{e}");
    let one = Sequence::from_xy(&[[0.0, 0.0]]).unwrap();
    let e = one_step_rmse(&one, &one).unwrap_err().to_string();
    assert_eq!(e, "the sequence has 1 rows, needs at least 2");
}

/// `seq` with every value mapped by `f`.
fn mapped(seq: &Sequence, f: impl Fn(f64) -> f64) -> Sequence {
    Sequence::new(seq.dim(), seq.as_slice().iter().map(|&v| f(v)).collect()).unwrap()
}

/// The largest difference between `a` and `b` mapped back by `back`.
fn gap(a: &Sequence, b: &Sequence, back: impl Fn(f64) -> f64) -> f64 {
    a.as_slice()
        .iter()
        .zip(b.as_slice())
        .map(|(x, y)| (x - back(*y)).abs())
        .fold(0.0, f64::max)
}

#[test]
fn huge_values_are_refused_by_name_or_scaled_never_nan() {
    // Found by scripts/fuzz_python.py: squares of values past 1e154 overflowed, and recognition
    // and prediction returned NaN or inf without an error.
    let (m, data) = model();
    let walk = &data[0].1;
    let label = PbChoice::Label(data[0].0.clone());
    let mut rows = walk.as_slice().to_vec();
    rows[20] = 1e154;
    let outlier = Sequence::new(2, rows).unwrap();
    let e = m
        .recognise(&outlier, &RecogniserOptions::default())
        .unwrap_err();
    assert!(matches!(e, Error::OutOfScale { .. }), "{e:?}");
    assert!(e.to_string().contains("beyond the ±1e100"), "{e}");
    let mut rec = m.recogniser(&RecogniserOptions::default()).unwrap();
    rec.push(walk.row(0)).unwrap();
    let e = rec.push(&[1e154, 0.0]).unwrap_err();
    assert!(matches!(e, Error::OutOfScale { .. }), "{e:?}");
    let far = mapped(walk, |v| v * 1e160);
    let e = m.predict(&far, &label).unwrap_err();
    assert!(matches!(e, Error::OutOfScale { index: 2, .. }), "{e:?}");
    assert!(e.to_string().contains("row 1, column 0"), "{e}");
    assert!(matches!(
        m.generate(&label, 5, &far),
        Err(Error::OutOfScale { .. })
    ));
    // Trained on the walks in units of 1e-300 m (steps of 1e297, whose squares overflow), the
    // default's scaler, noise and gait period are the same: the same model, scaled, and the
    // same error.
    let scale = 1e300;
    let big: Vec<(String, Sequence)> = data
        .iter()
        .map(|(l, s)| (l.clone(), mapped(s, |v| v * scale)))
        .collect();
    let mb = train(&big, &quick()).unwrap();
    let (a, b) = (
        m.predict(walk, &label).unwrap(),
        mb.predict(&big[0].1, &label).unwrap(),
    );
    let g = gap(&a, &b, |y| y / scale);
    assert!(g < 1e-12, "{g}");
    let (ea, eb) = (
        one_step_rmse(walk, &a).unwrap(),
        one_step_rmse(&big[0].1, &b).unwrap(),
    );
    for (x, y) in ea.iter().zip(&eb) {
        assert!((x - y / scale).abs() < 1e-12 * x, "{ea:?} against {eb:?}");
    }
    // Positions near 1.5e308, where the sum of the smallest and largest overflows: the position
    // encoding's scaler halves first.
    let paper = Config {
        epochs: 40,
        ..Config::paper()
    };
    let (shift, unit) = (1.5e308, 1e305);
    let near_max: Vec<(String, Sequence)> = data
        .iter()
        .map(|(l, s)| (l.clone(), mapped(s, |v| shift + v * unit)))
        .collect();
    let (a, b) = (
        train(&data, &paper).unwrap().predict(walk, &label).unwrap(),
        train(&near_max, &paper)
            .unwrap()
            .predict(&near_max[0].1, &label)
            .unwrap(),
    );
    let g = gap(&a, &b, |y| (y - shift) / unit);
    assert!(g < 1e-9, "{g}");
}

/// A model file sealed by an earlier version (5b1e5db: before `Config::label_rule`), with a
/// course network inside: a field added since must not break its checksum.
#[test]
fn a_model_file_of_an_earlier_version_still_loads() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/model_v3_course_network.json"
    );
    let text = std::fs::read_to_string(path).unwrap();
    let m = Model::from_json(&text).unwrap();
    assert_eq!(m.labels(), ["line", "circle"]);
    assert!(m.has_course_networks());
    assert_eq!(m.config().label_rule, LabelRule::NearestPb);
    // Written again it is the same file.
    assert_eq!(m.to_json().unwrap(), text.trim_end());
}

#[test]
fn a_file_without_a_checksum_is_flagged_and_huge_weights_are_refused() {
    let (m, _) = model();
    assert!(!m.unchecked());
    let value: serde_json::Value = serde_json::from_str(&m.to_json().unwrap()).unwrap();
    let old = Model::from_json(&edited(&value)).unwrap();
    assert!(
        old.unchecked(),
        "a version 2 file loads unchecked, and says so"
    );
    assert!(
        !Model::from_json(&old.to_json().unwrap())
            .unwrap()
            .unchecked()
    );
    let v2: serde_json::Value = serde_json::from_str(&edited(&value)).unwrap();
    assert!(serde_json::from_value::<Model>(v2).unwrap().unchecked());
    // Finite weights too large for a step's sums would give NaN results, silently.
    for weight in [1e308, -1e101] {
        let mut huge = value.clone();
        huge["weights"]["v"]["data"][0] = serde_json::json!(weight);
        match Model::from_json(&edited(&huge)) {
            Err(Error::ModelFormat(e)) => {
                assert!(e.contains(&format!("weights hold {weight:e}")), "{e}")
            }
            other => panic!("expected the weight refused, got {other:?}"),
        }
    }
}
