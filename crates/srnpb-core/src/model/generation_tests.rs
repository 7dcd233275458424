//! Generation by the course networks of a trained model, and their model file.

use super::*;

/// 120 rows along an arc turning `turn` radians per row, 1 cm apart, from (x0, y0).
fn arc(turn: f64, x0: f64, y0: f64) -> Sequence {
    let (mut p, mut h) = ([x0, y0], 0.0f64);
    let rows: Vec<[f64; 2]> = (0..120)
        .map(|_| {
            let r = p;
            p = [p[0] + 0.01 * h.cos(), p[1] + 0.01 * h.sin()];
            h += turn;
            r
        })
        .collect();
    Sequence::from_xy(&rows).unwrap()
}

fn trained() -> (Model, Vec<(String, Sequence)>) {
    let data = vec![
        ("left".to_string(), arc(0.02, 0.0, 0.0)),
        ("right".to_string(), arc(-0.02, 5.0, 1.0)),
    ];
    let config = Config {
        epochs: 800,
        shape_networks: 0,
        course_networks: 2,
        ..Config::default()
    };
    (train(&data, &config).unwrap(), data)
}

fn mean_dist(a: &Sequence, b: &Sequence) -> f64 {
    let d = |p: &[f64], q: &[f64]| (p[0] - q[0]).hypot(p[1] - q[1]);
    (0..a.len())
        .map(|t| {
            (0..b.len())
                .map(|u| d(a.row(t), b.row(u)))
                .fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / a.len() as f64
}

#[test]
fn courses_follow_each_label_from_anywhere_it_starts() {
    let (model, data) = trained();
    let course = model.course.as_ref().unwrap();
    assert_eq!(course.members.len(), 2);
    assert!(course.validate(model.labels(), 2).is_ok());
    for (label, walk) in &data {
        let primer = Sequence::new(2, walk.as_slice()[..20].to_vec()).unwrap();
        let g = model
            .generate(&PbChoice::Label(label.clone()), 100, &primer)
            .unwrap();
        let off = mean_dist(&g, walk);
        // Each arc's own course, not the other label's bend from the same start.
        let (x0, y0) = (walk.row(0)[0], walk.row(0)[1]);
        let other = if label == "left" { -0.02 } else { 0.02 };
        let mirrored = mean_dist(&g, &arc(other, x0, y0));
        // Measured: 18 and 7 mm; the other bend is 400 mm away.
        assert!(off < 0.03, "{label}: {off} m off its arc");
        assert!(off < mirrored, "{label}: {off} vs {mirrored}");
        // Moved to another start, the course moves with it, to the last bits of rounding.
        let shift = [-3.25, 7.5];
        let moved: Vec<f64> = primer
            .as_slice()
            .chunks_exact(2)
            .flat_map(|r| [r[0] + shift[0], r[1] + shift[1]])
            .collect();
        let h = model
            .generate(
                &PbChoice::Label(label.clone()),
                100,
                &Sequence::new(2, moved).unwrap(),
            )
            .unwrap();
        for (p, q) in g
            .as_slice()
            .chunks_exact(2)
            .zip(h.as_slice().chunks_exact(2))
        {
            assert!((q[0] - p[0] - shift[0]).abs() < 1e-9);
            assert!((q[1] - p[1] - shift[1]).abs() < 1e-9);
        }
    }
}

#[test]
fn a_fitted_course_follows_a_walk_between_the_patterns() {
    let (model, data) = trained();
    let rms = |g: &Sequence, walk: &Sequence, primer: usize| {
        let rest = &walk.as_slice()[primer * 2..];
        // Row by row, as the fit sums.
        let sum: f64 = g
            .as_slice()
            .chunks_exact(2)
            .zip(rest.chunks_exact(2))
            .map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
            .sum();
        (sum / (walk.len() - primer) as f64).sqrt()
    };
    // Straight on: between the left and the right bend the networks were trained on.
    let walk = arc(0.0, 1.0, -2.0);
    let primer = 20;
    let fit = model.fit_course(&walk, primer).unwrap();
    let head = Sequence::new(2, walk.as_slice()[..2 * primer].to_vec()).unwrap();
    let g = model
        .generate(
            &PbChoice::Course(fit.pbs.clone()),
            walk.len() - primer,
            &head,
        )
        .unwrap();
    // The fit's distance is the generated course's, to the last bit.
    assert_eq!(rms(&g, &walk, primer), fit.rmse);
    let own = model
        .generate(
            &PbChoice::Label(fit.label.clone()),
            walk.len() - primer,
            &head,
        )
        .unwrap();
    assert_eq!(rms(&own, &walk, primer), fit.label_rmse);
    // Measured: 0.52 m as the nearer bend, 0.29 m fitted.
    assert!(
        fit.rmse < 0.7 * fit.label_rmse,
        "{} vs {}",
        fit.rmse,
        fit.label_rmse
    );
    // A trained walk starts from its own label and gets no worse.
    let (label, left) = &data[0];
    let fit = model.fit_course(left, primer).unwrap();
    assert_eq!(&fit.label, label);
    assert!(fit.rmse <= fit.label_rmse);
    // Deterministic.
    assert_eq!(model.fit_course(left, primer).unwrap(), fit);
    // Bad calls are named.
    for primer in [0, left.len()] {
        let e = model.fit_course(left, primer).unwrap_err().to_string();
        assert!(e.contains("primer"), "{e}");
    }
    let one = PbChoice::Course(fit.pbs[..1].to_vec());
    let e = model.generate(&one, 5, &head).unwrap_err().to_string();
    assert!(e.contains("one per course network: 2 expected"), "{e}");
    let outside = PbChoice::Course(vec![vec![1.5, 0.0, 0.0]; 2]);
    assert!(model.generate(&outside, 5, &head).is_err());
    let e = model
        .predict(left, &PbChoice::Course(fit.pbs.clone()))
        .unwrap_err()
        .to_string();
    assert!(e.contains("course PBs drive only generation"), "{e}");
}

#[test]
fn course_networks_survive_the_model_file_and_foreign_ones_are_refused() {
    let (model, _) = trained();
    let text = model.to_json().unwrap();
    let back = Model::from_json(&text).unwrap();
    let primer = Sequence::from_xy(&[[0.0, 0.0]]).unwrap();
    let run = |m: &Model| {
        m.generate(&PbChoice::Label("left".into()), 50, &primer)
            .unwrap()
    };
    assert_eq!(run(&model).as_slice(), run(&back).as_slice());
    // A course network for other labels is not this model's.
    let mut foreign = model.clone();
    let mut member = foreign.course.as_ref().unwrap().members[0].clone();
    member.labels.reverse();
    foreign.course.as_mut().unwrap().members[0] = member;
    assert!(matches!(
        foreign
            .course
            .as_ref()
            .unwrap()
            .validate(foreign.labels(), 2),
        Err(Error::ModelFormat(_))
    ));
    // None asked for: generation runs the time network.
    let plain = train(
        &[("a".into(), arc(0.02, 0.0, 0.0))],
        &Config {
            epochs: 5,
            course_networks: 0,
            ..Config::default()
        },
    )
    .unwrap();
    assert!(!plain.has_course_networks());
}
