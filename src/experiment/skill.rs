//! Skill against the trivial baselines: one-step, forecasts, recognition and switches.

use srnpb_core::{FORECAST, RecogniserOptions, copy_last, one_step_rmse, pooled};

use super::continuous::Switches;
use super::measures::online;
use super::tables::SkillRow;
use super::{Run, Walk};
use crate::cli::error::Result;

/// The skill table rows of one configuration.
pub(super) fn skill_rows(
    run: &Run,
    walks: &[Walk],
    switches: &Switches,
    gait: usize,
    line_from: usize,
) -> Result<Vec<SkillRow>> {
    let opts = RecogniserOptions::default();
    let mut rows = Vec::with_capacity(walks.len());
    for ((w, rec), base) in walks.iter().zip(&run.recs).zip(&run.base_labels) {
        // The walk repeated at the chain's end is scored there, after a walk of another family.
        let switch_steps = switches
            .iter()
            .rev()
            .find(|s| s.walk == w.name)
            .and_then(|s| s.steps);
        let scores = online(&run.model, w.name, &w.seq, rec, base, gait, line_from)?;
        rows.push(SkillRow {
            walk: w.name.to_string(),
            config: run.name.to_string(),
            rmse1: scores.rmse1,
            copy1: pooled(&one_step_rmse(&w.seq, &copy_last(&w.seq))?),
            cv1: scores.cv1,
            rmse30: FORECAST.network(&run.model, &w.seq, &opts)?,
            cv30: FORECAST.constant_velocity(&w.seq)?,
            recog_frac: scores.recog_frac,
            recog_decidable: scores.recog_decidable,
            base_decidable: scores.base_decidable,
            switch_steps,
        });
    }
    Ok(rows)
}
