//! `srnpb recognise`: online recognition of a walk with a trained model.
//!
//! A walk file is streamed: read, recognised and written one row at a time, in memory that does
//! not grow with its length. Only a walk that must be resampled to the model's sample period,
//! one from standard input that needs its period checked, or one drawn with `--plot` is held
//! in memory whole.

use std::collections::BTreeMap;
use std::path::PathBuf;

use clap::Args;

use srnpb_core::{Model, Sequence, needs_resampling};
use srnpb_sim::bag::ResultBag;
use srnpb_sim::{CsvOptions, RowStream};

use super::data::{
    InputArgs, ReadFor, Walk, is_bag, is_mcap, label_of, load_model, read_placed_walk_for,
    warn_if_foreign,
};
use super::error::{CliError, Result, usage};
use super::interrupt;
use super::recogniser::RecogniserArgs;
use crate::figures::pb_trace;
use crate::output::{fixed, num};
use crate::traces::RecognitionTrace;

/// Arguments of `srnpb recognise`.
#[derive(Args, Debug)]
pub struct RecogniseArgs {
    /// Trained model (JSON from `srnpb train`).
    pub model: PathBuf,
    /// Walk to recognise (CSV with x,y columns, or a bag `.mcap` with --topic).
    pub walk: PathBuf,
    /// How the walk is recognised.
    #[command(flatten)]
    pub recogniser: RecogniserArgs,
    /// Per-step trace CSV: position, prediction, PB, label, confidences; or, for a name ending
    /// in `.mcap`, a ROS 2 bag of the observed poses, predictions, labels, confidences and PB
    /// (topics `/srnpb/...`, in the walk's frame and at its stamps).
    #[arg(long, short)]
    pub output: Option<PathBuf>,
    /// Also draw the PB outputs over the steps (SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Use the walk at its own sample period even when the model was trained at another.
    #[arg(long)]
    pub no_resample: bool,
    #[command(flatten)]
    pub input: InputArgs,
}

/// Where the rows come from: the file as it is read, or a walk read (and resampled) whole.
enum Rows {
    Stream(Box<RowStream>),
    Memory { walk: Walk, next: usize },
}

impl Rows {
    /// The next row: its time (None for an untimed walk) and its position.
    fn next(&mut self) -> Result<Option<(Option<f64>, [f64; 2])>> {
        match self {
            Rows::Stream(s) => {
                let untimed = s.untimed();
                Ok(s.next_row()?
                    .map(|r| ((!untimed).then_some(r.t), [r.x, r.y])))
            }
            Rows::Memory { walk, next } => {
                let t = *next;
                if t >= walk.seq.len() {
                    return Ok(None);
                }
                *next += 1;
                let row = walk.seq.row(t);
                let time = walk.times.as_ref().map(|times| times[t]);
                Ok(Some((time, [row[0], row[1]])))
            }
        }
    }
}

/// Where the steps go: a CSV trace, or a bag (`-o out.mcap`).
enum Trace<'a> {
    Csv(Box<RecognitionTrace<'a>>),
    Bag(Box<ResultBag>),
}

/// Rows of a walk looked at to warn that its steps are far from the model's.
const PROBE_ROWS: usize = 200;

/// Most distinct step lengths the first pass keeps count of; a walk with more (a jittery clock)
/// is read whole, so the pass stays bounded.
const MAX_DISTINCT_STEPS: usize = 100_000;

/// The median step of the times `stream` yields, as `sample_period` gives it, from counts of
/// each distinct step (a recorder's clock has few); NaN without steps, None past
/// [`MAX_DISTINCT_STEPS`].
fn median_step(stream: &mut RowStream) -> Result<Option<f64>> {
    // Positive floats order as their bits do, so the map iterates from the shortest step.
    let mut counts: BTreeMap<u64, usize> = BTreeMap::new();
    let (mut last, mut steps) = (None, 0usize);
    while let Some(row) = stream.next_row()? {
        if let Some(prev) = last {
            let step: f64 = row.t - prev;
            *counts.entry(step.to_bits()).or_insert(0) += 1;
            steps += 1;
            if counts.len() > MAX_DISTINCT_STEPS {
                return Ok(None);
            }
        }
        last = Some(row.t);
    }
    let nth = |k: usize| -> f64 {
        let mut seen = 0;
        for (&bits, &c) in &counts {
            seen += c;
            if seen > k {
                return f64::from_bits(bits);
            }
        }
        f64::NAN
    };
    let mid = steps / 2;
    Ok(Some(if steps == 0 {
        f64::NAN
    } else if steps % 2 == 1 {
        nth(mid)
    } else {
        nth(mid - 1) / 2.0 + nth(mid) / 2.0
    }))
}

/// Whether the walk file can be streamed for `model`: no plot, and no resampling needed (its
/// median step, from a first pass over the times only, within 1 % of the model's period).
fn streamable(a: &RecogniseArgs, model: &Model, csv: &CsvOptions) -> Result<bool> {
    // A result bag is placed in the walk's frame and at its stamps, which its header holds.
    if a.plot.is_some() || a.output.as_deref().is_some_and(is_mcap) {
        return Ok(false);
    }
    let Some(period) = model.sample_period().filter(|_| !a.no_resample) else {
        return Ok(true);
    };
    if a.walk.as_os_str() == "-" {
        return Ok(false);
    }
    let mut stream = RowStream::open(&a.walk, csv.delimiter, csv.time_unit)?;
    if stream.untimed() {
        return Ok(true);
    }
    Ok(match median_step(&mut stream)? {
        Some(step) => step.is_nan() || !needs_resampling(step, period),
        None => false,
    })
}

/// Run `srnpb recognise`.
pub fn run(a: &RecogniseArgs, quiet: bool) -> Result<()> {
    let model = load_model(&a.model)?;
    if model.dim() != 2 {
        return Err(usage(format!(
            "the model expects {} coordinates per row; walk files have 2 (x, y)",
            model.dim()
        )));
    }
    let input = a.input.input()?;
    let csv = input.csv.clone();
    let in_file = |e: CliError| e.in_file(&a.walk);
    let (mut rows, origin) = if !is_bag(&a.walk)? && streamable(a, &model, &csv).map_err(in_file)? {
        let stream = RowStream::open(&a.walk, csv.delimiter, csv.time_unit)
            .map_err(|e| in_file(e.into()))?;
        (Rows::Stream(Box::new(stream)), None)
    } else {
        let how = ReadFor {
            input,
            keep_rate: a.no_resample,
            quiet,
        };
        let (walk, origin) = read_placed_walk_for(&a.walk, &model, &how)?;
        (Rows::Memory { walk, next: 0 }, Some(origin))
    };
    let opts = a.recogniser.options()?;
    let window = opts.window.unwrap_or(model.config().window);
    let labels = model.labels();
    let mut rec = model.recogniser(&opts)?;
    let n_pb = rec.pb().len();
    let mut trace = match (&a.output, origin) {
        (Some(out), Some(origin)) if is_mcap(out) => {
            Some(Trace::Bag(Box::new(ResultBag::create(out, origin)?)))
        }
        (Some(out), _) => Some(Trace::Csv(Box::new(RecognitionTrace::create(
            out, n_pb, labels,
        )?))),
        (None, _) => None,
    };
    let cancel = interrupt::cancel();
    // What the summary needs, gathered as the rows pass: per-label counts of the steps after
    // the first window, the one-step squared errors, the last label.
    let mut after_window = vec![0usize; labels.len()];
    let mut squares = [0.0f64; 2];
    let (mut n, mut last, mut pred) = (0usize, None, [0.0f64; 2]);
    let mut plotted = Vec::new();
    // The first rows of a streamed walk tell a walk in another unit (one read whole was
    // looked at as it was read).
    let streamed = matches!(rows, Rows::Stream(_));
    let mut probe = Vec::new();
    while let Some((t, xy)) = rows.next().map_err(in_file)? {
        cancel.check()?;
        if streamed && n < PROBE_ROWS {
            probe.extend_from_slice(&xy);
            if n + 1 == PROBE_ROWS {
                warn_if_foreign(
                    &a.walk,
                    &model,
                    &Sequence::new(2, std::mem::take(&mut probe))?,
                );
            }
        }
        rec.observe(&xy).map_err(|e| in_file(e.into()))?;
        if n > 0 {
            // Summed in row order, as `one_step_rmse` sums: the same bits.
            for k in 0..2 {
                squares[k] += (xy[k] - pred[k]) * (xy[k] - pred[k]);
            }
        }
        pred.copy_from_slice(&rec.prediction()[..2]);
        let near = rec.nearest();
        if n >= window {
            after_window[near.label] += 1;
        }
        match &mut trace {
            Some(Trace::Csv(csv)) => {
                let t = t.map_or_else(|| n.to_string(), num);
                csv.push(t, &xy, &pred, rec.pb(), &near)?;
            }
            Some(Trace::Bag(bag)) => {
                let confidence = near.confidence[near.label];
                let t = t.unwrap_or(n as f64);
                bag.step(t, xy, pred, rec.pb(), &labels[near.label], confidence)?;
            }
            None => {}
        }
        if a.plot.is_some() {
            plotted.extend_from_slice(rec.pb());
        }
        last = Some(near);
        n += 1;
    }
    let Some(near) = last else {
        return Err(usage(format!("{} has no rows", a.walk.display())));
    };
    if !probe.is_empty() {
        warn_if_foreign(&a.walk, &model, &Sequence::new(2, probe)?);
    }
    if n < 2 {
        return Err(in_file(
            srnpb_core::Error::TooShort {
                label: String::new(),
                len: n,
                min: 2,
            }
            .into(),
        ));
    }
    match trace {
        Some(Trace::Csv(csv)) => csv.commit()?,
        Some(Trace::Bag(bag)) => bag.commit()?,
        None => {}
    }
    if let Some(svg) = &a.plot {
        let title = format!("PB outputs while recognising {}", label_of(&a.walk));
        pb_trace(svg, &title, n_pb, &plotted, n, &[])?;
    }
    if quiet {
        return Ok(());
    }
    let name = &labels[near.label];
    let confidence = near.confidence[near.label];
    let counted: usize = after_window.iter().sum();
    let share = if counted == 0 {
        format!("the walk has {n} rows, no steps after the first {window} to count")
    } else {
        format!(
            "{:.0}% of steps after the first {window}",
            100.0 * after_window[near.label] as f64 / counted as f64
        )
    };
    let rmse = squares.map(|s| (s / (n - 1) as f64).sqrt());
    crate::output::say(&format!(
        "recognised {}: {name} (confidence {confidence:.2}; {share}; \
         one-step RMSE x {}, y {} {}){}",
        a.walk.display(),
        fixed(rmse[0], 4),
        fixed(rmse[1], 4),
        model.unit_or_default(),
        a.output
            .as_ref()
            .map(|p| format!(" -> {}", p.display()))
            .unwrap_or_default()
    ));
    Ok(())
}
