//! `srnpb experiment`: the paper's experiment end to end, plus what the paper did not measure
//! (trivial baselines, forecasts, generation, RNNPB). Writes everything under `--out`.

pub mod continuous;
pub mod decidable;
mod imitation;
pub mod measures;
pub mod robustness;
pub mod tables;

use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

use indicatif::MultiProgress;
use srnpb_core::paper::{PAPER_TABLE1, family};
use srnpb_core::{
    Architecture, Config, FORECAST, Model, PbChoice, RecogniserOptions, Recognition, Sequence,
    TemplateMetric, TemplateRecogniser, copy_last, extrapolate, one_step_rmse, pooled,
};
use srnpb_sim::{PRESETS, PathSpec, Trajectory, WalkerOptions, plot};

use crate::cli::ExperimentArgs;
use crate::cli::data::walk_sequence;
use crate::cli::error::{CliError, Result};
use crate::cli::interrupt;
use crate::cli::train::train_with_bar;
use crate::figures;
use crate::output::{Csv, create_dir, num, write_atomic};
use crate::traces::{write_positions, write_recognition};
use continuous::{
    Switches, continuous_chain, continuous_csv, continuous_markdown, continuous_switches,
    walker_gait,
};
use imitation::{Imitated, imitation_report};
use measures::{Chain, online};
use robustness::{RobustnessRow, VARIATIONS, robustness_csv, robustness_markdown, robustness_rows};
use srnpb::imitate::course_length;
use tables::{SkillRow, Table1Row, skill_csv, skill_markdown, table1_csv, table1_markdown};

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
    println!(
        "simulated {} walks ({}) in {:.1} s",
        walks.len(),
        walks
            .iter()
            .map(|w| format!("{} {} steps", w.name, w.seq.len()))
            .collect::<Vec<_>>()
            .join(", "),
        start.elapsed().as_secs_f64()
    );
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
    let mut switches = Vec::new();
    for run in [paper, default] {
        switches.push((run.name, continuous_switches(run, &continuous, gait, out)?));
    }
    continuous_csv(&switches)?.write(&out.join("switches_continuous.csv"))?;
    interrupt::check(&stopped("after the continuous walk"))?;
    let mut skill = Vec::new();
    for (run, (_, sw)) in [paper, default].into_iter().zip(&switches) {
        skill.extend(skill_rows(run, &walks, sw, gait)?);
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
    println!("\n{summary}");
    for r in &runs {
        println!(
            "trained {} in {:.1} s ({} epochs)",
            r.name,
            r.secs,
            r.model.meta().epochs
        );
    }
    println!(
        "imitated {} walks (recognised, generated, walked by B, twice with the family's PB too) in \
         {imitated_secs:.1} s",
        2 * PRESETS.len()
    );
    println!(
        "simulated and recognised {} perturbed walks in {perturbed_secs:.1} s",
        robustness.len() - walks.len()
    );
    println!(
        "\ndone in {:.1} s. Everything is in {}/:\n{WHERE}",
        start.elapsed().as_secs_f64(),
        out.display()
    );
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

/// Online recognition of every walk alone; traces and prediction figures.
fn recognise_all(run: &Run, walks: &[Walk], out: &Path) -> Result<Vec<Recognition>> {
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
fn forecast_figure(run: &Run, w: &Walk, out: &Path) -> Result<()> {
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

fn end_label(run: &Run, rec: &Recognition) -> String {
    rec.labels
        .last()
        .and_then(|&i| run.model.labels().get(i))
        .cloned()
        .unwrap_or_default()
}

/// Table 1 rows in the paper's column order.
fn table1_rows(run: &Run, walks: &[Walk]) -> Result<Vec<Table1Row>> {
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

/// Learning curves of SRNPB and RNNPB: CSV, figure and a Markdown paragraph.
fn learning_report(srn: &Run, rnn: &Run, out: &Path) -> Result<String> {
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

/// Recognise the chained stream; Fig. 3, the chain trace, and the label at the end of each of
/// Fig. 3's walks.
fn chain_report(run: &Run, chain: &Chain, out: &Path) -> Result<Vec<(&'static str, String)>> {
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

/// The skill table rows of one configuration.
fn skill_rows(
    run: &Run,
    walks: &[Walk],
    switches: &Switches,
    gait: usize,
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
        let scores = online(&run.model, w.name, &w.seq, rec, base, gait)?;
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

/// Generate every trained walk from its PB for each run: CSV, figures and a Markdown table.
/// Generate every trained walk with each run: `generation.csv`, a Markdown table, and the
/// scores by (config, walk).
fn generation_report(
    runs: &[&Run],
    walks: &[Walk],
    out: &Path,
) -> Result<(String, Vec<GeneratedRow>)> {
    let mut csv = Csv::new(&[
        "walk",
        "config",
        "primer",
        "steps",
        "rmse",
        "path_dist",
        "end_error",
        "length_ratio",
    ])?;
    let mut md = String::from(
        "| walk | config | primer rows | steps generated | RMSE (mm) | mean distance to the walked path (mm) | end point error (mm) | length generated / walked |\n|---|---|---|---|---|---|---|---|\n",
    );
    let mut scores = Vec::new();
    for run in runs {
        for w in TRAINED {
            let g = generate(run, walk(walks, w), out)?;
            csv.row(&[
                w.into(),
                run.name.into(),
                g.primer.to_string(),
                g.steps.to_string(),
                num(g.rmse),
                num(g.path_dist),
                num(g.end_error),
                num(g.length_ratio),
            ])?;
            let mm = |v: f64| format!("{:.1}", 1000.0 * v);
            let _ = writeln!(
                md,
                "| {w} | {} | {} | {} | {} | {} | {} | {:.2} |",
                run.name,
                g.primer,
                g.steps,
                mm(g.rmse),
                mm(g.path_dist),
                mm(g.end_error),
                g.length_ratio
            );
            scores.push((run.name, w, g));
        }
    }
    csv.write(&out.join("generation.csv"))?;
    Ok((md, scores))
}

/// One generation of a trained walk: (config, walk, score).
type GeneratedRow = (&'static str, &'static str, Generated);

/// How closely closed-loop generation from a trained PB follows the walk.
struct Generated {
    /// Rows of the walk given as primer.
    primer: usize,
    /// Rows generated after it.
    steps: usize,
    /// Time-aligned RMSE against the walk (m, pooled).
    rmse: f64,
    /// Mean distance from each generated point to the nearest walked point (m): the shape,
    /// whatever the speed.
    path_dist: f64,
    /// Distance between the two end points (m).
    end_error: f64,
    /// Course length of the generated path over that of the walk it replaces, both over
    /// gait-cycle chords as imitation measures them (a course without the torso's sway is not
    /// shorter): a generation that stalls stays close to the path yet covers little of it.
    length_ratio: f64,
}

fn generate(run: &Run, w: &Walk, out: &Path) -> Result<Generated> {
    let d = w.seq.dim();
    if w.seq.len() < 2 {
        return Err(CliError::Usage(format!(
            "walk {} is too short to generate",
            w.name
        )));
    }
    // The walk's first rows warm the context up, as a robot would see a movement begin: as many
    // as the recogniser's window, so the context sees what recognition would see.
    let primed = run.model.primer_rows(w.seq.len());
    let primer = Sequence::new(d, w.seq.as_slice()[..primed * d].to_vec())?;
    let steps = w.seq.len() - primed;
    let g = run
        .model
        .generate(&PbChoice::Label(w.name.to_string()), steps, &primer)?;
    write_positions(
        &out.join("traces")
            .join(run.name)
            .join(format!("generated_{}.csv", w.name)),
        &g,
    )?;
    let title = format!(
        "{}: {} generated in closed loop from its PB",
        run.title, w.name
    );
    figures::generation(
        &out.join("figures")
            .join(run.name)
            .join(format!("generation_{}.svg", w.name)),
        &title,
        &w.seq,
        &g,
    )?;
    let actual = Sequence::new(d, w.seq.as_slice()[primed * d..].to_vec())?;
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let path_dist = (0..g.len())
        .map(|t| {
            (0..w.seq.len())
                .map(|u| dist(g.row(t), w.seq.row(u)))
                .fold(f64::INFINITY, f64::min)
        })
        .sum::<f64>()
        / g.len().max(1) as f64;
    let rows = |s: &[f64]| -> Vec<[f64; 2]> { s.chunks_exact(d).map(|r| [r[0], r[1]]).collect() };
    let mut from_primer = primer.row(primed - 1).to_vec();
    from_primer.extend_from_slice(g.as_slice());
    let length_ratio = course_length(&rows(&from_primer))
        / course_length(&rows(&w.seq.as_slice()[(primed - 1) * d..]));
    Ok(Generated {
        primer: primed,
        length_ratio,
        steps,
        rmse: pooled(&srnpb_core::rmse(&actual, &g)?),
        path_dist,
        end_error: dist(g.row(g.len() - 1), w.seq.row(w.seq.len() - 1)),
    })
}

/// The robustness rows the quality bar holds to (the 40 ms walks as `srnpb recognise` sees them).
const BAR_ROWS: [&str; 5] = ["none", "noise", "sway", "period", "sample_resampled"];

/// `a >= b`, false when either is NaN (a share with no step to score fails its bar).
fn at_least(a: f64, b: f64) -> bool {
    a >= b
}

/// What the checklist checks.
struct Measured<'a> {
    table1: &'a [Table1Row],
    skill: &'a [SkillRow],
    robustness: &'a [RobustnessRow],
    /// The default run's switches on the continuous chain.
    switches: &'a Switches,
    fig3: &'a [(&'a str, String)],
    generated: &'a [GeneratedRow],
    imitated: &'a [Imitated],
}

/// The issues' quality bars, item by item.
fn quality_checks(m: &Measured) -> String {
    let Measured {
        table1,
        skill,
        robustness,
        switches,
        fig3,
        generated,
        imitated,
    } = *m;
    let mut s = String::new();
    let mut check = |ok: bool, what: String| {
        let _ = writeln!(s, "- [{}] {what}", if ok { "x" } else { " " });
    };
    for r in table1.iter().filter(|r| TRAINED.contains(&r.walk.as_str())) {
        check(
            r.meets_paper(),
            format!(
                "paper configuration, {}: RMSE at or below the paper's for x and y",
                r.walk
            ),
        );
    }
    for (walk, label) in fig3 {
        check(
            label == walk,
            format!("paper configuration, Fig. 3: {walk} labelled {walk} at its end (got {label})"),
        );
    }
    for r in skill.iter().filter(|r| r.config == "default") {
        let trained = TRAINED.contains(&r.walk.as_str());
        check(
            r.rmse1 < r.cv1,
            format!("default, {}: one-step RMSE below constant velocity", r.walk),
        );
        if family(&r.walk) == "line" {
            check(
                r.rmse30 <= 1.05 * r.cv30,
                format!(
                    "default, {}: 30-step forecast within 5% of constant velocity",
                    r.walk
                ),
            );
        } else {
            check(
                r.rmse30 < r.cv30,
                format!(
                    "default, {}: 30-step forecast below constant velocity",
                    r.walk
                ),
            );
        }
        let need = if trained { 0.95 } else { 0.90 };
        check(
            r.recog_decidable >= need,
            format!(
                "default, {}: labelled {} in >= {:.0}% of the decidable steps ({:.0}%; all steps after the first window: {:.0}%)",
                r.walk,
                family(&r.walk),
                100.0 * need,
                100.0 * r.recog_decidable,
                100.0 * r.recog_frac,
            ),
        );
    }
    for sw in switches {
        check(
            sw.steps.is_some_and(|v| v <= 30),
            format!(
                "default, continuous chain, {}: label switched within 30 steps ({}, from the {})",
                sw.walk,
                sw.steps.map_or("never".into(), |v| v.to_string()),
                if family(&sw.walk) == "line" {
                    "junction"
                } else {
                    "first decidable step"
                }
            ),
        );
    }
    for row in BAR_ROWS {
        let rows: Vec<&RobustnessRow> = robustness
            .iter()
            .filter(|r| r.perturbation == row)
            .collect();
        let low: Vec<String> = rows
            .iter()
            .filter(|r| !at_least(r.scores.recog_decidable, 0.90))
            .map(|r| format!("{} {:.0}%", r.walk, 100.0 * r.scores.recog_decidable))
            .collect();
        check(
            !rows.is_empty() && low.is_empty(),
            format!(
                "default, robustness `{row}`: every walk labelled right in >= 90% of its decidable steps{}",
                if low.is_empty() {
                    String::new()
                } else {
                    format!(" (not: {})", low.join(", "))
                }
            ),
        );
        let behind: Vec<String> = rows
            .iter()
            .filter(|r| !at_least(r.scores.recog_decidable, r.scores.base_decidable))
            .map(|r| {
                format!(
                    "{} {:.1}% < {:.1}%",
                    r.walk,
                    100.0 * r.scores.recog_decidable,
                    100.0 * r.scores.base_decidable
                )
            })
            .collect();
        check(
            !rows.is_empty() && behind.is_empty(),
            format!(
                "default, robustness `{row}`: the network at or above the template baseline on every walk{}",
                if behind.is_empty() {
                    String::new()
                } else {
                    format!(" (not: {})", behind.join(", "))
                }
            ),
        );
    }
    for (_, walk, g) in generated.iter().filter(|(c, _, _)| *c == "default") {
        check(
            g.path_dist <= 0.03 && g.end_error <= 0.10 && (0.9..=1.1).contains(&g.length_ratio),
            format!(
                "default, generation of {walk}: within 3 cm of the walk, ending within 10 cm, \
                 0.9-1.1 times as long ({:.1} mm, {:.1} mm, {:.2})",
                1000.0 * g.path_dist,
                1000.0 * g.end_error,
                g.length_ratio
            ),
        );
    }
    for i in imitated.iter().filter(|i| i.config == "default") {
        let mm = |v: f64| 1000.0 * v;
        if TRAINED.contains(&i.walk) {
            check(
                i.mean_dist <= 0.05,
                format!(
                    "default, imitation of {}: walker B within 5 cm of A's walk ({:.1} mm)",
                    i.walk,
                    mm(i.mean_dist)
                ),
            );
        } else {
            check(
                i.mean_dist < i.family_mean_dist,
                format!(
                    "default, imitation of {}: closer than with its family's PB ({:.1} mm against {:.1} mm)",
                    i.walk,
                    mm(i.mean_dist),
                    mm(i.family_mean_dist)
                ),
            );
        }
    }
    s
}
