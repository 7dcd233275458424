//! The `srnpb` command line: argument layout (clap) and dispatch to the subcommands.

pub mod classify;
pub mod data;
pub mod error;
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

/// The subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Walk a path with the simulated legged walker and record its trajectory (CSV).
    Simulate(simulate::SimulateArgs),
    /// Train a model on walks (CSV files with x,y columns), one PB vector per label.
    Train(train::TrainArgs),
    /// Recognise a walk online: PB, prediction and label at every step.
    #[command(visible_alias = "recognize")]
    Recognise(recognise::RecogniseArgs),
    /// Label whole recordings (any scale, rate and speed) with the trained pattern they are.
    Classify(classify::ClassifyArgs),
    /// Generate a trajectory in closed loop from a trained pattern's PB (or a given PB vector).
    Generate(generate::GenerateArgs),
    /// Recognise another walker's walk and walk it with walker B from its own start pose.
    Imitate(imitate::ImitateArgs),
    /// Recognise the start of a walk online, then forecast where it goes in closed loop.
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

/// Run the parsed command.
pub fn run(cli: Cli) -> Result<()> {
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
