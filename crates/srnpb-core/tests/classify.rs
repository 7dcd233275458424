//! Whole-recording classification: labels of shapes drawn at other scales, places, rates and
//! speeds, invariance of label and confidence, bad inputs, model file round trip.

mod common;

use common::edited;
use srnpb_core::*;

/// Shape `kind` drawn with `n` rows, scale `s`, offset `o`, a speed profile that varies with
/// `warp` (0: even speed) and a small per-recording wobble `w`.
fn draw(kind: &str, n: usize, s: f64, o: (f64, f64), warp: f64, w: f64) -> Sequence {
    let rows: Vec<[f64; 2]> = (0..n)
        .map(|t| {
            let u = t as f64 / (n - 1) as f64;
            let u = u + warp * u * (1.0 - u); // uneven drawing speed, same path
            let (x, y) = match kind {
                "circle" => {
                    let a = std::f64::consts::TAU * u;
                    (a.cos(), a.sin())
                }
                "line" => (u, 0.5 * u + w * (6.0 * u).sin()),
                _ => {
                    // zig-zag: four strokes left to right
                    let z = (4.0 * u).fract();
                    let up = ((4.0 * u) as usize).is_multiple_of(2);
                    (u, if up { z } else { 1.0 - z })
                }
            };
            [o.0 + s * (x + w * (3.0 * u).cos()), o.1 + s * y]
        })
        .collect();
    Sequence::from_xy(&rows).unwrap()
}

const KINDS: [&str; 3] = ["circle", "line", "zigzag"];

fn model() -> Model {
    model_with(Config::default().shape_networks)
}

fn model_with(shape_networks: usize) -> Model {
    let data: Vec<(String, Sequence)> = KINDS
        .iter()
        .flat_map(|k| {
            [
                (40, 1.0, 0.0, 0.0),
                (90, 3.0, 0.3, 0.02),
                (60, 0.5, -0.3, -0.02),
            ]
            .map(|(n, s, warp, w)| (k.to_string(), draw(k, n, s, (s, -s), warp, w)))
        })
        .collect();
    let config = Config {
        epochs: 600,
        shape_networks,
        ..Config::default()
    };
    train(&data, &config).unwrap()
}

#[test]
fn each_shape_network_trains_from_its_own_seed_and_none_means_no_classify() {
    let json =
        |m: &Model| -> serde_json::Value { serde_json::from_str(&m.to_json().unwrap()).unwrap() };
    let (three, one) = (json(&model()), json(&model_with(1)));
    let members = three["shape"]["members"].as_array().unwrap();
    assert_eq!(members.len(), 3);
    // The first network is the one a single-network model trains; the others start elsewhere.
    assert_eq!(members[0], one["shape"]["members"][0]);
    assert_ne!(members[1]["net"]["weights"], members[0]["net"]["weights"]);
    let none = model_with(0);
    let e = none
        .classify(&draw("circle", 50, 1.0, (0.0, 0.0), 0.0, 0.0))
        .unwrap_err();
    assert!(e.to_string().contains("shape_networks 0"), "{e}");
}

#[test]
fn shapes_at_other_scales_places_rates_and_speeds_are_labelled_right() {
    let m = model();
    for k in KINDS {
        for (n, s, o, warp) in [
            (25, 0.01, (5.0, 5.0), 0.0),
            (300, 1000.0, (-3e3, 2e4), -0.5),
            (70, 7.0, (0.0, 0.0), 0.6),
        ] {
            let c = m.classify(&draw(k, n, s, o, warp, 0.01)).unwrap();
            assert_eq!(c.label, k, "{k} drawn with {n} rows at scale {s}: {c:?}");
            let sum: f64 = c.confidence.iter().sum();
            assert!((sum - 1.0).abs() < 1e-12);
            let best = m.labels().iter().position(|l| l == k).unwrap();
            assert!(c.confidence[best] > 0.5, "{k}: {:?}", c.confidence);
            assert_eq!(c.pb.len(), 6);
            assert!(c.error.is_finite() && c.error >= 0.0);
        }
    }
}

#[test]
fn label_and_confidence_do_not_depend_on_scale_place_or_rate() {
    let m = model();
    for k in KINDS {
        let base = draw(k, 80, 2.0, (1.0, 1.0), 0.2, 0.01);
        let c = m.classify(&base).unwrap();
        // Scaling by a power of two is exact in floating point: bit-identical result.
        let doubled: Vec<f64> = base.as_slice().iter().map(|v| v * 4.0).collect();
        assert_eq!(m.classify(&Sequence::new(2, doubled).unwrap()).unwrap(), c);
        let moved: Vec<f64> = base
            .as_slice()
            .iter()
            .enumerate()
            .map(|(i, v)| 37.3 * v + if i % 2 == 0 { 1234.5 } else { -77.0 })
            .collect();
        let cm = m.classify(&Sequence::new(2, moved).unwrap()).unwrap();
        assert_eq!(cm.label, c.label);
        for (a, b) in cm.confidence.iter().zip(&c.confidence) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        // So large that a step's square overflows: still the same shape.
        let huge: Vec<f64> = base.as_slice().iter().map(|v| v * 1e160).collect();
        let ch = m.classify(&Sequence::new(2, huge).unwrap()).unwrap();
        assert_eq!(ch.label, c.label);
        for (a, b) in ch.confidence.iter().zip(&c.confidence) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        // The same path sampled at another rate and speed.
        let resampled = draw(k, 233, 2.0, (1.0, 1.0), -0.3, 0.01);
        let cr = m.classify(&resampled).unwrap();
        assert_eq!(cr.label, c.label);
        for (a, b) in cr.confidence.iter().zip(&c.confidence) {
            assert!((a - b).abs() < 0.05, "{a} vs {b}");
        }
    }
}

#[test]
fn bad_recordings_and_models_without_a_shape_network_are_refused() {
    let m = model();
    // A cancel asked before the labels' regenerations: no result, whatever the label count.
    let rec = draw("circle", 50, 1.0, (0.0, 0.0), 0.0, 0.0);
    let checks = std::sync::atomic::AtomicUsize::new(0);
    let after_two = || checks.fetch_add(1, std::sync::atomic::Ordering::SeqCst) >= 2;
    assert!(matches!(
        m.classify_with(&rec, &Cancel::new(&after_two)),
        Err(Error::Cancelled)
    ));
    assert_eq!(checks.into_inner(), 3, "one check per label until the stop");
    let c = m.classify_with(&rec, &Cancel::NEVER).unwrap();
    assert_eq!(c.label, m.classify(&rec).unwrap().label);
    let empty = Sequence::new(2, vec![]).unwrap();
    assert!(matches!(
        m.classify(&empty),
        Err(Error::EmptySequence { .. })
    ));
    let one = Sequence::from_xy(&[[1.0, 2.0]]).unwrap();
    assert!(matches!(
        m.classify(&one),
        Err(Error::TooShort { len: 1, .. })
    ));
    let still = Sequence::from_xy(&[[1.0, 2.0]; 10]).unwrap();
    let e = m.classify(&still).unwrap_err();
    assert!(e.to_string().contains("must move"), "{e}");
    let wide = Sequence::new(3, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
    assert!(matches!(
        m.classify(&wide),
        Err(Error::WidthMismatch { .. })
    ));
    let single = train(
        &[("a".to_string(), draw("line", 30, 1.0, (0.0, 0.0), 0.0, 0.0))],
        &Config {
            epochs: 5,
            ..Config::default()
        },
    )
    .unwrap();
    let e = single
        .classify(&draw("line", 30, 1.0, (0.0, 0.0), 0.0, 0.0))
        .unwrap_err();
    assert!(e.to_string().contains("no shape network"), "{e}");
}

#[test]
fn model_files_keep_classification_bit_identical_and_older_files_load() {
    let m = model();
    let back = Model::from_json(&m.to_json().unwrap()).unwrap();
    for k in KINDS {
        let seq = draw(k, 50, 3.0, (0.5, 0.5), 0.1, 0.0);
        assert_eq!(back.classify(&seq).unwrap(), m.classify(&seq).unwrap());
    }
    // A file written before the shape network existed: loads, and says why it cannot classify.
    let mut v: serde_json::Value = serde_json::from_str(&m.to_json().unwrap()).unwrap();
    v.as_object_mut().unwrap().remove("shape");
    let old = Model::from_json(&edited(&v)).unwrap();
    let e = old
        .classify(&draw("line", 30, 1.0, (0.0, 0.0), 0.0, 0.0))
        .unwrap_err();
    assert!(e.to_string().contains("no shape network"), "{e}");
    // A corrupted shape network is refused with a reason.
    let mut v: serde_json::Value = serde_json::from_str(&m.to_json().unwrap()).unwrap();
    v["shape"]["members"][1]["temperature"] = serde_json::json!(-1.0);
    let e = Model::from_json(&edited(&v)).unwrap_err();
    assert!(e.to_string().contains("member 1: temperature"), "{e}");
    let e = Model::from_json(&v.to_string()).unwrap_err();
    assert!(e.to_string().contains("checksum mismatch"), "{e}");
    // A file of one shape network in the layout before there were several: loads, and
    // classifies as that network alone does.
    let mut v: serde_json::Value = serde_json::from_str(&m.to_json().unwrap()).unwrap();
    let first = v["shape"]["members"][0].clone();
    v["shape"] = serde_json::json!({
        "points": v["shape"]["points"],
        "temperature": first["temperature"],
        "net": first["net"],
    });
    let single = Model::from_json(&edited(&v)).unwrap();
    let mut one: serde_json::Value = serde_json::from_str(&m.to_json().unwrap()).unwrap();
    one["shape"]["members"] = serde_json::json!([first]);
    let one = Model::from_json(&edited(&one)).unwrap();
    let seq = draw("circle", 50, 3.0, (0.5, 0.5), 0.1, 0.0);
    assert_eq!(single.classify(&seq).unwrap(), one.classify(&seq).unwrap());
    // Both layouts at once, or neither, is a broken file.
    v["shape"]["members"] = serde_json::json!([first]);
    let e = Model::from_json(&edited(&v)).unwrap_err();
    assert!(e.to_string().contains("either `members`"), "{e}");
}
