//! The `srnpb` command line: argument layout (clap) and dispatch to the subcommands.

pub mod classify;
pub mod data;
pub mod error;
pub mod files;
pub mod forecast;
pub mod generate;
pub mod imitate;
pub mod interrupt;
pub mod progress;
pub mod recognise;
pub mod recogniser;
pub mod simulate;
pub mod train;
pub mod walker;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

use error::Result;

/// Learn, recognise and predict walking trajectories with a simple recurrent network with
/// parametric bias (SRNPB, Zhong, Weber & Wermter 2011).
#[derive(Parser, Debug)]
#[command(name = "srnpb", version, about, propagate_version = true)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
    /// No progress bars and no summary lines on stdout (errors still go to stderr).
    #[arg(long, short, global = true)]
    pub quiet: bool,
}

/// How every subcommand's file arguments read, under its `--help`.
const FILES_HELP: &str = "Files: `-` as an input is standard input (at most one input per \
command), as an output standard output (at most one output). An output may not be one of the \
inputs or another output: that is refused before any work.";

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Walk a path with the simulated legged walker and record its trajectory (CSV).
    #[command(after_help = FILES_HELP)]
    Simulate(simulate::SimulateArgs),
    /// Train a model on walks (CSV files with x,y columns), one PB vector per label.
    #[command(after_help = FILES_HELP)]
    Train(train::TrainArgs),
    /// Recognise a walk online: PB, prediction and label at every step.
    #[command(visible_alias = "recognize", after_help = FILES_HELP)]
    Recognise(recognise::RecogniseArgs),
    /// Label whole recordings (any scale, rate and speed) with the trained pattern they are.
    #[command(after_help = FILES_HELP)]
    Classify(classify::ClassifyArgs),
    /// Generate a trajectory in closed loop from a trained pattern's PB (or a given PB vector).
    #[command(after_help = FILES_HELP)]
    Generate(generate::GenerateArgs),
    /// Recognise another walker's walk and walk it with walker B from its own start pose.
    #[command(after_help = FILES_HELP)]
    Imitate(imitate::ImitateArgs),
    /// Recognise the start of a walk online, then forecast where it goes in closed loop.
    #[command(after_help = FILES_HELP)]
    Forecast(forecast::ForecastArgs),
    /// Run the paper's experiment end to end and write tables and figures.
    Experiment(ExperimentArgs),
}

/// Arguments of `srnpb experiment`.
#[derive(Args, Debug)]
pub struct ExperimentArgs {
    /// Directory for every result (created if missing).
    #[arg(long, short, default_value = "results")]
    pub out: PathBuf,
    /// Seconds instead of minutes: 200 epochs, every step the same (for CI).
    #[arg(long)]
    pub quick: bool,
    /// Seed of the walker and of the networks.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// Override `field` with an option's value when it was given.
pub fn set<T>(field: &mut T, value: Option<T>) {
    if let Some(v) = value {
        *field = v;
    }
}

/// The files `command` reads and writes.
fn files(command: &Command) -> files::Files<'_> {
    let f = files::Files::default();
    match command {
        Command::Simulate(a) => f
            .input("path file", a.path.as_deref().map(std::path::Path::new))
            .input("--points", a.points.as_deref())
            .output("-o", Some(&a.output))
            .output("--plot", a.plot.as_deref()),
        Command::Train(a) => f.inputs("walk", &a.walks).output("-o", Some(&a.output)),
        Command::Recognise(a) => f
            .input("model", Some(&a.model))
            .input("walk", Some(&a.walk))
            .output("-o", a.output.as_deref())
            .output("--plot", a.plot.as_deref()),
        Command::Generate(a) => f
            .input("model", Some(&a.model))
            .input("--like", a.like.as_deref())
            .input("--primer", a.primer.as_deref())
            .output("-o", Some(&a.output))
            .output("--plot", a.plot.as_deref()),
        Command::Forecast(a) => f
            .input("model", Some(&a.model))
            .input("walk", Some(&a.walk))
            .output("-o", Some(&a.output)),
        Command::Imitate(a) => f
            .input("model", Some(&a.model))
            .input("walk", Some(&a.observed))
            .output("-o", Some(&a.output))
            .output("--plot", a.plot.as_deref()),
        Command::Classify(a) => f
            .input("model", Some(&a.model))
            .inputs("recording", &a.recordings)
            .output("-o", a.output.as_deref()),
        Command::Experiment(_) => f,
    }
}

/// Run the parsed command.
pub fn run(cli: Cli) -> Result<()> {
    files(&cli.command).check()?;
    let quiet = cli.quiet;
    let data_out = match &cli.command {
        Command::Simulate(a) => Some(&a.output),
        Command::Train(a) => Some(&a.output),
        Command::Recognise(a) => a.output.as_ref(),
        Command::Generate(a) => Some(&a.output),
        Command::Forecast(a) => Some(&a.output),
        Command::Imitate(a) => Some(&a.output),
        Command::Classify(a) => a.output.as_ref(),
        Command::Experiment(_) => None,
    };
    if let Some(path) = data_out {
        crate::output::claim_stdout(path);
    }
    match cli.command {
        Command::Simulate(a) => simulate::run(&a, quiet),
        Command::Train(a) => train::run(&a, quiet),
        Command::Imitate(a) => imitate::run(&a, quiet),
        Command::Recognise(a) => recognise::run(&a, quiet),
        Command::Generate(a) => generate::run(&a, quiet),
        Command::Forecast(a) => forecast::run(&a, quiet),
        Command::Classify(a) => classify::run(&a, quiet),
        Command::Experiment(a) => crate::experiment::run(&a, quiet),
    }
}
