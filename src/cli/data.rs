//! Walk files in, sequences out: the bridge between the simulator's CSV and the network.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use srnpb_core::{Model, Sequence, TimeUnit, Timed};
use srnpb_sim::bag::{BagQuery, Origin, read_bag};
use srnpb_sim::{CsvOptions, Recording, Trajectory};

use super::error::{CliError, Result, usage};

/// How input CSV files are read.
#[derive(Args, Debug, Clone)]
pub struct InputArgs {
    /// Field delimiter of the input CSV files (one ASCII character; `\t` for tabs).
    #[arg(long, default_value = ",")]
    pub delimiter: String,
    /// Unit of the time column (default: what its name says, `t_ms` milliseconds, else seconds).
    #[arg(long, value_enum)]
    pub time_unit: Option<TimeUnitArg>,
    #[command(flatten)]
    pub bag: BagArgs,
}

/// Which recording of a ROS 2 bag (`.mcap`) is read.
#[derive(Args, Debug, Clone, Default)]
pub struct BagArgs {
    /// Topic of the poses in a bag: geometry_msgs/msg/PoseStamped, PoseWithCovarianceStamped,
    /// PointStamped, nav_msgs/msg/Odometry, or tf2_msgs/msg/TFMessage with --child-frame.
    #[arg(long)]
    pub topic: Option<String>,
    /// On a TF topic: the frame whose positions are the recording.
    #[arg(long)]
    pub child_frame: Option<String>,
    /// On a TF topic: the frame they are in (default: the child frame's one parent).
    #[arg(long)]
    pub parent_frame: Option<String>,
    /// A std_msgs/msg/String topic holding the current label: the bag is cut into one labelled
    /// training recording per stretch of one label.
    #[arg(long)]
    pub labels: Option<String>,
    /// Seconds after the topic's first pose where the recording starts.
    #[arg(long, allow_negative_numbers = true)]
    pub from: Option<f64>,
    /// Seconds after the topic's first pose where it ends (inclusive).
    #[arg(long, allow_negative_numbers = true)]
    pub to: Option<f64>,
}

impl BagArgs {
    /// The query these options ask of a bag (an empty topic when none was given).
    pub fn query(&self) -> BagQuery {
        BagQuery {
            topic: self.topic.clone().unwrap_or_default(),
            child_frame: self.child_frame.clone(),
            parent_frame: self.parent_frame.clone(),
            labels: self.labels.clone(),
            start: self.from,
            end: self.to,
        }
    }

    /// Whether any bag option was given.
    fn given(&self) -> bool {
        self.topic.is_some()
            || self.child_frame.is_some()
            || self.parent_frame.is_some()
            || self.labels.is_some()
            || self.from.is_some()
            || self.to.is_some()
    }
}

/// How input files are read: CSV options, and what to take of a bag.
#[derive(Clone, Debug)]
pub struct Input {
    /// Delimiter and time unit of CSV files.
    pub csv: CsvOptions,
    /// The topic (and frames, labels, time range) of bags; unused for CSV files.
    pub bag: BagQuery,
    /// Whether a bag option was given (refused for a CSV file).
    bag_given: bool,
}

/// Whether `path` names a bag to read: an `.mcap` file (a `.db3` one is refused with what to
/// do).
pub fn is_bag(path: &Path) -> Result<bool> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("db3"))
    {
        return Err(usage(format!(
            "{}: a sqlite3 bag; convert it to MCAP first (`ros2 bag convert`, see the README's \
             \"From a robot\")",
            path.display()
        )));
    }
    Ok(is_mcap(path))
}

/// Whether `path` ends in `.mcap`: an output of that name is written as a bag.
pub fn is_mcap(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("mcap"))
}

/// The recordings `input` asks of the bag at `path` (one, or one per label with a label
/// topic); errors name the file.
pub fn read_bag_recordings(path: &Path, input: &Input) -> Result<Vec<Recording>> {
    if input.bag.topic.is_empty() {
        return Err(usage(format!(
            "{} is a bag: name the topic of the poses with --topic",
            path.display()
        )));
    }
    read_bag(path, &input.bag, &super::interrupt::cancel())
        .map_err(|e| CliError::from(e).in_file(path))
}

/// `--time-unit` values.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum TimeUnitArg {
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
}

impl InputArgs {
    /// The delimiter as the byte the CSV reader takes.
    pub fn delimiter(&self) -> Result<u8> {
        match self.delimiter.as_str() {
            "\\t" | "\t" => Ok(b'\t'),
            d if d.len() == 1 && d.is_ascii() && d != "\"" && d != "#" => Ok(d.as_bytes()[0]),
            d => Err(usage(format!(
                "--delimiter: expected one ASCII character other than '\"' and '#', got {d:?}"
            ))),
        }
    }

    /// How input files are read: the CSV options and the bag query.
    pub fn input(&self) -> Result<Input> {
        Ok(Input {
            csv: self.csv()?,
            bag: self.bag.query(),
            bag_given: self.bag.given(),
        })
    }

    /// How the CSV reader reads these files: delimiter and time unit.
    pub fn csv(&self) -> Result<CsvOptions> {
        Ok(CsvOptions {
            delimiter: self.delimiter()?,
            time_unit: self.time_unit.map(|u| match u {
                TimeUnitArg::S => TimeUnit::Seconds,
                TimeUnitArg::Ms => TimeUnit::Milliseconds,
            }),
            ..CsvOptions::default()
        })
    }
}

/// A training recording: its label, a name for messages, and its rows.
pub struct Labelled {
    /// The PB it trains.
    pub label: String,
    /// The file, or `file[id]` for a recording of a long table.
    pub name: PathBuf,
    /// Positions and times.
    pub walk: Walk,
}

/// The recordings of `files`: one per file (labels from `labels`, one per file, or the file
/// names), or with `id` every file is a long table split by that column, labelled by the one
/// column named in `labels` or, without it, by the id. The recordings of a label come together,
/// the labels in the order they first appear: the order of `srnpb.train`'s dict label ->
/// recordings (and of `srnpb.from_frame`), so that both train the same model.
pub fn read_recordings(
    files: &[PathBuf],
    labels: &[String],
    id: Option<&str>,
    input: &Input,
) -> Result<Vec<Labelled>> {
    let mut recordings = read_in_file_order(files, labels, id, input)?;
    let mut first: HashMap<String, usize> = HashMap::new();
    for (i, r) in recordings.iter().enumerate() {
        first.entry(r.label.clone()).or_insert(i);
    }
    // Stable: a label's recordings keep their order, and the first recording stays first.
    recordings.sort_by_key(|r| first[&r.label]);
    Ok(recordings)
}

fn read_in_file_order(
    files: &[PathBuf],
    labels: &[String],
    id: Option<&str>,
    input: &Input,
) -> Result<Vec<Labelled>> {
    let csv = &input.csv;
    if let Some(topic) = &input.bag.labels {
        if !labels.is_empty() || id.is_some() {
            return Err(usage(format!(
                "--labels {topic} labels the bags' recordings: give no --label or --id with it"
            )));
        }
        let mut out = Vec::new();
        for path in files {
            if !is_bag(path)? {
                return Err(usage(format!(
                    "--labels names a label topic of bags, and {} is not one (.mcap)",
                    path.display()
                )));
            }
            for (k, rec) in read_bag_recordings(path, input)?.into_iter().enumerate() {
                let name = PathBuf::from(format!("{}[{} {k}]", path.display(), input.bag.topic));
                out.push(Labelled {
                    label: rec.label.unwrap_or_default(),
                    walk: walk_of(&rec.trajectory).map_err(|e| e.in_file(&name))?,
                    name,
                });
            }
        }
        return Ok(out);
    }
    let Some(id) = id else {
        if !labels.is_empty() && labels.len() != files.len() {
            return Err(usage(format!(
                "{} labels for {} walk files: give one label per file or none",
                labels.len(),
                files.len()
            )));
        }
        return files
            .iter()
            .enumerate()
            .map(|(i, path)| {
                Ok(Labelled {
                    label: labels.get(i).cloned().unwrap_or_else(|| label_of(path)),
                    name: path.clone(),
                    walk: read_walk(path, input)?,
                })
            })
            .collect();
    };
    if labels.len() > 1 {
        return Err(usage(format!(
            "with --id, --label names the one label column, got {labels:?}"
        )));
    }
    let opts = CsvOptions {
        id: Some(id.to_string()),
        label: labels.first().cloned(),
        ..csv.clone()
    };
    let mut out = Vec::new();
    for path in files {
        let table =
            Trajectory::read_table(path, &opts).map_err(|e| CliError::from(e).in_file(path))?;
        for rec in table {
            let name = PathBuf::from(format!("{}[{}]", path.display(), rec.id));
            out.push(Labelled {
                label: rec.label.unwrap_or_else(|| rec.id.clone()),
                walk: walk_of(&rec.trajectory).map_err(|e| e.in_file(&name))?,
                name,
            });
        }
    }
    Ok(out)
}

/// A walk as read: its positions and, when the file had a time column, their seconds.
pub type Walk = Timed;

/// Say on stdout that `path` was resampled from `own` to `period` (seconds), unless `quiet`.
pub fn say_resampled(path: &Path, own: f64, period: f64, quiet: bool) {
    if !quiet {
        crate::output::say(&format!(
            "resampled {} from {:.1} ms to {:.1} ms steps",
            path.display(),
            1e3 * own,
            1e3 * period
        ));
    }
}

/// How a walk is read for a model: its CSV and bag options, whether to keep its own sample
/// period, and whether to stay silent about resampling.
#[derive(Clone, Debug)]
pub struct ReadFor {
    /// Delimiter and time unit, topic of a bag.
    pub input: Input,
    /// Keep the walk's own sample period.
    pub keep_rate: bool,
    /// No message on stdout.
    pub quiet: bool,
}

/// Read a walk and bring it to `model`'s sample period, unless `keep_rate` or the model has none;
/// a walk whose steps are far from the model's training steps is warned about.
pub fn read_walk_for(path: &Path, model: &Model, how: &ReadFor) -> Result<Walk> {
    Ok(read_placed_walk_for(path, model, how)?.0)
}

/// [`read_walk_for`], with where the walk is placed (for results written as a bag).
pub fn read_placed_walk_for(path: &Path, model: &Model, how: &ReadFor) -> Result<(Walk, Origin)> {
    let traj = read_trajectory(path, &how.input)?;
    let origin = Origin::of(&traj);
    let mut walk = walk_of(&traj).map_err(|e| e.in_file(path))?;
    if !how.keep_rate
        && let Some(own) = walk
            .conform_to(model)
            .map_err(|e| CliError::from(e).in_file(path))?
        && let Some(p) = model.sample_period()
    {
        say_resampled(path, own, p, how.quiet);
    }
    warn_if_foreign(path, model, &walk.seq);
    Ok((walk, origin))
}

/// Warn on stderr when the steps of `seq` (from `path`) are far from the model's training
/// steps: most likely another unit.
pub fn warn_if_foreign(path: &Path, model: &Model, seq: &Sequence) {
    if let Some(ratio) = model.foreign_steps(seq) {
        eprintln!(
            "srnpb: warning: {}: its steps are {ratio:.2e} times as long as the model's training \
             steps: is it in another unit than the model's ({})? The results will mean nothing",
            path.display(),
            model.unit_or_default()
        );
    }
}

/// Read a walk (any CSV with x,y columns, optionally times, or a bag's topic); errors name the
/// file.
pub fn read_walk(path: &Path, input: &Input) -> Result<Walk> {
    walk_of(&read_trajectory(path, input)?).map_err(|e| e.in_file(path))
}

/// Read one recording (a CSV walk or a bag's topic) whole, with its metadata.
pub fn read_trajectory(path: &Path, input: &Input) -> Result<Trajectory> {
    if is_bag(path)? {
        if let Some(topic) = &input.bag.labels {
            return Err(usage(format!(
                "--labels {topic} cuts training recordings; this command reads one recording \
                 (use --from/--to for a part of the bag)"
            )));
        }
        return Ok(read_bag_recordings(path, input)?.remove(0).trajectory);
    }
    if input.bag_given {
        return Err(usage(format!(
            "--topic, --labels, --from, --to and the frames apply to bags (.mcap), and {} is \
             not one",
            path.display()
        )));
    }
    Trajectory::read_table(path, &input.csv)
        .map(|mut table| table.remove(0).trajectory)
        .map_err(|e| CliError::from(e).in_file(path))
}

/// A trajectory's positions, and its times unless it had none.
fn walk_of(traj: &Trajectory) -> Result<Walk> {
    let times = (!traj.meta.untimed).then(|| traj.t.clone());
    Ok(Timed::new(walk_sequence(traj)?, times)?)
}

/// Load a model file; errors name the file, and a file without a checksum is warned about.
pub fn load_model(path: &Path) -> Result<Model> {
    let model = Model::load(path).map_err(|e| CliError::from(e).in_file(path))?;
    if model.unchecked() {
        eprintln!(
            "srnpb: warning: {}: a version 2 model file, without a checksum: loaded unchecked, so \
             damage or an edit went unnoticed; train it again, or load and save it in Python \
             (srnpb.load(path).save(path)) to seal it with one",
            path.display()
        );
    }
    Ok(model)
}

/// A trajectory's ground-plane positions as a sequence.
pub fn walk_sequence(traj: &Trajectory) -> Result<Sequence> {
    Ok(Sequence::from_xy(&traj.xy())?)
}

/// The default label of a walk file: its name without directory and extension.
pub fn label_of(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A sequence's rows as (x, y) points for plots; the first two coordinates.
pub fn points(seq: &Sequence) -> Vec<[f64; 2]> {
    (0..seq.len())
        .map(|t| {
            let r = seq.row(t);
            [r[0], r.get(1).copied().unwrap_or(0.0)]
        })
        .collect()
}
