//! Recognition of walks that differ a little from the simulated training walks, as real
//! recordings will: each preset walked again with one walker option changed.

use std::fmt::Write as _;

use std::f64::consts::PI;

use srnpb_core::{RecogniserOptions, Recognition, Sequence, resample};
use srnpb_sim::{PRESETS, PathSpec, Turn, WalkerOptions};

use super::continuous::walker_gait;
use super::decidable::{gait_samples, line_start};
use super::measures::{Online, online};
use super::{Run, Walk, simulate_presets};
use crate::cli::data::walk_sequence;
use crate::cli::error::Result;
use crate::output::{Csv, num};

/// One walker option changed from the experiment's.
pub struct Perturbation {
    /// Name in robustness.csv.
    pub name: &'static str,
    /// What changed, for the summary.
    pub what: &'static str,
    /// The change, applied to the experiment's options.
    pub apply: fn(WalkerOptions) -> WalkerOptions,
}

/// The perturbations measured; each one, tried with `srnpb simulate`, already misled the default
/// model on some walks.
pub const PERTURBATIONS: [Perturbation; 7] = [
    Perturbation {
        name: "noise",
        what: "position noise, sd 0.5 mm",
        apply: |o| WalkerOptions { noise: 0.0005, ..o },
    },
    Perturbation {
        name: "noise1",
        what: "position noise, sd 1 mm",
        apply: |o| WalkerOptions { noise: 0.001, ..o },
    },
    Perturbation {
        name: "noise2",
        what: "position noise, sd 2 mm",
        apply: |o| WalkerOptions { noise: 0.002, ..o },
    },
    Perturbation {
        name: "noise5",
        what: "position noise, sd 5 mm",
        apply: |o| WalkerOptions { noise: 0.005, ..o },
    },
    Perturbation {
        name: "sway",
        what: "sway 3 cm",
        apply: |o| WalkerOptions { sway: 0.03, ..o },
    },
    Perturbation {
        name: "period",
        what: "gait period 0.7 s",
        apply: |o| WalkerOptions { period: 0.7, ..o },
    },
    Perturbation {
        name: "sample",
        what: "sampling every 40 ms",
        apply: |o| WalkerOptions { sample: 0.04, ..o },
    },
];

/// The extra recordings of each trained walk that the default config trains on, each with one
/// walker option changed, none to a value of [`PERTURBATIONS`]: recognition has to hold on
/// gaits it was not trained on.
pub const VARIATIONS: [Perturbation; 6] = [
    Perturbation {
        name: "sway1.5",
        what: "sway 1.5 cm",
        apply: |o| WalkerOptions { sway: 0.015, ..o },
    },
    Perturbation {
        name: "sway2.5",
        what: "sway 2.5 cm",
        apply: |o| WalkerOptions { sway: 0.025, ..o },
    },
    Perturbation {
        name: "period0.75",
        what: "gait period 0.75 s",
        apply: |o| WalkerOptions { period: 0.75, ..o },
    },
    Perturbation {
        name: "period0.9",
        what: "gait period 0.9 s",
        apply: |o| WalkerOptions { period: 0.9, ..o },
    },
    Perturbation {
        name: "sample28",
        what: "sampling every 28 ms",
        apply: |o| WalkerOptions { sample: 0.028, ..o },
    },
    Perturbation {
        name: "sample36",
        what: "sampling every 36 ms",
        apply: |o| WalkerOptions { sample: 0.036, ..o },
    },
];

/// The name of the unperturbed rows, scored on the experiment's own walks.
const NONE: &str = "none";

/// A walk of a trained family that no training recording walks: another size, heading or gait.
pub struct TestWalk {
    /// Name in robustness.csv; its family is the name without the trailing digits.
    pub name: &'static str,
    /// What it is, for the summary.
    pub what: &'static str,
    /// The path, and the heading (radians) it starts at.
    pub path: fn() -> (PathSpec, f64),
    /// The walker, from the experiment's.
    pub walker: fn(WalkerOptions) -> WalkerOptions,
}

/// The independent test walks: two of each family, each at a heading, size or gait of its own
/// (lines long enough that at least 250 steps count after D); the walker is deterministic, so
/// a walk like a training one would be that recording again.
pub const TEST_WALKS: [TestWalk; 6] = [
    TestWalk {
        name: "sine3",
        what: "sine, amplitude 0.4 m over a 2.6 m wave, turned 100 degrees",
        path: || {
            let s = PathSpec::Sine {
                amplitude: 0.4,
                wavenumber: 2.0 * PI / 2.6,
                length: 1.3,
            };
            (s, 100f64.to_radians())
        },
        walker: |o| o,
    },
    TestWalk {
        name: "sine4",
        what: "sine, amplitude 0.6 m over a 3.4 m wave, turned -60 degrees, gait 0.85 s",
        path: || {
            let s = PathSpec::Sine {
                amplitude: 0.6,
                wavenumber: 2.0 * PI / 3.4,
                length: 1.4,
            };
            (s, (-60f64).to_radians())
        },
        walker: |o| WalkerOptions { period: 0.85, ..o },
    },
    TestWalk {
        name: "circle3",
        what: "left half circle, radius 0.45 m, turned 135 degrees",
        path: || {
            let s = PathSpec::HalfCircle {
                radius: 0.45,
                turn: Turn::Left,
            };
            (s, 135f64.to_radians())
        },
        walker: |o| o,
    },
    TestWalk {
        name: "circle4",
        what: "left half circle, radius 0.8 m, turned -90 degrees, sway 2 cm",
        path: || {
            let s = PathSpec::HalfCircle {
                radius: 0.8,
                turn: Turn::Left,
            };
            (s, (-90f64).to_radians())
        },
        walker: |o| WalkerOptions { sway: 0.02, ..o },
    },
    TestWalk {
        name: "line3",
        what: "line, 1.6 m heading 160 degrees",
        path: || {
            let s = PathSpec::Line {
                length: 1.6,
                heading: 160f64.to_radians(),
            };
            (s, 0.0)
        },
        walker: |o| o,
    },
    TestWalk {
        name: "line4",
        what: "line, 1.8 m heading -70 degrees, gait 0.7 s",
        path: || {
            let s = PathSpec::Line {
                length: 1.8,
                heading: (-70f64).to_radians(),
            };
            (s, 0.0)
        },
        walker: |o| WalkerOptions { period: 0.7, ..o },
    },
];

/// The rows of the test walks as recorded, and with this noise (sd, m).
const TEST_NOISE: (&str, &str, f64) = ("test_noise2", "the test walks, noise sd 2 mm", 0.002);

impl TestWalk {
    /// The path: turned by a 1 cm lead-in at the start heading, which the next segment of a
    /// composite path follows tangentially.
    pub fn spec(&self) -> PathSpec {
        let (path, turn) = (self.path)();
        if turn == 0.0 {
            return path;
        }
        let lead = PathSpec::Line {
            length: 0.01,
            heading: path.start_heading() + turn,
        };
        PathSpec::Composite {
            segments: vec![lead, path],
        }
    }
}

/// One (perturbation, walk) row of robustness.csv.
#[derive(Clone, Debug)]
pub struct RobustnessRow {
    /// Perturbation name, `none` for the experiment's own walks; `<name>_resampled` for a walk
    /// at another sampling period brought to the training period first.
    pub perturbation: String,
    /// Walk name.
    pub walk: &'static str,
    /// How online recognition did.
    pub scores: Online,
}

/// Name and description of the rows of a perturbation's walks resampled to the training period.
fn resampled(p: &Perturbation, base: &WalkerOptions) -> (String, String) {
    (
        format!("{}_resampled", p.name),
        format!("{}, resampled to {} ms", p.what, 1e3 * base.sample),
    )
}

/// Whether a perturbation records at another sampling period than `base`, so that `srnpb
/// recognise` would resample its walks.
fn changes_sampling(p: &Perturbation, base: &WalkerOptions) -> bool {
    (p.apply)(base.clone()).sample != base.sample
}

/// Score `run` on its clean walks (`none`), then on every preset walked with each perturbation
/// of `base`; walks at another sampling period also after resampling to `base`'s, as the
/// command does.
pub(super) fn robustness_rows(
    run: &Run,
    walks: &[Walk],
    base: &WalkerOptions,
) -> Result<Vec<RobustnessRow>> {
    let sine = walks
        .iter()
        .find(|w| w.name == "sine")
        .ok_or_else(|| crate::cli::error::usage("the experiment walks no sine"))?;
    let line_from = line_start(&sine.seq, walker_gait(base)).unwrap_or(0);
    let row = |perturbation: &str,
               walk: &'static str,
               seq: &Sequence,
               rec: &Recognition,
               labels: &[usize],
               gait: usize| {
        Ok(RobustnessRow {
            perturbation: perturbation.to_string(),
            walk,
            scores: online(&run.model, walk, seq, rec, labels, gait, line_from)?,
        })
    };
    let mut rows = walks
        .iter()
        .zip(&run.recs)
        .zip(&run.base_labels)
        .map(|((w, rec), labels)| row(NONE, w.name, &w.seq, rec, labels, walker_gait(base)))
        .collect::<Result<Vec<_>>>()?;
    let opts = RecogniserOptions::default();
    let mut templates = run.base.clone();
    for p in &PERTURBATIONS {
        let walker = (p.apply)(base.clone());
        let walks = simulate_presets(&PRESETS, &walker)?;
        let mut score = |name: &str, walk: &'static str, seq: &Sequence, gait: usize| {
            let rec = run.model.recognise(seq, &opts)?;
            let labels = templates.recognise(seq)?;
            rows.push(row(name, walk, seq, &rec, &labels, gait)?);
            Ok::<(), crate::cli::error::CliError>(())
        };
        for w in &walks {
            score(p.name, w.name, &w.seq, walker_gait(&walker))?;
        }
        if changes_sampling(p, base) {
            let name = resampled(p, base).0;
            for w in &walks {
                let seq = resample(&w.traj.t, &w.seq, base.sample)?;
                score(
                    &name,
                    w.name,
                    &seq,
                    gait_samples(walker.period, base.sample),
                )?;
            }
        }
    }
    for (name, noise) in [(TEST, 0.0), (TEST_NOISE.0, TEST_NOISE.2)] {
        for t in &TEST_WALKS {
            let walker = WalkerOptions {
                noise,
                ..(t.walker)(base.clone())
            };
            let seq = walk_sequence(&srnpb_sim::simulate(&t.spec(), &walker)?)?;
            let rec = run.model.recognise(&seq, &opts)?;
            let labels = templates.recognise(&seq)?;
            rows.push(row(
                name,
                t.name,
                &seq,
                &rec,
                &labels,
                walker_gait(&walker),
            )?);
        }
    }
    Ok(rows)
}

/// The name of the test walks' rows as recorded.
const TEST: &str = "test";

/// `perturbation,walk,recog_frac,recog_decidable,base_decidable,rmse1,cv1`.
pub fn robustness_csv(rows: &[RobustnessRow]) -> Result<Csv> {
    let mut csv = Csv::new(&[
        "perturbation",
        "walk",
        "recog_frac",
        "recog_decidable",
        "base_decidable",
        "rmse1",
        "cv1",
    ])?;
    for r in rows {
        csv.row(&[
            r.perturbation.clone(),
            r.walk.to_string(),
            num(r.scores.recog_frac),
            num(r.scores.recog_decidable),
            num(r.scores.base_decidable),
            num(r.scores.rmse1),
            num(r.scores.cv1),
        ])?;
    }
    Ok(csv)
}

/// The labelled-right fractions as Markdown: a row per perturbation, a column per walk.
pub fn robustness_markdown(rows: &[RobustnessRow], base: &WalkerOptions) -> String {
    let mut s = format!(
        "Each preset walked again with one option of the experiment's walker (sway {} m, period \
         {} s, sample {} s, noise {} m, seed {}) changed; cells: decidable steps labelled with \
         the walk's family by the default model (in brackets: by the template baseline), trained \
         on the unchanged walks and on the trained walks walked with {}.\n\n\
         | perturbation | what changed | {} |\n|---|---|{}\n",
        base.sway,
        base.period,
        base.sample,
        base.noise,
        base.seed,
        VARIATIONS.map(|v| v.what).join(", "),
        PRESETS.join(" | "),
        "---|".repeat(PRESETS.len()),
    );
    let mut described = vec![(NONE.to_string(), "nothing".to_string())];
    for p in &PERTURBATIONS {
        described.push((p.name.to_string(), p.what.to_string()));
        if changes_sampling(p, base) {
            described.push(resampled(p, base));
        }
    }
    for (name, what) in described {
        let cells: Vec<String> = PRESETS.iter().map(|w| cell(rows, &name, w)).collect();
        let _ = writeln!(s, "| {name} | {what} | {} |", cells.join(" | "));
    }
    let _ = write!(
        s,
        "\nThe independent test walks (a family each, walked by no training recording), clean \
         and with {}:\n\n| walk | what | clean | noise |\n|---|---|---|---|\n",
        TEST_NOISE.1
    );
    for t in &TEST_WALKS {
        let cell = |name: &str| cell(rows, name, t.name);
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            t.name,
            t.what,
            cell(TEST),
            cell(TEST_NOISE.0)
        );
    }
    s
}

/// "network% (template%)" of one row, "-" where it has none.
fn cell(rows: &[RobustnessRow], perturbation: &str, walk: &str) -> String {
    let pct = |f: f64| {
        if f.is_finite() {
            format!("{:.0}%", 100.0 * f)
        } else {
            "-".to_string()
        }
    };
    rows.iter()
        .find(|r| r.perturbation == perturbation && r.walk == walk)
        .map_or("-".to_string(), |r| {
            format!(
                "{} ({})",
                pct(r.scores.recog_decidable),
                pct(r.scores.base_decidable)
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(o: &WalkerOptions) -> [f64; 6] {
        [
            o.seed as f64,
            o.sway,
            o.period,
            o.sample,
            o.physics_hz,
            o.noise,
        ]
    }

    #[test]
    fn every_perturbation_and_variation_is_one_valid_change() {
        let base = WalkerOptions {
            seed: 3,
            ..WalkerOptions::default()
        };
        for p in PERTURBATIONS.iter().chain(&VARIATIONS) {
            let o = (p.apply)(base.clone());
            o.validate().unwrap();
            let changed = fields(&o)
                .iter()
                .zip(fields(&base))
                .filter(|(a, b)| **a != *b)
                .count();
            assert_eq!(changed, 1, "{}", p.name);
        }
    }

    #[test]
    fn no_variation_is_tested() {
        let base = WalkerOptions::default();
        for v in &VARIATIONS {
            for p in &PERTURBATIONS {
                assert_ne!(
                    (v.apply)(base.clone()),
                    (p.apply)(base.clone()),
                    "{}",
                    v.name
                );
            }
        }
    }

    #[test]
    fn csv_and_markdown_rows() {
        let scores = |recog_frac| Online {
            rmse1: 0.001,
            cv1: 0.002,
            recog_frac,
            recog_decidable: recog_frac,
            base_decidable: 0.5,
        };
        let rows = [
            RobustnessRow {
                perturbation: NONE.to_string(),
                walk: "line",
                scores: scores(1.0),
            },
            RobustnessRow {
                perturbation: "sway".to_string(),
                walk: "line",
                scores: scores(0.06),
            },
            RobustnessRow {
                perturbation: "sway".to_string(),
                walk: "sine",
                scores: scores(f64::NAN),
            },
        ];
        let text = robustness_csv(&rows).unwrap().into_string().unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines[0],
            "perturbation,walk,recog_frac,recog_decidable,base_decidable,rmse1,cv1"
        );
        assert_eq!(lines[2], "sway,line,0.06,0.06,0.5,0.001,0.002");
        let md = robustness_markdown(&rows, &WalkerOptions::default());
        assert!(
            md.contains("| none | nothing | - | - | 100% (50%) | - | - | - |"),
            "{md}"
        );
        assert!(
            md.contains("| sway | sway 3 cm | - (50%) | - | 6% (50%) | - | - | - |"),
            "{md}"
        );
        assert!(md.contains("| perturbation | what changed | sine | circle |"));
        // The 40 ms perturbation gets a resampled row (here without scores: dashes).
        assert!(
            md.contains("| sample_resampled | sampling every 40 ms, resampled to 32 ms | - |"),
            "{md}"
        );
        assert!(!md.contains("sway_resampled"), "{md}");
    }
}
