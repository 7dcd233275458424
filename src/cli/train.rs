//! `srnpb train`: learn walks, one PB vector per label, and save the model.

use std::path::PathBuf;
use std::time::Instant;

use clap::{Args, ValueEnum};
use srnpb_core::{Config, Encoding, Model, Optimizer, Sequence};

use super::data::{label_of, read_walk};
use super::error::{CliError, Result, usage};
use super::interrupt;
use super::progress::{EVERY, TrainBar};
use super::set;

/// Arguments of `srnpb train`.
#[derive(Args, Debug)]
pub struct TrainArgs {
    /// Walk CSV files (x,y columns in metres), one training sequence each.
    #[arg(required = true)]
    pub walks: Vec<PathBuf>,
    /// Labels of the walks, in order (default: the file names without extension); walks given
    /// the same label are recordings of one pattern and share its PB.
    #[arg(long, short, value_delimiter = ',')]
    pub label: Vec<String>,
    /// Named configuration the options below start from.
    #[arg(long, default_value = "default")]
    pub config: String,
    #[command(flatten)]
    pub net: NetArgs,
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
        "training {name} stopped at epoch {}",
        model.meta().epochs
    ))?;
    Ok(model)
}

/// Run `srnpb train`.
pub fn run(a: &TrainArgs, quiet: bool) -> Result<()> {
    if !a.label.is_empty() && a.label.len() != a.walks.len() {
        return Err(usage(format!(
            "{} labels for {} walk files: give one label per file or none",
            a.label.len(),
            a.walks.len()
        )));
    }
    let config = a.net.config(&a.config)?;
    let mut walks = a
        .walks
        .iter()
        .map(|path| read_walk(path))
        .collect::<Result<Vec<_>>>()?;
    // One period for the model: the first walk's, the others brought to it. A single walk
    // without times leaves the period unknown, as guessing it would mislead recognition.
    let period = match walks.first() {
        Some(first) if walks.iter().all(|w| w.times.is_some()) => first.period()?,
        _ => None,
    };
    if let Some(p) = period {
        for (walk, path) in walks.iter_mut().zip(&a.walks).skip(1) {
            walk.conform(path, p)?;
        }
    }
    let data: Vec<(String, Sequence)> = walks
        .into_iter()
        .zip(&a.walks)
        .enumerate()
        .map(|(i, (walk, path))| {
            let label = a.label.get(i).cloned().unwrap_or_else(|| label_of(path));
            (label, walk.seq)
        })
        .collect();
    let start = Instant::now();
    let mut model = train_with_bar("train", &data, &config, quiet, None).map_err(|e| match e {
        CliError::Interrupted(m) => CliError::Interrupted(format!("{m}; nothing written")),
        e => e,
    })?;
    model.set_sample_period(period)?;
    model.save(&a.output)?;
    let meta = model.meta();
    println!(
        "trained {} on {} walk{} in {:.1} s: {} epochs, final loss {:.4e} -> {}",
        model.labels().join(", "),
        data.len(),
        if data.len() == 1 { "" } else { "s" },
        start.elapsed().as_secs_f64(),
        meta.epochs,
        meta.final_loss,
        a.output.display()
    );
    Ok(())
}
