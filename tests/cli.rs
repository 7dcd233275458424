//! The `srnpb` command end to end: each subcommand on small inputs, what it writes, and how it
//! fails on bad input (one line on stderr, non-zero exit, never a panic).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use srnpb::sim::Trajectory;

#[path = "cli/bag.rs"]
mod bag;

fn srnpb(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_srnpb"))
        .args(args)
        .output()
        .expect("the srnpb binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = srnpb(args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "srnpb {args:?} failed: {stderr}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Run a command that must fail; return its single stderr line.
fn fails(args: &[&str]) -> String {
    let out = srnpb(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "srnpb {args:?} should fail");
    assert!(
        !stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"),
        "{stderr}"
    );
    let lines: Vec<&str> = stderr.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "one line on stderr, got: {stderr}");
    assert!(lines[0].starts_with("srnpb: error: "), "{stderr}");
    lines[0].to_string()
}

/// `args` with `--label-rule nearest` fail with an error naming the known rules.
fn refuses_an_unknown_label_rule(args: &[&str]) {
    let e = fails(&[args, &["--label-rule", "nearest"][..]].concat());
    assert!(
        e.contains("label_rule") && e.contains("window_error"),
        "{e}"
    );
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Rows of a CSV file as header + records.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|r| r.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], rows: &[Vec<String>], name: &str) -> Vec<f64> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    rows.iter()
        .map(|r| {
            r[i].parse::<f64>()
                .unwrap_or_else(|_| panic!("{name}: {:?}", r[i]))
        })
        .collect()
}

/// Simulate `preset` into `dir`, return the CSV path.
fn walk(dir: &Path, preset: &str) -> PathBuf {
    let path = dir.join(format!("{preset}.csv"));
    ok(&["simulate", preset, "-o", s(&path)]);
    path
}

/// Train a small model on line and circle.
fn model(dir: &Path) -> PathBuf {
    let (line, circle) = (walk(dir, "line"), walk(dir, "circle"));
    let path = dir.join("model.json");
    let stdout = ok(&[
        "train",
        s(&line),
        s(&circle),
        "--epochs",
        "30",
        "--seed",
        "3",
        "-o",
        s(&path),
    ]);
    assert!(stdout.contains("line, circle"), "{stdout}");
    path
}

#[test]
fn simulate_writes_a_readable_walk_and_a_plot() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, svg) = (dir.path().join("w.csv"), dir.path().join("w.svg"));
    let stdout = ok(&[
        "simulate",
        "sine",
        "--seed",
        "1",
        "-o",
        s(&csv),
        "--plot",
        s(&svg),
    ]);
    assert!(stdout.contains("sine"), "{stdout}");
    let traj = Trajectory::read_csv(&csv).unwrap();
    assert!(traj.len() > 50, "{} samples", traj.len());
    assert!(
        traj.x
            .iter()
            .chain(&traj.y)
            .all(|v| v.is_finite() && v.abs() < 5.0)
    );
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    assert!(svg_text.contains("<svg"), "not an SVG");
    // An inline JSON path works as well.
    let line = dir.path().join("l.csv");
    ok(&[
        "simulate",
        r#"{"kind":"line","length":0.4,"heading":0.0}"#,
        "-o",
        s(&line),
    ]);
    assert!(Trajectory::read_csv(&line).unwrap().len() > 10);
    // Any x,y CSV is a path through its rows: an L, its corner rounded.
    let (pts, ell) = (dir.path().join("l_points.csv"), dir.path().join("ell.csv"));
    std::fs::write(&pts, "x,y\n0,0\n0.6,0\n0.6,0.5\n").unwrap();
    ok(&["simulate", "--points", s(&pts), "-o", s(&ell)]);
    let t = Trajectory::read_csv(&ell).unwrap();
    let n = t.len();
    let miss = (t.x[n - 1] - 0.6).hypot(t.y[n - 1] - 0.5);
    assert!(miss < 0.015, "ended {miss} m from the L's end");
    std::fs::write(&pts, "x,y\n0.2,0.3\n").unwrap();
    let e = fails(&["simulate", "--points", s(&pts), "-o", s(&ell)]);
    assert!(
        e.contains("l_points.csv") && e.contains("at least 2 points, got 1"),
        "{e}"
    );
}

#[test]
fn walks_with_one_label_train_one_pb() {
    let dir = tempfile::tempdir().unwrap();
    let (line, circle) = (walk(dir.path(), "line"), walk(dir.path(), "circle"));
    let out = dir.path().join("m.json");
    let stdout = ok(&[
        "train",
        s(&line),
        s(&circle),
        s(&line),
        "--label",
        "a,b,a",
        "--epochs",
        "5",
        "-o",
        s(&out),
    ]);
    assert!(stdout.contains("a, b on 3 walks"), "{stdout}");
    let model = srnpb::Model::load(&out).unwrap();
    assert_eq!(model.labels(), ["a", "b"]);
}

#[test]
fn train_recognise_generate_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let model_path = model(dir.path());
    let model = srnpb::Model::load(&model_path).unwrap();
    assert_eq!(model.labels(), ["line", "circle"]);
    assert_eq!(model.meta().epochs, 30);

    let circle = dir.path().join("circle.csv");
    let trace = dir.path().join("trace.csv");
    let svg = dir.path().join("pb.svg");
    let stdout = ok(&[
        "recognise",
        s(&model_path),
        s(&circle),
        "-o",
        s(&trace),
        "--plot",
        s(&svg),
    ]);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    assert!(
        stdout.contains("recognised") && stdout.contains("RMSE"),
        "{stdout}"
    );
    let (header, rows) = read_csv(&trace);
    assert_eq!(&header[..5], ["t", "x", "y", "pred_x", "pred_y"]);
    let by_error = dir.path().join("by_error.csv");
    let rule = ["--label-rule", "window_error"];
    ok(&[
        &["recognise", s(&model_path), s(&circle), "-o", s(&by_error)][..],
        &rule,
    ]
    .concat());
    let (h, r) = read_csv(&by_error);
    // The PB moves as before; the confidences are the clamped PBs' window errors.
    assert_eq!(column(&h, &r, "pb1"), column(&header, &rows, "pb1"));
    assert_ne!(
        column(&h, &r, "conf_line"),
        column(&header, &rows, "conf_line")
    );
    refuses_an_unknown_label_rule(&["recognise", s(&model_path), s(&circle)]);

    assert!(header.contains(&"pb1".to_string()) && header.contains(&"conf_circle".to_string()));
    assert_eq!(rows.len(), Trajectory::read_csv(&circle).unwrap().len());
    for name in [
        "pred_x",
        "pred_y",
        "pb1",
        "distance",
        "conf_line",
        "conf_circle",
    ] {
        assert!(
            column(&header, &rows, name).iter().all(|v| v.is_finite()),
            "{name}"
        );
    }
    let conf: Vec<f64> = column(&header, &rows, "conf_line")
        .iter()
        .zip(column(&header, &rows, "conf_circle"))
        .map(|(a, b)| a + b)
        .collect();
    assert!(
        conf.iter().all(|c| (c - 1.0).abs() < 1e-9),
        "confidences sum to one"
    );
    let li = header.iter().position(|h| h == "label").unwrap();
    assert!(rows.iter().all(|r| r[li] == "line" || r[li] == "circle"));

    let generated = dir.path().join("gen.csv");
    ok(&[
        "generate",
        s(&model_path),
        "--label",
        "circle",
        "--steps",
        "40",
        "-o",
        s(&generated),
    ]);
    let (header, rows) = read_csv(&generated);
    assert_eq!(header, ["step", "x", "y"]);
    assert_eq!(rows.len(), 40);
    assert!(
        column(&header, &rows, "x")
            .iter()
            .all(|v| v.is_finite() && v.abs() < 10.0)
    );
    // A PB vector instead of a label, with a negative component and a start position.
    let pb = model.pb("line").unwrap();
    let pb_arg = pb
        .iter()
        .map(|v| format!("{v}"))
        .collect::<Vec<_>>()
        .join(",");
    ok(&[
        "generate",
        s(&model_path),
        "--pb",
        &pb_arg,
        "--steps",
        "5",
        "--start",
        "1,-2",
        "-o",
        s(&generated),
    ]);
    assert_eq!(read_csv(&generated).1.len(), 5);
    // A walk like the circle: the course networks' PBs fitted to it, its first rows the primer.
    ok(&[
        "generate",
        s(&model_path),
        "--like",
        s(&circle),
        "--steps",
        "30",
        "-o",
        s(&generated),
    ]);
    let walked = srnpb::Sequence::from_xy(&Trajectory::read_csv(&circle).unwrap().xy()).unwrap();
    let rows_in = model.primer_rows(walked.len());
    let fit = model.fit_course(&walked, rows_in).unwrap();
    let primer = srnpb::Sequence::new(2, walked.as_slice()[..2 * rows_in].to_vec()).unwrap();
    let want = model
        .generate(&srnpb::PbChoice::Course(fit.pbs), 30, &primer)
        .unwrap();
    let (header, rows) = read_csv(&generated);
    let (x, y) = (column(&header, &rows, "x"), column(&header, &rows, "y"));
    assert_eq!(x.len(), 30);
    for t in 0..30 {
        assert_eq!([x[t], y[t]], [want.row(t)[0], want.row(t)[1]], "row {t}");
    }
    let e = fails(&[
        "generate",
        s(&model_path),
        "--like",
        s(&circle),
        "--label",
        "line",
        "-o",
        s(&generated),
    ]);
    assert!(e.contains("--like"), "{e}");
    // A primer from a walk: the generated rows continue after its first rows.
    ok(&[
        "generate",
        s(&model_path),
        "--label",
        "circle",
        "--primer",
        s(&circle),
        "--primer-rows",
        "20",
        "--steps",
        "30",
        "-o",
        s(&generated),
    ]);
    let (header, rows) = read_csv(&generated);
    assert_eq!(rows.len(), 30);
    let walked = Trajectory::read_csv(&circle).unwrap();
    let (x0, y0) = (
        column(&header, &rows, "x")[0],
        column(&header, &rows, "y")[0],
    );
    let gap = ((x0 - walked.x[19]).powi(2) + (y0 - walked.y[19]).powi(2)).sqrt();
    assert!(
        gap < 0.1,
        "first generated row {gap} m from the primer's end"
    );
}

#[test]
fn bad_input_gives_one_line_and_a_non_zero_exit() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let missing = d.join("missing.csv");
    let out = d.join("m.json");
    let e = fails(&["train", s(&missing), "-o", s(&out)]);
    assert!(e.contains("missing.csv"), "{e}");
    assert!(!out.exists());

    let bad = d.join("bad.csv");
    std::fs::write(&bad, "x,y\n0,0\n1,oops\n").unwrap();
    let e = fails(&["train", s(&bad), "-o", s(&out)]);
    assert!(
        e.contains("oops") || e.contains("line 3") || e.contains("number"),
        "{e}"
    );
    assert!(!out.exists());

    let line = walk(d, "line");
    for (args, needle) in [
        (
            vec!["train", s(&line), "--hidden", "0", "-o", s(&out)],
            "hidden",
        ),
        (
            vec!["train", s(&line), "--eta-bp", "-1", "-o", s(&out)],
            "eta",
        ),
        (
            vec!["train", s(&line), "--epochs", "lots", "-o", s(&out)],
            "lots",
        ),
        (
            vec!["train", s(&line), "--train-noise", "-0.001", "-o", s(&out)],
            "train_noise",
        ),
        (
            vec!["train", s(&line), "--config", "fancy", "-o", s(&out)],
            "fancy",
        ),
        (
            vec!["train", s(&line), "--label", "a,b", "-o", s(&out)],
            "label",
        ),
        (vec!["train", s(&line), "--bogus", "-o", s(&out)], "bogus"),
        (vec!["simulate", "zigzag", "-o", s(&out)], "zigzag"),
        (
            vec!["simulate", "line", "--sample", "-0.1", "-o", s(&out)],
            "sample",
        ),
    ] {
        let e = fails(&args);
        assert!(e.contains(needle), "{args:?}: {e}");
    }
    assert!(!out.exists());

    let not_a_model = d.join("nm.json");
    std::fs::write(&not_a_model, "{\"hello\": 1}").unwrap();
    let e = fails(&["recognise", s(&not_a_model), s(&line)]);
    assert!(e.contains("nm.json"), "{e}");
    let e = fails(&["recognise", s(&line)]);
    assert!(e.contains("<WALK>"), "names the missing argument: {e}");
    fails(&["generate", s(&missing), "--label", "line", "-o", s(&out)]);
    fails(&[]);
    let help = srnpb(&["--help"]);
    assert!(help.status.success() && String::from_utf8_lossy(&help.stdout).contains("experiment"));
}

#[test]
fn generate_refuses_an_unknown_label_and_a_wrong_pb() {
    let dir = tempfile::tempdir().unwrap();
    let model_path = model(dir.path());
    let out = dir.path().join("g.csv");
    let e = fails(&[
        "generate",
        s(&model_path),
        "--label",
        "zigzag",
        "-o",
        s(&out),
    ]);
    assert!(e.contains("zigzag"), "{e}");
    fails(&["generate", s(&model_path), "--pb", "0.1", "-o", s(&out)]);
    fails(&[
        "generate",
        s(&model_path),
        "--label",
        "line",
        "--start",
        "1,2,3",
        "-o",
        s(&out),
    ]);
    assert!(!out.exists());
}

#[test]
fn quick_experiment_writes_every_table_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let res = dir.path().join("res");
    let stdout = ok(&["experiment", "--quick", "-q", "--out", s(&res)]);
    assert!(stdout.contains("Everything is in"), "{stdout}");

    let (header, rows) = read_csv(&res.join("table1.csv"));
    assert_eq!(
        header,
        ["walk", "rmse_x", "rmse_y", "paper_x", "paper_y", "label"]
    );
    let walks: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(
        walks,
        ["sine", "line", "circle", "sine2", "line2", "circle2"]
    );
    for name in ["rmse_x", "rmse_y"] {
        let v = column(&header, &rows, name);
        assert!(
            v.iter().all(|e| e.is_finite() && *e >= 0.0 && *e < 1.0),
            "{name}: {v:?}"
        );
    }
    assert_eq!(column(&header, &rows, "paper_x")[3], 0.2655);
    assert!(
        rows.iter()
            .all(|r| ["sine", "circle", "line"].contains(&r[5].as_str()))
    );

    let (header, rows) = read_csv(&res.join("skill.csv"));
    assert_eq!(
        header,
        [
            "walk",
            "config",
            "rmse1",
            "copy1",
            "cv1",
            "rmse30",
            "cv30",
            "recog_frac",
            "recog_decidable",
            "base_decidable",
            "switch_steps"
        ]
    );
    assert_eq!(rows.len(), 12);
    for name in ["rmse1", "copy1", "cv1", "rmse30", "cv30"] {
        let v = column(&header, &rows, name);
        assert!(
            v.iter().all(|e| e.is_finite() && *e >= 0.0 && *e < 2.0),
            "{name}: {v:?}"
        );
    }
    // Copying the last position is never better than constant velocity on a smooth walk by 10x.
    let (copy, cv) = (
        column(&header, &rows, "copy1"),
        column(&header, &rows, "cv1"),
    );
    assert!(copy.iter().zip(&cv).all(|(c, v)| v < c), "{copy:?} {cv:?}");
    for name in ["recog_frac", "recog_decidable", "base_decidable"] {
        let frac = column(&header, &rows, name);
        assert!(
            frac.iter().all(|f| (0.0..=1.0).contains(f)),
            "{name}: {frac:?}"
        );
    }

    let (header, rows) = read_csv(&res.join("switches_continuous.csv"));
    assert_eq!(
        header,
        [
            "walk",
            "config",
            "decidable_after",
            "switch_steps",
            "switch_junction"
        ]
    );
    assert_eq!(
        rows.len(),
        12,
        "six walks after the first, paper and default"
    );
    let walks: Vec<&str> = rows.iter().take(6).map(|r| r[0].as_str()).collect();
    assert_eq!(
        walks,
        ["line", "sine", "circle2", "line2", "sine2", "circle"]
    );
    // A walk of ~2700 samples: a switch delay is a step count inside it, or empty (never).
    assert!(
        rows.iter().all(|r| r[2..]
            .iter()
            .all(|c| c.is_empty() || c.parse::<usize>().is_ok_and(|v| v < 2000))),
        "{rows:?}"
    );
    assert!(res.join("traces/default/chain_continuous.csv").exists());

    let (header, rows) = read_csv(&res.join("robustness.csv"));
    assert_eq!(
        header,
        [
            "perturbation",
            "walk",
            "recog_frac",
            "recog_decidable",
            "base_decidable",
            "rmse1",
            "cv1"
        ]
    );
    let perturbations: Vec<&str> = rows.iter().step_by(6).map(|r| r[0].as_str()).collect();
    assert_eq!(
        perturbations,
        [
            "none",
            "noise",
            "noise1",
            "noise2",
            "noise5",
            "sway",
            "period",
            "sample",
            "sample_resampled",
            "test",
            "test_noise2"
        ]
    );
    // The six presets under each of nine conditions, and the six test walks twice.
    assert_eq!(rows.len(), 66);
    let walks: Vec<&str> = rows[54..60].iter().map(|r| r[1].as_str()).collect();
    assert_eq!(
        walks,
        ["sine3", "sine4", "circle3", "circle4", "line3", "line4"]
    );
    let frac = column(&header, &rows, "recog_frac");
    assert!(frac.iter().all(|f| (0.0..=1.0).contains(f)), "{frac:?}");
    for name in ["rmse1", "cv1"] {
        let v = column(&header, &rows, name);
        assert!(v.iter().all(|e| e.is_finite() && *e > 0.0), "{name}: {v:?}");
    }
    let summary = std::fs::read_to_string(res.join("summary.md")).unwrap();
    assert!(
        summary.contains("## Recognition of perturbed walks, default configuration"),
        "{summary}"
    );

    for f in [
        "table1.md",
        "table1_rnnpb.csv",
        "summary.md",
        "learning.csv",
        "generation.csv",
        "models/paper.json",
        "models/rnnpb.json",
        "models/default.json",
        "walks/sine2.csv",
        "traces/paper/chain.csv",
        "traces/default/sine.csv",
        "figures/walks.svg",
        "figures/learning_curves.svg",
        "figures/paper/fig2_sine.svg",
        "figures/paper/fig3_pb.svg",
        "figures/paper/fig4_circle2.svg",
        "figures/default/generation_line.svg",
        "figures/default/forecast_sine2.svg",
    ] {
        let p = res.join(f);
        assert!(
            p.is_file() && std::fs::metadata(&p).unwrap().len() > 0,
            "{f} missing"
        );
    }
    assert!(srnpb::Model::load(res.join("models/default.json")).is_ok());
}

#[test]
fn ctrl_c_stops_training_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let line = walk(dir.path(), "line");
    let out = dir.path().join("m.json");
    let child = Command::new(env!("CARGO_BIN_EXE_srnpb"))
        .args(["train", s(&line), "--epochs", "100000000", "-o", s(&out)])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let started = std::time::Instant::now();
    let result = child.wait_with_output().unwrap();
    assert!(
        started.elapsed().as_secs_f64() < 10.0,
        "training did not stop"
    );
    assert_eq!(result.status.code(), Some(130));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("interrupted") && stderr.contains("nothing written"),
        "{stderr}"
    );
    assert!(stderr.contains("training stopped at epoch"), "{stderr}");
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "no temp files left"
    );
}

#[test]
fn same_seed_gives_bit_identical_files() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (a, b) = (d.join("a.csv"), d.join("b.csv"));
    ok(&["simulate", "circle2", "--seed", "7", "-o", s(&a)]);
    ok(&["simulate", "circle2", "--seed", "7", "-o", s(&b)]);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let (ma, mb) = (d.join("a.json"), d.join("b.json"));
    for m in [&ma, &mb] {
        ok(&[
            "train",
            s(&a),
            "--epochs",
            "20",
            "--seed",
            "5",
            "-q",
            "-o",
            s(m),
        ]);
    }
    assert_eq!(std::fs::read(&ma).unwrap(), std::fs::read(&mb).unwrap());
    let (ta, tb) = (d.join("ta.csv"), d.join("tb.csv"));
    ok(&["recognise", s(&ma), s(&a), "-o", s(&ta)]);
    ok(&["recognise", s(&mb), s(&a), "-o", s(&tb)]);
    assert_eq!(std::fs::read(&ta).unwrap(), std::fs::read(&tb).unwrap());
}

#[test]
fn ctrl_c_stops_the_experiment_with_complete_files_only() {
    let dir = tempfile::tempdir().unwrap();
    let res = dir.path().join("res");
    let child = Command::new(env!("CARGO_BIN_EXE_srnpb"))
        .args(["experiment", "--out", s(&res)])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(3000));
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let result = child.wait_with_output().unwrap();
    assert_eq!(result.status.code(), Some(130));
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert!(
        stderr.contains("interrupted") && stderr.contains("complete"),
        "{stderr}"
    );
    // Training never finishes in 3 s of a debug build: no models, no tables.
    assert!(!res.join("table1.csv").exists());
    assert!(!res.join("models/paper.json").exists());
    for entry in std::fs::read_dir(res.join("walks")).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        assert!(
            name.ends_with(".csv") && !name.starts_with('.'),
            "left behind: {name}"
        );
    }
}

#[test]
fn train_options_reach_the_model() {
    let dir = tempfile::tempdir().unwrap();
    let line = walk(dir.path(), "line");
    let out = dir.path().join("m.json");
    let args = [
        "train",
        s(&line),
        "--config",
        "paper",
        "--optimizer",
        "adam",
        "--encoding",
        "displacement",
        "--hidden",
        "7",
        "--pb",
        "2",
        "--epochs",
        "12",
        "--eta-bp",
        "0.002",
        "--window",
        "20",
        "--label",
        "straight",
        "-q",
        "-o",
        s(&out),
    ];
    ok(&args);
    let model = srnpb::Model::load(&out).unwrap();
    let c = model.config();
    assert!(
        matches!(c.optimizer, srnpb::Optimizer::Adam { .. }),
        "{:?}",
        c.optimizer
    );
    assert_eq!(c.encoding, srnpb::Encoding::Displacement);
    assert_eq!(
        (c.hidden, c.pb, c.epochs, c.window, c.eta_bp),
        (7, 2, 12, 20, 0.002)
    );
    assert_eq!(model.labels(), ["straight"]);
    assert_eq!(model.pb("straight").unwrap().len(), 2);
}

/// Simulate `preset` sampled every `sample` seconds into `dir`.
fn sampled_walk(dir: &Path, preset: &str, sample: &str) -> PathBuf {
    let path = dir.join(format!("{preset}-{sample}.csv"));
    ok(&["simulate", preset, "--sample", sample, "-o", s(&path)]);
    path
}

/// Steps between consecutive values.
fn steps(values: &[f64]) -> Vec<f64> {
    values.windows(2).map(|w| w[1] - w[0]).collect()
}

#[test]
fn walks_at_another_sample_period_are_resampled_to_the_models() {
    let dir = tempfile::tempdir().unwrap();
    let line = sampled_walk(dir.path(), "line", "0.032");
    let circle = sampled_walk(dir.path(), "circle", "0.032");
    let slow = sampled_walk(dir.path(), "line", "0.04");
    let model = dir.path().join("m.json");
    let train = |walks: &[&PathBuf], labels: &str| {
        let mut args = vec!["train", "--epochs", "20", "-o", s(&model)];
        args.extend(walks.iter().map(|p| s(p)));
        args.extend(["--label", labels]);
        ok(&args)
    };
    let stdout = train(&[&line, &circle], "line,circle");
    assert!(!stdout.contains("resampled"), "{stdout}");
    let period = srnpb::Model::load(&model).unwrap().sample_period().unwrap();
    assert!((period - 0.032).abs() < 1e-9, "{period}");

    let trace = dir.path().join("trace.csv");
    let stdout = ok(&["recognise", s(&model), s(&slow), "-o", s(&trace)]);
    assert!(
        stdout.contains(&format!(
            "resampled {} from 40.0 ms to 32.0 ms steps",
            s(&slow)
        )),
        "{stdout}"
    );
    let (header, rows) = read_csv(&trace);
    let t = column(&header, &rows, "t");
    let walked = Trajectory::read_csv(&slow).unwrap();
    assert_eq!(t[0], walked.t[0]);
    assert!(t.last().unwrap() <= walked.t.last().unwrap());
    assert!(walked.t.last().unwrap() - t.last().unwrap() < 0.032);
    assert!(steps(&t).iter().all(|d| (d - 0.032).abs() < 1e-9), "{t:?}");

    let stdout = ok(&[
        "recognise",
        s(&model),
        s(&slow),
        "--no-resample",
        "-o",
        s(&trace),
    ]);
    assert!(!stdout.contains("resampled"), "{stdout}");
    let (header, rows) = read_csv(&trace);
    assert_eq!(rows.len(), walked.len());
    let t = column(&header, &rows, "t");
    assert!(steps(&t).iter().all(|d| (d - 0.04).abs() < 1e-9), "{t:?}");

    // A walk at the model's own period is used as it is.
    let stdout = ok(&["recognise", s(&model), s(&line)]);
    assert!(!stdout.contains("resampled"), "{stdout}");

    let generated = dir.path().join("gen.csv");
    let primer = [
        "generate",
        s(&model),
        "--label",
        "line",
        "--primer",
        s(&slow),
        "--steps",
        "5",
        "-o",
        s(&generated),
    ];
    assert!(ok(&primer).contains("resampled"));
    let mut unresampled = primer.to_vec();
    unresampled.push("--no-resample");
    assert!(!ok(&unresampled).contains("resampled"));

    // Training brings a walk of another period to the first walk's.
    let stdout = train(&[&line, &slow], "line,slow");
    assert!(
        stdout.contains(&format!(
            "resampled {} from 40.0 ms to 32.0 ms steps",
            s(&slow)
        )),
        "{stdout}"
    );
    let period = srnpb::Model::load(&model).unwrap().sample_period().unwrap();
    assert!((period - 0.032).abs() < 1e-9, "{period}");

    // A walk without times: no period is stored, and recognition does not resample.
    let untimed = dir.path().join("untimed.csv");
    let xy: String = walked
        .x
        .iter()
        .zip(&walked.y)
        .map(|(x, y)| format!("{x},{y}\n"))
        .collect();
    std::fs::write(&untimed, format!("x,y\n{xy}")).unwrap();
    train(&[&line, &untimed], "line,untimed");
    assert_eq!(srnpb::Model::load(&model).unwrap().sample_period(), None);
    train(&[&line, &circle], "line,circle");
    assert!(!ok(&["recognise", s(&model), s(&untimed)]).contains("resampled"));
}

/// The long options `srnpb <sub> --help` lists.
fn long_options(sub: &str) -> Vec<String> {
    let help = ok(&[sub, "--help"]);
    let mut out: Vec<String> = help
        .lines()
        .filter_map(|l| {
            let l = l.trim_start();
            let l = l
                .strip_prefix('-')
                .and_then(|r| r.split_once(", "))
                .map_or(l, |(_, r)| r);
            l.strip_prefix("--")
                .map(|r| r.split([' ', '=']).next().unwrap_or("").replace('-', "_"))
        })
        .collect();
    out.sort();
    out
}

/// The keywords of `def train(` in the Python stub (which stubtest holds to the extension).
fn python_train_keywords() -> Vec<String> {
    let stub = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/python/srnpb/_srnpb.pyi"
    ))
    .unwrap();
    let start = stub.find("def train(").expect("train in the stub");
    let body = &stub[start..start + stub[start..].find(") ->").unwrap()];
    let mut out: Vec<String> = body
        .lines()
        .skip(1)
        .filter_map(|l| l.trim().split(':').next())
        .filter(|n| !n.is_empty() && !n.starts_with('*'))
        .map(String::from)
        .collect();
    out.sort();
    out
}

#[test]
fn every_train_option_is_a_python_keyword_and_back() {
    // What each side does with no counterpart: the CLI reads files and writes one; Python takes
    // the data in memory, returns the model and reports progress to a callback.
    // A bag's topic, frames, label topic and time range are `srnpb.read_bag`'s in Python.
    let cli_only = [
        "child_frame",
        "delimiter",
        "from",
        "help",
        "id",
        "label",
        "labels",
        "output",
        "parent_frame",
        "quiet",
        "to",
        "topic",
        "version",
    ];
    let python_only = ["callback", "data", "every", "progress", "t"];
    let cli: Vec<String> = long_options("train")
        .into_iter()
        .filter(|o| !cli_only.contains(&o.as_str()))
        .collect();
    let python: Vec<String> = python_train_keywords()
        .into_iter()
        .filter(|k| !python_only.contains(&k.as_str()))
        .collect();
    assert_eq!(cli, python);
    assert!(cli.len() >= 14, "{cli:?}");
    assert!(cli.contains(&"time_unit".to_string()) && cli.contains(&"unit".to_string()));
}

/// A long table of `rows` rows per recording: seq_id, t, x, y, label, with `sep` between fields.
fn long_table(dir: &Path, sep: &str, walks: &[(&str, &str, &Path)]) -> PathBuf {
    let mut text = ["seq_id", "t", "x", "y", "label"].join(sep) + "\n";
    for (id, label, path) in walks {
        let traj = Trajectory::read_csv(path).unwrap();
        for i in 0..traj.len() {
            let row = [
                id.to_string(),
                traj.t[i].to_string(),
                traj.x[i].to_string(),
                traj.y[i].to_string(),
                label.to_string(),
            ];
            text += &(row.join(sep) + "\n");
        }
    }
    let path = dir.join("table.csv");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn train_reads_one_long_table_like_the_files_it_holds() {
    let dir = tempfile::tempdir().unwrap();
    let (line, circle) = (walk(dir.path(), "line"), walk(dir.path(), "circle"));
    let table = long_table(
        dir.path(),
        ";",
        &[
            ("1", "line", &line),
            ("2", "circle", &circle),
            ("3", "line", &line),
        ],
    );
    let (from_files, from_table) = (dir.path().join("f.json"), dir.path().join("t.json"));
    let args = ["--epochs", "10", "--seed", "2", "-q"];
    let files = [
        s(&line),
        s(&circle),
        s(&line),
        "--label",
        "line,circle,line",
    ];
    let stdout = ok(&[&["train"][..], &files, &args, &["-o", s(&from_files)]].concat());
    assert_eq!(stdout, "", "-q prints nothing");
    let table_args = [
        s(&table),
        "--id",
        "seq_id",
        "--label",
        "label",
        "--delimiter",
        ";",
    ];
    ok(&[&["train"][..], &table_args, &args, &["-o", s(&from_table)]].concat());
    let (a, b) = (
        srnpb::Model::load(&from_files).unwrap(),
        srnpb::Model::load(&from_table).unwrap(),
    );
    assert_eq!(a.labels(), ["line", "circle"]);
    assert_eq!(a.labels(), b.labels());
    assert_eq!(a.pb("line").unwrap(), b.pb("line").unwrap());
    assert_eq!(a.meta().final_loss, b.meta().final_loss);
    assert_eq!(a.sample_period(), b.sample_period());
    // A label's recordings train together, as `srnpb.train({"line": [l, l], "circle": c})`
    // takes them: the same model from the files listed so.
    let grouped = dir.path().join("g.json");
    let files = [
        s(&line),
        s(&line),
        s(&circle),
        "--label",
        "line,line,circle",
    ];
    ok(&[&["train"][..], &files, &args, &["-o", s(&grouped)]].concat());
    assert_eq!(
        srnpb::Model::load(&grouped).unwrap().to_json().unwrap(),
        b.to_json().unwrap()
    );
    // Without --label every id is its own label.
    ok(&[
        "train",
        s(&table),
        "--id",
        "seq_id",
        "--delimiter",
        ";",
        "--epochs",
        "2",
        "-q",
        "-o",
        s(&from_table),
    ]);
    assert_eq!(
        srnpb::Model::load(&from_table).unwrap().labels(),
        ["1", "2", "3"]
    );
    let err = fails(&[
        "train",
        s(&table),
        "--id",
        "nope",
        "--delimiter",
        ";",
        "-o",
        s(&from_table),
    ]);
    assert!(err.contains("no `nope` column"), "{err}");
    let err = fails(&[
        "train",
        s(&table),
        "--id",
        "seq_id",
        "--label",
        "a,b",
        "-o",
        s(&from_table),
    ]);
    assert!(err.contains("one label column"), "{err}");
    let err = fails(&["train", s(&line), "--delimiter", "ab", "-o", s(&from_table)]);
    assert!(err.contains("--delimiter"), "{err}");
}

#[test]
fn forecast_continues_a_walk_and_scores_the_rows_after() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let line = walk(dir.path(), "line");
    let out = dir.path().join("ahead.csv");
    let stdout = ok(&[
        "forecast",
        s(&m),
        s(&line),
        "--at",
        "60",
        "--horizon",
        "12",
        "-o",
        s(&out),
    ]);
    assert!(
        stdout.contains("forecast 12 steps after 60 rows"),
        "{stdout}"
    );
    assert!(
        stdout.contains("mean distance to the walk's next 12 rows"),
        "{stdout}"
    );
    let (header, rows) = read_csv(&out);
    assert_eq!(rows.len(), 12);
    let x = column(&header, &rows, "x");
    assert!(x.iter().all(|v| v.is_finite()));
    // The same numbers as the library's forecast of the same prefix.
    let model = srnpb::Model::load(&m).unwrap();
    let traj = Trajectory::read_csv(&line).unwrap();
    let xy = traj.xy();
    let prefix = srnpb::Sequence::from_xy(&xy[..60]).unwrap();
    let want = model
        .forecast(&prefix, 12, &srnpb::RecogniserOptions::default())
        .unwrap();
    assert_eq!(x, (0..12).map(|k| want.row(k)[0]).collect::<Vec<_>>());
    assert_eq!(ok(&["forecast", s(&m), s(&line), "-q", "-o", s(&out)]), "");
    // The recogniser's options reach it as they reach `srnpb recognise`.
    let flags = ["--window", "12", "--label-rule", "window_error"];
    ok(&[
        &[
            "forecast",
            s(&m),
            s(&line),
            "--at",
            "60",
            "-q",
            "-o",
            s(&out),
        ][..],
        &flags,
    ]
    .concat());
    let opts = srnpb::RecogniserOptions {
        window: Some(12),
        label: Some(srnpb::LabelRule::WindowError),
        ..Default::default()
    };
    let want12 = model.forecast(&prefix, 30, &opts).unwrap();
    let (header, rows) = read_csv(&out);
    let x12 = column(&header, &rows, "x");
    assert_eq!(x12, (0..30).map(|k| want12.row(k)[0]).collect::<Vec<_>>());
    assert_ne!(x12[..12], x[..]);
    refuses_an_unknown_label_rule(&["forecast", s(&m), s(&line), "-o", s(&out)]);
    let err = fails(&["forecast", s(&m), s(&line), "--at", "0", "-o", s(&out)]);
    assert!(err.contains("--at 0"), "{err}");
}

#[test]
fn imitate_writes_the_three_series_and_refuses_a_bad_start() {
    let dir = tempfile::tempdir().unwrap();
    let (line, circle) = (walk(dir.path(), "line"), walk(dir.path(), "circle"));
    let model = dir.path().join("m.json");
    ok(&[
        "train",
        s(&line),
        s(&circle),
        "--epochs",
        "300",
        "-q",
        "-o",
        s(&model),
    ]);
    let (out, svg) = (dir.path().join("i.csv"), dir.path().join("i.svg"));
    let stdout = ok(&[
        "imitate",
        s(&model),
        s(&line),
        "-o",
        s(&out),
        "--plot",
        s(&svg),
        "--start",
        "2,-1,0.5",
        "--seed",
        "3",
    ]);
    assert!(stdout.contains("mean distance"), "{stdout}");
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["series", "step", "x", "y"]);
    for name in ["observed", "plan", "walked"] {
        assert!(rows.iter().filter(|r| r[0] == name).count() > 10, "{name}");
    }
    let plan0 = rows.iter().find(|r| r[0] == "plan").unwrap();
    assert_eq!((plan0[2].as_str(), plan0[3].as_str()), ("2", "-1"));
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
    let e = fails(&[
        "imitate",
        s(&model),
        s(&line),
        "-o",
        s(&out),
        "--start",
        "1,2",
    ]);
    assert!(
        e.contains("--start takes x,y,heading (3 values), got 2"),
        "{e}"
    );
    // The recogniser's options are those of `srnpb recognise`.
    refuses_an_unknown_label_rule(&["imitate", s(&model), s(&line), "-o", s(&out)]);
}

/// Start `srnpb args`, send SIGINT after `after`, return (exit code, stderr, seconds to exit).
fn interrupt_after(args: &[&str], after: std::time::Duration) -> (Option<i32>, String, f64) {
    let child = Command::new(env!("CARGO_BIN_EXE_srnpb"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(after);
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let t = std::time::Instant::now();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        t.elapsed().as_secs_f64(),
    )
}

#[test]
fn ctrl_c_stops_generate_recognise_imitate_forecast_and_classify_with_130_and_nothing_written() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let long = dir.path().join("long.csv");
    ok(&[
        "generate",
        s(&m),
        "-l",
        "line",
        "--steps",
        "400000",
        "-o",
        s(&long),
    ]);
    // Long enough for the handler to be installed even on a loaded machine.
    let wait = std::time::Duration::from_millis(1000);
    let out = dir.path().join("out.csv");
    // Many long recordings: classify is still busy when the SIGINT comes.
    let mut classify = vec!["classify", s(&m)];
    classify.extend(std::iter::repeat_n(s(&long), 200));
    classify.extend(["-o", s(&out)]);
    for args in [
        vec![
            "generate",
            s(&m),
            "-l",
            "line",
            "--steps",
            "10000000",
            "-o",
            s(&out),
        ],
        vec!["recognise", s(&m), s(&long), "-o", s(&out)],
        vec!["imitate", s(&m), s(&long), "-o", s(&out)],
        vec!["forecast", s(&m), s(&long), "-o", s(&out)],
        classify,
    ] {
        let (code, stderr, secs) = interrupt_after(&args, wait);
        assert_eq!(code, Some(130), "{args:?}: {stderr}");
        assert!(secs < 5.0, "{args:?} took {secs} s to stop");
        assert!(stderr.contains("cancelled"), "{stderr}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    let mut left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    left.sort();
    assert_eq!(left, ["circle.csv", "line.csv", "long.csv", "model.json"]);
}

#[test]
fn a_dash_is_stdout_for_outputs_and_stdin_for_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let out = srnpb(&["generate", s(&m), "-l", "line", "--steps", "5", "-o", "-"]);
    assert!(out.status.success());
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.starts_with("step,x,y\n"), "{stdout}");
    assert_eq!(stdout.lines().count(), 6, "{stdout}");
    // The message goes to stderr, so stdout is only the data.
    assert!(String::from_utf8_lossy(&out.stderr).contains("generated 5 steps"));
    let walk = dir.path().join("line.csv");
    let child = Command::new(env!("CARGO_BIN_EXE_srnpb"))
        .args(["recognise", s(&m), "-"])
        .stdin(std::fs::File::open(&walk).unwrap())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&child.stdout);
    assert!(child.status.success(), "{stdout}");
    let from_file = ok(&["recognise", s(&m), s(&walk)]);
    assert_eq!(stdout, from_file.replace(s(&walk), "-"));
}

#[test]
fn endless_or_binary_inputs_fail_fast() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let t = std::time::Instant::now();
    let e = fails(&["recognise", s(&m), "/dev/zero"]);
    assert!(e.contains("/dev/zero") && e.contains("NUL byte"), "{e}");
    let e = fails(&["recognise", "/dev/zero", s(&m)]);
    assert!(e.contains("NUL byte"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 5.0);
    // The size limit is configurable; over it the file is refused naming the variable.
    let out = Command::new(env!("CARGO_BIN_EXE_srnpb"))
        .args(["recognise", s(&m), s(&dir.path().join("line.csv"))])
        .env("SRNPB_MAX_INPUT_MB", "1")
        .output()
        .unwrap();
    assert!(out.status.success(), "a small walk is under 1 MiB");
    let big = dir.path().join("big.csv");
    // Over 1 MiB in few rows (each is recognised in the streaming check below).
    let mut text = String::from("x,y\n");
    for i in 0..30_000 {
        text.push_str(&format!("{:.15e},{:.15e}\n", i as f64 * 1e-3, 1e-6));
    }
    assert!(text.len() > 1 << 20);
    std::fs::write(&big, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_srnpb"))
        .args(["train", s(&big), "-o", s(&dir.path().join("big.json"))])
        .env("SRNPB_MAX_INPUT_MB", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("SRNPB_MAX_INPUT_MB"), "{stderr}");
    // recognise streams the walk row by row: no limit needed, memory does not grow with it.
    let out = Command::new(env!("CARGO_BIN_EXE_srnpb"))
        .args(["recognise", s(&m), s(&big)])
        .env("SRNPB_MAX_INPUT_MB", "1")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A line without end is refused, not buffered.
    let endless = dir.path().join("endless.csv");
    std::fs::write(&endless, format!("x,y\n1,{}", "2".repeat(3 << 20))).unwrap();
    let e = fails(&["recognise", s(&m), s(&endless)]);
    assert!(e.contains("longer than 1048576 bytes"), "{e}");
}

#[test]
fn a_streamed_recognition_is_the_one_held_in_memory() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let walk = dir.path().join("circle.csv");
    let (streamed, whole) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    let said_streamed = ok(&["recognise", s(&m), s(&walk), "-o", s(&streamed)]);
    // --plot holds the walk in memory; the trace and the summary must not change.
    let svg = dir.path().join("pb.svg");
    let said_whole = ok(&[
        "recognise",
        s(&m),
        s(&walk),
        "-o",
        s(&whole),
        "--plot",
        s(&svg),
    ]);
    assert_eq!(
        said_streamed.replace(s(&streamed), ""),
        said_whole.replace(s(&whole), "")
    );
    assert_eq!(
        std::fs::read_to_string(&streamed).unwrap(),
        std::fs::read_to_string(&whole).unwrap()
    );
    assert!(svg.exists());
    // The library's recognition, row by row.
    let model = srnpb::Model::load(&m).unwrap();
    let xy = Trajectory::read_csv(&walk).unwrap().xy();
    let rec = model
        .recognise(&srnpb::Sequence::from_xy(&xy).unwrap(), &Default::default())
        .unwrap();
    let (header, rows) = read_csv(&streamed);
    assert_eq!(rows.len(), xy.len());
    let pb1 = column(&header, &rows, "pb1");
    for (t, v) in pb1.iter().enumerate() {
        assert_eq!(v.to_bits(), rec.pb[t * rec.n_pb].to_bits(), "row {t}");
    }
    let err =
        srnpb::one_step_rmse(&srnpb::Sequence::from_xy(&xy).unwrap(), &rec.prediction).unwrap();
    assert!(said_streamed.contains(&format!("one-step RMSE x {:.4}, y {:.4}", err[0], err[1])));
}

#[test]
fn silent_wrong_results_are_errors_now() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    // A walk shorter than the window: no share of steps to give, and it says so (not NaN%).
    let short = dir.path().join("short.csv");
    std::fs::write(&short, "t,x,y\n0,0,0\n0.032,0.001,0\n0.064,0.002,0\n").unwrap();
    let said = ok(&["recognise", s(&m), s(&short)]);
    assert!(
        said.contains("no steps after the first 30 to count"),
        "{said}"
    );
    assert!(!said.contains("NaN"), "{said}");
    // A column named twice.
    let dup = dir.path().join("dup.csv");
    std::fs::write(&dup, "t,x,x,y\n0,1,1,2\n1,2,2,3\n").unwrap();
    let e = fails(&["recognise", s(&m), s(&dup)]);
    assert!(e.contains("columns 2 and 3 are both `x`"), "{e}");
    // A learning rate that blows the loss up (Adam keeps it finite): an error naming it.
    let line = dir.path().join("line.csv");
    let out = dir.path().join("wild.json");
    let e = fails(&[
        "train",
        s(&line),
        "--epochs",
        "300",
        "--eta-bp",
        "1e6",
        "-q",
        "-o",
        s(&out),
    ]);
    assert!(e.contains("diverged") && e.contains("--eta-bp"), "{e}");
    assert!(!out.exists());
    // A damaged model file.
    let text = std::fs::read_to_string(&m).unwrap();
    let at = text.find("\"b_h\": [").unwrap() + 20;
    let digit = text[at..].find(|c: char| c.is_ascii_digit()).unwrap() + at;
    let flipped = if &text[digit..=digit] == "1" {
        "2"
    } else {
        "1"
    };
    let damaged = dir.path().join("damaged.json");
    std::fs::write(
        &damaged,
        format!("{}{flipped}{}", &text[..digit], &text[digit + 1..]),
    )
    .unwrap();
    let e = fails(&["recognise", s(&damaged), s(&line)]);
    assert!(e.contains("checksum mismatch"), "{e}");
    // A heading the composite would ignore.
    let path = r#"{"kind":"composite","segments":[{"kind":"line","length":0.3},{"kind":"line","length":0.3,"heading":1.0}]}"#;
    let e = fails(&["simulate", path, "-o", s(&dir.path().join("c.csv"))]);
    assert!(
        e.contains("segments[1].heading = 1.0 would be ignored"),
        "{e}"
    );
}

/// Temp files the writer left in `dir` (ours end in `.srnpb-tmp`).
fn temp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".srnpb-tmp"))
        .collect()
}

/// kill -9 at spread-out moments of `srnpb train -o m.json`: the file is always a complete model
/// (old or new) and the next save leaves no temp file. `SRNPB_KILL_TRIALS` sets the count.
#[test]
fn kill_9_during_saves_leaves_a_complete_model_and_no_temp_files() {
    let trials: u64 = std::env::var("SRNPB_KILL_TRIALS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100);
    let dir = tempfile::tempdir().unwrap();
    let line = walk(dir.path(), "line");
    let m = dir.path().join("m.json");
    let train = [
        "train",
        s(&line),
        "--epochs",
        "1",
        "--hidden",
        "300",
        "-q",
        "-o",
        s(&m),
    ];
    let t = std::time::Instant::now();
    ok(&train);
    let full = t.elapsed().as_micros() as u64;
    let mut tmp_seen = 0;
    for i in 0..trials {
        let mut child = Command::new(env!("CARGO_BIN_EXE_srnpb"))
            .args(train)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        // Spread over the run, denser near its end where the save happens.
        let frac = 1.0 - ((i * 7919) % trials) as f64 / trials as f64 * 0.6;
        std::thread::sleep(std::time::Duration::from_micros(
            (full as f64 * frac) as u64,
        ));
        let _ = child.kill();
        let _ = child.wait();
        tmp_seen += temp_files(dir.path()).len();
        let model = srnpb::Model::load(&m);
        assert!(model.is_ok(), "trial {i}: {:?}", model.err());
    }
    ok(&train);
    assert_eq!(temp_files(dir.path()), Vec::<String>::new());
    eprintln!("{trials} kills, {tmp_seen} temp files seen before the next save, 0 after");
}

#[test]
fn zero_primer_rows_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let line = dir.path().join("line.csv");
    let out = dir.path().join("g.csv");
    let e = fails(&[
        "generate",
        s(&m),
        "-l",
        "line",
        "--primer",
        s(&line),
        "--primer-rows",
        "0",
        "-o",
        s(&out),
    ]);
    assert!(e.contains("--primer-rows must be at least 1"), "{e}");
    assert!(!out.exists());
}

#[test]
fn classify_labels_whole_recordings_and_writes_one_row_each() {
    let dir = tempfile::tempdir().unwrap();
    let (line, circle) = (walk(dir.path(), "line"), walk(dir.path(), "circle"));
    let path = dir.path().join("shapes.json");
    ok(&[
        "train",
        s(&line),
        s(&circle),
        "--epochs",
        "400",
        "-q",
        "-o",
        s(&path),
    ]);
    let out = dir.path().join("labels.csv");
    let stdout = ok(&["classify", s(&path), s(&circle), s(&line), "-o", s(&out)]);
    assert!(stdout.contains("circle.csv: circle"), "{stdout}");
    let (header, rows) = read_csv(&out);
    assert_eq!(header, ["file", "label", "confidence", "error"]);
    let labels: Vec<&str> = rows.iter().map(|r| r[1].as_str()).collect();
    assert_eq!(labels, ["circle", "line"]);
    for c in column(&header, &rows, "confidence") {
        assert!(c > 0.5 && c <= 1.0, "{c}");
    }
    let e = fails(&["classify", s(&path), s(&dir.path().join("missing.csv"))]);
    assert!(e.contains("missing.csv"), "{e}");
}

/// A walk CSV with a `t_name` time column holding `t` scaled by `scale`, and x,y.
fn timed_csv(dir: &Path, name: &str, t_name: &str, scale: f64, walk: &Trajectory) -> PathBuf {
    let path = dir.join(name);
    let rows: String = (0..walk.len())
        .map(|k| format!("{},{},{}\n", scale * walk.t[k], walk.x[k], walk.y[k]))
        .collect();
    std::fs::write(&path, format!("{t_name},x,y\n{rows}")).unwrap();
    path
}

#[test]
fn times_in_milliseconds_by_header_or_option() {
    let dir = tempfile::tempdir().unwrap();
    let line = walk(dir.path(), "line");
    let walked = Trajectory::read_csv(&line).unwrap();
    let by_header = timed_csv(dir.path(), "ms.csv", "t_ms", 1000.0, &walked);
    let plain = timed_csv(dir.path(), "plain.csv", "t", 1000.0, &walked);
    let model = dir.path().join("m.json");
    let period = |args: &[&str]| {
        let mut all = vec!["train", "--epochs", "2", "-o", s(&model)];
        all.extend(args);
        let stdout = ok(&all);
        assert!(!stdout.contains("resampled"), "{stdout}");
        srnpb::Model::load(&model).unwrap().sample_period().unwrap()
    };
    let seconds = period(&[s(&line)]);
    assert!((seconds - 0.032).abs() < 1e-9, "{seconds}");
    // Mouse logs: t_ms says milliseconds; a plain t in ms needs --time-unit ms.
    for (file, unit) in [
        (&by_header, None),
        (&plain, Some("ms")),
        (&by_header, Some("ms")),
    ] {
        let mut args = vec![s(file)];
        if let Some(u) = unit {
            args.extend(["--time-unit", u]);
        }
        let p = period(&args);
        assert!((p - seconds).abs() < 1e-12, "{file:?} {unit:?}: {p}");
    }
    // Read as seconds, a t in ms is 1000 times the period: the mislabelling of issue 10.
    assert!((period(&[s(&plain)]) - 1000.0 * seconds).abs() < 1e-6);
    // recognise and forecast take the option too: a ms walk at the model's period is not resampled.
    period(&[s(&line)]);
    let trace = dir.path().join("trace.csv");
    let stdout = ok(&[
        "recognise",
        s(&model),
        s(&plain),
        "--time-unit",
        "ms",
        "-o",
        s(&trace),
    ]);
    assert!(!stdout.contains("resampled"), "{stdout}");
    let (header, rows) = read_csv(&trace);
    assert_eq!(rows.len(), walked.len());
    assert!((column(&header, &rows, "t")[1] - walked.t[1]).abs() < 1e-12);
    // Read as seconds, ms rows are resampled a thousandfold: a few rows show it.
    let text = std::fs::read_to_string(&plain).unwrap();
    let head: Vec<&str> = text.lines().take(5).collect();
    let short = dir.path().join("short.csv");
    std::fs::write(&short, head.join("\n")).unwrap();
    let stdout = ok(&["recognise", s(&model), s(&short)]);
    assert!(stdout.contains("resampled"), "{stdout}");
    let ahead = dir.path().join("ahead.csv");
    let stdout = ok(&[
        "forecast",
        s(&model),
        s(&by_header),
        "--at",
        "40",
        "-o",
        s(&ahead),
    ]);
    assert!(!stdout.contains("resampled"), "{stdout}");
    let e = fails(&["recognise", s(&model), s(&by_header), "--time-unit", "s"]);
    assert!(e.contains("contradicts the time column `t_ms`"), "{e}");
    let e = fails(&["train", s(&line), "--time-unit", "min", "-o", s(&model)]);
    assert!(e.contains("--time-unit"), "{e}");
}

#[test]
fn summaries_name_the_models_unit_or_none() {
    let dir = tempfile::tempdir().unwrap();
    let (line, circle) = (walk(dir.path(), "line"), walk(dir.path(), "circle"));
    let model = dir.path().join("m.json");
    let ahead = dir.path().join("ahead.csv");
    for (unit, says) in [(None, "data units"), (Some("px"), "px")] {
        let mut args = vec![
            "train",
            s(&line),
            s(&circle),
            "--epochs",
            "3",
            "-o",
            s(&model),
        ];
        if let Some(u) = unit {
            args.extend(["--unit", u]);
        }
        ok(&args);
        assert_eq!(srnpb::Model::load(&model).unwrap().unit(), unit);
        let stdout = ok(&["recognise", s(&model), s(&line)]);
        assert!(stdout.contains(&format!(" {says})")), "{stdout}");
        assert!(
            !stdout.contains(" m)") && !stdout.contains("walk's units"),
            "{stdout}"
        );
        let stdout = ok(&[
            "forecast",
            s(&model),
            s(&line),
            "--at",
            "60",
            "-o",
            s(&ahead),
        ]);
        assert!(
            stdout.contains("rows 0.") && stdout.contains(&format!(" {says} ->")),
            "{stdout}"
        );
    }
    let e = fails(&[
        "train",
        s(&line),
        "--unit",
        "a,b",
        "--epochs",
        "1",
        "-o",
        s(&model),
    ]);
    assert!(e.contains("unit"), "{e}");
}

#[test]
fn train_says_so_when_the_held_out_recordings_choose_no_epochs() {
    let dir = tempfile::tempdir().unwrap();
    // 50 straight recordings in one long table: with the skip path constant velocity is exact,
    // so no epoch beats the untrained model on the held-out ones.
    let mut table = String::from("id,t,x,y\n");
    for i in 0..50 {
        let a = 3.0 * i as f64 / 49.0;
        for k in 0..40 {
            let d = 0.01 * k as f64;
            table.push_str(&format!(
                "{i},{},{},{}\n",
                0.032 * k as f64,
                d * a.cos(),
                d * a.sin()
            ));
        }
    }
    let path = dir.path().join("straight.csv");
    std::fs::write(&path, table).unwrap();
    let model = dir.path().join("m.json");
    let stdout = ok(&[
        "train",
        s(&path),
        "--id",
        "id",
        "--epochs",
        "30",
        "-o",
        s(&model),
    ]);
    assert!(
        stdout.contains("0 epochs (no epoch beat the untrained model on the held-out recordings)"),
        "{stdout}"
    );
    assert!(!stdout.contains("NaN"), "{stdout}");
    assert_eq!(srnpb::Model::load(&model).unwrap().meta().epochs, 0);
}

/// A stdout whose reader has gone (`| head -1` after its line): a pipe with its read end closed.
fn closed_pipe() -> std::process::Stdio {
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    writer.into()
}

fn dev_full() -> std::process::Stdio {
    std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap()
        .into()
}

/// `srnpb args` with `stdout`; returns (exit code, stderr).
fn with_stdout(args: &[&str], stdout: std::process::Stdio) -> (Option<i32>, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_srnpb"))
        .args(args)
        .stdout(stdout)
        .stderr(std::process::Stdio::piped())
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        !stderr.contains("panicked") && !stderr.contains("internal error"),
        "{args:?}: {stderr}"
    );
    (out.status.code(), stderr)
}

#[test]
fn a_closed_or_full_stdout_loses_only_the_messages_and_every_file_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let (line, circle) = (dir.path().join("line.csv"), dir.path().join("circle.csv"));
    let labels = dir.path().join("labels.csv");
    let mut classify = vec!["classify", s(&m)];
    for _ in 0..20 {
        classify.extend([s(&line), s(&circle)]);
    }
    classify.extend(["-o", s(&labels)]);
    let forecast = dir.path().join("f.csv");
    let trained = dir.path().join("m2.json");
    let runs: [(&[&str], &Path); 3] = [
        (&classify, &labels),
        (
            &["forecast", s(&m), s(&line), "-o", s(&forecast)],
            &forecast,
        ),
        (
            &[
                "train",
                s(&line),
                s(&circle),
                "--epochs",
                "3",
                "-o",
                s(&trained),
            ],
            &trained,
        ),
    ];
    for (args, written) in runs {
        for (name, stdout) in [("closed pipe", closed_pipe()), ("/dev/full", dev_full())] {
            let _ = std::fs::remove_file(written);
            let (code, stderr) = with_stdout(args, stdout);
            assert_eq!(code, Some(0), "{args:?} with a {name} as stdout: {stderr}");
            assert!(
                written.exists(),
                "{args:?} with a {name}: no {}",
                written.display()
            );
        }
    }
    assert_eq!(read_csv(&labels).1.len(), 40);
    // Data on stdout whose reader has gone: the reader took what it wanted, a quiet end; a full
    // disk is a failure, said once.
    let generate = [
        "generate",
        s(&m),
        "-l",
        "line",
        "--steps",
        "100000",
        "-o",
        "-",
    ];
    let (code, stderr) = with_stdout(&generate, closed_pipe());
    assert_eq!(code, Some(0), "{stderr}");
    assert!(!stderr.contains("error"), "{stderr}");
    let (code, stderr) = with_stdout(&generate, dev_full());
    assert_eq!(code, Some(1), "{stderr}");
    assert!(stderr.contains("cannot write -: No space left"), "{stderr}");
}

#[test]
fn an_output_that_is_an_input_or_another_output_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let line = dir.path().join("line.csv");
    let (model_bytes, line_bytes) = (std::fs::read(&m).unwrap(), std::fs::read(&line).unwrap());
    let same = dir.path().join("same.out");
    let e = fails(&[
        "generate",
        s(&m),
        "-l",
        "line",
        "-o",
        s(&same),
        "--plot",
        s(&same),
    ]);
    assert!(e.contains("--plot") && e.contains("is also -o"), "{e}");
    assert!(!same.exists());
    let e = fails(&["recognise", s(&m), s(&line), "-o", s(&m)]);
    assert!(e.contains("is also the model read"), "{e}");
    // Through a symlink, and for every command with an input.
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&m, &link).unwrap();
    let e = fails(&["forecast", s(&m), s(&line), "-o", s(&link)]);
    assert!(e.contains("model"), "{e}");
    let e = fails(&["train", s(&line), "--epochs", "1", "-o", s(&line)]);
    assert!(e.contains("is also the walk read"), "{e}");
    let e = fails(&["classify", s(&m), s(&line), "-o", s(&line)]);
    assert!(e.contains("recording"), "{e}");
    let e = fails(&[
        "imitate",
        s(&m),
        s(&line),
        "-o",
        s(&dir.path().join("i.csv")),
        "--plot",
        s(&line),
    ]);
    assert!(e.contains("--plot"), "{e}");
    let e = fails(&["generate", s(&m), "-l", "line", "-o", "-", "--plot", "-"]);
    assert!(e.contains("at most once"), "{e}");
    assert_eq!(std::fs::read(&m).unwrap(), model_bytes);
    assert_eq!(std::fs::read(&line).unwrap(), line_bytes);
    // Standard input is read once.
    let e = fails(&["classify", s(&m), "-", "-"]);
    assert!(e.contains("standard input can be read once"), "{e}");
    let e = fails(&["recognise", "-", "-"]);
    assert!(e.contains("model, walk"), "{e}");
    for sub in [
        "simulate",
        "train",
        "recognise",
        "classify",
        "generate",
        "imitate",
        "forecast",
    ] {
        let help = ok(&[sub, "--help"]);
        assert!(
            help.contains("`-` as an input is standard input"),
            "{sub}: {help}"
        );
    }
}

/// The model file at `m` as version 2 (no checksum), its first output weight set to `weight`.
fn version_2(m: &Path, weight: Option<f64>, to: &Path) {
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(m).unwrap()).unwrap();
    let file = value.as_object_mut().unwrap();
    file.remove("checksum");
    file.insert("version".into(), 2.into());
    if let Some(w) = weight {
        value["weights"]["v"]["data"][0] = serde_json::json!(w);
    }
    std::fs::write(to, value.to_string()).unwrap();
}

#[test]
fn a_model_without_checksum_is_warned_about_and_huge_weights_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let line = dir.path().join("line.csv");
    let old = dir.path().join("old.json");
    version_2(&m, Some(0.5), &old);
    let out = dir.path().join("f.csv");
    let run = srnpb(&["forecast", s(&old), s(&line), "-o", s(&out)]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning") && stderr.contains("old.json") && stderr.contains("unchecked"),
        "{stderr}"
    );
    std::fs::remove_file(&out).unwrap();
    version_2(&m, Some(1e308), &old);
    for args in [
        vec!["forecast", s(&old), s(&line), "-o", s(&out)],
        vec!["classify", s(&old), s(&line), "-o", s(&out)],
    ] {
        let run = srnpb(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(stderr.contains("weights hold 1e308"), "{stderr}");
        assert!(!out.exists());
    }
}

/// The labels a model file holds, in order.
fn labels_in(model: &Path) -> Vec<String> {
    let value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(model).unwrap()).unwrap();
    value["patterns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["label"].as_str().unwrap().to_string())
        .collect()
}

#[test]
fn spaces_after_the_commas_of_labels_are_not_part_of_them() {
    let dir = tempfile::tempdir().unwrap();
    let (line, circle) = (walk(dir.path(), "line"), walk(dir.path(), "circle"));
    let m = dir.path().join("m.json");
    ok(&[
        "train",
        s(&line),
        s(&circle),
        "--label",
        "wave, sine",
        "--epochs",
        "2",
        "-o",
        s(&m),
    ]);
    assert_eq!(labels_in(&m), ["wave", "sine"]);
    ok(&[
        "train",
        s(&line),
        s(&circle),
        "--label",
        " a ,b",
        "--epochs",
        "2",
        "-o",
        s(&m),
    ]);
    assert_eq!(labels_in(&m), ["a", "b"]);
}

#[test]
fn primer_rows_count_for_like_too_and_too_many_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let line = dir.path().join("line.csv");
    let (a, b) = (dir.path().join("a.csv"), dir.path().join("b.csv"));
    let like = ["generate", s(&m), "--like", s(&line), "--steps", "20"];
    ok(&[&like[..], &["-o", s(&a)]].concat());
    ok(&[&like[..], &["--primer-rows", "3", "-o", s(&b)]].concat());
    assert_ne!(
        read_csv(&a).1,
        read_csv(&b).1,
        "--primer-rows changed nothing"
    );
    let e = fails(&[&like[..], &["--primer-rows", "100000", "-o", s(&b)]].concat());
    assert!(
        e.contains("--primer-rows 100000") && e.contains("line.csv"),
        "{e}"
    );
    let primer = ["generate", s(&m), "-l", "line", "--primer", s(&line)];
    let e = fails(&[&primer[..], &["--primer-rows", "100000", "-o", s(&b)]].concat());
    assert!(e.contains("--primer-rows 100000"), "{e}");
    let e = fails(&[
        "generate",
        s(&m),
        "-l",
        "line",
        "--primer-rows",
        "5",
        "-o",
        s(&b),
    ]);
    assert!(e.contains("--primer or --like"), "{e}");
}

#[test]
fn times_in_the_wrong_unit_that_collapse_a_walk_are_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let line = dir.path().join("line.csv");
    let out = dir.path().join("f.csv");
    let e = fails(&[
        "forecast",
        s(&m),
        s(&line),
        "--time-unit",
        "ms",
        "-o",
        s(&out),
    ]);
    assert!(
        e.contains("line.csv") && e.contains("leave 1 of the walk's") && e.contains("--time-unit"),
        "{e}"
    );
    assert!(!out.exists());
}

#[test]
fn messages_name_the_file_at_fault_and_the_way_out() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let line = dir.path().join("line.csv");
    let out = dir.path().join("o.csv");
    let one = dir.path().join("one.json");
    ok(&["train", s(&line), "--epochs", "2", "-o", s(&one)]);
    let e = fails(&["classify", s(&one), s(&line)]);
    assert!(e.contains("one.json:") && !e.contains("line.csv"), "{e}");
    let e = fails(&["generate", s(&m), "-o", s(&out)]);
    assert!(
        e.contains("--label") && e.contains("--pb") && e.contains("--like"),
        "{e}"
    );
    let row = dir.path().join("row.csv");
    std::fs::write(&row, "x,y\n0,0\n").unwrap();
    let e = fails(&["generate", s(&m), "--like", s(&row), "-o", s(&out)]);
    assert!(
        e.contains("row.csv has 1 row") && !e.contains("primer ="),
        "{e}"
    );
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    value["version"] = 2.into();
    let sealed_2 = dir.path().join("v2.json");
    std::fs::write(&sealed_2, value.to_string()).unwrap();
    let e = fails(&["forecast", s(&sealed_2), s(&line), "-o", s(&out)]);
    assert!(e.contains("yet this one has one"), "{e}");
    let huge = dir.path().join("huge.csv");
    std::fs::write(&huge, "x,y\n0,0\n1e200,0\n2e200,0\n3e200,0\n").unwrap();
    for args in [
        vec!["forecast", s(&m), s(&huge), "-o", s(&out)],
        vec!["imitate", s(&m), s(&huge), "-o", s(&out)],
    ] {
        // After the warning that its steps are far from the model's, the error names it too.
        let run = srnpb(&args);
        let stderr = String::from_utf8_lossy(&run.stderr);
        assert_eq!(run.status.code(), Some(1), "{args:?}: {stderr}");
        let error = stderr.lines().find(|l| l.starts_with("srnpb: error: "));
        assert!(
            error.is_some_and(|e| e.contains("huge.csv")),
            "{args:?}: {stderr}"
        );
    }
    assert!(!out.exists());
}

#[test]
fn a_walk_in_another_unit_than_the_model_is_warned_about() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let line = dir.path().join("line.csv");
    let walked = Trajectory::read_csv(&line).unwrap();
    let out = dir.path().join("f.csv");
    let forecast = |walk: &Path| srnpb(&["forecast", s(&m), s(walk), "-o", s(&out)]);
    let same = forecast(&line);
    assert!(same.status.success());
    assert!(!String::from_utf8_lossy(&same.stderr).contains("warning"));
    let mm = dir.path().join("mm.csv");
    let rows: String = (0..walked.len())
        .map(|k| {
            format!(
                "{},{},{}\n",
                walked.t[k],
                1e3 * walked.x[k],
                1e3 * walked.y[k]
            )
        })
        .collect();
    std::fs::write(&mm, format!("t,x,y\n{rows}")).unwrap();
    let run = forecast(&mm);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning: ")
            && stderr.contains("mm.csv")
            && stderr.contains("times as long as the model's training steps"),
        "{stderr}"
    );
    // A streamed recognition warns too, once.
    let run = srnpb(&["recognise", s(&m), s(&mm)]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert_eq!(
        stderr.matches("times as long as the model's").count(),
        1,
        "{stderr}"
    );
}

#[test]
fn results_that_are_not_finite_are_an_error_not_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let m = model(dir.path());
    let line = dir.path().join("line.csv");
    // A gain of the smallest double decodes every output to an infinity.
    let mut value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&m).unwrap()).unwrap();
    value.as_object_mut().unwrap().remove("checksum");
    value["version"] = 2.into();
    value["scaler"]["gain"] = serde_json::json!([5e-324, 5e-324]);
    let broken = dir.path().join("broken.json");
    std::fs::write(&broken, value.to_string()).unwrap();
    let out = dir.path().join("f.csv");
    let run = srnpb(&["forecast", s(&broken), s(&line), "-o", s(&out)]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("is not finite") && stderr.contains("f.csv"),
        "{stderr}"
    );
    assert!(!out.exists());
}

#[test]
fn a_huge_training_noise_is_named_not_the_learning_rate() {
    let dir = tempfile::tempdir().unwrap();
    let line = walk(dir.path(), "line");
    let out = dir.path().join("m.json");
    let e = fails(&["train", s(&line), "--train-noise", "1e300", "-o", s(&out)]);
    assert!(e.contains("train_noise") && !e.contains("eta_bp"), "{e}");
    assert!(!out.exists());
}
