//! Imitation in the experiment: walker B watches each of the six walks, recognises it and walks
//! it itself from its own start pose, with another seed and sway than walker A.

use std::fmt::Write as _;
use std::path::Path;

use srnpb::imitate::{ImitationOptions, enact, imitate};
use srnpb_core::PbChoice;
use srnpb_core::paper::family;
use srnpb_sim::{PRESETS, WalkerOptions};

use super::{Run, Walk, walk};
use crate::cli::error::Result;
use crate::figures;
use crate::output::{Csv, num};

/// Walker B: A's options with another seed, a little recording noise (so the seed matters:
/// B's start pose and record differ from A's) and a smaller sway.
fn walker_b(a: &WalkerOptions) -> ImitationOptions {
    ImitationOptions {
        walker: WalkerOptions {
            seed: a.seed.wrapping_add(1),
            sway: 0.6 * a.sway,
            noise: 0.001,
            ..a.clone()
        },
        ..ImitationOptions::default()
    }
}

/// What `recognised` says when the generated plan turns tighter than walker B can: the plan is
/// the result (its doubling back is the generator's), not a reason to stop the experiment.
const UNWALKABLE: &str = "unwalkable plan";

/// The imitation, or None when walker B cannot walk the plan it generated.
fn walkable<T>(r: srnpb::imitate::Result<T>) -> Result<Option<T>> {
    match r {
        Ok(v) => Ok(Some(v)),
        Err(srnpb::imitate::Error::Sim(srnpb_sim::Error::InvalidPath(_))) => Ok(None),
        Err(e) => Err(e.into()),
    }
}

/// One walk imitated by one run, for the checklist (metres; NaN where B could not walk it).
pub(super) struct Imitated {
    pub walk: &'static str,
    pub config: &'static str,
    pub mean_dist: f64,
    /// The same with the trained family's own PB.
    pub family_mean_dist: f64,
}

/// Imitate every walk with each run: `imitation.csv` rows, figures, a Markdown table, and the
/// scores.
pub(super) fn imitation_report(
    runs: &[&Run],
    walks: &[Walk],
    walker: &WalkerOptions,
    out: &Path,
) -> Result<(Csv, String, Vec<Imitated>)> {
    let mut csv = Csv::new(&[
        "walk",
        "config",
        "recognised",
        "mean_dist",
        "end_error",
        "length_ratio",
        "family_mean_dist",
    ])?;
    let mut md = String::from(
        "| walk | config | recognised | mean distance (mm) | end point error (mm) | length B / A | mean distance with the family's PB (mm) |\n|---|---|---|---|---|---|---|\n",
    );
    let opts = walker_b(walker);
    let mut scores = Vec::new();
    for run in runs {
        for name in PRESETS {
            let w = walk(walks, name);
            let own = PbChoice::Label(family(name).to_string());
            let fam = walkable(enact(&run.model, &w.seq, &own, &opts))?
                .map_or(f64::NAN, |a| a.score.mean_dist);
            let imitated = walkable(imitate(&run.model, &w.seq, &opts))?;
            scores.push(Imitated {
                walk: name,
                config: run.name,
                mean_dist: imitated
                    .as_ref()
                    .map_or(f64::NAN, |d| d.act.score.mean_dist),
                family_mean_dist: fam,
            });
            let Some(done) = imitated else {
                csv.row(&[
                    name.to_string(),
                    run.name.to_string(),
                    UNWALKABLE.to_string(),
                    num(f64::NAN),
                    num(f64::NAN),
                    num(f64::NAN),
                    num(fam),
                ])?;
                let _ = writeln!(
                    md,
                    "| {name} | {} | {UNWALKABLE} | - | - | - | {:.1} |",
                    run.name,
                    1000.0 * fam
                );
                continue;
            };
            let s = done.act.score;
            csv.row(&[
                name.to_string(),
                run.name.to_string(),
                done.label.clone(),
                num(s.mean_dist),
                num(s.end_error),
                num(s.length_ratio),
                num(fam),
            ])?;
            let mm = |v: f64| format!("{:.1}", 1000.0 * v);
            let _ = writeln!(
                md,
                "| {name} | {} | {} | {} | {} | {:.2} | {} |",
                run.name,
                done.label,
                mm(s.mean_dist),
                mm(s.end_error),
                s.length_ratio,
                mm(fam)
            );
            let title = format!(
                "{}: walker B imitates {name} (recognised {})",
                run.title, done.label
            );
            figures::imitation(
                &out.join("figures")
                    .join(run.name)
                    .join(format!("imitation_{name}.svg")),
                &title,
                &w.seq,
                &done.act.plan,
                &done.act.walked,
            )?;
        }
    }
    Ok((csv, md, scores))
}
