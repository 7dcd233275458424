//! Reading input files (`-` is standard input) with a size limit, refusing binary data early, so
//! `/dev/zero` or a huge file fails fast instead of filling memory.
//!
//! Limits default to [`MAX_INPUT_MB`] (walk CSVs) and [`MAX_MODEL_MB`] (model files) and can be
//! changed with the environment variables `SRNPB_MAX_INPUT_MB` and `SRNPB_MAX_MODEL_MB`.

use std::io::Read;
use std::path::Path;

use crate::error::{Error, Result};

/// Default size limit of a walk CSV, MiB (about 30 million rows of `t,x,y`).
pub const MAX_INPUT_MB: u64 = 1024;
/// Default size limit of a model file, MiB (a 2048-hidden-unit model is about 150 MiB).
pub const MAX_MODEL_MB: u64 = 256;

/// Bytes read per chunk; binary data is refused after the first chunk that shows it.
const CHUNK: usize = 1 << 16;

/// Which limit applies to an input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// A walk or other data file ([`MAX_INPUT_MB`], `SRNPB_MAX_INPUT_MB`).
    Data,
    /// A model file ([`MAX_MODEL_MB`], `SRNPB_MAX_MODEL_MB`).
    Model,
}

impl InputKind {
    fn variable(self) -> &'static str {
        match self {
            InputKind::Data => "SRNPB_MAX_INPUT_MB",
            InputKind::Model => "SRNPB_MAX_MODEL_MB",
        }
    }

    /// The limit in MiB: the environment variable's value if it is a positive integer, else
    /// the default.
    pub fn limit_mb(self) -> u64 {
        let default = match self {
            InputKind::Data => MAX_INPUT_MB,
            InputKind::Model => MAX_MODEL_MB,
        };
        std::env::var(self.variable())
            .ok()
            .and_then(|v| v.trim().parse::<u64>().ok())
            .filter(|&v| v > 0)
            .unwrap_or(default)
    }
}

/// The text of `path` (`-`: standard input), at most the kind's limit, valid UTF-8 without NUL
/// bytes; errors name the path and, for the limit, the variable that raises it.
pub fn read_text(path: &Path, kind: InputKind) -> Result<String> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    if path.as_os_str() == "-" {
        read_from(&mut std::io::stdin().lock(), path, kind)
    } else {
        let mut f = std::fs::File::open(path).map_err(io)?;
        read_from(&mut f, path, kind)
    }
}

/// [`read_text`] from any reader; `path` names it in errors.
pub fn read_from(r: &mut dyn Read, path: &Path, kind: InputKind) -> Result<String> {
    let limit = kind.limit_mb().saturating_mul(1 << 20);
    let bad = |message: String| Error::Input {
        path: path.to_path_buf(),
        message,
    };
    let mut buf: Vec<u8> = Vec::new();
    let mut valid = 0;
    let mut chunk = vec![0u8; CHUNK];
    loop {
        let n = match r.read(&mut chunk) {
            Ok(0) => break,
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(source) => {
                return Err(Error::Io {
                    path: path.to_path_buf(),
                    source,
                });
            }
        };
        if (buf.len() + n) as u64 > limit {
            return Err(bad(format!(
                "larger than the {} MiB limit (set {} to raise it)",
                kind.limit_mb(),
                kind.variable()
            )));
        }
        if let Some(i) = chunk[..n].iter().position(|&b| b == 0) {
            return Err(bad(format!(
                "binary data (a NUL byte at offset {}), not a text file",
                buf.len() + i
            )));
        }
        buf.extend_from_slice(&chunk[..n]);
        // Check UTF-8 as it comes; a sequence cut by the chunk end is completed by the next.
        match std::str::from_utf8(&buf[valid..]) {
            Ok(_) => valid = buf.len(),
            Err(e) if e.error_len().is_none() => valid += e.valid_up_to(),
            Err(e) => {
                return Err(bad(format!(
                    "not UTF-8 text (invalid byte at offset {})",
                    valid + e.valid_up_to()
                )));
            }
        }
    }
    String::from_utf8(buf).map_err(|e| {
        bad(format!(
            "not UTF-8 text (cut off at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_and_cut_utf8_are_refused_text_passes() {
        let p = Path::new("in.csv");
        let zeros = &mut std::io::repeat(0).take(1 << 40);
        let e = read_from(zeros, p, InputKind::Data).unwrap_err();
        assert!(e.to_string().contains("NUL byte at offset 0"), "{e}");
        let e = read_from(&mut &b"x,y\n\xff\n"[..], p, InputKind::Data).unwrap_err();
        assert!(e.to_string().contains("offset 4"), "{e}");
        let e = read_from(&mut &b"x,\xc3"[..], p, InputKind::Data).unwrap_err();
        assert!(e.to_string().contains("cut off"), "{e}");
        // A two-byte character split across the chunk boundary is fine.
        let mut text = vec![b'a'; CHUNK - 1];
        text.extend_from_slice("é\n".as_bytes());
        let s = read_from(&mut &text[..], p, InputKind::Data).unwrap();
        assert!(s.ends_with("é\n"));
        // Endless text stops at the limit.
        let ys = &mut std::io::repeat(b'y').take(1 << 40);
        let e = read_from(ys, p, InputKind::Model).unwrap_err();
        assert!(e.to_string().contains("SRNPB_MAX_MODEL_MB"), "{e}");
    }
}
