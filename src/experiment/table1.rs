//! Table 1: online recognition of every walk, its traces and figures, by the paper's numbers.

use std::path::Path;

use srnpb_core::paper::PAPER_TABLE1;
use srnpb_core::{FORECAST, RecogniserOptions, Recognition, Sequence, extrapolate, one_step_rmse};

use super::tables::Table1Row;
use super::{Run, TRAINED, Walk, walk_index};
use crate::cli::error::Result;
use crate::figures;
use crate::traces::write_recognition;

/// Online recognition of every walk alone; traces and prediction figures.
pub(super) fn recognise_all(run: &Run, walks: &[Walk], out: &Path) -> Result<Vec<Recognition>> {
    let opts = RecogniserOptions::default();
    let labels = run.model.labels();
    let mut recs = Vec::with_capacity(walks.len());
    for w in walks {
        let rec = run.model.recognise(&w.seq, &opts)?;
        write_recognition(
            &out.join("traces")
                .join(run.name)
                .join(format!("{}.csv", w.name)),
            &w.seq,
            None,
            &rec,
            labels,
        )?;
        let fig = if TRAINED.contains(&w.name) {
            "fig2"
        } else {
            "fig4"
        };
        let title = format!("{}: one-step prediction of {}", run.title, w.name);
        let path = out
            .join("figures")
            .join(run.name)
            .join(format!("{fig}_{}.svg", w.name));
        figures::predictions(&path, &title, &w.seq, &rec.prediction)?;
        forecast_figure(run, w, out)?;
        recs.push(rec);
    }
    Ok(recs)
}

/// One forecast from the middle of the walk, drawn close up beside constant velocity.
pub(super) fn forecast_figure(run: &Run, w: &Walk, out: &Path) -> Result<()> {
    let (d, observed) = (w.seq.dim(), w.seq.len() / 2);
    let prefix = Sequence::new(d, w.seq.as_slice()[..observed * d].to_vec())?;
    let opts = RecogniserOptions::default();
    let network = run.model.forecast(&prefix, FORECAST.horizon, &opts)?;
    let extrapolated = extrapolate(&w.seq, observed, FORECAST.horizon)?;
    let title = format!(
        "{}: {} steps ahead of {} after {observed} observed",
        run.title, FORECAST.horizon, w.name
    );
    let path = out
        .join("figures")
        .join(run.name)
        .join(format!("forecast_{}.svg", w.name));
    figures::forecast(&path, &title, &w.seq, observed, &network, &extrapolated)
}

pub(super) fn end_label(run: &Run, rec: &Recognition) -> String {
    rec.labels
        .last()
        .and_then(|&i| run.model.labels().get(i))
        .cloned()
        .unwrap_or_default()
}

/// Table 1 rows in the paper's column order.
pub(super) fn table1_rows(run: &Run, walks: &[Walk]) -> Result<Vec<Table1Row>> {
    PAPER_TABLE1
        .iter()
        .map(|p| {
            let i = walk_index(walks, p.walk);
            let rec = &run.recs[i];
            let rmse = one_step_rmse(&walks[i].seq, &rec.prediction)?;
            Ok(Table1Row {
                walk: p.walk.to_string(),
                rmse: [rmse[0], rmse[1]],
                label: end_label(run, rec),
            })
        })
        .collect()
}
