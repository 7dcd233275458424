//! The learning curves of the SRNPB and the RNNPB.

use std::path::Path;

use super::Run;
use crate::cli::error::Result;
use crate::figures;
use crate::output::{Csv, num};

/// Learning curves of SRNPB and RNNPB: CSV, figure and a Markdown paragraph.
pub(super) fn learning_report(srn: &Run, rnn: &Run, out: &Path) -> Result<String> {
    let (a, b) = (
        &srn.model.meta().loss_history,
        &rnn.model.meta().loss_history,
    );
    let mut csv = Csv::new(&["epoch", "srnpb", "rnnpb"])?;
    for e in 0..a.len().max(b.len()) {
        let get = |h: &Vec<f64>| h.get(e).copied().map(num).unwrap_or_default();
        csv.row(&[(e + 1).to_string(), get(a), get(b)])?;
    }
    csv.write(&out.join("learning.csv"))?;
    figures::learning_curves(
        &out.join("figures/learning_curves.svg"),
        "Training loss, paper configuration: SRNPB vs RNNPB",
        &[("SRNPB", a), ("RNNPB", b)],
    )?;
    // Plain SGD's loss jitters from epoch to epoch; a single last epoch would decide by noise.
    let tail = (a.len().min(b.len()) / 20).max(1);
    let last = |h: &[f64]| {
        let t = &h[h.len().saturating_sub(tail)..];
        if t.is_empty() {
            f64::NAN
        } else {
            t.iter().sum::<f64>() / t.len() as f64
        }
    };
    let (la, lb) = (last(a), last(b));
    let reach = |h: &[f64], target: f64| h.iter().position(|&l| l <= target).map(|e| e + 1);
    let (winner, loser, wl, target, wh) = if la <= lb {
        ("SRNPB", "RNNPB", la, lb, a)
    } else {
        ("RNNPB", "SRNPB", lb, la, b)
    };
    let when = reach(wh, target).map_or("never".to_string(), |e| format!("at epoch {e}"));
    Ok(format!(
        "## Learning effort (learning.csv, figures/learning_curves.svg)\n\n\
         Same walks, same {} epochs: final training loss (mean of the last {tail} epochs) SRNPB {la:.4e}, RNNPB {lb:.4e} \
         (mean squared one-step error, scaled units). {winner} ends {:.2}x lower and first reached {loser}'s final loss {when}.\n",
        a.len(),
        target / wl,
    ))
}
