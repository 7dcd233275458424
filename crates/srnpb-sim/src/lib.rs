#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

pub mod bag;
mod csv;
mod csv_stream;
mod error;
mod options;
mod paths;
pub mod plot;
mod record;
mod sim;
mod steer;
mod trajectory;
mod walker;
mod waypoints;

pub use csv::{CsvOptions, Recording};
pub use csv_stream::{MAX_LINE, Row, RowStream};
pub use error::{Error, Result};
pub use options::{MAX_SWAY, WalkerOptions};
pub use paths::{MAX_PATH_LENGTH, MIN_TURN_RADIUS, PRESETS, PathSpec, Turn};
pub use sim::{SETTLE_TIME, simulate, simulate_preset, simulate_with};
pub use trajectory::{Metadata, Trajectory};
pub use waypoints::{MAX_WAYPOINTS, SMOOTHING as WAYPOINT_SMOOTHING};

/// The crate version written into every trajectory's metadata.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
