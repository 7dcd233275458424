//! Per-step CSV traces: online recognition (PB, prediction, label) and generated trajectories.

use std::path::Path;

use srnpb_core::{Nearest, Output, Recognition, Sequence};

use crate::cli::error::{CliError, Result};
use crate::output::{Csv, num};

/// A recognition trace streamed row by row (`t,x,y,pred_x,pred_y,pb1..pbN,label,distance,
/// conf_<label>...`), as [`write_recognition`] writes a whole one.
pub struct RecognitionTrace<'a> {
    csv: Csv<Output>,
    labels: &'a [String],
    row: Vec<String>,
}

impl<'a> RecognitionTrace<'a> {
    /// Starts the trace at `path` (nothing replaces the target before [`Self::commit`]).
    pub fn create(path: &Path, n_pb: usize, labels: &'a [String]) -> Result<Self> {
        let mut header: Vec<String> = ["t", "x", "y", "pred_x", "pred_y"]
            .map(String::from)
            .to_vec();
        header.extend((1..=n_pb).map(|k| format!("pb{k}")));
        header.push("label".into());
        header.push("distance".into());
        header.extend(labels.iter().map(|l| format!("conf_{l}")));
        let row = Vec::with_capacity(header.len());
        Ok(RecognitionTrace {
            csv: Csv::create(path, &header)?,
            labels,
            row,
        })
    }

    /// One observation `obs` at time `t` (text), the prediction of the next, the PB after it
    /// and the nearest pattern.
    pub fn push(
        &mut self,
        t: String,
        obs: &[f64],
        pred: &[f64],
        pb: &[f64],
        near: &Nearest,
    ) -> Result<()> {
        let row = &mut self.row;
        row.clear();
        row.push(t);
        row.extend(obs.iter().take(2).map(|&v| num(v)));
        row.extend(pred.iter().take(2).map(|&v| num(v)));
        row.extend(pb.iter().map(|&v| num(v)));
        row.push(self.labels.get(near.label).cloned().unwrap_or_default());
        row.push(num(near.distance));
        row.extend(near.confidence.iter().map(|&v| num(v)));
        self.csv.row(row)
    }

    /// Finishes the file.
    pub fn commit(self) -> Result<()> {
        self.csv.commit()
    }
}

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
    let mut trace = RecognitionTrace::create(path, rec.n_pb, labels)?;
    let n_labels = labels.len();
    for t in 0..seq.len() {
        let near = Nearest {
            label: rec.labels[t],
            distance: rec.distance[t],
            confidence: rec.confidence[t * n_labels..(t + 1) * n_labels].to_vec(),
        };
        trace.push(
            times.map_or_else(|| t.to_string(), |times| num(times[t])),
            seq.row(t),
            rec.prediction.row(t),
            &rec.pb[t * rec.n_pb..(t + 1) * rec.n_pb],
            &near,
        )?;
    }
    trace.commit()
}

/// Refuses a result holding a NaN or infinity before anything is written: written as an empty
/// cell it would pass for data.
fn finite(path: &Path, what: &str, seq: &Sequence) -> Result<()> {
    match seq.as_slice().iter().position(|v| !v.is_finite()) {
        Some(i) => Err(CliError::InFile {
            path: path.to_path_buf(),
            message: format!(
                "not written: row {} of the {what} is not finite (the model's numbers overflow \
                 on this input; is the model file damaged, or the walk in another unit?)",
                i / seq.dim()
            ),
        }),
        None => Ok(()),
    }
}

/// Write a trajectory as `step,x,y` (readable back by `srnpb train` and `recognise`); a result
/// that is not finite is an error.
pub fn write_positions(path: &Path, seq: &Sequence) -> Result<()> {
    finite(path, "result", seq)?;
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

/// Write named trajectories one after another as `series,step,x,y`; a series that is not finite
/// is an error.
pub fn write_series(path: &Path, series: &[(&str, &Sequence)]) -> Result<()> {
    for (name, seq) in series {
        finite(path, name, seq)?;
    }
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
