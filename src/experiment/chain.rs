//! The walks one after another: how soon the label switches.

use std::path::Path;

use srnpb_core::RecogniserOptions;

use super::measures::Chain;
use super::{CHAIN, Run};
use crate::cli::error::Result;
use crate::figures;
use crate::traces::write_recognition;

/// Recognise the chained stream; Fig. 3, the chain trace, and the label at the end of each of
/// Fig. 3's walks.
pub(super) fn chain_report(
    run: &Run,
    chain: &Chain,
    out: &Path,
) -> Result<Vec<(&'static str, String)>> {
    let rec = run
        .model
        .recognise(&chain.seq, &RecogniserOptions::default())?;
    let labels = run.model.labels();
    write_recognition(
        &out.join("traces").join(run.name).join("chain.csv"),
        &chain.seq,
        None,
        &rec,
        labels,
    )?;
    let starts: Vec<(usize, &str)> = chain.starts.iter().copied().zip(CHAIN).collect();
    let fig3_rows = chain.segment(2).end;
    let title = format!(
        "{}: PB outputs, circle, line, sine fed one after another",
        run.title
    );
    figures::pb_trace(
        &out.join("figures").join(run.name).join("fig3_pb.svg"),
        &title,
        rec.n_pb,
        &rec.pb,
        fig3_rows,
        &starts,
    )?;
    let title = format!("{}: PB outputs over the whole chain", run.title);
    figures::pb_trace(
        &out.join("figures").join(run.name).join("chain_pb.svg"),
        &title,
        rec.n_pb,
        &rec.pb,
        chain.seq.len(),
        &starts,
    )?;
    Ok((0..3)
        .map(|i| {
            let end = chain.segment(i).end - 1;
            let label = labels.get(rec.labels[end]).cloned().unwrap_or_default();
            (CHAIN[i], label)
        })
        .collect())
}
