//! The experiment's tables: Table 1 beside the paper's numbers, and the skill table against the
//! trivial predictors; as CSV, Markdown and terminal text.

use std::fmt::Write as _;

use srnpb_core::paper::paper_rmse;

use crate::cli::error::Result;
use crate::output::{Csv, num};

/// One walk's row of Table 1.
#[derive(Clone, Debug)]
pub struct Table1Row {
    /// Walk name.
    pub walk: String,
    /// One-step RMSE of x and y (m), PB adapted online.
    pub rmse: [f64; 2],
    /// The label recognised at the end of the walk.
    pub label: String,
}

impl Table1Row {
    fn paper(&self) -> (f64, f64, bool) {
        paper_rmse(&self.walk).map_or((f64::NAN, f64::NAN, false), |p| (p.x, p.y, p.trained))
    }

    /// Whether both coordinates are at or below the paper's value.
    pub fn meets_paper(&self) -> bool {
        let (px, py, _) = self.paper();
        self.rmse[0] <= px && self.rmse[1] <= py
    }
}

/// `walk,rmse_x,rmse_y,paper_x,paper_y,label`.
pub fn table1_csv(rows: &[Table1Row]) -> Result<Csv> {
    let mut csv = Csv::new(&["walk", "rmse_x", "rmse_y", "paper_x", "paper_y", "label"])?;
    for r in rows {
        let (px, py, _) = r.paper();
        csv.row(&[
            r.walk.clone(),
            num(r.rmse[0]),
            num(r.rmse[1]),
            num(px),
            num(py),
            r.label.clone(),
        ])?;
    }
    Ok(csv)
}

/// Table 1 as Markdown (also used for the terminal).
pub fn table1_markdown(title: &str, rows: &[Table1Row]) -> String {
    let mut s = format!(
        "{title}\n\n| walk | trained | RMSE x (m) | paper x | RMSE y (m) | paper y | recognised as |\n\
         |---|---|---|---|---|---|---|\n"
    );
    for r in rows {
        let (px, py, trained) = r.paper();
        let mark = |v: f64, p: f64| {
            if v <= p {
                format!("**{v:.4}**")
            } else {
                format!("{v:.4}")
            }
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {px:.4} | {} | {py:.4} | {} |",
            r.walk,
            if trained { "yes" } else { "no" },
            mark(r.rmse[0], px),
            mark(r.rmse[1], py),
            r.label
        );
    }
    s.push_str("\nBold: at or below the paper's value.\n");
    s
}

/// One (walk, configuration) row of the skill table.
#[derive(Clone, Debug)]
pub struct SkillRow {
    /// Walk name.
    pub walk: String,
    /// Configuration name (`paper` or `default`).
    pub config: String,
    /// One-step RMSE (m, both coordinates pooled), PB adapted online.
    pub rmse1: f64,
    /// Same for copying the last position.
    pub copy1: f64,
    /// Same for constant velocity.
    pub cv1: f64,
    /// 30-step forecast error (m), mean over starts every 10 steps after the first 60.
    pub rmse30: f64,
    /// Same for constant-velocity extrapolation.
    pub cv30: f64,
    /// Fraction of steps after the first window labelled with the walk's family.
    pub recog_frac: f64,
    /// Fraction of the decidable steps labelled with the walk's family.
    pub recog_decidable: f64,
    /// Same for the template-matching baseline.
    pub base_decidable: f64,
    /// Steps the label took to switch to this walk's family on the continuous chain (from the
    /// junction for a line, from the first decidable step for a curve).
    pub switch_steps: Option<usize>,
}

const SKILL_HEADER: [&str; 11] = [
    "walk",
    "config",
    "rmse1",
    "copy1",
    "cv1",
    "rmse30",
    "cv30",
    "recog_frac",
    "recog_decidable",
    "base_decidable",
    "switch_steps",
];

/// `walk,config,rmse1,copy1,cv1,rmse30,cv30,recog_frac,recog_decidable,base_decidable,switch_steps`
/// (empty: never switched).
pub fn skill_csv(rows: &[SkillRow]) -> Result<Csv> {
    let mut csv = Csv::new(&SKILL_HEADER)?;
    for r in rows {
        csv.row(&[
            r.walk.clone(),
            r.config.clone(),
            num(r.rmse1),
            num(r.copy1),
            num(r.cv1),
            num(r.rmse30),
            num(r.cv30),
            num(r.recog_frac),
            num(r.recog_decidable),
            num(r.base_decidable),
            r.switch_steps.map(|s| s.to_string()).unwrap_or_default(),
        ])?;
    }
    Ok(csv)
}

/// The skill table as Markdown, errors in millimetres for readability.
pub fn skill_markdown(rows: &[SkillRow]) -> String {
    let mut s = String::from(
        "| walk | config | 1-step (mm) | copy (mm) | const. vel. (mm) | 30-step (mm) | c.v. 30-step (mm) | labelled right | decidable steps right | baseline | switch (steps) |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    let mm = |v: f64| {
        if v.is_finite() {
            format!("{:.2}", 1000.0 * v)
        } else {
            "-".into()
        }
    };
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {:.0}% | {:.0}% | {:.0}% | {} |",
            r.walk,
            r.config,
            mm(r.rmse1),
            mm(r.copy1),
            mm(r.cv1),
            mm(r.rmse30),
            mm(r.cv30),
            100.0 * r.recog_frac,
            100.0 * r.recog_decidable,
            100.0 * r.base_decidable,
            r.switch_steps
                .map_or("never".to_string(), |v| v.to_string())
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table1_has_the_paper_columns_and_numbers() {
        let rows = vec![Table1Row {
            walk: "sine2".into(),
            rmse: [0.01, 0.3],
            label: "sine".into(),
        }];
        let text = table1_csv(&rows).unwrap().into_string().unwrap();
        assert_eq!(
            text,
            "walk,rmse_x,rmse_y,paper_x,paper_y,label\nsine2,0.01,0.3,0.2655,0.1884,sine\n"
        );
        assert!(!rows[0].meets_paper());
        let md = table1_markdown("T", &rows);
        assert!(
            md.contains("| sine2 | no | **0.0100** | 0.2655 | 0.3000 | 0.1884 | sine |"),
            "{md}"
        );
    }

    #[test]
    fn skill_csv_leaves_never_empty() {
        let row = SkillRow {
            walk: "line".into(),
            config: "default".into(),
            rmse1: 0.001,
            copy1: 0.002,
            cv1: 0.0005,
            rmse30: 0.01,
            cv30: f64::NAN,
            recog_frac: 1.0,
            recog_decidable: 0.5,
            base_decidable: 0.25,
            switch_steps: None,
        };
        let text = skill_csv(&[row]).unwrap().into_string().unwrap();
        assert_eq!(
            text.lines().nth(1),
            Some("line,default,0.001,0.002,0.0005,0.01,,1,0.5,0.25,")
        );
    }
}
