//! The chain of walks as one continuous walk: the walker goes from each path straight into the
//! next (the sim's composite path), so no walk starts from rest; label switches counted from
//! the sample nearest to each junction.

use srnpb_core::RecogniserOptions;
use srnpb_sim::{PathSpec, WalkerOptions};

use super::measures::Chain;
use super::{CHAIN, HOLD, Run, chain_switches};
use crate::cli::data::walk_sequence;
use crate::cli::error::{CliError, Result};
use crate::output::Csv;
use crate::traces::write_recognition;

/// Each walk after the first with the steps its label took to switch (None: never).
pub type Switches = Vec<(String, Option<usize>)>;

/// A sample counts as at a junction when the walker passes within this distance of it (m).
const NEAR: f64 = 0.05;

/// Walk the presets of [`CHAIN`] as one composite path; the chain's `starts` are the samples
/// nearest to each junction.
pub(super) fn continuous_chain(opts: &WalkerOptions) -> Result<Chain> {
    let segments = CHAIN
        .iter()
        .map(|name| PathSpec::preset(name))
        .collect::<srnpb_sim::Result<Vec<_>>>()?;
    let traj = srnpb_sim::simulate(
        &PathSpec::Composite {
            segments: segments.clone(),
        },
        opts,
    )?;
    let seq = walk_sequence(&traj)?;
    let mut starts = vec![0];
    for j in 1..segments.len() {
        let prefix = PathSpec::Composite {
            segments: segments[..j].to_vec(),
        };
        let end = *prefix
            .points(0.005)
            .last()
            .ok_or_else(|| CliError::Usage("an empty composite path".into()))?;
        let from = starts[j - 1];
        let dist = |t: usize| (seq.row(t)[0] - end[0]).hypot(seq.row(t)[1] - end[1]);
        // The first pass near the junction after the previous one: paths may cross later.
        let first = (from..seq.len()).find(|&t| dist(t) < NEAR).ok_or_else(|| {
            CliError::Usage(format!("the continuous walk never reached junction {j}"))
        })?;
        let last = (first..seq.len())
            .find(|&t| dist(t) >= NEAR)
            .unwrap_or(seq.len());
        let nearest = (first..last)
            .min_by(|&a, &b| dist(a).total_cmp(&dist(b)))
            .unwrap_or(first);
        starts.push(nearest);
    }
    Ok(Chain { seq, starts })
}

/// Recognise the continuous walk with `run`; write its trace and return each walk's switch
/// delay after the first, counted from its junction.
pub(super) fn continuous_switches(
    run: &Run,
    chain: &Chain,
    out: &std::path::Path,
) -> Result<Switches> {
    let rec = run
        .model
        .recognise(&chain.seq, &RecogniserOptions::default())?;
    write_recognition(
        &out.join("traces")
            .join(run.name)
            .join("chain_continuous.csv"),
        &chain.seq,
        None,
        &rec,
        run.model.labels(),
    )?;
    Ok(chain_switches(chain, &rec, run.model.labels()))
}

/// `walk,config,switch_steps` (empty when the label never switched).
pub fn continuous_csv(rows: &[(&str, Switches)]) -> Result<Csv> {
    let mut csv = Csv::new(&["walk", "config", "switch_steps"])?;
    for (config, switches) in rows {
        for (walk, steps) in switches {
            csv.row(&[
                walk.clone(),
                config.to_string(),
                steps.map_or(String::new(), |s| s.to_string()),
            ])?;
        }
    }
    Ok(csv)
}

/// The switch delays as Markdown: a row per walk, a column per configuration.
pub fn continuous_markdown(rows: &[(&str, Switches)]) -> String {
    let configs: Vec<&str> = rows.iter().map(|(c, _)| *c).collect();
    let mut s = format!(
        "The chain's walks walked as one continuous path (no stop between walks); steps from the \
         sample nearest each junction until the label holds the walk's family for {HOLD} steps.\n\n\
         | walk | {} |\n|---|{}\n",
        configs.join(" | "),
        "---|".repeat(configs.len())
    );
    let walks = rows.first().map_or(&[][..], |(_, w)| w.as_slice());
    for (i, (walk, _)) in walks.iter().enumerate() {
        let cells: Vec<String> = rows
            .iter()
            .map(|(_, w)| {
                w.get(i)
                    .and_then(|(_, s)| *s)
                    .map_or("never".into(), |s| s.to_string())
            })
            .collect();
        s.push_str(&format!("| {walk} | {} |\n", cells.join(" | ")));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn junctions_are_found_in_order_on_the_walk() {
        let chain = continuous_chain(&WalkerOptions::default()).unwrap();
        assert_eq!(chain.starts.len(), CHAIN.len());
        assert!(
            chain.starts.windows(2).all(|w| w[0] + 100 < w[1]),
            "{:?}",
            chain.starts
        );
        let segments: Vec<PathSpec> = CHAIN.iter().map(|n| PathSpec::preset(n).unwrap()).collect();
        for (j, &t) in chain.starts.iter().enumerate().skip(1) {
            let end = *PathSpec::Composite {
                segments: segments[..j].to_vec(),
            }
            .points(0.005)
            .last()
            .unwrap();
            let at = chain.seq.row(t);
            assert!(
                (at[0] - end[0]).hypot(at[1] - end[1]) < NEAR,
                "junction {j}"
            );
        }
    }

    #[test]
    fn csv_and_markdown() {
        let rows = vec![
            (
                "paper",
                vec![("line".to_string(), None), ("sine".to_string(), Some(3))],
            ),
            (
                "default",
                vec![
                    ("line".to_string(), Some(0)),
                    ("sine".to_string(), Some(69)),
                ],
            ),
        ];
        let text = continuous_csv(&rows).unwrap().into_string().unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines,
            [
                "walk,config,switch_steps",
                "line,paper,",
                "sine,paper,3",
                "line,default,0",
                "sine,default,69"
            ]
        );
        let md = continuous_markdown(&rows);
        assert!(md.contains("| walk | paper | default |"), "{md}");
        assert!(md.contains("| line | never | 0 |"), "{md}");
        assert!(md.contains("| sine | 3 | 69 |"), "{md}");
    }
}
