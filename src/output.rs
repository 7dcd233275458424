//! Files the command writes, all through the core's [`Output`]: regular files via a temp file
//! and a rename (a crash or Ctrl-C never leaves a half-written file), `-` and devices streamed.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use srnpb_core::Output;

use crate::cli::error::{CliError, Result};

/// Write `bytes` to `path` atomically (the core's writer, with the command's error wording).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    srnpb_core::write_atomic(path, bytes).map_err(write_error)
}

static STDOUT_IS_DATA: AtomicBool = AtomicBool::new(false);

/// Notes that `path` is `-`, so the command's messages go to stderr, not into the data.
pub fn claim_stdout(path: &Path) {
    if path.as_os_str() == "-" {
        STDOUT_IS_DATA.store(true, Ordering::SeqCst);
    }
}

/// Print one of the command's messages: on stdout, or on stderr when stdout carries data. A
/// message is no result: a closed or full stdout (`| head -1`, `> /dev/full`) loses it and the
/// command goes on to write its files.
pub fn say(msg: &str) {
    if STDOUT_IS_DATA.load(Ordering::SeqCst) {
        eprintln!("{msg}");
    } else {
        let _ = writeln!(std::io::stdout().lock(), "{msg}");
    }
}

/// Create a directory and its parents.
pub fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|source| CliError::Io {
        action: "create directory",
        path: path.to_path_buf(),
        source,
    })
}

/// A CSV table: built in memory ([`Csv::new`]) or streamed row by row into a file
/// ([`Csv::create`], bounded memory, atomic for regular files).
pub struct Csv<W: Write = Vec<u8>> {
    writer: csv::Writer<W>,
    path: Option<PathBuf>,
}

impl Csv {
    /// A table in memory with the given header row.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Result<Csv> {
        let mut csv = Csv {
            writer: csv::Writer::from_writer(Vec::new()),
            path: None,
        };
        csv.row(header)?;
        Ok(csv)
    }

    /// The table as text.
    pub fn into_string(self) -> Result<String> {
        let bytes = self
            .writer
            .into_inner()
            .map_err(|e| csv_error(e.into_error().into(), None))?;
        String::from_utf8(bytes).map_err(|e| CliError::Usage(format!("CSV is not UTF-8: {e}")))
    }

    /// Write the table to `path` atomically.
    pub fn write(self, path: &Path) -> Result<()> {
        write_atomic(path, self.into_string()?.as_bytes())
    }
}

impl Csv<Output> {
    /// A table streamed to `path` (`-`: stdout) as rows come; nothing replaces the target
    /// until [`Csv::commit`], and dropping the table (an error, Ctrl-C) leaves the old file.
    pub fn create<S: AsRef<str>>(path: &Path, header: &[S]) -> Result<Csv<Output>> {
        let out = Output::create(path).map_err(write_error)?;
        let mut csv = Csv {
            writer: csv::Writer::from_writer(out),
            path: Some(path.to_path_buf()),
        };
        csv.row(header)?;
        Ok(csv)
    }

    /// Finish the file: flush, sync, rename over the target.
    pub fn commit(self) -> Result<()> {
        let path = self.path.clone();
        let out = self
            .writer
            .into_inner()
            .map_err(|e| csv_error(e.into_error().into(), path.as_deref()))?;
        out.commit().map_err(write_error)
    }
}

impl<W: Write> Csv<W> {
    /// Append one row of fields (already formatted).
    pub fn row<S: AsRef<str>>(&mut self, fields: &[S]) -> Result<()> {
        self.writer
            .write_record(fields.iter().map(|f| f.as_ref()))
            .map_err(|e| csv_error(e, self.path.as_deref()))
    }
}

/// The core writer's I/O error with the command's wording.
fn write_error(e: srnpb_core::Error) -> CliError {
    match e {
        srnpb_core::Error::Io { path, source } => CliError::Io {
            action: "write",
            path,
            source,
        },
        other => other.into(),
    }
}

fn csv_error(e: csv::Error, path: Option<&Path>) -> CliError {
    match (e.into_kind(), path) {
        (csv::ErrorKind::Io(source), Some(path)) => CliError::Io {
            action: "write",
            path: path.to_path_buf(),
            source,
        },
        (kind, _) => CliError::Usage(format!("cannot format CSV: {:?}", kind)),
    }
}

/// A measure for a summary line with `digits` decimals, in scientific notation once it is large:
/// a walk in another unit would print hundreds of digits.
pub fn fixed(v: f64, digits: usize) -> String {
    if v.abs() < 1e6 || !v.is_finite() {
        format!("{v:.digits$}")
    } else {
        format!("{v:.digits$e}")
    }
}

/// A float as the shortest text that parses back to the same bits; NaN (no value) as empty.
pub fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_the_file_and_leaves_no_temp() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.csv");
        write_atomic(&path, b"one").unwrap();
        write_atomic(&path, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn writing_into_a_missing_directory_names_the_path() {
        let err = write_atomic(Path::new("/nonexistent-dir-srnpb/x.csv"), b"x").unwrap_err();
        assert!(
            err.to_string().contains("/nonexistent-dir-srnpb/x.csv"),
            "{err}"
        );
    }

    #[test]
    fn csv_quotes_fields_and_round_trips_floats() {
        let mut csv = Csv::new(&["a", "b"]).unwrap();
        csv.row(&["x,y".to_string(), num(0.1 + 0.2)]).unwrap();
        csv.row(&["z".to_string(), num(f64::NAN)]).unwrap();
        let text = csv.into_string().unwrap();
        assert_eq!(text, "a,b\n\"x,y\",0.30000000000000004\nz,\n");
        assert_eq!("0.30000000000000004".parse::<f64>().unwrap(), 0.1 + 0.2);
    }

    #[test]
    fn summaries_print_large_measures_short() {
        assert_eq!(fixed(0.12345, 4), "0.1235");
        assert_eq!(fixed(2.2e160, 4), "2.2000e160");
        assert_eq!(fixed(f64::NAN, 3), "NaN");
    }
}
