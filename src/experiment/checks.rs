//! The quality bars the experiment's results are checked against.

use std::fmt::Write as _;

use srnpb_core::paper::family;

use super::TRAINED;
use super::continuous::Switches;
use super::generation::GeneratedRow;
use super::imitation::Imitated;
use super::robustness::RobustnessRow;
use super::tables::{SkillRow, Table1Row};

/// The robustness rows held to 90 % right (the 40 ms walks as `srnpb recognise` sees them);
/// every row is held to the template baseline.
pub(super) const BAR_ROWS: [&str; 7] = [
    "none",
    "noise",
    "noise1",
    "noise2",
    "sway",
    "period",
    "sample_resampled",
];

/// `a >= b`, false when either is NaN (a share with no step to score fails its bar).
pub(super) fn at_least(a: f64, b: f64) -> bool {
    a >= b
}

/// What the checklist checks.
pub(super) struct Measured<'a> {
    pub(super) table1: &'a [Table1Row],
    pub(super) skill: &'a [SkillRow],
    pub(super) robustness: &'a [RobustnessRow],
    /// The default run's switches on the continuous chain.
    pub(super) switches: &'a Switches,
    pub(super) fig3: &'a [(&'a str, String)],
    pub(super) generated: &'a [GeneratedRow],
    pub(super) imitated: &'a [Imitated],
}

/// The issues' quality bars, item by item.
pub(super) fn quality_checks(m: &Measured) -> String {
    let Measured {
        table1,
        skill,
        robustness,
        switches,
        fig3,
        generated,
        imitated,
    } = *m;
    let mut s = String::new();
    let mut check = |ok: bool, what: String| {
        let _ = writeln!(s, "- [{}] {what}", if ok { "x" } else { " " });
    };
    for r in table1.iter().filter(|r| TRAINED.contains(&r.walk.as_str())) {
        check(
            r.meets_paper(),
            format!(
                "paper configuration, {}: RMSE at or below the paper's for x and y",
                r.walk
            ),
        );
    }
    for (walk, label) in fig3 {
        check(
            label == walk,
            format!("paper configuration, Fig. 3: {walk} labelled {walk} at its end (got {label})"),
        );
    }
    for r in skill.iter().filter(|r| r.config == "default") {
        let trained = TRAINED.contains(&r.walk.as_str());
        check(
            r.rmse1 < r.cv1,
            format!("default, {}: one-step RMSE below constant velocity", r.walk),
        );
        if family(&r.walk) == "line" {
            check(
                r.rmse30 <= 1.05 * r.cv30,
                format!(
                    "default, {}: 30-step forecast within 5% of constant velocity",
                    r.walk
                ),
            );
        } else {
            check(
                r.rmse30 < r.cv30,
                format!(
                    "default, {}: 30-step forecast below constant velocity",
                    r.walk
                ),
            );
        }
        let need = if trained { 0.95 } else { 0.90 };
        check(
            r.recog_decidable >= need,
            format!(
                "default, {}: labelled {} in >= {:.0}% of the decidable steps ({:.0}%; all steps after the first window: {:.0}%)",
                r.walk,
                family(&r.walk),
                100.0 * need,
                100.0 * r.recog_decidable,
                100.0 * r.recog_frac,
            ),
        );
    }
    for sw in switches {
        check(
            sw.steps.is_some_and(|v| v <= 30),
            format!(
                "default, continuous chain, {}: label switched within 30 steps ({}, from the {})",
                sw.walk,
                sw.steps.map_or("never".into(), |v| v.to_string()),
                if family(&sw.walk) == "line" {
                    "junction"
                } else {
                    "first decidable step"
                }
            ),
        );
    }
    let mut names: Vec<&str> = Vec::new();
    for r in robustness {
        if !names.contains(&r.perturbation.as_str()) {
            names.push(&r.perturbation);
        }
    }
    // The walks that miss a check, for its line.
    let not = |miss: &[String]| {
        if miss.is_empty() {
            String::new()
        } else {
            format!(" (not: {})", miss.join(", "))
        }
    };
    for row in BAR_ROWS.iter().filter(|r| !names.contains(r)) {
        check(false, format!("default, robustness `{row}`: walks scored"));
    }
    for row in names {
        let rows: Vec<&RobustnessRow> = robustness
            .iter()
            .filter(|r| r.perturbation == row)
            .collect();
        if BAR_ROWS.contains(&row) {
            let low: Vec<String> = rows
                .iter()
                .filter(|r| !at_least(r.scores.recog_decidable, 0.90))
                .map(|r| format!("{} {:.0}%", r.walk, 100.0 * r.scores.recog_decidable))
                .collect();
            check(
                low.is_empty(),
                format!(
                    "default, robustness `{row}`: every walk labelled right in >= 90% of its decidable steps{}",
                    not(&low)
                ),
            );
        }
        let behind: Vec<String> = rows
            .iter()
            .filter(|r| !at_least(r.scores.recog_decidable, r.scores.base_decidable))
            .map(|r| {
                format!(
                    "{} {:.1}% < {:.1}%",
                    r.walk,
                    100.0 * r.scores.recog_decidable,
                    100.0 * r.scores.base_decidable
                )
            })
            .collect();
        check(
            behind.is_empty(),
            format!(
                "default, robustness `{row}`: the network at or above the template baseline on every walk{}",
                not(&behind)
            ),
        );
    }
    for (_, walk, g) in generated.iter().filter(|(c, _, _)| *c == "default") {
        check(
            g.path_dist <= 0.03 && g.end_error <= 0.10 && (0.9..=1.1).contains(&g.length_ratio),
            format!(
                "default, generation of {walk}: within 3 cm of the walk, ending within 10 cm, \
                 0.9-1.1 times as long ({:.1} mm, {:.1} mm, {:.2})",
                1000.0 * g.path_dist,
                1000.0 * g.end_error,
                g.length_ratio
            ),
        );
    }
    for i in imitated.iter().filter(|i| i.config == "default") {
        let mm = |v: f64| 1000.0 * v;
        if TRAINED.contains(&i.walk) {
            check(
                i.mean_dist <= 0.05,
                format!(
                    "default, imitation of {}: walker B within 5 cm of A's walk ({:.1} mm)",
                    i.walk,
                    mm(i.mean_dist)
                ),
            );
        } else {
            check(
                i.mean_dist < i.family_mean_dist,
                format!(
                    "default, imitation of {}: closer than with its family's PB ({:.1} mm against {:.1} mm)",
                    i.walk,
                    mm(i.mean_dist),
                    mm(i.family_mean_dist)
                ),
            );
        }
    }
    s
}
