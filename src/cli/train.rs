//! `srnpb train`: learn walks, one PB vector per label, and save the model.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};
use srnpb_core::{Config, Encoding, Model, Optimizer, Sequence};

use super::data::{InputArgs, read_recordings, say_resampled};
use super::error::{CliError, Result};
use super::interrupt;
use super::progress::{EVERY, TrainBar};
use super::set;

/// Arguments of `srnpb train`.
#[derive(Args, Debug)]
pub struct TrainArgs {
    /// Walk CSV files (x,y columns), one training sequence each, or long tables with `--id`, or
    /// bags (`.mcap`) with --topic (cut into labelled recordings by --labels).
    #[arg(required = true)]
    pub walks: Vec<PathBuf>,
    /// Labels of the walks, in order (default: the file names without extension); walks given
    /// the same label are recordings of one pattern and share its PB (spaces around each label
    /// are dropped). With `--id`: the one column holding each recording's label (default: the
    /// id).
    #[arg(long, short, value_delimiter = ',')]
    pub label: Vec<String>,
    /// Read each file as one long table of several recordings, told apart by this column.
    #[arg(long)]
    pub id: Option<String>,
    #[command(flatten)]
    pub input: InputArgs,
    /// Named configuration the options below start from.
    #[arg(long, default_value = "default")]
    pub config: String,
    #[command(flatten)]
    pub net: NetArgs,
    /// Unit of the positions (`m`, `mm`, `px`, ...), recorded in the model so that summaries
    /// name it (default: none, "data units").
    #[arg(long)]
    pub unit: Option<String>,
    /// Output model file (JSON).
    #[arg(long, short)]
    pub output: PathBuf,
}

/// Network and training options; each unset one keeps the named configuration's value.
#[derive(Args, Debug, Clone, Default)]
pub struct NetArgs {
    /// Maximum number of epochs.
    #[arg(long)]
    pub epochs: Option<usize>,
    /// Stop once the loss is at or below this value.
    #[arg(long, allow_negative_numbers = true)]
    pub loss_target: Option<f64>,
    /// Hidden (and context) units.
    #[arg(long)]
    pub hidden: Option<usize>,
    /// Parametric-bias units.
    #[arg(long)]
    pub pb: Option<usize>,
    /// Seed of the weight initialisation.
    #[arg(long)]
    pub seed: Option<u64>,
    /// What the network sees of a trajectory.
    #[arg(long, value_enum)]
    pub encoding: Option<EncodingArg>,
    /// Weight optimiser.
    #[arg(long, value_enum)]
    pub optimizer: Option<OptimizerArg>,
    /// Learning rate of the weights (eta_BP).
    #[arg(long, allow_negative_numbers = true)]
    pub eta_bp: Option<f64>,
    /// Learning rate of the PB values (eta_l).
    #[arg(long, allow_negative_numbers = true)]
    pub eta_pb: Option<f64>,
    /// Share of each training piece's last steps fed the network's own output (0 = teacher
    /// forcing, 1 = closed loop after the warm-up).
    #[arg(long, allow_negative_numbers = true)]
    pub closed_loop: Option<f64>,
    /// Recognition window l (steps) stored as the model's default.
    #[arg(long)]
    pub window: Option<usize>,
    /// Recognition rate eta_r stored as the model's default.
    #[arg(long, allow_negative_numbers = true)]
    pub eta_r: Option<f64>,
    /// Sd of fresh Gaussian noise on the training positions every epoch, as a share of the
    /// data's RMS step (0: none).
    #[arg(long, allow_negative_numbers = true)]
    pub train_noise: Option<f64>,
}

/// `--encoding` values.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum EncodingArg {
    /// Scaled absolute positions (the paper).
    Position,
    /// Per-step displacements: independent of where a pattern is walked.
    Displacement,
    /// Displacements in the walker's heading frame: independent of where and in which direction.
    Egocentric,
}

/// `--optimizer` values.
#[derive(ValueEnum, Clone, Copy, Debug)]
pub enum OptimizerArg {
    /// Plain gradient descent (the paper).
    Sgd,
    /// Gradient descent with momentum (the library's constant).
    Momentum,
    /// Adam (the library's constants).
    Adam,
}

impl OptimizerArg {
    /// The core's name of this optimiser.
    fn name(self) -> &'static str {
        match self {
            OptimizerArg::Sgd => "sgd",
            OptimizerArg::Momentum => "momentum",
            OptimizerArg::Adam => "adam",
        }
    }
}

impl NetArgs {
    /// The named configuration with these overrides, validated.
    pub fn config(&self, name: &str) -> Result<Config> {
        let mut c = Config::named(name)?;
        set(&mut c.epochs, self.epochs);
        if self.loss_target.is_some() {
            c.loss_target = self.loss_target;
        }
        set(&mut c.hidden, self.hidden);
        set(&mut c.pb, self.pb);
        set(&mut c.seed, self.seed);
        set(&mut c.eta_bp, self.eta_bp);
        set(&mut c.eta_pb, self.eta_pb);
        set(&mut c.closed_loop, self.closed_loop);
        set(&mut c.window, self.window);
        set(&mut c.eta_r, self.eta_r);
        set(&mut c.train_noise, self.train_noise);
        if let Some(e) = self.encoding {
            c.encoding = match e {
                EncodingArg::Position => Encoding::Position,
                EncodingArg::Displacement => Encoding::Displacement,
                EncodingArg::Egocentric => Encoding::Egocentric,
            };
        }
        if let Some(o) = self.optimizer {
            c.optimizer = Optimizer::named(o.name())?;
        }
        c.validate()?;
        Ok(c)
    }
}

/// Train with a progress bar; Ctrl-C gives `Interrupted` and no model.
pub fn train_with_bar(
    name: &str,
    data: &[(String, Sequence)],
    config: &Config,
    quiet: bool,
    multi: Option<&indicatif::MultiProgress>,
) -> Result<Model> {
    let bar = TrainBar::new(name, config.epochs, quiet, multi);
    let model = srnpb_core::train_with(data, config, EVERY, &mut |p| bar.observe(p));
    bar.finish();
    let model = model?;
    interrupt::check(&format!(
        "training stopped at epoch {} ({name})",
        model.meta().epochs
    ))?;
    Ok(model)
}

/// Run `srnpb train`.
pub fn run(a: &TrainArgs, quiet: bool) -> Result<()> {
    let config = a.net.config(&a.config)?;
    srnpb_core::check_unit(a.unit.as_deref())?;
    // `--label "wave, sine"` means "wave" and "sine": the space after a comma is layout.
    let labels: Vec<String> = a.label.iter().map(|l| l.trim().to_string()).collect();
    let mut walks = read_recordings(&a.walks, &labels, a.id.as_deref(), &a.input.input()?)?;
    // One period for the model: the first walk's, the others brought to it (the core's rule,
    // the same as Python's).
    let settled = srnpb_core::conform_training(walks.iter_mut().map(|w| &mut w.walk))?;
    let period = settled.period;
    if let Some(p) = period {
        for (i, own) in settled.resampled {
            say_resampled(&walks[i].name, own, p, quiet);
        }
    }
    let data: Vec<(String, Sequence)> = walks.into_iter().map(|w| (w.label, w.walk.seq)).collect();
    let start = Instant::now();
    let mut model = train_with_bar("train", &data, &config, quiet, None).map_err(|e| match e {
        CliError::Interrupted(m) => CliError::Interrupted(format!("{m}; nothing written")),
        e => e,
    })?;
    model.set_sample_period(period)?;
    model.set_unit(a.unit.as_deref())?;
    model.save(&a.output)?;
    if quiet {
        return Ok(());
    }
    let meta = model.meta();
    let epochs = match meta.epochs {
        0 => "0 epochs (no epoch beat the untrained model on the held-out recordings)".to_string(),
        n => format!("{n} epochs, final loss {:.4e}", meta.final_loss),
    };
    crate::output::say(&format!(
        "trained {} on {} walk{} in {:.1} s: {epochs} -> {}",
        shown_labels(model.labels()),
        data.len(),
        if data.len() == 1 { "" } else { "s" },
        start.elapsed().as_secs_f64(),
        a.output.display()
    ));
    Ok(())
}

/// Labels as the summary names them: all of a few, the count and both ends of many (a list of
/// 1000 recordings trains 1000 labels).
fn shown_labels(labels: &[String]) -> String {
    const SHOWN: usize = 8;
    if labels.len() <= SHOWN {
        return labels.join(", ");
    }
    format!(
        "{} labels ({}, ..., {})",
        labels.len(),
        labels[..SHOWN - 2].join(", "),
        labels[labels.len() - 1]
    )
}

#[cfg(test)]
mod tests {
    use super::shown_labels;

    #[test]
    fn many_labels_are_counted_not_listed() {
        let few: Vec<String> = ["line", "circle"].map(String::from).to_vec();
        assert_eq!(shown_labels(&few), "line, circle");
        let many: Vec<String> = (0..1000).map(|i| format!("r{i}")).collect();
        assert_eq!(
            shown_labels(&many),
            "1000 labels (r0, r1, r2, r3, r4, r5, ..., r999)"
        );
    }
}
