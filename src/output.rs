//! Files the command writes: always through a temp file in the target directory and a rename,
//! so a crash or Ctrl-C never leaves a half-written file behind.

use std::io::Write;
use std::path::Path;

use crate::cli::error::{CliError, Result};

/// Write `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |source| CliError::Io {
        action: "write",
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::Builder::new()
        .prefix(".srnpb-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    tmp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// Create a directory and its parents.
pub fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|source| CliError::Io {
        action: "create directory",
        path: path.to_path_buf(),
        source,
    })
}

/// A CSV table built in memory and written in one atomic step.
pub struct Csv {
    writer: csv::Writer<Vec<u8>>,
}

impl Csv {
    /// A table with the given header row.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Result<Csv> {
        let mut csv = Csv {
            writer: csv::Writer::from_writer(Vec::new()),
        };
        csv.row(header)?;
        Ok(csv)
    }

    /// Append one row of fields (already formatted).
    pub fn row<S: AsRef<str>>(&mut self, fields: &[S]) -> Result<()> {
        self.writer
            .write_record(fields.iter().map(|f| f.as_ref()))
            .map_err(csv_error)
    }

    /// The table as text.
    pub fn into_string(self) -> Result<String> {
        let bytes = self
            .writer
            .into_inner()
            .map_err(|e| csv_error(e.into_error().into()))?;
        String::from_utf8(bytes).map_err(|e| CliError::Usage(format!("CSV is not UTF-8: {e}")))
    }

    /// Write the table to `path` atomically.
    pub fn write(self, path: &Path) -> Result<()> {
        write_atomic(path, self.into_string()?.as_bytes())
    }
}

fn csv_error(e: csv::Error) -> CliError {
    CliError::Usage(format!("cannot format CSV: {e}"))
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
}
