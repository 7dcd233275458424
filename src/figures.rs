//! The experiment's figures, all drawn by the simulator crate's `plot::line_chart` (SVG).

use std::path::Path;

use srnpb_core::{Recognition, Sequence};
use srnpb_sim::plot::{Series, line_chart};

use crate::cli::data::points;
use crate::cli::error::Result;

/// Most points per curve: keeps SVGs small without visible change.
const MAX_POINTS: usize = 2000;

/// True walk (solid) and one-step predictions (dashed), top-down, like the paper's Fig. 2 and 4.
pub fn predictions(path: &Path, title: &str, seq: &Sequence, pred: &Sequence) -> Result<()> {
    let truth = points(seq);
    // Row t predicts t+1; the last prediction lies beyond the walk.
    let mut predicted = points(pred);
    predicted.truncate(truth.len().saturating_sub(1));
    let series = [
        Series {
            name: "true position",
            points: &truth,
            dashed: false,
        },
        Series {
            name: "one-step prediction",
            points: &predicted,
            dashed: true,
        },
    ];
    Ok(line_chart(path, title, "x (m)", "y (m)", &series, true)?)
}

/// True walk (solid) and closed-loop generation (dashed), top-down.
pub fn generation(path: &Path, title: &str, seq: &Sequence, generated: &Sequence) -> Result<()> {
    let (truth, gen_pts) = (points(seq), points(generated));
    let series = [
        Series {
            name: "trained walk",
            points: &truth,
            dashed: false,
        },
        Series {
            name: "generated from its PB",
            points: &gen_pts,
            dashed: true,
        },
    ];
    Ok(line_chart(path, title, "x (m)", "y (m)", &series, true)?)
}

/// PB outputs over the steps of a stream of walks (the paper's Fig. 3), with dashed markers where
/// a new walk starts; `rows` limits the plot to the first walks.
pub fn pb_trace(
    path: &Path,
    title: &str,
    rec: &Recognition,
    rows: usize,
    starts: &[(usize, &str)],
) -> Result<()> {
    let n_pb = rec.n_pb;
    let rows = rows.min(rec.pb.len() / n_pb.max(1));
    let curves: Vec<Vec<[f64; 2]>> = (0..n_pb)
        .map(|k| {
            (0..rows)
                .map(|t| [t as f64, rec.pb[t * n_pb + k]])
                .collect()
        })
        .collect();
    let (lo, hi) = rec.pb[..rows * n_pb]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let markers: Vec<Vec<[f64; 2]>> = starts
        .iter()
        .filter(|(t, _)| *t > 0 && *t < rows)
        .map(|&(t, _)| vec![[t as f64, lo], [t as f64, hi]])
        .collect();
    let names: Vec<String> = (1..=n_pb).map(|k| format!("PB unit {k}")).collect();
    let mut series: Vec<Series> = curves
        .iter()
        .zip(&names)
        .map(|(c, n)| Series {
            name: n,
            points: c,
            dashed: false,
        })
        .collect();
    let walk_names: Vec<String> = starts
        .iter()
        .filter(|(t, _)| *t > 0 && *t < rows)
        .map(|(_, w)| format!("{w} starts"))
        .collect();
    series.extend(markers.iter().zip(&walk_names).map(|(m, n)| Series {
        name: n,
        points: m,
        dashed: true,
    }));
    Ok(line_chart(
        path,
        title,
        "step",
        "PB output",
        &series,
        false,
    )?)
}

/// Training loss per epoch (log10) of several runs.
pub fn learning_curves(path: &Path, title: &str, runs: &[(&str, &[f64])]) -> Result<()> {
    let curves: Vec<Vec<[f64; 2]>> = runs
        .iter()
        .map(|(_, loss)| {
            let stride = loss.len().div_ceil(MAX_POINTS).max(1);
            loss.iter()
                .enumerate()
                .filter(|(e, _)| e % stride == 0 || *e + 1 == loss.len())
                .filter(|(_, l)| l.is_finite() && **l > 0.0)
                .map(|(e, l)| [(e + 1) as f64, l.log10()])
                .collect()
        })
        .collect();
    let series: Vec<Series> = runs
        .iter()
        .zip(&curves)
        .map(|((name, _), c)| Series {
            name,
            points: c,
            dashed: false,
        })
        .collect();
    Ok(line_chart(
        path,
        title,
        "epoch",
        "log10 training loss",
        &series,
        false,
    )?)
}

/// Several walks top-down in one chart.
pub fn walks(path: &Path, title: &str, walks: &[(&str, &Sequence)]) -> Result<()> {
    let curves: Vec<Vec<[f64; 2]>> = walks.iter().map(|(_, s)| points(s)).collect();
    let series: Vec<Series> = walks
        .iter()
        .zip(&curves)
        .map(|((name, _), c)| Series {
            name,
            points: c,
            dashed: name.ends_with('2'),
        })
        .collect();
    Ok(line_chart(path, title, "x (m)", "y (m)", &series, true)?)
}
