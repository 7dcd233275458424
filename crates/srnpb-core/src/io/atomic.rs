//! The one file writer of srnpb (core, simulator and command line): safe atomic replacement of
//! regular files, streaming for everything else.
//!
//! * `-` is standard output; FIFOs, character devices, sockets and anything under `/dev` or
//!   `/proc` (e.g. `/dev/stdout`, `/dev/null`) are opened and streamed in place, never replaced.
//! * A regular file (or a new one) is written to a temporary sibling created exclusively
//!   (`O_CREAT|O_EXCL`, so a planted symlink is never followed) under an unpredictable name
//!   `.<name>.<pid>.<random>.srnpb-tmp`, synced, given the old file's permissions and renamed
//!   over it: a reader or a crash sees the old or the new complete file.
//! * A symlink is written through: its final target is replaced atomically, the link stays.
//! * Temp files a killed run left for the same target are removed on the next write when their
//!   process is gone (or they are over an hour old); nothing else in the directory is touched.

use std::ffi::{OsStr, OsString};
use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use crate::error::{Error, Result};

/// Suffix of every temporary file this writer creates.
const TMP_SUFFIX: &str = ".srnpb-tmp";

/// A temp file older than this is stale even if a process of its pid still runs (pid reuse).
const STALE_AGE: Duration = Duration::from_secs(3600);

/// Most symlinks followed to the final target (the kernel's own limit).
const MAX_LINKS: usize = 40;

/// An output being written: `create`, `write_all` as often as needed, then `commit`.
///
/// Dropping it without `commit` (an error, Ctrl-C) removes the temp file and leaves the old
/// target untouched; streamed outputs (stdout, devices, FIFOs) cannot be taken back.
///
/// ```
/// use std::io::Write;
/// let dir = std::env::temp_dir().join(format!("srnpb-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let mut out = srnpb_core::Output::create(&dir.join("a.txt")).unwrap();
/// out.write_all(b"hello").unwrap();
/// out.commit().unwrap();
/// assert_eq!(std::fs::read_to_string(dir.join("a.txt")).unwrap(), "hello");
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub struct Output {
    path: PathBuf,
    sink: Option<Sink>,
}

enum Sink {
    Stdout(BufWriter<io::Stdout>),
    Stream(BufWriter<File>),
    Atomic {
        file: BufWriter<File>,
        tmp: PathBuf,
        target: PathBuf,
    },
}

fn io_err(path: &Path, source: io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Whether `path` is written in place rather than replaced: `-`, non-regular files, and the
/// kernel's pseudo-files (whose link targets such as `pipe:[123]` are not paths).
fn streamed(path: &Path) -> io::Result<bool> {
    if path.starts_with("/dev") || path.starts_with("/proc") {
        return Ok(true);
    }
    match fs::metadata(path) {
        Ok(m) if m.is_dir() => Err(io::Error::new(
            io::ErrorKind::IsADirectory,
            "is a directory",
        )),
        Ok(m) => Ok(!m.is_file()),
        Err(e) if e.kind() == io::ErrorKind::NotFound => Ok(false),
        Err(e) => Err(e),
    }
}

/// The file a chain of symlinks ends at (it may not exist yet: a dangling link is created).
fn final_target(path: &Path) -> io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = fs::read_link(&p)?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(io::Error::other(format!(
        "more than {MAX_LINKS} symlinks to follow"
    )))
}

fn dir_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// `.<name>.` : the prefix of our temp files for a target named `name`.
fn tmp_prefix(name: &OsStr) -> OsString {
    let mut s = OsString::from(".");
    s.push(name);
    s.push(".");
    s
}

/// The pid in a temp file name of ours for `name`, None if the name is not one of ours
/// (`.<name>.<pid>.<hex>.srnpb-tmp`, or the older `.<name>.tmp<pid>`).
fn tmp_pid(file: &str, name: &str) -> Option<u32> {
    let rest = file.strip_prefix('.')?.strip_prefix(name)?;
    if let Some(pid) = rest.strip_prefix(".tmp") {
        return pid.parse().ok();
    }
    let (pid, random) = rest
        .strip_prefix('.')?
        .strip_suffix(TMP_SUFFIX)?
        .split_once('.')?;
    (random.len() == 16 && random.bytes().all(|b| b.is_ascii_hexdigit()))
        .then(|| pid.parse().ok())
        .flatten()
}

/// Whether process `pid` may still be running; without /proc only age decides.
fn alive(pid: u32) -> bool {
    pid == std::process::id()
        || !Path::new("/proc/self").exists()
        || Path::new(&format!("/proc/{pid}")).exists()
}

/// Removes temp files a killed run left for `target`: ours by name, regular files, whose
/// process is gone or which are older than an hour. Failures are ignored (best effort).
fn remove_stale(target: &Path) {
    let (Some(name), Ok(entries)) = (
        target.file_name().and_then(|n| n.to_str()),
        fs::read_dir(dir_of(target)),
    ) else {
        return;
    };
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(pid) = file.to_str().and_then(|f| tmp_pid(f, name)) else {
            continue;
        };
        let Ok(meta) = fs::symlink_metadata(entry.path()) else {
            continue;
        };
        let old = meta
            .modified()
            .ok()
            .and_then(|m| SystemTime::now().duration_since(m).ok())
            .is_some_and(|age| age > STALE_AGE);
        if meta.is_file() && (old || !alive(pid)) {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// A fresh temp file next to `target`, created exclusively; retried on the (unlikely) clash.
fn create_tmp(target: &Path) -> io::Result<(File, PathBuf)> {
    let name = target
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "path has no file name"))?;
    let dir = dir_of(target);
    let mut last = None;
    for _ in 0..16 {
        let mut tmp = tmp_prefix(name);
        tmp.push(format!(
            "{}.{:016x}{TMP_SUFFIX}",
            std::process::id(),
            rand::random::<u64>()
        ));
        let tmp = dir.join(tmp);
        match OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => return Ok((f, tmp)),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| io::Error::other("no temp name")))
}

impl Output {
    /// Opens `path` for writing as described in the module docs (`-` is stdout).
    pub fn create(path: &Path) -> Result<Output> {
        let err = |e| io_err(path, e);
        let sink = if path.as_os_str() == "-" {
            Sink::Stdout(BufWriter::new(io::stdout()))
        } else if streamed(path).map_err(err)? {
            let f = OpenOptions::new().write(true).open(path).map_err(err)?;
            Sink::Stream(BufWriter::new(f))
        } else {
            let target = final_target(path).map_err(err)?;
            remove_stale(&target);
            let (file, tmp) = create_tmp(&target).map_err(err)?;
            // Keep the permissions of the file being replaced (a `chmod 600` model stays 600).
            if let Ok(m) = fs::metadata(&target)
                && let Err(e) = file.set_permissions(m.permissions())
            {
                let _ = fs::remove_file(&tmp);
                return Err(err(e));
            }
            Sink::Atomic {
                file: BufWriter::new(file),
                tmp,
                target,
            }
        };
        Ok(Output {
            path: path.to_path_buf(),
            sink: Some(sink),
        })
    }

    /// The path as given to [`Output::create`].
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the output replaces a file atomically (false for stdout, devices, FIFOs).
    pub fn is_atomic(&self) -> bool {
        matches!(self.sink, Some(Sink::Atomic { .. }))
    }

    /// Flushes, syncs and renames the temp file over the target; errors name the path.
    pub fn commit(mut self) -> Result<()> {
        let path = self.path.clone();
        let err = |e| io_err(&path, e);
        match self.sink.take() {
            Some(Sink::Stdout(mut w)) => w.flush().map_err(err),
            Some(Sink::Stream(mut w)) => w.flush().map_err(err),
            Some(Sink::Atomic { file, tmp, target }) => {
                let done = (|| {
                    let file = file.into_inner().map_err(|e| e.into_error())?;
                    file.sync_all()?;
                    fs::rename(&tmp, &target)
                })();
                if done.is_err() {
                    let _ = fs::remove_file(&tmp);
                }
                done.map_err(err)
            }
            None => Ok(()),
        }
    }

    fn writer(&mut self) -> io::Result<&mut dyn Write> {
        match self.sink.as_mut() {
            Some(Sink::Stdout(w)) => Ok(w),
            Some(Sink::Stream(w)) => Ok(w),
            Some(Sink::Atomic { file, .. }) => Ok(file),
            // `sink` is only taken by `commit`, which consumes the output.
            None => Err(io::Error::other("output already committed")),
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer()?.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer()?.flush()
    }
}

impl Drop for Output {
    fn drop(&mut self) {
        if let Some(Sink::Atomic { tmp, .. }) = self.sink.take() {
            let _ = fs::remove_file(tmp);
        }
    }
}

/// Writes `bytes` to `path` in one step with [`Output`] (atomic for regular files).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut out = Output::create(path)?;
    out.write_all(bytes).map_err(|e| io_err(path, e))?;
    out.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn temp_names_are_recognised_and_nothing_else() {
        assert_eq!(
            tmp_pid(".m.json.123.00112233aabbccdd.srnpb-tmp", "m.json"),
            Some(123)
        );
        assert_eq!(tmp_pid(".m.json.tmp99", "m.json"), Some(99));
        for other in [
            "m.json",
            ".m.json",
            ".m.json.123.0011.srnpb-tmp",
            ".m.json.x.00112233aabbccdd.srnpb-tmp",
            ".m.jsonx.1.00112233aabbccdd.srnpb-tmp",
            ".other.1.00112233aabbccdd.srnpb-tmp",
            ".m.json.tmpx",
        ] {
            assert_eq!(tmp_pid(other, "m.json"), None, "{other}");
        }
    }
}
