//! What crosses the file system: model files, atomic writes, and the size limits on what is read.

mod atomic;
mod input;
mod model_file;

pub use atomic::{Output, write_atomic};
pub use input::{InputKind, MAX_INPUT_MB, MAX_MODEL_MB, read_from, read_text};
pub use model_file::{MODEL_FORMAT, MODEL_VERSION, MODEL_VERSION_UNSEALED};
