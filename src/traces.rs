//! Per-step CSV traces: online recognition (PB, prediction, label) and generated trajectories.

use std::path::Path;

use srnpb_core::{Recognition, Sequence};

use crate::cli::error::Result;
use crate::output::{Csv, num};

/// Write the recognition of `seq` step by step:
/// `t,x,y,pred_x,pred_y,pb1..pbN,label,distance,conf_<label>...`; row t predicts row t+1, `t` is
/// the time (s) of the row when `times` are given, else the step index.
pub fn write_recognition(
    path: &Path,
    seq: &Sequence,
    times: Option<&[f64]>,
    rec: &Recognition,
    labels: &[String],
) -> Result<()> {
    let mut header: Vec<String> = ["t", "x", "y", "pred_x", "pred_y"]
        .map(String::from)
        .to_vec();
    header.extend((1..=rec.n_pb).map(|k| format!("pb{k}")));
    header.push("label".into());
    header.push("distance".into());
    header.extend(labels.iter().map(|l| format!("conf_{l}")));
    let mut csv = Csv::create(path, &header)?;
    let n_labels = labels.len();
    let mut row = Vec::with_capacity(header.len());
    for t in 0..seq.len() {
        row.clear();
        row.push(times.map_or_else(|| t.to_string(), |times| num(times[t])));
        row.extend(seq.row(t).iter().take(2).map(|&v| num(v)));
        row.extend(rec.prediction.row(t).iter().take(2).map(|&v| num(v)));
        row.extend(
            rec.pb[t * rec.n_pb..(t + 1) * rec.n_pb]
                .iter()
                .map(|&v| num(v)),
        );
        row.push(labels.get(rec.labels[t]).cloned().unwrap_or_default());
        row.push(num(rec.distance[t]));
        row.extend(
            rec.confidence[t * n_labels..(t + 1) * n_labels]
                .iter()
                .map(|&v| num(v)),
        );
        csv.row(&row)?;
    }
    csv.commit()
}

/// Write a trajectory as `step,x,y` (readable back by `srnpb train` and `recognise`).
pub fn write_positions(path: &Path, seq: &Sequence) -> Result<()> {
    let mut csv = Csv::create(path, &["step", "x", "y"])?;
    for t in 0..seq.len() {
        let r = seq.row(t);
        csv.row(&[
            t.to_string(),
            num(r[0]),
            num(r.get(1).copied().unwrap_or(0.0)),
        ])?;
    }
    csv.commit()
}

/// Write named trajectories one after another as `series,step,x,y`.
pub fn write_series(path: &Path, series: &[(&str, &Sequence)]) -> Result<()> {
    let mut csv = Csv::new(&["series", "step", "x", "y"])?;
    for (name, seq) in series {
        for t in 0..seq.len() {
            let r = seq.row(t);
            csv.row(&[
                name.to_string(),
                t.to_string(),
                num(r[0]),
                num(r.get(1).copied().unwrap_or(0.0)),
            ])?;
        }
    }
    csv.write(path)
}
