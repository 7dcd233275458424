//! The experiment's figures, all drawn by the simulator crate's `plot::line_chart` (SVG).

use std::path::Path;

use srnpb_core::Sequence;
use srnpb_sim::plot::{Series, line_chart};

use crate::cli::data::points;
use crate::cli::error::{Result, usage};

/// Most points per curve: keeps SVGs small without visible change.
const MAX_POINTS: usize = 2000;

/// A named curve that owns its points; `line_chart` borrows them as `Series`.
struct Curve {
    name: String,
    points: Vec<[f64; 2]>,
    dashed: bool,
}

impl Curve {
    fn new(name: impl Into<String>, points: Vec<[f64; 2]>, dashed: bool) -> Curve {
        Curve {
            name: name.into(),
            points,
            dashed,
        }
    }
}

/// Draw `curves` with the shared chart style.
fn chart(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    curves: &[Curve],
    equal: bool,
) -> Result<()> {
    let series: Vec<Series> = curves
        .iter()
        .map(|c| Series {
            name: &c.name,
            points: &c.points,
            dashed: c.dashed,
        })
        .collect();
    Ok(line_chart(path, title, axes.0, axes.1, &series, equal)?)
}

const GROUND: (&str, &str) = ("x (m)", "y (m)");

/// True walk (solid) and one-step predictions (dashed), top-down, like the paper's Fig. 2 and 4.
pub fn predictions(path: &Path, title: &str, seq: &Sequence, pred: &Sequence) -> Result<()> {
    let truth = points(seq);
    // Row t predicts t+1; the last prediction lies beyond the walk.
    let mut predicted = points(pred);
    predicted.truncate(truth.len().saturating_sub(1));
    let curves = [
        Curve::new("true position", truth, false),
        Curve::new("one-step prediction", predicted, true),
    ];
    chart(path, title, GROUND, &curves, true)
}

/// True walk (solid) and closed-loop generation (dashed), top-down.
pub fn generation(path: &Path, title: &str, seq: &Sequence, generated: &Sequence) -> Result<()> {
    let curves = [
        Curve::new("trained walk", points(seq), false),
        Curve::new("generated from its PB", points(generated), true),
    ];
    chart(path, title, GROUND, &curves, true)
}

/// Imitation, top-down in A's frame: A's walk (solid), B's plan (dashed) at B's own start pose,
/// and B's walk (solid).
pub fn imitation(
    path: &Path,
    title: &str,
    observed: &Sequence,
    plan: &Sequence,
    walked: &Sequence,
) -> Result<()> {
    let curves = [
        Curve::new("walker A (observed)", points(observed), false),
        Curve::new(
            "B's plan, generated from the recognised PB",
            points(plan),
            true,
        ),
        Curve::new("walker B (walked)", points(walked), false),
    ];
    chart(path, title, GROUND, &curves, true)
}

/// PB outputs (`n_pb` per row of `pb`) over the steps of a stream of walks (the paper's Fig. 3),
/// with dashed markers where a new walk starts; `rows` limits the plot to the first walks.
pub fn pb_trace(
    path: &Path,
    title: &str,
    n_pb: usize,
    pb: &[f64],
    rows: usize,
    starts: &[(usize, &str)],
) -> Result<()> {
    let n_pb = n_pb.max(1);
    let rows = rows.min(pb.len() / n_pb);
    let pb = &pb[..rows * n_pb];
    let (lo, hi) = pb
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let mut curves: Vec<Curve> = (0..n_pb)
        .map(|k| {
            let trace = (0..rows).map(|t| [t as f64, pb[t * n_pb + k]]).collect();
            Curve::new(format!("PB unit {}", k + 1), trace, false)
        })
        .collect();
    curves.extend(
        starts
            .iter()
            .filter(|(t, _)| *t > 0 && *t < rows)
            .map(|&(t, walk)| {
                Curve::new(
                    format!("{walk} starts"),
                    vec![[t as f64, lo], [t as f64, hi]],
                    true,
                )
            }),
    );
    chart(path, title, ("step", "PB output"), &curves, false)
}

/// Training loss per epoch (log10) of several runs.
pub fn learning_curves(path: &Path, title: &str, runs: &[(&str, &[f64])]) -> Result<()> {
    let curves: Vec<Curve> = runs
        .iter()
        .map(|&(name, loss)| {
            let stride = loss.len().div_ceil(MAX_POINTS).max(1);
            let pts = loss
                .iter()
                .enumerate()
                .filter(|(e, l)| {
                    (e % stride == 0 || e + 1 == loss.len()) && l.is_finite() && **l > 0.0
                })
                .map(|(e, l)| [(e + 1) as f64, l.log10()])
                .collect();
            Curve::new(name, pts, false)
        })
        .collect();
    chart(
        path,
        title,
        ("epoch", "log10 training loss"),
        &curves,
        false,
    )
}

/// A forecast close up: the observed rows before `observed`, what followed, the network's
/// closed-loop forecast and constant-velocity extrapolation, each forecast starting from the last
/// observed position.
pub fn forecast(
    path: &Path,
    title: &str,
    seq: &Sequence,
    observed: usize,
    network: &Sequence,
    extrapolated: &Sequence,
) -> Result<()> {
    let all = points(seq);
    if all.is_empty() {
        return Err(usage("no rows to draw a forecast from"));
    }
    let observed = observed.clamp(1, all.len());
    let horizon = network.len();
    let from = observed.saturating_sub(2 * horizon);
    let last = all[observed - 1];
    let ahead = |s: &Sequence| std::iter::once(last).chain(points(s)).collect::<Vec<_>>();
    let curves = [
        Curve::new("observed", all[from..observed].to_vec(), false),
        Curve::new(
            "what followed",
            all[observed - 1..(observed + horizon).min(all.len())].to_vec(),
            false,
        ),
        Curve::new("network forecast", ahead(network), true),
        Curve::new("constant velocity", ahead(extrapolated), true),
    ];
    chart(path, title, GROUND, &curves, true)
}

/// Several walks top-down in one chart; the untrained variants (`...2`) dashed.
pub fn walks(path: &Path, title: &str, walks: &[(&str, &Sequence)]) -> Result<()> {
    let curves: Vec<Curve> = walks
        .iter()
        .map(|&(name, seq)| Curve::new(name, points(seq), name.ends_with('2')))
        .collect();
    chart(path, title, GROUND, &curves, true)
}
