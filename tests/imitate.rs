//! The imitation loop end to end: walker A walks, walker B recognises, generates and walks it.

use srnpb::imitate::{ImitationOptions, Pose, enact, imitate};
use srnpb::sim::{WalkerOptions, simulate_preset};
use srnpb::{Config, Model, PbChoice, Sequence, train};

fn walk(name: &str) -> Sequence {
    Sequence::from_xy(
        &simulate_preset(name, &WalkerOptions::default())
            .unwrap()
            .xy(),
    )
    .unwrap()
}

/// The library default trained on the three walks, once for both tests (the costliest step).
fn model() -> &'static Model {
    static MODEL: std::sync::OnceLock<Model> = std::sync::OnceLock::new();
    MODEL.get_or_init(|| {
        let data: Vec<(String, Sequence)> = ["sine", "circle", "line"]
            .iter()
            .map(|n| (n.to_string(), walk(n)))
            .collect();
        train(&data, &Config::default()).unwrap()
    })
}

/// Walker B: another seed, sway and a start pose of its own.
fn b() -> ImitationOptions {
    ImitationOptions {
        walker: WalkerOptions {
            seed: 5,
            sway: 0.015,
            ..WalkerOptions::default()
        },
        ..ImitationOptions::default()
    }
}

#[test]
fn trained_walks_are_recognised_and_walked_again_from_another_pose() {
    let model = model();
    // Measured with this model of one recording per walk: line 3.7 mm, circle 7.3 mm.
    for (name, bound) in [("line", 0.02), ("circle", 0.02)] {
        let seen = walk(name);
        let done = imitate(model, &seen, &b()).unwrap();
        let s = done.act.score;
        println!("{name}: recognised {}, {s:?}", done.label);
        assert_eq!(done.label, name);
        assert!(s.mean_dist < bound, "{name}: {s:?}");
        assert!((0.9..1.1).contains(&s.length_ratio), "{name}: {s:?}");
        // B started 1 m to the right of A, turned 90 degrees, and walked from there.
        let w0 = done.act.walked.row(0);
        let (a0, p0) = (seen.row(0), done.act.plan.row(0));
        assert!(((p0[0] - a0[0]).hypot(p0[1] - a0[1]) - 1.0).abs() < 1e-9);
        assert!((w0[0] - p0[0]).hypot(w0[1] - p0[1]) < 0.01);
        assert_eq!(done.recognition.labels.len(), seen.len());
    }
    // Any start pose gives the same shape: the score is taken after aligning the start poses.
    let seen = walk("line");
    let far = ImitationOptions {
        start: Some(Pose {
            x: -3.0,
            y: 2.0,
            heading: -2.5,
        }),
        ..b()
    };
    let s = enact(model, &seen, &PbChoice::Label("line".into()), &far)
        .unwrap()
        .score;
    assert!(s.mean_dist < 0.1, "{s:?}");
    // An untrained walk is walked as itself, closer than its family's course would take it.
    for (name, family) in [("line2", "line"), ("circle2", "circle")] {
        let seen = walk(name);
        let done = imitate(model, &seen, &b()).unwrap().act.score;
        let own = PbChoice::Label(family.into());
        let fam = enact(model, &seen, &own, &b()).unwrap().score;
        // Measured: line2 6.1 mm against 298, circle2 27 against 129.
        println!("{name}: {done:?}, family's course {fam:?}");
        assert!(
            done.mean_dist < fam.mean_dist,
            "{name}: {done:?} vs {fam:?}"
        );
    }
}

#[test]
fn bad_input_is_refused_by_name() {
    let model = model();
    let err =
        |seq: &Sequence, o: &ImitationOptions| imitate(model, seq, o).unwrap_err().to_string();
    let short = Sequence::from_xy(&[[0.0, 0.0], [0.01, 0.0]]).unwrap();
    let e = err(&short, &b());
    assert!(e.contains("2 rows; at least 3"), "{e}");
    let still = Sequence::from_xy(&[[0.0, 0.0]; 40]).unwrap();
    let e = err(&still, &b());
    assert!(e.contains("never gets 0.08 m from its start"), "{e}");
    let nan = ImitationOptions {
        start: Some(Pose {
            x: f64::NAN,
            y: 0.0,
            heading: 0.0,
        }),
        ..b()
    };
    let e = err(&walk("line"), &nan);
    assert!(
        e.contains("start pose (NaN, 0.0, 0.0) is not finite"),
        "{e}"
    );
    let far = ImitationOptions {
        start: Some(Pose {
            x: 1e17,
            y: 0.0,
            heading: 0.0,
        }),
        ..b()
    };
    let e = err(&walk("line"), &far);
    assert!(
        e.contains("beyond ±1e6") && e.contains("too few digits"),
        "{e}"
    );
    let three = Sequence::new(3, vec![0.0; 30]).unwrap();
    let e = err(&three, &b());
    assert!(e.contains("need 2 columns"), "{e}");
}
