//! `srnpb experiment`: the paper's experiment end to end, plus what the paper did not measure
//! (trivial baselines, forecasts, generation, RNNPB). Writes everything under `--out`.

mod chain;
mod checks;
pub mod continuous;
pub mod decidable;
mod generation;
mod imitation;
mod learning;
pub mod measures;
pub mod robustness;
mod skill;
mod table1;
pub mod tables;

use std::path::Path;
use std::time::Instant;

use indicatif::MultiProgress;
use srnpb_core::{
    Architecture, Config, Model, Recognition, Sequence, TemplateMetric, TemplateRecogniser,
};
use srnpb_sim::{PRESETS, PathSpec, Trajectory, WalkerOptions, plot};

use crate::cli::ExperimentArgs;
use crate::cli::data::walk_sequence;
use crate::cli::error::{CliError, Result};
use crate::cli::interrupt;
use crate::cli::train::train_with_bar;
use crate::figures;
use crate::output::{create_dir, say, write_atomic};
use chain::chain_report;
use checks::{Measured, quality_checks};
use continuous::{
    continuous_chain, continuous_csv, continuous_markdown, continuous_switches, walker_gait,
};
use generation::generation_report;
use imitation::imitation_report;
use learning::learning_report;
use measures::Chain;
use robustness::{VARIATIONS, robustness_csv, robustness_markdown, robustness_rows};
use skill::skill_rows;
use table1::{recognise_all, table1_rows};
use tables::{skill_csv, skill_markdown, table1_csv, table1_markdown};

/// The walks the network is trained on, in the order of training.
const TRAINED: [&str; 3] = ["sine", "circle", "line"];
/// The stream for switch delays: every walk follows one of another family, so the first walk
/// is repeated at the end; its first three walks are the paper's Fig. 3.
const CHAIN: [&str; 7] = [
    "circle", "line", "sine", "circle2", "line2", "sine2", "circle",
];
/// Epoch cap of `--quick`.
const QUICK_EPOCHS: usize = 200;
/// A label counts as switched once it holds this many steps.
const HOLD: usize = 10;
/// How the baseline recogniser compares windows: DTW within 3 rows labelled the decidable steps
/// of the bar's walks about as well (80.5 % against 79.9 %) at 8 times the cost (README.md).
const BASE_METRIC: TemplateMetric = TemplateMetric::Euclidean;

/// What the experiment writes where, printed at its end.
const WHERE: &str = "  summary.md        every table printed above, in one file
  table1.md, table1.csv, table1_rnnpb.csv   Table 1 beside the paper's numbers
  skill.csv         against copy-last and constant velocity, 30-step forecasts, recognition, switches
  switches_continuous.csv   label switches when the chain is walked as one continuous path
  generation.csv    closed-loop generation from each trained PB
  imitation.csv     walker B recognises each walk and walks it from its own pose (metres)
  robustness.csv    recognition of the walks perturbed (noise, sway, gait period, sampling), default
  learning.csv      training loss per epoch, SRNPB and RNNPB
  walks/*.csv       the six simulated walks
  models/*.json     paper, rnnpb, default
  traces/<config>/  per-step recognition of each walk, chain.csv, chain_continuous.csv, generated_*.csv
  figures/          walks.svg, learning_curves.svg, walks/*.svg,
                    <config>/fig2_*.svg, fig3_pb.svg, chain_pb.svg, fig4_*.svg, forecast_*.svg,
                    generation_*.svg, imitation_*.svg";

/// One simulated walk.
struct Walk {
    name: &'static str,
    spec: PathSpec,
    traj: Trajectory,
    seq: Sequence,
}

/// One trained configuration and how it did on every walk.
struct Run {
    name: &'static str,
    title: &'static str,
    model: Model,
    secs: f64,
    /// The template-matching baseline over the run's training recordings.
    base: TemplateRecogniser,
    /// Online recognition of each walk alone, in `PRESETS` order.
    recs: Vec<Recognition>,
    /// The baseline's labels of each walk alone, in `PRESETS` order.
    base_labels: Vec<Vec<usize>>,
}

/// Run `srnpb experiment`.
pub fn run(args: &ExperimentArgs, quiet: bool) -> Result<()> {
    let start = Instant::now();
    let out = &args.out;
    for sub in [
        "walks",
        "models",
        "traces/paper",
        "traces/rnnpb",
        "traces/default",
        "figures",
    ] {
        create_dir(&out.join(sub))?;
    }
    for sub in ["walks", "paper", "rnnpb", "default"] {
        create_dir(&out.join("figures").join(sub))?;
    }
    let stopped = |stage: &str| {
        format!(
            "the experiment stopped {stage}; the files in {} are complete but the run is not",
            out.display()
        )
    };

    let walker = WalkerOptions {
        seed: args.seed,
        ..WalkerOptions::default()
    };
    let walks = simulate_walks(&walker, out)?;
    say(&format!(
        "simulated {} walks ({}) in {:.1} s",
        walks.len(),
        walks
            .iter()
            .map(|w| format!("{} {} steps", w.name, w.seq.len()))
            .collect::<Vec<_>>()
            .join(", "),
        start.elapsed().as_secs_f64()
    ));
    interrupt::check(&stopped("after the simulation"))?;

    let mut runs = train_runs(&walks, &walker, args, quiet).map_err(|e| match e {
        CliError::Interrupted(m) => {
            CliError::Interrupted(format!("{m}; {}", stopped("during training")))
        }
        e => e,
    })?;
    for r in &runs {
        r.model
            .save(out.join("models").join(format!("{}.json", r.name)))?;
    }
    interrupt::check(&stopped("after training"))?;

    for run in &mut runs {
        run.recs = recognise_all(run, &walks, out)?;
        run.base_labels = walks
            .iter()
            .map(|w| run.base.recognise(&w.seq).map_err(CliError::from))
            .collect::<Result<_>>()?;
    }
    let (paper, rnnpb, default) = (&runs[0], &runs[1], &runs[2]);
    let table1 = table1_rows(paper, &walks)?;
    let table1_rnn = table1_rows(rnnpb, &walks)?;
    table1_csv(&table1)?.write(&out.join("table1.csv"))?;
    table1_csv(&table1_rnn)?.write(&out.join("table1_rnnpb.csv"))?;
    let learning = learning_report(paper, rnnpb, out)?;
    let table1_md = format!(
        "{}\n{}\n{learning}",
        table1_markdown(
            "## Table 1: one-step RMSE (m), SRNPB, paper configuration, PB adapted online",
            &table1
        ),
        table1_markdown(
            "## The same for an RNNPB of the same size and epoch budget",
            &table1_rnn
        ),
    );
    write_atomic(&out.join("table1.md"), table1_md.as_bytes())?;
    interrupt::check(&stopped("after Table 1"))?;

    let chain_walks: Vec<&Sequence> = CHAIN.iter().map(|n| &walk(&walks, n).seq).collect();
    // The paper's network sees absolute positions, trained on walks from the origin: its chain
    // is the records fed one after another as recorded (the paper leaves it open); a walk
    // continued a metre away would be outside everything it learnt. The egocentric default
    // sees the walks continued from each other, as a walker would walk them.
    let fig3 = chain_report(paper, &Chain::new(&chain_walks, false)?, out)?;
    chain_report(default, &Chain::new(&chain_walks, true)?, out)?;
    let continuous = continuous_chain(&walker)?;
    let gait = walker_gait(&walker);
    let line_from = line_from(&walks, gait)?;
    let mut switches = Vec::new();
    for run in [paper, default] {
        switches.push((
            run.name,
            continuous_switches(run, &continuous, gait, line_from, out)?,
        ));
    }
    continuous_csv(&switches)?.write(&out.join("switches_continuous.csv"))?;
    interrupt::check(&stopped("after the continuous walk"))?;
    let mut skill = Vec::new();
    for (run, (_, sw)) in [paper, default].into_iter().zip(&switches) {
        skill.extend(skill_rows(run, &walks, sw, gait, line_from)?);
        interrupt::check(&stopped(&format!("after evaluating {}", run.name)))?;
    }
    skill_csv(&skill)?.write(&out.join("skill.csv"))?;
    let (generation_md, generated) = generation_report(&[paper, default], &walks, out)?;
    interrupt::check(&stopped("after generation"))?;
    let imitated = Instant::now();
    let (imitation, imitation_md, imitated_scores) =
        imitation_report(&[paper, default], &walks, &walker, out)?;
    imitation.write(&out.join("imitation.csv"))?;
    let imitated_secs = imitated.elapsed().as_secs_f64();
    interrupt::check(&stopped("after imitation"))?;

    let perturbed = Instant::now();
    let robustness = robustness_rows(default, &walks, &walker)?;
    robustness_csv(&robustness)?.write(&out.join("robustness.csv"))?;
    let perturbed_secs = perturbed.elapsed().as_secs_f64();

    let checks = quality_checks(&Measured {
        table1: &table1,
        skill: &skill,
        robustness: &robustness,
        switches: &switches[1].1,
        fig3: &fig3,
        generated: &generated,
        imitated: &imitated_scores,
    });
    let summary = format!(
        "# srnpb experiment (seed {}{})\n\n{table1_md}\n## Skill against trivial predictors (skill.csv)\n\n{}\n\
         ## Label switches on one continuous walk (switches_continuous.csv)\n\n{}\n\
         ## Generation in closed loop from each trained PB (generation.csv)\n\n{generation_md}\n\
         ## Imitation: walker B recognises each walk and walks it from 1 m away, turned 90 degrees (imitation.csv)\n\n{imitation_md}\n\
         ## Recognition of perturbed walks, default configuration (robustness.csv)\n\n{}\n## Checks\n\n{checks}",
        args.seed,
        if args.quick {
            ", --quick: short training, numbers not meaningful"
        } else {
            ""
        },
        skill_markdown(&skill),
        continuous_markdown(&switches),
        robustness_markdown(&robustness, &walker),
    );
    write_atomic(&out.join("summary.md"), summary.as_bytes())?;
    say(&format!("\n{summary}"));
    for r in &runs {
        say(&format!(
            "trained {} in {:.1} s ({} epochs)",
            r.name,
            r.secs,
            r.model.meta().epochs
        ));
    }
    say(&format!(
        "imitated {} walks (recognised, generated, walked by B, twice with the family's PB too) in \
         {imitated_secs:.1} s",
        2 * PRESETS.len()
    ));
    say(&format!(
        "simulated and recognised {} perturbed walks in {perturbed_secs:.1} s",
        robustness.len() - walks.len()
    ));
    say(&format!(
        "\ndone in {:.1} s. Everything is in {}/:\n{WHERE}",
        start.elapsed().as_secs_f64(),
        out.display()
    ));
    Ok(())
}

/// Index of a preset among the simulated walks (all of `PRESETS`, in that order).
fn walk_index(walks: &[Walk], name: &str) -> usize {
    walks.iter().position(|w| w.name == name).unwrap_or(0)
}

fn walk<'a>(walks: &'a [Walk], name: &str) -> &'a Walk {
    &walks[walk_index(walks, name)]
}

/// Simulate the six presets in parallel; write their CSVs and plots.
fn simulate_walks(opts: &WalkerOptions, out: &Path) -> Result<Vec<Walk>> {
    let walks = simulate_presets(&PRESETS, opts)?;
    for w in &walks {
        w.traj
            .write_csv(out.join("walks").join(format!("{}.csv", w.name)))?;
        plot::walk(
            &out.join("figures/walks").join(format!("{}.svg", w.name)),
            &w.traj,
            Some(&w.spec),
        )?;
    }
    let all: Vec<(&str, &Sequence)> = walks.iter().map(|w| (w.name, &w.seq)).collect();
    figures::walks(
        &out.join("figures/walks.svg"),
        "The six walks (dashed: untrained)",
        &all,
    )?;
    Ok(walks)
}

/// Simulate the named presets in parallel, in that order.
fn simulate_presets(names: &[&'static str], opts: &WalkerOptions) -> Result<Vec<Walk>> {
    let results: Vec<Result<Walk>> = std::thread::scope(|s| {
        let handles: Vec<_> = names
            .iter()
            .map(|&name| {
                s.spawn(move || -> Result<Walk> {
                    let spec = PathSpec::preset(name)?;
                    let mut traj = srnpb_sim::simulate(&spec, opts)?;
                    traj.meta.preset = Some(name.to_string());
                    let seq = walk_sequence(&traj)?;
                    Ok(Walk {
                        name,
                        spec,
                        traj,
                        seq,
                    })
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(CliError::Usage("the walker thread failed".into())))
            })
            .collect()
    });
    results.into_iter().collect()
}

/// Train the paper's SRNPB, an RNNPB of the same size and budget, and the library default, in
/// parallel (each run is deterministic on its own). The paper's two train on one recording of
/// each trained walk, as in the paper; the default also on the walks walked with each of
/// [`VARIATIONS`], under the same label, so that it learns the pattern rather than the gait.
fn train_runs(
    walks: &[Walk],
    walker: &WalkerOptions,
    args: &ExperimentArgs,
    quiet: bool,
) -> Result<Vec<Run>> {
    let data: Vec<(String, Sequence)> = TRAINED
        .iter()
        .map(|&n| (n.to_string(), walk(walks, n).seq.clone()))
        .collect();
    let varied = VARIATIONS
        .iter()
        .map(|v| simulate_presets(&TRAINED, &(v.apply)(walker.clone())))
        .collect::<Result<Vec<_>>>()?;
    // Each label's clean walk first: it supplies the start rows that generation replays.
    let mut recordings = Vec::with_capacity(data.len() * (1 + VARIATIONS.len()));
    for (i, clean) in data.iter().enumerate() {
        recordings.push(clean.clone());
        recordings.extend(varied.iter().map(|v| (clean.0.clone(), v[i].seq.clone())));
    }
    let cap = |mut c: Config| {
        c.seed = args.seed;
        // The experiment never classifies whole recordings.
        c.shape_networks = 0;
        if args.quick {
            c.epochs = c.epochs.min(QUICK_EPOCHS);
        }
        c
    };
    let paper = cap(Config::paper());
    let rnnpb = Config {
        architecture: Architecture::Rnnpb {
            context: paper.hidden,
        },
        ..paper.clone()
    };
    let default = cap(Config::default());
    let plan = [
        ("paper", "SRNPB, paper configuration", paper, &data),
        ("rnnpb", "RNNPB, paper configuration", rnnpb, &data),
        ("default", "SRNPB, library default", default, &recordings),
    ];
    let multi = MultiProgress::new();
    let results: Vec<Result<Run>> = std::thread::scope(|s| {
        let handles: Vec<_> = plan
            .iter()
            .map(|(name, title, config, data)| {
                let multi = &multi;
                s.spawn(move || -> Result<Run> {
                    let t = Instant::now();
                    let model = train_with_bar(name, data, config, quiet, Some(multi))?;
                    let secs = t.elapsed().as_secs_f64();
                    Ok(Run {
                        name,
                        title,
                        base: TemplateRecogniser::new(&model, data, None, BASE_METRIC)?,
                        model,
                        secs,
                        recs: Vec::new(),
                        base_labels: Vec::new(),
                    })
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(CliError::Usage("a training thread failed".into())))
            })
            .collect()
    });
    results.into_iter().collect()
}

/// D of [`decidable::line_start`], from the experiment's sine walk.
fn line_from(walks: &[Walk], gait: usize) -> Result<usize> {
    walks
        .iter()
        .find(|w| w.name == "sine")
        .and_then(|w| decidable::line_start(&w.seq, gait))
        .ok_or_else(|| CliError::Usage("the experiment's sine never curves".into()))
}
