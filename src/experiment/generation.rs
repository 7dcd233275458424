//! Closed-loop generation from each trained PB.

use std::fmt::Write as _;
use std::path::Path;

use srnpb_core::{PbChoice, Sequence, pooled};

use super::{Run, TRAINED, Walk, walk};
use crate::cli::error::{CliError, Result};
use crate::figures;
use crate::output::{Csv, num};
use crate::traces::write_positions;
use srnpb::imitate::course_length;

/// Generate every trained walk from its PB for each run: CSV, figures and a Markdown table.
/// Generate every trained walk with each run: `generation.csv`, a Markdown table, and the
/// scores by (config, walk).
pub(super) fn generation_report(
    runs: &[&Run],
    walks: &[Walk],
    out: &Path,
) -> Result<(String, Vec<GeneratedRow>)> {
    let mut csv = Csv::new(&[
        "walk",
        "config",
        "primer",
        "steps",
        "rmse",
        "path_dist",
        "end_error",
        "length_ratio",
    ])?;
    let mut md = String::from(
        "| walk | config | primer rows | steps generated | RMSE (mm) | mean distance to the walked path (mm) | end point error (mm) | length generated / walked |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut scores = Vec::new();
    for run in runs {
        for w in TRAINED {
            let g = generate(run, walk(walks, w), out)?;
            csv.row(&[
                w.into(),
                run.name.into(),
                g.primer.to_string(),
                g.steps.to_string(),
                num(g.rmse),
                num(g.path_dist),
                num(g.end_error),
                num(g.length_ratio),
            ])?;
            let mm = |v: f64| format!("{:.1}", 1000.0 * v);
            let _ = writeln!(
                md,
                "| {w} | {} | {} | {} | {} | {} | {} | {:.2} |",
                run.name,
                g.primer,
                g.steps,
                mm(g.rmse),
                mm(g.path_dist),
                mm(g.end_error),
                g.length_ratio
            );
            scores.push((run.name, w, g));
        }
    }
    csv.write(&out.join("generation.csv"))?;
    Ok((md, scores))
}

/// One generation of a trained walk: (config, walk, score).
pub(super) type GeneratedRow = (&'static str, &'static str, Generated);

/// How closely closed-loop generation from a trained PB follows the walk.
pub(super) struct Generated {
    /// Rows of the walk given as primer.
    pub(super) primer: usize,
    /// Rows generated after it.
    pub(super) steps: usize,
    /// Time-aligned RMSE against the walk (m, pooled).
    pub(super) rmse: f64,
    /// Mean distance from each generated point to the nearest walked point (m): the shape,
    /// whatever the speed.
    pub(super) path_dist: f64,
    /// Distance between the two end points (m).
    pub(super) end_error: f64,
    /// Course length of the generated path over that of the walk it replaces, both over
    /// gait-cycle chords as imitation measures them (a course without the torso's sway is not
    /// shorter): a generation that stalls stays close to the path yet covers little of it.
    pub(super) length_ratio: f64,
}

pub(super) fn generate(run: &Run, w: &Walk, out: &Path) -> Result<Generated> {
    let d = w.seq.dim();
    if w.seq.len() < 2 {
        return Err(CliError::Usage(format!(
            "walk {} is too short to generate",
            w.name
        )));
    }
    // The walk's first rows warm the context up, as a robot would see a movement begin: as many
    // as the recogniser's window, so the context sees what recognition would see.
    let primed = run.model.primer_rows(w.seq.len());
    let primer = Sequence::new(d, w.seq.as_slice()[..primed * d].to_vec())?;
    let steps = w.seq.len() - primed;
    let g = run
        .model
        .generate(&PbChoice::Label(w.name.to_string()), steps, &primer)?;
    write_positions(
        &out.join("traces")
            .join(run.name)
            .join(format!("generated_{}.csv", w.name)),
        &g,
    )?;
    let title = format!(
        "{}: {} generated in closed loop from its PB",
        run.title, w.name
    );
    figures::generation(
        &out.join("figures")
            .join(run.name)
            .join(format!("generation_{}.svg", w.name)),
        &title,
        &w.seq,
        &g,
    )?;
    let actual = Sequence::new(d, w.seq.as_slice()[primed * d..].to_vec())?;
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let path_dist = (0..g.len())
        .map(|t| {
            (0..w.seq.len())
                .map(|u| dist(g.row(t), w.seq.row(u)))
                .fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / g.len().max(1) as f64;
    let rows = |s: &[f64]| -> Vec<[f64; 2]> { s.chunks_exact(d).map(|r| [r[0], r[1]]).collect() };
    let mut from_primer = primer.row(primed - 1).to_vec();
    from_primer.extend_from_slice(g.as_slice());
    let length_ratio = course_length(&rows(&from_primer))
        / course_length(&rows(&w.seq.as_slice()[(primed - 1) * d..]));
    Ok(Generated {
        primer: primed,
        length_ratio,
        steps,
        rmse: pooled(&srnpb_core::rmse(&actual, &g)?),
        path_dist,
        end_error: dist(g.row(g.len() - 1), w.seq.row(w.seq.len() - 1)),
    })
}
