//! ROS 2 bags (MCAP, CDR messages): recordings read from a topic, walks and results written as
//! topics a robotics viewer shows.
//!
//! The container is the `mcap` crate's (its streaming reader, its writer) and the messages go
//! through `cdr-encoding` with serde, so no byte of either format is parsed here by hand.
//! `.db3` (sqlite3) bags are not read: `ros2 bag convert` turns them into MCAP.

mod cdr;
pub mod msgs;
mod read;
mod results;
mod select;
mod write;

pub use cdr::{decode, encode};
pub use read::MAX_RECORD;
pub use results::{Origin, ResultBag, step_of, time_of, write_recognition};
pub use select::{BagQuery, read_bag, read_bag_bytes};
pub use write::{
    BagWriter, frame_of, ground_pose, header, log_time, nav_path, stamp_ns, write_trajectory,
};
