//! The files a command names, checked before any work: no output replaces an input or another
//! output, and standard input (`-`) is read once.

use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

use super::error::{Result, usage};

/// What a path refers to, as far as clobbering goes.
#[derive(PartialEq, Eq)]
enum Identity {
    /// `-`: standard input for an input, standard output for an output.
    Dash,
    /// An existing regular file (device and inode: a symlink or hard link is the same file).
    File(u64, u64),
    /// A file still to be created, by its absolute path.
    New(PathBuf),
    /// A device, FIFO or directory: streamed or refused by the writer, never replaced.
    Other,
}

fn identity(path: &Path) -> Identity {
    if path.as_os_str() == "-" {
        return Identity::Dash;
    }
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => Identity::File(m.dev(), m.ino()),
        Ok(_) => Identity::Other,
        Err(_) => {
            let dir = match path.parent() {
                Some(p) if !p.as_os_str().is_empty() => p,
                _ => Path::new("."),
            };
            let dir = dir.canonicalize().unwrap_or_else(|_| dir.to_path_buf());
            Identity::New(dir.join(path.file_name().unwrap_or_default()))
        }
    }
}

/// The files of one command line: inputs and outputs, each with the argument that named it.
#[derive(Default)]
pub struct Files<'a> {
    inputs: Vec<(&'static str, &'a Path)>,
    outputs: Vec<(&'static str, &'a Path)>,
}

impl<'a> Files<'a> {
    /// Adds an input named by argument `what`.
    pub fn input(mut self, what: &'static str, path: Option<&'a Path>) -> Files<'a> {
        self.inputs.extend(path.map(|p| (what, p)));
        self
    }

    /// Adds inputs named by argument `what`.
    pub fn inputs(mut self, what: &'static str, paths: &'a [PathBuf]) -> Files<'a> {
        self.inputs
            .extend(paths.iter().map(|p| (what, p.as_path())));
        self
    }

    /// Adds an output named by argument `what`.
    pub fn output(mut self, what: &'static str, path: Option<&'a Path>) -> Files<'a> {
        self.outputs.extend(path.map(|p| (what, p)));
        self
    }

    /// Refuses `-` as more than one input, an output that is one of the inputs, and two outputs
    /// that are one file (or both `-`), naming both arguments and the way out.
    pub fn check(&self) -> Result<()> {
        let inputs: Vec<_> = self
            .inputs
            .iter()
            .map(|&(what, p)| (what, p, identity(p)))
            .collect();
        let dashes: Vec<&str> = inputs
            .iter()
            .filter(|i| i.2 == Identity::Dash)
            .map(|i| i.0)
            .collect();
        if dashes.len() > 1 {
            return Err(usage(format!(
                "`-` (standard input) is given {} times ({}): standard input can be read once; \
                 save all but one of them to files",
                dashes.len(),
                dashes.join(", ")
            )));
        }
        let mut outputs: Vec<(&str, &Path, Identity)> = Vec::new();
        for &(what, path) in &self.outputs {
            let id = identity(path);
            let read = inputs
                .iter()
                .find(|i| matches!(id, Identity::File(..)) && i.2 == id);
            if let Some((input, _, _)) = read {
                return Err(usage(format!(
                    "{what} {} is also the {input} read: refused, writing it would destroy \
                     the input; write to another file",
                    path.display()
                )));
            }
            let twice = outputs
                .iter()
                .find(|o| !matches!(id, Identity::Other) && o.2 == id);
            if let Some((other, _, _)) = twice {
                return Err(usage(format!(
                    "{what} {} is also {other}: each output needs a file of its own (`-`, \
                     standard output, at most once)",
                    path.display()
                )));
            }
            outputs.push((what, path, id));
        }
        Ok(())
    }
}
