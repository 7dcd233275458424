//! The `srnpb` command: simulate walks, train, recognise, generate, and run the paper's experiment.

mod cli;
mod experiment;
mod figures;
mod output;
mod traces;

use clap::Parser;
use clap::error::ErrorKind;

use cli::error::one_line;

fn main() {
    // A bug must still surface as one line, never as a backtrace dump.
    std::panic::set_hook(Box::new(|info| {
        let msg = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!(
            "srnpb: internal error{at}: {} (please report)",
            one_line(&msg)
        );
    }));

    let cli = match cli::Cli::try_parse() {
        Ok(c) => c,
        Err(e) if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) => {
            let _ = e.print();
            return;
        }
        Err(e) if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            eprintln!(
                "srnpb: error: no subcommand: use simulate, train, recognise, generate, imitate or experiment (see srnpb --help)"
            );
            std::process::exit(2);
        }
        Err(e) => {
            // clap's first paragraph names the problem (and any missing arguments); the rest
            // (usage, tips) stays behind --help.
            let text = e.render().to_string();
            let first: Vec<&str> = text
                .trim_start()
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .collect();
            let first = one_line(&first.join(" "));
            eprintln!(
                "srnpb: error: {} (see srnpb --help)",
                first.trim_start_matches("error:").trim()
            );
            std::process::exit(2);
        }
    };
    let result = cli::interrupt::install().and_then(|()| cli::run(cli));
    if let Err(e) = result {
        if e.is_closed_pipe() {
            return;
        }
        eprintln!("srnpb: error: {}", e.one_line());
        std::process::exit(e.exit_code());
    }
}
