//! CSV I/O: `t,x,y,heading` rows after a `# key: json` metadata header; reading accepts any CSV
//! with `x` and `y` columns, such as a Webots supervisor log.

use srnpb_core::TimeUnit;

use crate::{Error, Metadata, Result, Trajectory};

pub(crate) const MAGIC: &str = "# srnpb-sim trajectory";

pub(crate) fn csv_err(line: u64, column: &str, message: impl Into<String>) -> Error {
    Error::Csv {
        line,
        column: column.to_string(),
        message: message.into(),
    }
}

/// Longest field value echoed into a message, in characters; a longer one is cut.
const SHOWN_CHARS: usize = 40;
/// Most header names listed in a message.
const SHOWN_NAMES: usize = 12;

/// A field value for a message, quoted, cut to [`SHOWN_CHARS`] characters with its full
/// length said, so a 10 MB field does not become a 10 MB message.
fn shown(s: &str) -> String {
    match s.char_indices().nth(SHOWN_CHARS) {
        None => format!("{s:?}"),
        Some((end, _)) => format!("{:?}... ({} bytes)", &s[..end], s.len()),
    }
}

/// The header's names for a message, each [`shown`], at most [`SHOWN_NAMES`] of them.
fn shown_header(header: &csv::StringRecord) -> String {
    let mut names: Vec<String> = header.iter().take(SHOWN_NAMES).map(shown).collect();
    if header.len() > SHOWN_NAMES {
        names.push(format!("... ({} columns)", header.len()));
    }
    format!("[{}]", names.join(", "))
}

fn json<T: serde::Serialize>(v: &T) -> Result<String> {
    serde_json::to_string(v).map_err(|e| csv_err(0, "", format!("metadata not serialisable: {e}")))
}

/// Format a trajectory (the inverse of [`read`]; f64 `Display` round-trips exactly).
pub(crate) fn write(traj: &Trajectory) -> Result<String> {
    let n = traj.len();
    for (name, col) in [("t", &traj.t), ("y", &traj.y), ("heading", &traj.heading)] {
        if col.len() != n {
            return Err(csv_err(
                0,
                name,
                format!("column has {} values but x has {n}", col.len()),
            ));
        }
    }
    let m = &traj.meta;
    let mut out = String::with_capacity(64 * n + 512);
    out.push_str(MAGIC);
    out.push('\n');
    out.push_str(&format!("# version: {}\n", json(&m.version)?));
    if let Some(p) = &m.preset {
        out.push_str(&format!("# preset: {}\n", json(p)?));
    }
    if let Some(p) = &m.path {
        out.push_str(&format!("# path: {}\n", json(p)?));
    }
    if let Some(o) = &m.options {
        out.push_str(&format!("# options: {}\n", json(o)?));
    }
    if let Some(s) = &m.source {
        out.push_str(&format!("# source: {}\n", json(s)?));
    }
    // The t column written below holds indices then; without this a reader would take them
    // for seconds.
    if m.untimed {
        out.push_str("# untimed: true\n");
    }
    if let Some(f) = &m.frame {
        out.push_str(&format!("# frame: {}\n", json(f)?));
    }
    if let Some(ns) = m.start_ns {
        out.push_str(&format!("# start_ns: {ns}\n"));
    }
    out.push_str("t,x,y,heading\n");
    for i in 0..n {
        use std::fmt::Write;
        // Writing to a String cannot fail.
        let _ = writeln!(
            out,
            "{},{},{},{}",
            traj.t[i], traj.x[i], traj.y[i], traj.heading[i]
        );
    }
    Ok(out)
}

/// Parse a `# key: json` header line into the metadata; unknown keys and free comments pass.
pub(crate) fn header_line(meta: &mut Metadata, line_no: u64, line: &str) -> Result<()> {
    let Some((key, value)) = line.trim_start_matches('#').trim().split_once(':') else {
        return Ok(());
    };
    let value = value.trim();
    let bad = |e: serde_json::Error| csv_err(line_no, "", format!("bad `{key}` metadata: {e}"));
    match key.trim() {
        "version" => meta.version = serde_json::from_str(value).map_err(bad)?,
        "preset" => meta.preset = Some(serde_json::from_str(value).map_err(bad)?),
        "path" => meta.path = Some(serde_json::from_str(value).map_err(bad)?),
        "options" => meta.options = Some(serde_json::from_str(value).map_err(bad)?),
        "source" => meta.source = Some(serde_json::from_str(value).map_err(bad)?),
        "untimed" => meta.untimed = serde_json::from_str(value).map_err(bad)?,
        "frame" => meta.frame = Some(serde_json::from_str(value).map_err(bad)?),
        "start_ns" => meta.start_ns = Some(serde_json::from_str(value).map_err(bad)?),
        _ => {}
    }
    Ok(())
}

/// Which input column holds each field.
pub(crate) struct Columns {
    pub(crate) t: Option<usize>,
    pub(crate) x: usize,
    pub(crate) y: usize,
    pub(crate) heading: Option<usize>,
}

/// The name of column `i` for a message, cut to [`SHOWN_CHARS`] characters.
fn column_name(header: &csv::StringRecord, i: usize) -> String {
    let h = header.get(i).unwrap_or("").trim();
    h.chars().take(SHOWN_CHARS).collect()
}

/// The unit of the time column `t` of `header` (seconds without one): `given`, or what the
/// column's name says (`t_ms`), refused where the two disagree.
pub(crate) fn time_unit_of(
    header: &csv::StringRecord,
    t: Option<usize>,
    given: Option<TimeUnit>,
    line: u64,
) -> Result<TimeUnit> {
    let Some(c) = t else {
        return Ok(TimeUnit::Seconds);
    };
    TimeUnit::resolve(header.get(c).unwrap_or("").trim(), given)
        .map_err(|e| csv_err(line, &column_name(header, c), e.to_string()))
}

/// Field `i` of `record` as a finite number; errors name line and column.
pub(crate) fn number(
    record: &csv::StringRecord,
    header: &csv::StringRecord,
    i: usize,
    line: u64,
) -> Result<f64> {
    let column = || column_name(header, i);
    let s = record.get(i).unwrap_or("");
    let v: f64 = s
        .parse()
        .map_err(|_| csv_err(line, &column(), format!("{} is not a number", shown(s))))?;
    if v.is_finite() {
        Ok(v)
    } else {
        Err(csv_err(
            line,
            &column(),
            format!("{} is not finite", shown(s)),
        ))
    }
}

pub(crate) fn find_columns(header: &csv::StringRecord, line: u64) -> Result<Columns> {
    // A field named twice (`t,x,x,y`, or `t` and `time`) is refused: which one holds the data
    // cannot be told.
    let find = |names: &[&str]| -> Result<Option<usize>> {
        let mut found = header
            .iter()
            .enumerate()
            .filter(|(_, h)| names.iter().any(|n| h.trim().eq_ignore_ascii_case(n)))
            .map(|(i, _)| i);
        let first = found.next();
        match (first, found.next()) {
            (Some(a), Some(b)) => Err(csv_err(
                line,
                names[0],
                format!(
                    "columns {} and {} are both `{}` in the header {}; keep one",
                    a + 1,
                    b + 1,
                    names[0],
                    shown_header(header)
                ),
            )),
            _ => Ok(first),
        }
    };
    let need = |name: &str| -> Result<usize> {
        find(&[name])?.ok_or_else(|| {
            csv_err(
                line,
                name,
                format!("no `{name}` column in the header {}", shown_header(header)),
            )
        })
    };
    Ok(Columns {
        x: need("x")?,
        y: need("y")?,
        t: find(&["t", "time", "t_s", "time_s", "t_ms", "time_ms"])?,
        heading: find(&["heading", "yaw", "theta"])?,
    })
}

/// How to read a CSV file: its field delimiter, the unit of its times and, for one long table of
/// several recordings, the columns naming each row's recording and its label.
#[derive(Clone, Debug)]
pub struct CsvOptions {
    /// Field delimiter (one byte: `b','`, `b';'`, `b'\t'`).
    pub delimiter: u8,
    /// Column whose value names the recording a row belongs to; None: the file is one recording.
    pub id: Option<String>,
    /// Column holding each recording's label (one value per recording); only with `id`.
    pub label: Option<String>,
    /// Unit of the time column; None: the column's name says (`t_ms` milliseconds), else
    /// seconds. Times are read into seconds.
    pub time_unit: Option<TimeUnit>,
}

impl Default for CsvOptions {
    fn default() -> Self {
        CsvOptions {
            delimiter: b',',
            id: None,
            label: None,
            time_unit: None,
        }
    }
}

/// One recording of a long table.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// The value of the id column ("" for a file read as one recording).
    pub id: String,
    /// The value of the label column, if one was named.
    pub label: Option<String>,
    /// The recording's rows, in the file's order.
    pub trajectory: Trajectory,
}

/// The rows of one recording while a table is read.
#[derive(Default)]
struct Rows {
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    heading: Vec<f64>,
    label: Option<String>,
}

/// Parse CSV text as one recording: comment lines (`#`) anywhere, blank lines skipped, a header
/// naming at least `x` and `y`. Times come from a column `t`, `time` or `t_s` (seconds) or `t_ms`
/// (milliseconds, read into seconds); missing, `t` becomes the sample index (and
/// `meta.untimed`). Missing `heading` becomes the direction of travel.
pub(crate) fn read(text: &str) -> Result<Trajectory> {
    let mut recordings = read_table(text, &CsvOptions::default())?;
    Ok(recordings.remove(0).trajectory)
}

/// Parse CSV text as [`read`] does, split into recordings by `opts.id` (in the order each id
/// first appears; a recording's rows need not be contiguous, but its times must increase).
pub(crate) fn read_table(text: &str, opts: &CsvOptions) -> Result<Vec<Recording>> {
    if opts.label.is_some() && opts.id.is_none() {
        return Err(csv_err(0, "", "a label column needs an id column"));
    }
    // Spreadsheet exports often start with a byte-order mark, which would hide the first name.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut meta = Metadata::default();
    let mut is_ours = false;
    for (i, line) in text.lines().enumerate() {
        let line_no = i as u64 + 1;
        let trimmed = line.trim_start();
        if let Some(rest) = trimmed.strip_prefix('#') {
            if trimmed.trim_end() == MAGIC {
                is_ours = true;
            } else if is_ours {
                header_line(&mut meta, line_no, rest)?;
            }
        }
    }
    if !is_ours {
        meta.version = crate::VERSION.to_string();
    }

    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .delimiter(opts.delimiter)
        .trim(csv::Trim::All)
        .flexible(false)
        .from_reader(text.as_bytes());
    let header = reader
        .headers()
        .map_err(|e| from_csv_error(&e, "reading the header"))?
        .clone();
    // The csv crate does not keep the header's position: the first line neither blank nor a comment.
    let header_line_no = text
        .lines()
        .position(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map_or(1, |i| i as u64 + 1);
    let cols = find_columns(&header, header_line_no)?;
    let name = |i: usize| column_name(&header, i);
    let named = |col: &Option<String>| -> Result<Option<usize>> {
        let Some(want) = col else { return Ok(None) };
        let mut found = header.iter().enumerate().filter(|(_, h)| h.trim() == want);
        match (found.next(), found.next()) {
            (Some((i, _)), None) => Ok(Some(i)),
            (Some((a, _)), Some((b, _))) => Err(csv_err(
                header_line_no,
                want,
                format!(
                    "columns {} and {} are both `{want}` in the header {}; keep one",
                    a + 1,
                    b + 1,
                    shown_header(&header)
                ),
            )),
            (None, _) => Err(csv_err(
                header_line_no,
                want,
                format!("no `{want}` column in the header {}", shown_header(&header)),
            )),
        }
    };
    let (id_col, label_col) = (named(&opts.id)?, named(&opts.label)?);
    let time_unit = time_unit_of(&header, cols.t, opts.time_unit, header_line_no)?;

    let mut ids: Vec<String> = Vec::new();
    let mut index: std::collections::HashMap<String, usize> = std::collections::HashMap::new();
    let mut groups: Vec<Rows> = Vec::new();
    let mut record = csv::StringRecord::new();
    loop {
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(from_csv_error(&e, "reading a row")),
        }
        let line = record.position().map_or(0, |p| p.line());
        let num = |i: usize| number(&record, &header, i, line);
        let id = id_col.map_or("", |c| record.get(c).unwrap_or(""));
        let g = match index.get(id) {
            Some(&g) => g,
            None => {
                index.insert(id.to_string(), groups.len());
                ids.push(id.to_string());
                groups.push(Rows::default());
                groups.len() - 1
            }
        };
        let rows = &mut groups[g];
        if let Some(c) = label_col {
            let label = record.get(c).unwrap_or("");
            match &rows.label {
                None => rows.label = Some(label.to_string()),
                Some(l) if l != label => {
                    return Err(csv_err(
                        line,
                        &name(c),
                        format!(
                            "recording {} has two labels, {} and {}",
                            shown(id),
                            shown(l),
                            shown(label)
                        ),
                    ));
                }
                Some(_) => {}
            }
        }
        rows.x.push(num(cols.x)?);
        rows.y.push(num(cols.y)?);
        if let Some(c) = cols.heading {
            rows.heading.push(num(c)?);
        }
        let time = match cols.t {
            Some(c) => num(c)?,
            None => rows.t.len() as f64,
        };
        if let Some(&prev) = rows.t.last()
            && time <= prev
        {
            return Err(csv_err(
                line,
                &cols.t.map_or_else(String::new, name),
                format!("time {time} does not increase (previous {prev})"),
            ));
        }
        rows.t.push(time);
    }
    if groups.is_empty() {
        return Err(csv_err(header_line_no, "", "no data rows after the header"));
    }
    meta.untimed = meta.untimed || cols.t.is_none();
    Ok(ids
        .into_iter()
        .zip(groups)
        .map(|(id, mut rows)| {
            if cols.t.is_some() {
                time_unit.to_seconds(&mut rows.t);
            }
            let heading = match cols.heading {
                Some(_) => rows.heading,
                None => travel_heading(&rows.x, &rows.y),
            };
            Recording {
                id,
                label: rows.label,
                trajectory: Trajectory {
                    t: rows.t,
                    x: rows.x,
                    y: rows.y,
                    heading,
                    meta: meta.clone(),
                },
            }
        })
        .collect())
}

/// Heading from the direction of travel between samples, unwrapped; the last sample repeats the
/// previous one, standing still keeps the last heading.
pub(crate) fn travel_heading(x: &[f64], y: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mut out = Vec::with_capacity(n);
    let mut last = 0.0_f64;
    for i in 0..n {
        if i + 1 < n {
            let (dx, dy) = (x[i + 1] - x[i], y[i + 1] - y[i]);
            if dx != 0.0 || dy != 0.0 {
                let a = dy.atan2(dx);
                // Unwrap onto the previous heading so turns stay continuous.
                let d = (a - last + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                last = if i == 0 { a } else { last + d };
            }
        }
        out.push(last);
    }
    out
}

pub(crate) fn from_csv_error(e: &csv::Error, doing: &str) -> Error {
    let line = e.position().map_or(0, |p| p.line());
    let message = match e.kind() {
        csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } => format!("row has {len} fields, the header has {expected_len}"),
        csv::ErrorKind::Utf8 { .. } => "not valid UTF-8".to_string(),
        _ => format!("{doing}: {e}"),
    };
    csv_err(line, "", message)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{PathSpec, WalkerOptions};

    fn sample() -> Trajectory {
        Trajectory {
            t: vec![0.0, 0.032, 0.064],
            x: vec![0.0, 0.1 / 3.0, -1e-300],
            y: vec![0.0, 2.0_f64.sqrt(), 1e22],
            heading: vec![0.5, -std::f64::consts::PI, 7.25],
            meta: Metadata {
                path: Some(PathSpec::preset("sine").unwrap()),
                preset: Some("sine".into()),
                options: Some(WalkerOptions {
                    seed: u64::MAX,
                    ..WalkerOptions::default()
                }),
                version: crate::VERSION.into(),
                source: Some("test: \"quoted\", with comma".into()),
                untimed: false,
                frame: Some("odom".into()),
                start_ns: Some(1_700_000_000_123_456_789),
            },
        }
    }

    #[test]
    fn round_trip_is_exact() {
        let tr = sample();
        let s = tr.to_csv_string().unwrap();
        assert!(
            s.starts_with("# srnpb-sim trajectory\n# version: \"0.1.0\"\n"),
            "{s}"
        );
        assert!(s.contains("\nt,x,y,heading\n0,0,0,0.5\n"), "{s}");
        assert_eq!(Trajectory::from_csv_str(&s).unwrap(), tr);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("walk.csv");
        tr.write_csv(&p).unwrap();
        assert_eq!(Trajectory::read_csv(&p).unwrap(), tr);
        // Only the target is left behind, no temp file.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn foreign_csv_with_extra_columns() {
        let s = "# a Webots supervisor log\nstep, Time ,X,Z,Y\n1,0.0,0.5,9,1.0\n2,0.02,0.5,9,1.5\n\n3,0.04,0.0,9,1.5\n";
        let tr = Trajectory::from_csv_str(s).unwrap();
        assert_eq!(tr.t, vec![0.0, 0.02, 0.04]);
        assert_eq!(tr.x, vec![0.5, 0.5, 0.0]);
        assert_eq!(tr.y, vec![1.0, 1.5, 1.5]);
        let h = std::f64::consts::FRAC_PI_2;
        assert!((tr.heading[0] - h).abs() < 1e-12 && (tr.heading[1] - 2.0 * h).abs() < 1e-12);
        assert_eq!(tr.heading[2], tr.heading[1]);
        assert_eq!(tr.meta.path, None);
        // A byte-order mark and CRLF line ends, as spreadsheets write them.
        let e = Trajectory::from_csv_str("\u{feff}x,y\r\n").unwrap_err();
        assert!(e.to_string().contains("no data rows"), "{e}");
        let tr = Trajectory::from_csv_str("\u{feff}x,y\r\n1,2\r\n3,4\r\n").unwrap();
        assert_eq!((tr.x, tr.y), (vec![1.0, 3.0], vec![2.0, 4.0]));
        // No time column: the sample index.
        let tr = Trajectory::from_csv_str("x,y\n1,2\n3,4\n").unwrap();
        assert_eq!(tr.t, vec![0.0, 1.0]);
        assert!(tr.meta.untimed);
        // ... and says so when written, so the indices are not read back as seconds.
        let again = Trajectory::from_csv_str(&tr.to_csv_string().unwrap()).unwrap();
        assert_eq!(again, tr);
        assert!(!sample().meta.untimed && !Trajectory::from_csv_str(s).unwrap().meta.untimed);
    }

    fn err(s: &str) -> (u64, String, String) {
        match Trajectory::from_csv_str(s).unwrap_err() {
            Error::Csv {
                line,
                column,
                message,
            } => (line, column, message),
            e => panic!("not a CSV error: {e}"),
        }
    }

    #[test]
    fn malformed_csvs_name_line_and_column() {
        let (l, c, m) = err("# c\nt,x,y\n0,1,2\n1,abc,2\n");
        assert_eq!((l, c.as_str()), (4, "x"), "{m}");
        assert!(m.contains("\"abc\" is not a number"), "{m}");
        let (l, c, _) = err("t,x,y\n0,1,2\n1,2,NaN\n");
        assert_eq!((l, c.as_str()), (3, "y"));
        let (l, _, m) = err("t,x,y\n0,1,2\n1,2\n");
        assert_eq!(l, 3, "{m}");
        assert!(m.contains("2 fields"), "{m}");
        let (l, c, m) = err("# c\n# d\nt,x,z\n0,1,2\n");
        assert_eq!((l, c.as_str()), (3, "y"), "{m}");
        let (l, c, m) = err("t,x,y\n0,1,2\n0,1,2\n");
        assert_eq!((l, c.as_str()), (3, "t"), "{m}");
        assert!(m.contains("does not increase"), "{m}");
        let (_, _, m) = err("t,x,y\n");
        assert!(m.contains("no data rows"), "{m}");
        // A column named twice, or a time column under both of its names.
        let (l, c, m) = err("t,x,x,y\n0,1,2,3\n");
        assert_eq!((l, c.as_str()), (1, "x"), "{m}");
        assert!(m.contains("columns 2 and 3 are both `x`"), "{m}");
        let (_, c, m) = err("t,time,x,y\n0,0,1,2\n");
        assert_eq!(c, "t", "{m}");
        // A 10 MB field is not echoed whole.
        let huge = "9".repeat(10 << 20) + "z";
        let (l, c, m) = err(&format!("t,x,y\n0,{huge},1\n"));
        assert_eq!((l, c.as_str()), (2, "x"));
        assert!(m.len() < 200, "{} bytes", m.len());
        assert!(
            m.contains(&format!("({} bytes) is not a number", huge.len())),
            "{m}"
        );
        let wide = format!("t,{},y\n0,1\n", "w".repeat(1 << 20));
        let e = Trajectory::from_csv_str(&wide).unwrap_err().to_string();
        assert!(e.len() < 400, "{} bytes", e.len());
        let (l, _, m) = err("");
        assert!(m.contains("no `x` column"), "{l} {m}");
        let (l, _, m) = err("# srnpb-sim trajectory\n# path: {\"kind\":\"spiral\"}\nx,y\n1,2\n");
        assert_eq!(l, 2, "{m}");
        assert!(m.contains("path"), "{m}");
    }

    #[test]
    fn long_tables_split_by_id_in_first_appearance_order() {
        let opts = CsvOptions {
            delimiter: b';',
            id: Some("seq".into()),
            label: Some("label".into()),
            ..CsvOptions::default()
        };
        let text = "seq;t;x;y;label\nb;0;1;2;up\na;0;5;6;down\nb;0.5;3;4;up\na;1;7;8;down\n";
        let table = Trajectory::table_from_str(text, &opts).unwrap();
        let ids: Vec<&str> = table.iter().map(|r| r.id.as_str()).collect();
        assert_eq!(ids, ["b", "a"]);
        assert_eq!(table[0].label.as_deref(), Some("up"));
        assert_eq!(
            (&table[0].trajectory.x, &table[0].trajectory.t),
            (&vec![1.0, 3.0], &vec![0.0, 0.5])
        );
        assert_eq!(table[1].trajectory.y, [6.0, 8.0]);
        // The same file read as one recording (comma-separated) is what read gives.
        let one = Trajectory::table_from_str("x,y\n1,2\n3,4\n", &CsvOptions::default()).unwrap();
        assert_eq!(one.len(), 1);
        assert_eq!(
            one[0].trajectory,
            Trajectory::from_csv_str("x,y\n1,2\n3,4\n").unwrap()
        );
        let bad = |text: &str, opts: &CsvOptions| {
            Trajectory::table_from_str(text, opts)
                .unwrap_err()
                .to_string()
        };
        let m = bad("seq;t;x;y;label\nb;0;1;2;up\nb;1;3;4;down\n", &opts);
        assert!(m.contains("two labels") && m.contains("line 3"), "{m}");
        let m = bad("seq;t;x;y;label\nb;1;1;2;up\nb;0;3;4;up\n", &opts);
        assert!(m.contains("does not increase"), "{m}");
        let m = bad("t;x;y\n0;1;2\n", &opts);
        assert!(m.contains("no `seq` column"), "{m}");
        let m = bad(
            "x,y\n1,2\n",
            &CsvOptions {
                label: Some("l".into()),
                ..CsvOptions::default()
            },
        );
        assert!(m.contains("needs an id column"), "{m}");
    }

    #[test]
    fn times_in_milliseconds_are_read_into_seconds() {
        let ms = "t_ms,x,y\n0,1,2\n10,3,4\n20,5,6\n";
        let tr = Trajectory::from_csv_str(ms).unwrap();
        assert_eq!(tr.t, [0.0, 0.01, 0.02]);
        assert!(!tr.meta.untimed);
        let read = |text: &str, unit: Option<TimeUnit>| {
            let opts = CsvOptions {
                time_unit: unit,
                ..CsvOptions::default()
            };
            Trajectory::table_from_str(text, &opts).map(|mut t| t.remove(0).trajectory.t)
        };
        let plain = "t,x,y\n0,1,2\n10,3,4\n20,5,6\n";
        assert_eq!(read(plain, None).unwrap(), [0.0, 10.0, 20.0]);
        assert_eq!(
            read(plain, Some(TimeUnit::Milliseconds)).unwrap(),
            [0.0, 0.01, 0.02]
        );
        assert_eq!(
            read(ms, Some(TimeUnit::Milliseconds)).unwrap(),
            [0.0, 0.01, 0.02]
        );
        assert_eq!(
            read(&plain.replace("t,", "t_s,"), None).unwrap(),
            [0.0, 10.0, 20.0]
        );
        let e = read(ms, Some(TimeUnit::Seconds)).unwrap_err().to_string();
        assert!(
            e.contains("line 1") && e.contains("contradicts the time column `t_ms`"),
            "{e}"
        );
        // Without a time column the unit does not matter: sample indices, untimed.
        assert_eq!(
            read("x,y\n1,2\n3,4\n", Some(TimeUnit::Milliseconds)).unwrap(),
            [0.0, 1.0]
        );
    }
}
