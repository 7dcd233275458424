//! Walking the presets with the rapier walker: arrival, accuracy, determinism, gait and sway.

use srnpb_sim::{
    Error, PRESETS, PathSpec, Trajectory, Turn, WalkerOptions, simulate, simulate_preset,
};
use std::f64::consts::TAU;

/// Largest distance of a sample from the reference path, metres.
fn max_off_path(tr: &Trajectory, path: &PathSpec) -> f64 {
    let reference = path.points(0.002);
    tr.xy()
        .iter()
        .map(|p| {
            reference
                .iter()
                .map(|q| (q[0] - p[0]).hypot(q[1] - p[1]))
                .fold(f64::MAX, f64::min)
        })
        .fold(0.0, f64::max)
}

fn no_sway() -> WalkerOptions {
    WalkerOptions {
        sway: 0.0,
        ..WalkerOptions::default()
    }
}

/// Stated accuracy: within 1 cm of the path without sway, within sway + 1.5 cm with it.
const TOLERANCE: f64 = 0.01;
const TOLERANCE_SWAYING: f64 = 0.015;

#[test]
fn every_preset_is_walked_to_its_end_near_the_path() {
    for (opts, tol) in [
        (no_sway(), TOLERANCE),
        (
            WalkerOptions::default(),
            WalkerOptions::default().sway + TOLERANCE_SWAYING,
        ),
    ] {
        for name in PRESETS {
            let tr = simulate_preset(name, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
            let path = PathSpec::preset(name).unwrap();
            let off = max_off_path(&tr, &path);
            let end = *path.points(0.01).last().unwrap();
            let n = tr.len();
            let miss = (tr.x[n - 1] - end[0]).hypot(tr.y[n - 1] - end[1]);
            // Course speed: path length over walking time, NAO-like 0.1 m/s.
            let speed = path.arc_length() / tr.t[n - 1];
            println!(
                "{name} sway {}: {n} samples, {:.2} s, {speed:.3} m/s, max off path {off:.4} m, \
                 end miss {miss:.4} m",
                opts.sway,
                tr.t[n - 1]
            );
            assert!(off < tol, "{name}: {off} m off the path");
            assert!(miss < tol, "{name}: ended {miss} m from the end");
            assert!((0.08..0.13).contains(&speed), "{name}: {speed} m/s");
            assert_eq!(tr.t[0], 0.0);
            assert!(
                tr.x[0].abs() < 0.003 && tr.y[0].abs() < 0.003,
                "{name} starts at the origin"
            );
            for w in tr.t.windows(2) {
                assert!((w[1] - w[0] - opts.sample).abs() < 1e-9);
            }
            assert_eq!(tr.meta.preset.as_deref(), Some(name));
            assert_eq!(tr.meta.options.as_ref(), Some(&opts));
        }
    }
}

#[test]
fn a_composite_path_is_walked() {
    let path = PathSpec::Composite {
        segments: vec![
            PathSpec::Line {
                length: 0.3,
                heading: 0.0,
            },
            PathSpec::HalfCircle {
                radius: 0.3,
                turn: Turn::Right,
            },
            PathSpec::Sine {
                amplitude: 0.1,
                wavenumber: 5.0,
                length: 0.5,
            },
        ],
    };
    let tr = simulate(&path, &no_sway()).unwrap();
    let off = max_off_path(&tr, &path);
    assert!(off < TOLERANCE, "{off}");
    assert_eq!(tr.meta.path.as_ref(), Some(&path));
}

/// Distance from `p` to the polyline `line`.
fn to_polyline(p: [f64; 2], line: &[[f64; 2]]) -> f64 {
    line.windows(2)
        .map(|w| {
            let (a, b) = (w[0], w[1]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let f =
                (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            (a[0] + f * dx - p[0]).hypot(a[1] + f * dy - p[1])
        })
        .fold(f64::INFINITY, f64::min)
}

/// Stated accuracy on waypoints: within 1.5 cm of the smoothed path; its rounded corners are
/// within 11 cm of the given corners (a fillet of 0.25 m cuts a right angle by 10.4 cm).
const WAYPOINT_TOLERANCE: f64 = 0.015;
const CORNER_CUT: f64 = 0.11;

#[test]
fn waypoint_polylines_are_walked_with_rounded_corners() {
    let ell = vec![[0.0, 0.0], [0.8, 0.0], [0.8, 0.6]];
    let square = vec![[0.0, 0.0], [0.7, 0.0], [0.7, 0.7], [0.0, 0.7], [0.0, 0.05]];
    for (name, corners) in [("L", ell), ("square", square)] {
        let path = PathSpec::Waypoints {
            points: corners.clone(),
        };
        let tr = simulate(&path, &no_sway()).unwrap_or_else(|e| panic!("{name}: {e}"));
        let off = max_off_path(&tr, &path);
        let raw = tr
            .xy()
            .iter()
            .map(|&p| to_polyline(p, &corners))
            .fold(0.0, f64::max);
        let n = tr.len();
        let end = corners[corners.len() - 1];
        let miss = (tr.x[n - 1] - end[0]).hypot(tr.y[n - 1] - end[1]);
        println!(
            "{name}: {n} samples, off the smoothed path {off:.4} m, off the polyline {raw:.4} m, end miss {miss:.4} m"
        );
        assert!(off < WAYPOINT_TOLERANCE, "{name}: {off}");
        assert!(raw < CORNER_CUT, "{name}: {raw}");
        assert!(miss < WAYPOINT_TOLERANCE, "{name}: {miss}");
    }
}

#[test]
fn a_recorded_walk_is_walked_again_as_waypoints() {
    // Walker A sways 2 cm; walker B walks A's record without sway and stays on A's course.
    let a = simulate_preset("sine", &WalkerOptions::default()).unwrap();
    let path = PathSpec::Waypoints { points: a.xy() };
    let b = simulate(&path, &no_sway()).unwrap();
    let mean = b.xy().iter().map(|&p| to_polyline(p, &a.xy())).sum::<f64>() / b.len() as f64;
    let n = (a.len(), b.len());
    let miss = (a.x[n.0 - 1] - b.x[n.1 - 1]).hypot(a.y[n.0 - 1] - b.y[n.1 - 1]);
    println!("sine walked again: mean distance {mean:.4} m, end miss {miss:.4} m");
    assert!(mean < 0.02, "{mean}");
    assert!(miss < 0.03, "{miss}");
}

#[test]
fn one_seed_gives_identical_bits_another_noise_seed_differs() {
    let noisy = |seed| WalkerOptions {
        seed,
        noise: 0.003,
        ..WalkerOptions::default()
    };
    let a = simulate_preset("circle2", &noisy(1)).unwrap();
    let b = simulate_preset("circle2", &noisy(1)).unwrap();
    let bits = |t: &Trajectory| -> Vec<u64> {
        t.t.iter()
            .chain(&t.x)
            .chain(&t.y)
            .chain(&t.heading)
            .map(|v| v.to_bits())
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    let c = simulate_preset("circle2", &noisy(2)).unwrap();
    assert_ne!(bits(&a), bits(&c));
    // The noise is of the requested size: the start is off the origin by about 3 mm.
    let start = a.x[0].hypot(a.y[0]);
    assert!(start > 1e-4 && start < 0.02, "{start}");
    // White noise of 5 mm on the recorded positions: second differences of a smooth walk are
    // sub-millimetre, of white noise sqrt(6) * 5 mm.
    let tr = simulate_preset(
        "line",
        &WalkerOptions {
            noise: 0.005,
            seed: 4,
            ..no_sway()
        },
    )
    .unwrap();
    let d2: Vec<f64> = tr.x.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect();
    let sd = (d2.iter().map(|v| v * v).sum::<f64>() / d2.len() as f64).sqrt();
    assert!((sd / (6.0_f64.sqrt() * 0.005) - 1.0).abs() < 0.15, "{sd}");
    // Without noise the seed has nothing to act on.
    let quiet = |seed| WalkerOptions {
        seed,
        ..WalkerOptions::default()
    };
    assert_eq!(
        bits(&simulate_preset("line", &quiet(1)).unwrap()),
        bits(&simulate_preset("line", &quiet(9)).unwrap())
    );
}

/// Child half of the cross-process test: writes a walk where the parent asks.
#[test]
fn child_writes_a_walk() {
    if let Ok(out) = std::env::var("SRNPB_SIM_CHILD_OUT") {
        let opts = WalkerOptions {
            seed: 5,
            noise: 0.002,
            ..WalkerOptions::default()
        };
        simulate_preset("sine", &opts)
            .unwrap()
            .write_csv(out)
            .unwrap();
    }
}

#[test]
fn runs_in_another_process_are_bit_identical() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("child.csv");
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "child_writes_a_walk", "--test-threads", "1"])
        .env("SRNPB_SIM_CHILD_OUT", &out)
        .stdout(std::process::Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());
    let child = Trajectory::read_csv(&out).unwrap();
    let opts = WalkerOptions {
        seed: 5,
        noise: 0.002,
        ..WalkerOptions::default()
    };
    let here = simulate_preset("sine", &opts).unwrap();
    assert_eq!(child, here);
}

/// Share of the variance of `v` (sampled every `dt`) at frequency `f`, from a DFT over a
/// whole number of its cycles.
fn power_share(v: &[f64], dt: f64, f: f64) -> f64 {
    let cycles = (v.len() as f64 * dt * f).floor();
    let n = (cycles / (dt * f)).round() as usize;
    let v = &v[..n.min(v.len())];
    let mean = v.iter().sum::<f64>() / v.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (i, x) in v.iter().enumerate() {
        let a = TAU * f * i as f64 * dt;
        re += (x - mean) * a.cos();
        im += (x - mean) * a.sin();
    }
    let var: f64 = v.iter().map(|x| (x - mean).powi(2)).sum();
    2.0 * (re * re + im * im) / (v.len() as f64 * var)
}

/// Forward speed along a line walked up the y axis, skipping the first cycle's ramp.
fn forward_speed(tr: &Trajectory, skip: f64) -> Vec<f64> {
    let start = tr.t.iter().position(|&t| t >= skip).unwrap();
    (start..tr.len() - 1)
        .map(|i| (tr.y[i + 1] - tr.y[i]) / (tr.t[i + 1] - tr.t[i]))
        .collect()
}

#[test]
fn forward_speed_oscillates_at_the_gait_frequency() {
    for period in [0.8, 0.6] {
        let opts = WalkerOptions {
            period,
            ..no_sway()
        };
        let tr = simulate_preset("line", &opts).unwrap();
        let v = forward_speed(&tr, period);
        let dt = opts.sample;
        // Each tripod pushes once per cycle: two speed surges per gait cycle.
        let step = power_share(&v, dt, 2.0 / period);
        let cycle = power_share(&v, dt, 1.0 / period);
        let off = power_share(&v, dt, 1.37 / period);
        println!("period {period}: share at 2/T {step:.3}, 1/T {cycle:.3}, 1.37/T {off:.3}");
        assert!(step > 0.3, "{step}");
        assert!(off < 0.05, "{off}");
    }
}

#[test]
fn sway_has_the_requested_size() {
    // `line` walks up the y axis, so x is the lateral deviation.
    let lateral = |sway: f64| {
        let tr = simulate_preset(
            "line",
            &WalkerOptions {
                sway,
                ..WalkerOptions::default()
            },
        )
        .unwrap();
        let start = tr.t.iter().position(|&t| t >= 1.6).unwrap();
        let x = &tr.x[start..];
        let peak = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt();
        let share = power_share(x, tr.t[1], 1.0 / tr.meta.options.as_ref().unwrap().period);
        (peak, rms, share)
    };
    for sway in [0.01, 0.02, 0.03] {
        let (peak, rms, share) = lateral(sway);
        println!("sway {sway}: peak {peak:.4} m, rms {rms:.4} m, share at 1/T {share:.2}");
        assert!(
            peak > 0.7 * sway && peak < 1.4 * sway,
            "sway {sway}: peak {peak}"
        );
        assert!(share > 0.5, "sway {sway}: once per cycle {share}");
    }
    let (peak, _, _) = lateral(0.0);
    assert!(peak < 0.003, "no sway: {peak}");
}

#[test]
fn bad_input_is_refused_before_walking() {
    let t0 = std::time::Instant::now();
    let d = WalkerOptions::default();
    let e = simulate_preset(
        "circle",
        &WalkerOptions {
            sample: 0.005,
            ..d.clone()
        },
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::InvalidOption { name: "sample", .. }),
        "{e}"
    );
    let e = simulate_preset("square", &d).unwrap_err();
    assert!(matches!(e, Error::UnknownPreset(_)), "{e}");
    let e = simulate(&PathSpec::Composite { segments: vec![] }, &d).unwrap_err();
    assert!(matches!(e, Error::InvalidPath(_)), "{e}");
    let e = simulate(
        &PathSpec::HalfCircle {
            radius: 0.1,
            turn: Turn::Left,
        },
        &d,
    )
    .unwrap_err();
    assert!(e.to_string().contains("tighter"), "{e}");
    let e = simulate(
        &PathSpec::Waypoints {
            points: vec![[0.0, 0.0], [f64::INFINITY, 0.0]],
        },
        &d,
    )
    .unwrap_err();
    assert!(e.to_string().contains("point 1 = [inf, 0.0]"), "{e}");
    let e = simulate_preset(
        "line",
        &WalkerOptions {
            period: -1.0,
            ..d.clone()
        },
    )
    .unwrap_err();
    assert!(
        matches!(e, Error::InvalidOption { name: "period", .. }),
        "{e}"
    );
    assert!(t0.elapsed().as_millis() < 50, "refusing must not simulate");
}

#[test]
fn a_simulated_walk_round_trips_through_csv() {
    let tr = simulate_preset("circle2", &WalkerOptions::default()).unwrap();
    let back = Trajectory::from_csv_str(&tr.to_csv_string().unwrap()).unwrap();
    assert_eq!(back, tr);
}
