//! The paper's and the default settings, validation and the serde names.

use super::*;

#[test]
fn paper_is_as_printed() {
    let p = Config::named("paper").unwrap();
    assert_eq!((p.hidden, p.pb, p.window), (10, 3, 30));
    assert_eq!((p.eta_bp, p.eta_pb, p.eta_r), (0.01, 0.01, 0.5));
    assert_eq!(
        (p.encoding, p.optimizer, p.recognition),
        (Encoding::Position, Optimizer::Sgd, RecognitionRule::Paper)
    );
    assert_eq!(p.label_rule, LabelRule::WindowError);
    for rule in LabelRule::ALL {
        let name = serde_json::to_value(rule).unwrap();
        assert_eq!(name.as_str(), Some(rule.name()));
        assert_eq!(LabelRule::named(rule.name()).unwrap(), rule);
    }
    assert!(matches!(
        LabelRule::named("nearest"),
        Err(Error::InvalidParameter {
            name: "label_rule",
            ..
        })
    ));
    assert_eq!(Config::default().label_rule, LabelRule::Evidence);
    p.validate().unwrap();
    Config::default().validate().unwrap();
    assert!(Config::named("fast").is_err());
    assert_eq!(
        Optimizer::named("momentum").unwrap(),
        Optimizer::Momentum { beta: 0.9 }
    );
    assert!(matches!(
        Optimizer::named("adam"),
        Ok(Optimizer::Adam { beta2: 0.999, .. })
    ));
    assert!(matches!(
        Optimizer::named("rmsprop"),
        Err(Error::InvalidParameter {
            name: "optimizer",
            ..
        })
    ));
}

#[test]
fn validate_names_the_field() {
    let bad = |f: fn(&mut Config)| {
        let mut c = Config::default();
        f(&mut c);
        match c.validate() {
            Err(Error::InvalidParameter { name, .. }) => name,
            other => panic!("expected InvalidParameter, got {other:?}"),
        }
    };
    assert_eq!(bad(|c| c.eta_bp = 0.0), "eta_bp");
    assert_eq!(bad(|c| c.eta_pb = f64::NAN), "eta_pb");
    assert_eq!(bad(|c| c.eta_r = -1.0), "eta_r");
    assert_eq!(bad(|c| c.window = 0), "window");
    assert_eq!(bad(|c| c.window = 1 << 40), "window");
    assert_eq!(bad(|c| c.burn_in = 1_000_000_000_000), "burn_in");
    assert_eq!(bad(|c| c.hidden = 0), "hidden");
    assert_eq!(bad(|c| c.epochs = 0), "epochs");
    assert_eq!(bad(|c| c.train_noise = -1e-3), "train_noise");
    assert_eq!(bad(|c| c.train_noise = f64::NAN), "train_noise");
    assert_eq!(bad(|c| c.clip = Some(f64::INFINITY)), "clip");
    assert_eq!(
        bad(|c| c.architecture = Architecture::Rnnpb { context: 0 }),
        "context"
    );
    assert_eq!(
        bad(|c| c.optimizer = Optimizer::Momentum { beta: 1.0 }),
        "beta"
    );
    assert_eq!(bad(|c| c.closed_loop = f64::NAN), "closed_loop");
    assert_eq!(bad(|c| c.closed_loop = -0.1), "closed_loop");
    assert_eq!(bad(|c| c.closed_loop = 1.5), "closed_loop");
    assert_eq!(bad(|c| c.shape_networks = 65), "shape_networks");
    assert_eq!(bad(|c| c.course_networks = 65), "course_networks");
    assert_eq!(bad(|c| c.output_activation = Activation::Tanh), "residual");
    // A skip path from an absolute position: the same place again.
    let position = Config {
        encoding: Encoding::Position,
        ..Config::default()
    };
    assert!(position.residual && position.validate().is_ok());
}

#[test]
fn configs_without_newer_fields_still_load() {
    let mut json: serde_json::Value = serde_json::to_value(Config::default()).unwrap();
    json.as_object_mut().unwrap().remove("heading_span");
    json.as_object_mut().unwrap().remove("train_noise");
    json.as_object_mut().unwrap().remove("closed_loop");
    let mut paper: serde_json::Value = serde_json::to_value(Config::paper()).unwrap();
    paper.as_object_mut().unwrap().remove("label_rule");
    let back: Config = serde_json::from_value(json).unwrap();
    assert_eq!(
        (back.heading_span, back.train_noise, back.closed_loop),
        (0, 0.0, 0.0)
    );
    // A model saved before the field named its labels by the nearest PB, whatever its config.
    let old_paper: Config = serde_json::from_value(paper).unwrap();
    assert_eq!(old_paper.label_rule, LabelRule::NearestPb);
    let long = Config {
        heading_span: MAX_WINDOW + 1,
        ..Config::default()
    };
    assert!(matches!(
        long.validate(),
        Err(Error::InvalidParameter {
            name: "heading_span",
            ..
        })
    ));
}

#[test]
fn serde_names() {
    let json = serde_json::to_string(&Config::paper()).unwrap();
    assert!(json.contains(r#""encoding":"position""#), "{json}");
    assert!(json.contains(r#""optimizer":{"kind":"sgd"}"#), "{json}");
    assert!(json.contains(r#""label_rule":"window_error""#), "{json}");
    // At serde's default (files written before the field) the rule is left out, so older
    // files re-serialize as they were sealed.
    let default = serde_json::to_string(&Config::default()).unwrap();
    assert!(default.contains(r#""label_rule":"evidence""#), "{default}");
    let nearest = Config {
        label_rule: LabelRule::NearestPb,
        ..Config::default()
    };
    let plain = serde_json::to_string(&nearest).unwrap();
    assert!(!plain.contains("label_rule"), "{plain}");
    let back: Config = serde_json::from_str(&json).unwrap();
    assert_eq!(back, Config::paper());
}
