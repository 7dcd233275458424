//! One recording's rows read from a file or stdin as they come, in bounded memory: the reader of
//! [`crate::csv`] (same header rules, columns, numbers and messages) without holding the file.

use std::io::{BufRead, BufReader, Cursor, Read};

use std::path::Path;

use crate::csv::{MAGIC, csv_err, find_columns, from_csv_error, header_line, number, time_unit_of};
use crate::{Error, Metadata, Result};
use srnpb_core::TimeUnit;

/// Longest line accepted, bytes: a file without line breaks (`/dev/zero`, a binary) is refused
/// instead of buffered whole.
pub const MAX_LINE: usize = 1 << 20;

/// One row of a walk: time (the sample index when the file has no time column) and position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Row {
    /// Seconds, or the row's index for an untimed file.
    pub t: f64,
    /// Metres (or the file's unit).
    pub x: f64,
    /// Metres (or the file's unit).
    pub y: f64,
}

/// Refuses NUL bytes (binary data) and lines over [`MAX_LINE`] bytes while passing bytes on.
struct Guard<R> {
    inner: R,
    line: usize,
}

impl<R: Read> Read for Guard<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.inner.read(buf)?;
        for &b in &buf[..n] {
            if b == 0 {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    "binary data (a NUL byte), not a CSV file",
                ));
            }
            self.line = if b == b'\n' { 0 } else { self.line + 1 };
            if self.line > MAX_LINE {
                return Err(std::io::Error::new(
                    std::io::ErrorKind::InvalidData,
                    format!("a line longer than {MAX_LINE} bytes"),
                ));
            }
        }
        Ok(n)
    }
}

type Source = std::io::Chain<Cursor<Vec<u8>>, Guard<Box<dyn BufRead>>>;

/// The rows of a CSV walk, one at a time: `# key: json` metadata and comments before the
/// header, a header naming `x` and `y` (a time column optional, as [`crate::Trajectory`] reads
/// it), times strictly increasing.
pub struct RowStream {
    reader: csv::Reader<Source>,
    header: csv::StringRecord,
    t: Option<usize>,
    unit: TimeUnit,
    x: usize,
    y: usize,
    meta: Metadata,
    record: csv::StringRecord,
    rows: usize,
    last_t: Option<f64>,
}

impl RowStream {
    /// Opens `path` (`-`: standard input) with field delimiter `delimiter`, times in
    /// `time_unit` (None: as the column's name says, `t_ms` milliseconds, else seconds) read
    /// into seconds; errors name the file.
    pub fn open(path: &Path, delimiter: u8, time_unit: Option<TimeUnit>) -> Result<RowStream> {
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        let input: Box<dyn BufRead> = if path.as_os_str() == "-" {
            Box::new(BufReader::new(std::io::stdin()))
        } else {
            Box::new(BufReader::new(std::fs::File::open(path).map_err(io)?))
        };
        Self::from_reader(input, delimiter, time_unit)
    }

    /// [`RowStream::open`] on any buffered reader.
    pub fn from_reader(
        mut input: Box<dyn BufRead>,
        delimiter: u8,
        time_unit: Option<TimeUnit>,
    ) -> Result<RowStream> {
        // The lines before the header, for the metadata the csv crate would skip as comments.
        let mut meta = Metadata::default();
        let (mut is_ours, mut line_no, mut header_text) = (false, 0u64, Vec::new());
        loop {
            let mut bytes = Vec::new();
            let n = (&mut input)
                .take(MAX_LINE as u64 + 1)
                .read_until(b'\n', &mut bytes)
                .map_err(|e| csv_err(line_no + 1, "", e.to_string()))?;
            if n == 0 {
                break;
            }
            line_no += 1;
            if bytes.contains(&0) {
                return Err(csv_err(
                    line_no,
                    "",
                    "binary data (a NUL byte), not a CSV file",
                ));
            }
            if n > MAX_LINE {
                return Err(csv_err(
                    line_no,
                    "",
                    format!("a line longer than {MAX_LINE} bytes"),
                ));
            }
            let text =
                std::str::from_utf8(&bytes).map_err(|_| csv_err(line_no, "", "not valid UTF-8"))?;
            let text = text.strip_prefix('\u{feff}').unwrap_or(text);
            let trimmed = text.trim();
            if let Some(rest) = trimmed.strip_prefix('#') {
                if trimmed == MAGIC {
                    is_ours = true;
                } else if is_ours {
                    header_line(&mut meta, line_no, rest)?;
                }
            } else if !trimmed.is_empty() {
                header_text = text.as_bytes().to_vec();
                break;
            }
        }
        if !is_ours {
            meta.version = crate::VERSION.to_string();
        }
        let header_line_no = line_no.max(1);
        let source: Source = Cursor::new(header_text).chain(Guard {
            inner: input,
            line: 0,
        });
        let mut reader = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .delimiter(delimiter)
            .trim(csv::Trim::All)
            .flexible(false)
            .from_reader(source);
        let header = reader
            .headers()
            .map_err(|e| from_csv_error(&e, "reading the header"))?
            .clone();
        let cols = find_columns(&header, header_line_no)?;
        meta.untimed = meta.untimed || cols.t.is_none();
        let unit = time_unit_of(&header, cols.t, time_unit, header_line_no)?;
        // The csv crate counts lines from the header it was handed.
        Ok(RowStream {
            reader,
            header,
            t: cols.t,
            unit,
            x: cols.x,
            y: cols.y,
            meta,
            record: csv::StringRecord::new(),
            rows: header_line_no as usize - 1,
            last_t: None,
        })
    }

    /// Whether the times are sample indices (no time column, or `# untimed: true`).
    pub fn untimed(&self) -> bool {
        self.meta.untimed
    }

    /// The next row, or None at the end of the file.
    pub fn next_row(&mut self) -> Result<Option<Row>> {
        match self.reader.read_record(&mut self.record) {
            Ok(false) => return Ok(None),
            Ok(true) => {}
            Err(e) => return Err(self.located(from_csv_error(&e, "reading a row"))),
        }
        let line = self.record.position().map_or(0, |p| p.line()) + self.rows as u64;
        let num = |i: usize| number(&self.record, &self.header, i, line);
        let (x, y) = (num(self.x)?, num(self.y)?);
        let t = match self.t {
            Some(c) => num(c)?,
            None => self.last_t.map_or(0.0, |t| t + 1.0),
        };
        if let Some(prev) = self.last_t
            && t <= prev
        {
            let column = self.t.map_or_else(String::new, |c| {
                self.header
                    .get(c)
                    .unwrap_or("")
                    .trim()
                    .chars()
                    .take(40)
                    .collect()
            });
            return Err(csv_err(
                line,
                &column,
                format!("time {t} does not increase (previous {prev})"),
            ));
        }
        self.last_t = Some(t);
        // Compared in the file's unit, as the whole-file reader does, then converted as it does.
        let mut t = [t];
        if self.t.is_some() {
            self.unit.to_seconds(&mut t);
        }
        Ok(Some(Row { t: t[0], x, y }))
    }

    /// A csv error with its line counted from the file's start.
    fn located(&self, e: Error) -> Error {
        match e {
            Error::Csv {
                line,
                column,
                message,
            } => Error::Csv {
                line: line + self.rows as u64,
                column,
                message,
            },
            e => e,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{CsvOptions, Trajectory};

    fn stream(text: &str) -> Result<(bool, Vec<Row>)> {
        let mut s = RowStream::from_reader(Box::new(Cursor::new(text.to_string())), b',', None)?;
        let mut rows = Vec::new();
        while let Some(r) = s.next_row()? {
            rows.push(r);
        }
        Ok((s.untimed(), rows))
    }

    #[test]
    fn rows_and_errors_are_those_of_the_whole_file_reader() {
        let walk = crate::simulate_preset("circle2", &crate::WalkerOptions::default()).unwrap();
        let mut untimed = walk.clone();
        untimed.meta.untimed = true;
        for text in [
            walk.to_csv_string().unwrap(),
            untimed.to_csv_string().unwrap(),
            "\u{feff}x,y\r\n1,2\r\n\r\n# c\r\n3,4\r\n".to_string(),
            "# a log\nstep, Time ,X,Z,Y\n1,0.0,0.5,9,1.0\n2,0.02,0.5,9,1.5\n".to_string(),
            "t_ms,x,y\n0,1,2\n10,3,4\n33,5,6\n".to_string(),
        ] {
            let whole = Trajectory::table_from_str(&text, &CsvOptions::default()).unwrap();
            let tr = &whole[0].trajectory;
            let (untimed, rows) = stream(&text).unwrap();
            assert_eq!(untimed, tr.meta.untimed);
            assert_eq!(rows.len(), tr.len());
            for (i, r) in rows.iter().enumerate() {
                assert_eq!((r.t, r.x, r.y), (tr.t[i], tr.x[i], tr.y[i]), "row {i}");
            }
        }
        for bad in [
            "# c\nt,x,y\n0,1,2\n1,abc,2\n",
            "t,x,y\n0,1,2\n0,1,2\n",
            "t,x,y\n0,1,2\n1,2\n",
            "t,x,x,y\n0,1,2,3\n",
            "# c\n# d\nt,x,z\n0,1,2\n",
            "t_ms,x,y\n0,1,2\n10,3,4\n10,5,6\n",
        ] {
            let whole = Trajectory::table_from_str(bad, &CsvOptions::default())
                .unwrap_err()
                .to_string();
            assert_eq!(stream(bad).unwrap_err().to_string(), whole, "{bad:?}");
        }
    }

    #[test]
    fn a_given_time_unit_is_read_as_the_whole_file_reader_reads_it() {
        let text = "t,x,y\n0,1,2\n40,3,4\n";
        let ms = Some(TimeUnit::Milliseconds);
        let mut s =
            RowStream::from_reader(Box::new(Cursor::new(text.to_string())), b',', ms).unwrap();
        let opts = CsvOptions {
            time_unit: ms,
            ..CsvOptions::default()
        };
        let whole = Trajectory::table_from_str(text, &opts).unwrap();
        for t in &whole[0].trajectory.t {
            assert_eq!(s.next_row().unwrap().unwrap().t, *t);
        }
        let seconds = Some(TimeUnit::Seconds);
        let e = RowStream::from_reader(Box::new(Cursor::new("t_ms,x,y\n0,1,2\n")), b',', seconds)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("contradicts the time column `t_ms`"), "{e}");
    }

    #[test]
    fn binary_data_and_endless_lines_are_refused_not_buffered() {
        let e = stream("t,x,y\n0,1\x002\n").unwrap_err().to_string();
        assert!(e.contains("NUL byte"), "{e}");
        let endless = |b: u8| Box::new(BufReader::new(std::io::repeat(b).take(1 << 30)));
        let zeros = RowStream::from_reader(endless(0), b',', None);
        assert!(zeros.err().unwrap().to_string().contains("NUL byte"));
        let e = RowStream::from_reader(endless(b'9'), b',', None)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("longer than"), "{e}");
        // After the header, in a row.
        let rows = Cursor::new(b"t,x,y\n0,".to_vec()).chain(std::io::repeat(b'9').take(1 << 30));
        let mut s = RowStream::from_reader(Box::new(BufReader::new(rows)), b',', None).unwrap();
        let e = s.next_row().unwrap_err().to_string();
        assert!(e.contains("longer than"), "{e}");
    }
}
