//! The one error type of the command: every failure becomes one line on stderr and an exit code.

use std::path::PathBuf;

/// Everything that can make a subcommand fail.
#[derive(thiserror::Error, Debug)]
pub enum CliError {
    /// The network library refused the input or failed.
    #[error(transparent)]
    Core(#[from] srnpb_core::Error),
    /// The simulator refused the input or failed.
    #[error(transparent)]
    Sim(#[from] srnpb_sim::Error),
    /// Imitation refused its input or its walk failed.
    #[error(transparent)]
    Imitate(#[from] srnpb::imitate::Error),
    /// Reading or writing a file failed.
    #[error("cannot {action} {}: {source}", path.display())]
    Io {
        action: &'static str,
        path: PathBuf,
        source: std::io::Error,
    },
    /// A file's content was refused; the message names the file.
    #[error("{}: {message}", path.display())]
    InFile { path: PathBuf, message: String },
    /// An argument is inconsistent with the others or with the model.
    #[error("{0}")]
    Usage(String),
    /// Ctrl-C: the work stopped cleanly; the message says what was (not) written.
    #[error("interrupted by Ctrl-C: {0}")]
    Interrupted(String),
}

/// The command's result type.
pub type Result<T> = std::result::Result<T, CliError>;

impl CliError {
    /// Exit status: 2 for bad arguments, 130 for Ctrl-C (the shell convention), 1 otherwise.
    pub fn exit_code(&self) -> i32 {
        match self {
            CliError::Usage(_) => 2,
            CliError::Interrupted(_)
            | CliError::Core(srnpb_core::Error::Cancelled)
            | CliError::Sim(srnpb_sim::Error::Cancelled)
            | CliError::Imitate(srnpb::imitate::Error::Core(srnpb_core::Error::Cancelled))
            | CliError::Imitate(srnpb::imitate::Error::Sim(srnpb_sim::Error::Cancelled)) => 130,
            _ => 1,
        }
    }

    /// Whether this is a write into a pipe whose reader has gone (`srnpb ... -o - | head -1`):
    /// the reader took what it wanted, an ordinary end of output rather than a failure.
    pub fn is_closed_pipe(&self) -> bool {
        let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(self);
        while let Some(e) = cause {
            if e.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
            {
                return true;
            }
            cause = e.source();
        }
        false
    }

    /// The message as a single line, so scripts can grep stderr.
    pub fn one_line(&self) -> String {
        one_line(&self.to_string())
    }
}

/// Collapse a possibly multi-line message into one line.
pub fn one_line(msg: &str) -> String {
    msg.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl CliError {
    /// Attach the file this error came from, unless the message already names it; a Ctrl-C
    /// stays one (exit 130).
    pub fn in_file(self, path: &std::path::Path) -> CliError {
        let message = self.one_line();
        if self.exit_code() == 130 || message.contains(&path.display().to_string()) {
            self
        } else {
            CliError::InFile {
                path: path.to_path_buf(),
                message,
            }
        }
    }
}

impl CliError {
    /// [`CliError::in_file`] for an error about a walk's values (beyond the network's scale, not
    /// finite), which the file they came from explains; any other error stays as it is.
    pub fn values_in(self, path: &std::path::Path) -> CliError {
        use srnpb_core::Error as E;
        match &self {
            CliError::Core(E::OutOfScale { .. } | E::NonFinite { .. })
            | CliError::Imitate(srnpb::imitate::Error::Core(
                E::OutOfScale { .. } | E::NonFinite { .. },
            )) => self.in_file(path),
            _ => self,
        }
    }
}

/// Shorthand for a usage error.
pub fn usage(msg: impl Into<String>) -> CliError {
    CliError::Usage(msg.into())
}
