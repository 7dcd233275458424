//! The chain of walks as one continuous walk: the walker goes from each path straight into the
//! next (the sim's composite path), so no walk starts from rest; label switches counted from
//! the sample nearest to each junction for a line, from the first decidable step for a curve.

use srnpb_core::paper::family;
use srnpb_core::{RecogniserOptions, Recognition};
use srnpb_sim::{PathSpec, WalkerOptions};

use super::decidable::{first_curved, gait_samples, junctions, smooth};
use super::measures::Chain;
use super::{CHAIN, HOLD, Run};
use crate::cli::data::walk_sequence;
use crate::cli::error::{CliError, Result};
use crate::output::Csv;
use crate::traces::write_recognition;

/// How the label switched into one walk of the continuous chain.
#[derive(Clone, Debug, PartialEq)]
pub struct Switch {
    /// Walk name.
    pub walk: String,
    /// Steps from the junction to the walk's first decidable step (0 for a line; None: a curve
    /// that never became decidable).
    pub decidable: Option<usize>,
    /// Steps from the first decidable step until the label held the walk's family (None: never).
    pub steps: Option<usize>,
    /// The same counted from the junction.
    pub from_junction: Option<usize>,
}

/// Each walk of the chain after the first.
pub type Switches = Vec<Switch>;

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
    let ends = (1..segments.len())
        .map(|j| {
            PathSpec::Composite {
                segments: segments[..j].to_vec(),
            }
            .points(0.005)
            .last()
            .copied()
            .ok_or_else(|| CliError::Usage("an empty composite path".into()))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut starts = junctions(&seq, &ends, NEAR)
        .ok_or_else(|| CliError::Usage("the continuous walk never reached a junction".into()))?;
    starts.insert(0, 0);
    Ok(Chain { seq, starts })
}

/// Recognise the continuous walk with `run`; write its trace and return each walk's switch
/// delays after the first (`gait`: the walker's gait period in samples).
pub(super) fn continuous_switches(
    run: &Run,
    chain: &Chain,
    gait: usize,
    line_from: usize,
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
    Ok(switches(chain, &rec, run.model.labels(), gait, line_from))
}

/// Each walk after the first: the first walk starts from the neutral PB, not another pattern.
/// A curve counts from its first decidable step, on its own smoothed path from the junction; a
/// line `line_from` steps after the junction (D of [`super::decidable::line_start`]).
fn switches(
    chain: &Chain,
    rec: &Recognition,
    labels: &[String],
    gait: usize,
    line_from: usize,
) -> Switches {
    let path = smooth(&chain.seq, gait);
    (1..CHAIN.len())
        .map(|i| {
            let (seg, fam) = (chain.segment(i), family(CHAIN[i]));
            let from = if fam == "line" {
                Some(seg.start + line_from).filter(|&f| f < seg.end)
            } else {
                first_curved(&path, seg.start, seg.end)
            };
            let steps = |from: usize| chain.switch_steps(i, from, rec, fam, labels, HOLD);
            Switch {
                walk: CHAIN[i].to_string(),
                decidable: from.map(|f| f - seg.start),
                steps: from.and_then(steps),
                from_junction: steps(seg.start),
            }
        })
        .collect()
}

/// The gait period of `opts`' walker in samples.
pub(super) fn walker_gait(opts: &WalkerOptions) -> usize {
    gait_samples(opts.period, opts.sample)
}

/// `walk,config,decidable_after,switch_steps,switch_junction` (empty: never).
pub fn continuous_csv(rows: &[(&str, Switches)]) -> Result<Csv> {
    let mut csv = Csv::new(&[
        "walk",
        "config",
        "decidable_after",
        "switch_steps",
        "switch_junction",
    ])?;
    let cell = |v: Option<usize>| v.map_or(String::new(), |s| s.to_string());
    for (config, switches) in rows {
        for s in switches {
            csv.row(&[
                s.walk.clone(),
                config.to_string(),
                cell(s.decidable),
                cell(s.steps),
                cell(s.from_junction),
            ])?;
        }
    }
    Ok(csv)
}

/// The switch delays as Markdown: a row per walk, a column per configuration.
pub fn continuous_markdown(rows: &[(&str, Switches)]) -> String {
    let configs: Vec<&str> = rows.iter().map(|(c, _)| *c).collect();
    let mut s = format!(
        "The chain's walks walked as one continuous path (no stop between walks); steps until the \
         label holds the walk's family for {HOLD} steps, counted from the sample nearest the \
         junction for a line and from the first decidable step for a curve (in brackets: from the \
         junction; the curve's first decidable step after it).\n\n\
         | walk | decidable after | {} |\n|---|---|{}\n",
        configs.join(" | "),
        "---|".repeat(configs.len())
    );
    let never = |v: Option<usize>| v.map_or("never".into(), |s| s.to_string());
    let walks = rows.first().map_or(&[][..], |(_, w)| w.as_slice());
    for (i, w) in walks.iter().enumerate() {
        let cells: Vec<String> = rows
            .iter()
            .map(|(_, w)| {
                w.get(i).map_or("-".into(), |s| {
                    format!("{} ({})", never(s.steps), never(s.from_junction))
                })
            })
            .collect();
        s.push_str(&format!(
            "| {} | {} | {} |\n",
            w.walk,
            never(w.decidable),
            cells.join(" | ")
        ));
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
        let switch = |walk: &str, decidable, steps, from_junction| Switch {
            walk: walk.to_string(),
            decidable,
            steps,
            from_junction,
        };
        let rows = vec![
            (
                "paper",
                vec![
                    switch("line", Some(0), None, None),
                    switch("sine", Some(150), Some(3), Some(153)),
                ],
            ),
            (
                "default",
                vec![
                    switch("line", Some(0), Some(0), Some(0)),
                    switch("sine", Some(150), Some(0), Some(69)),
                ],
            ),
        ];
        let text = continuous_csv(&rows).unwrap().into_string().unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(
            lines,
            [
                "walk,config,decidable_after,switch_steps,switch_junction",
                "line,paper,0,,",
                "sine,paper,150,3,153",
                "line,default,0,0,0",
                "sine,default,150,0,69"
            ]
        );
        let md = continuous_markdown(&rows);
        assert!(
            md.contains("| walk | decidable after | paper | default |"),
            "{md}"
        );
        assert!(md.contains("| line | 0 | never (never) | 0 (0) |"), "{md}");
        assert!(md.contains("| sine | 150 | 3 (153) | 0 (69) |"), "{md}");
    }

    #[test]
    fn a_curve_counts_from_its_decidable_step_a_line_from_the_junction() {
        let chain = continuous_chain(&WalkerOptions::default()).unwrap();
        let labels: Vec<String> = ["sine", "circle", "line"].map(String::from).into();
        // A recogniser that always says its walk's family from the junction on.
        let mut ids = vec![0; chain.seq.len()];
        for i in 0..CHAIN.len() {
            let k = labels.iter().position(|l| l == family(CHAIN[i])).unwrap();
            ids[chain.segment(i)].fill(k);
        }
        let rec = Recognition {
            n_pb: 1,
            pb: vec![0.0; ids.len()],
            prediction: chain.seq.clone(),
            labels: ids,
            distance: vec![0.0; chain.seq.len()],
            confidence: vec![1.0; chain.seq.len()],
        };
        let s = switches(
            &chain,
            &rec,
            &labels,
            walker_gait(&WalkerOptions::default()),
            40,
        );
        for sw in &s {
            assert_eq!(sw.steps, Some(0), "{sw:?}");
            assert_eq!(sw.from_junction, Some(0), "{sw:?}");
        }
        // A line counts D steps after its junction.
        let line = s.iter().find(|w| w.walk == "line").unwrap();
        assert_eq!(line.decidable, Some(40));
        // The sine starts straight: it is decidable only well after its junction.
        let sine = s.iter().find(|w| w.walk == "sine").unwrap();
        assert!(sine.decidable.is_some_and(|d| d > 50), "{sine:?}");
    }
}
