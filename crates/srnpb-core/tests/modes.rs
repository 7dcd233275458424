//! Learning, recognition and generation on simple synthetic walks, as the issue lists them.

mod common;

use common::*;
use srnpb_core::*;

/// The library default, with the zero-context pieces run without warm-up: on these short,
/// noise-free walks that keeps the PB the only thing that tells the patterns apart.
fn config(encoding: Encoding) -> Config {
    Config {
        encoding,
        burn_in: 0,
        ..Config::default()
    }
}

/// The library default (egocentric) trained on [`three`], once for every test that reads it:
/// a default training is the costliest step of these tests.
fn default_model() -> &'static Model {
    static MODEL: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
    MODEL.get_or_init(|| train(&three(), &config(Encoding::Egocentric)).unwrap())
}

/// [`default_model`] trained on whole sequences (`chunk: 0`), for closed-loop generation far
/// beyond the 30-step training pieces.
fn whole_sequence_model() -> &'static Model {
    static MODEL: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
    MODEL.get_or_init(|| {
        let config = Config {
            chunk: 0,
            ..config(Encoding::Egocentric)
        };
        train(&three(), &config).unwrap()
    })
}

/// The PB names the walk itself here (the paper's mode), whatever the config's label rule: the
/// default's evidence readout needs a few chords of a walk before it names a curve, and it is
/// tested in `evidence.rs` and scored on decidable steps by the experiment.
fn by_pb() -> RecogniserOptions {
    RecogniserOptions {
        label: Some(LabelRule::NearestPb),
        ..RecogniserOptions::default()
    }
}

/// Share of steps after the first window whose nearest label is `want`.
fn share_right(model: &Model, seq: &Sequence, want: &str) -> f64 {
    let rec = model.recognise(seq, &by_pb()).unwrap();
    share_of(model, &rec.labels, want)
}

/// Share of `labels` after the first window that are `want`.
fn share_of(model: &Model, labels: &[usize], want: &str) -> f64 {
    let want = model.labels().iter().position(|l| l == want).unwrap();
    let w = model.config().window;
    labels[w..].iter().filter(|&&l| l == want).count() as f64 / (labels.len() - w) as f64
}

/// Feeds the walks one after another through one recogniser, each starting where and in the
/// direction the last ended; returns, per walk after the first, the steps until the label
/// settled on it (10 in a row).
fn switch_steps(model: &Model, walks: &[(&str, Shape)]) -> Vec<Option<usize>> {
    let mut rec = model.recogniser(&by_pb()).unwrap();
    let (mut at, mut heading) = ([0.0, 0.0], 0.0);
    let mut out = Vec::new();
    for (i, (label, shape)) in walks.iter().enumerate() {
        let seq = walk(*shape, at, heading);
        let want = model.labels().iter().position(|l| l == label).unwrap();
        let labels: Vec<usize> = (0..seq.len())
            .map(|t| rec.push(seq.row(t)).unwrap().nearest.label)
            .collect();
        (at, heading) = (last(&seq), end_heading(&seq));
        if i > 0 {
            out.push((0..labels.len()).find(|&s| labels[s..].iter().take(10).all(|&l| l == want)));
        }
    }
    out
}

#[test]
fn training_lowers_the_loss_and_recognition_finds_each_walk() {
    let data = three();
    let model = default_model();
    let h = &model.meta().loss_history;
    assert_eq!(h.len(), model.config().epochs);
    // The untrained default is constant velocity (`residual`), so the first epoch's loss is
    // constant velocity's; training goes 4.5-fold below it (the noise puts a floor under it).
    assert!(
        h[0] / h[h.len() - 1] > 3.0,
        "loss only fell from {:e} to {:e}",
        h[0],
        h[h.len() - 1]
    );
    for (label, seq) in &data {
        let right = share_right(model, seq, label);
        assert!(
            right >= 0.95,
            "{label}: right in {:.1}% of the steps",
            100.0 * right
        );
    }
    // The clamped-PB window error names each walk too, and the template baseline, matching
    // the very windows it was built from, names every step of them after the first window.
    let by_error = RecogniserOptions {
        label: Some(LabelRule::WindowError),
        ..RecogniserOptions::default()
    };
    for metric in [TemplateMetric::Euclidean, TemplateMetric::Dtw { band: 3 }] {
        let mut base = TemplateRecogniser::new(model, &data, None, metric).unwrap();
        for (label, seq) in &data {
            assert_eq!(share_of(model, &base.recognise(seq).unwrap(), label), 1.0);
            assert_eq!(base.distance(), 0.0, "{label} {metric:?}");
        }
    }
    for (label, seq) in &data {
        let rec = model.recognise(seq, &by_error).unwrap();
        let right = share_of(model, &rec.labels, label);
        assert!(right >= 0.95, "{label}: window error right in {right}");
        let c = &rec.confidence[rec.confidence.len() - data.len()..];
        assert!((c.iter().sum::<f64>() - 1.0).abs() < 1e-12, "{c:?}");
    }
    // One after another (the paper's Fig. 3): the label follows within 30 steps of each change.
    let order = [
        ("line", LINE),
        ("left", LEFT),
        ("right", RIGHT),
        ("line", LINE),
        ("right", RIGHT),
        ("left", LEFT),
    ];
    for (k, s) in switch_steps(model, &order).into_iter().enumerate() {
        assert!(
            s.is_some_and(|s| s <= 30),
            "change {k} to {}: switched after {s:?} steps",
            order[k + 1].0
        );
    }
}

#[test]
fn displacement_recognises_shifted_copies() {
    let data = three();
    // A short warm-up lets the displacement model settle its context before the window.
    let model = train(
        &data,
        &Config {
            burn_in: 5,
            // Recognition only: no networks for classification or generation.
            shape_networks: 0,
            course_networks: 0,
            ..config(Encoding::Displacement)
        },
    )
    .unwrap();
    let shapes = [LINE, LEFT, RIGHT];
    for ((label, _), shape) in data.iter().zip(shapes) {
        let moved = walk(shape, [3.0, -7.5], 0.0);
        let right = share_right(&model, &moved, label);
        assert!(
            right >= 0.95,
            "shifted {label}: right in {:.1}% of the steps",
            100.0 * right
        );
    }
}

#[test]
fn egocentric_recognises_rotated_copies() {
    let data = three();
    let model = default_model();
    for ((label, _), shape) in data.iter().zip([LINE, LEFT, RIGHT]) {
        for angle in [1.0, -2.5] {
            let turned = walk(shape, [-4.0, 2.0], angle);
            let right = share_right(model, &turned, label);
            assert!(
                right >= 0.95,
                "{label} rotated by {angle}: right in {:.1}% of the steps",
                100.0 * right
            );
        }
    }
}

#[test]
fn one_step_prediction_beats_the_trivial_predictors() {
    let data = three();
    let model = default_model();
    for (label, seq) in &data {
        let pred = model.predict(seq, &PbChoice::Label(label.clone())).unwrap();
        let net = one_step_rmse(seq, &pred).unwrap();
        let copy = one_step_rmse(seq, &copy_last(seq)).unwrap();
        for k in 0..2 {
            assert!(
                net[k] < 0.25 * copy[k],
                "{label} coordinate {k}: {:e} m vs copy {:e} m",
                net[k],
                copy[k]
            );
        }
    }
}

#[test]
fn generation_reproduces_the_trained_shape() {
    let data = three();
    let model = whole_sequence_model();
    let error = |pb: &str, seq: &Sequence| {
        let primer = Sequence::new(2, seq.as_slice()[..2 * 20].to_vec()).unwrap();
        let steps = seq.len() - 20;
        let generated = model
            .generate(&PbChoice::Label(pb.to_string()), steps, &primer)
            .unwrap();
        assert_eq!((generated.len(), generated.dim()), (steps, 2));
        let truth = Sequence::new(2, seq.as_slice()[2 * 20..].to_vec()).unwrap();
        let e = rmse(&truth, &generated).unwrap();
        e[0].hypot(e[1])
    };
    for (label, seq) in &data {
        let own = error(label, seq);
        // The walks are 0.45 to 0.5 m long.
        assert!(own < 0.05, "{label}: closed-loop RMSE {own} m");
        for (other, _) in data.iter().filter(|(l, _)| l != label) {
            let e = error(other, seq);
            assert!(own < 0.5 * e, "{label}: own PB {own} m, {other}'s PB {e} m");
        }
    }
}

#[test]
fn generation_from_rest_sets_off_as_the_trained_walk_did() {
    // Like the simulated robot: a sideways lurch backwards before it walks along +y.
    let mut rows: Vec<[f64; 2]> = (0..6)
        .map(|t| [0.001 * t as f64, -0.002 * t as f64])
        .collect();
    let (x0, y0) = (rows[5][0], rows[5][1]);
    rows.extend((1..120).map(|t| {
        let t = t as f64;
        [x0 + 0.01 * (0.5 * t).sin(), y0 + 0.004 * t]
    }));
    let walk = Sequence::from_xy(&rows).unwrap();
    // The time network's closed loop (a label with course networks generates their course).
    let config = Config {
        epochs: 300,
        course_networks: 0,
        ..Config::default()
    };
    let model = train(&[("walk".to_string(), walk.clone())], &config).unwrap();
    let start = Sequence::from_xy(&[[2.0, 3.0]]).unwrap();
    let out = model
        .generate(&PbChoice::Label("walk".into()), 100, &start)
        .unwrap();
    assert_eq!(out.len(), 100);
    // The first rows replay the walk's own start, shifted to the start position.
    let lead = config.burn_in + config.window - 1;
    for t in 0..lead {
        for j in 0..2 {
            assert_eq!(
                out.row(t)[j],
                walk.row(t + 1)[j] - walk.row(0)[j] + start.row(0)[j]
            );
        }
    }
    let end = out.row(99);
    assert!(
        end[1] - 3.0 > 0.2,
        "ended at {end:?}: it did not walk along +y"
    );
    // Fewer steps than the replayed start: just those rows.
    let few = model
        .generate(&PbChoice::Label("walk".into()), 3, &start)
        .unwrap();
    assert_eq!(few.as_slice(), &out.as_slice()[..6]);
}

#[test]
fn generation_from_a_single_start_position_walks_the_trained_way() {
    let data = three();
    let model = whole_sequence_model();
    for (label, seq) in &data {
        let start = Sequence::from_xy(&[[0.0, 0.0]]).unwrap();
        let walked = model
            .generate(&PbChoice::Label(label.clone()), seq.len() - 1, &start)
            .unwrap();
        let truth = Sequence::new(2, seq.as_slice()[2..].to_vec()).unwrap();
        let e = rmse(&truth, &walked).unwrap();
        let end = walked.row(walked.len() - 1);
        assert!(
            end[0].hypot(end[1]) > 0.2,
            "{label}: ended at {end:?}, it hardly moved"
        );
        // Without a primer the first, least regular steps run closed-loop too and their heading
        // errors add up over the half-metre walk; it must still head off the trained way.
        assert!(
            e[0].hypot(e[1]) < 0.2,
            "{label}: RMSE {e:?} m from a single start row"
        );
    }
    // A forecast after one observation takes its heading from the nearest trained pattern too.
    let start_pb = Some(model.pb("line").unwrap());
    let mut rec = model
        .recogniser(&RecogniserOptions {
            start_pb,
            ..Default::default()
        })
        .unwrap();
    rec.observe(&[1.0, 1.0]).unwrap();
    let f = rec.forecast(50).unwrap();
    let end = f.row(49);
    assert!(
        (end[0] - 1.0).hypot(end[1] - 1.0) > 0.05,
        "forecast from one row stays at {end:?}"
    );
}

#[test]
fn forecast_continues_from_the_recognised_state() {
    let data = three();
    let model = default_model();
    let seq = &data[1].1;
    let prefix = Sequence::new(2, seq.as_slice()[..2 * 100].to_vec()).unwrap();
    let f = model
        .forecast(&prefix, 30, &RecogniserOptions::default())
        .unwrap();
    let truth = Sequence::new(2, seq.as_slice()[2 * 100..2 * 130].to_vec()).unwrap();
    let err = rmse(&truth, &f).unwrap();
    // Standing still for 30 steps would be off by up to 7.5 cm.
    assert!(
        err[0] < 0.01 && err[1] < 0.01,
        "30-step forecast RMSE {err:?} m"
    );
}

#[test]
fn rnnpb_and_the_paper_setting_train_and_recognise() {
    let data = three();
    let rnnpb = Config {
        architecture: Architecture::Rnnpb { context: 6 },
        epochs: 300,
        ..config(Encoding::Egocentric)
    };
    let model = train(&data, &rnnpb).unwrap();
    let h = &model.meta().loss_history;
    assert!(
        h[0] / h[h.len() - 1] > 2.0,
        "RNNPB loss {:e} -> {:e}",
        h[0],
        h[h.len() - 1]
    );
    let paper = Config {
        epochs: 200,
        ..Config::paper()
    };
    let model = train(&data, &paper).unwrap();
    let h = &model.meta().loss_history;
    assert!(
        h[h.len() - 1] < h[0],
        "paper loss {:e} -> {:e}",
        h[0],
        h[h.len() - 1]
    );
    let rec = model
        .recognise(&data[0].1, &RecogniserOptions::default())
        .unwrap();
    assert_eq!(
        (rec.pb.len(), rec.labels.len()),
        (3 * data[0].1.len(), data[0].1.len())
    );
    assert!(rec.pb.iter().all(|p| p.is_finite() && p.abs() <= 1.0));
}
