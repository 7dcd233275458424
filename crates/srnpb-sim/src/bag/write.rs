//! Writing MCAP bags of ROS 2 messages, each channel's `ros2msg` definition embedded so that a
//! viewer decodes them without ROS; the file appears whole or not at all.

use std::collections::{BTreeMap, HashMap};
use std::io::Cursor;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::cdr::encode;
use super::msgs::{
    Header, NavPath, Odometry, Pose, PoseStamped, PoseWithCovariance, Quaternion, Time, definition,
};
use crate::csv::travel_heading;
use crate::{Error, Result, Trajectory};

/// A bag being written; nothing replaces the target before [`BagWriter::commit`].
pub struct BagWriter {
    // Held in memory: srnpb's bags are results and walks, small beside the robot's own, and
    // the atomic write wants the whole file.
    mcap: mcap::Writer<Cursor<Vec<u8>>>,
    channels: HashMap<String, (u16, &'static str)>,
    sequence: u32,
    path: PathBuf,
}

fn failed(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Bag(format!("{}: writing the bag failed: {e}", path.display()))
}

impl BagWriter {
    /// Starts a bag for `path` (zstd chunks, as `ros2 bag record` writes by default).
    pub fn create(path: &Path) -> Result<BagWriter> {
        let mcap = mcap::WriteOptions::new()
            .profile("ros2")
            .library(format!("srnpb {}", crate::VERSION))
            .create(Cursor::new(Vec::new()))
            .map_err(|e| failed(path, e))?;
        Ok(BagWriter {
            mcap,
            channels: HashMap::new(),
            sequence: 0,
            path: path.to_path_buf(),
        })
    }

    /// Writes `msg`, of ROS 2 type `ty` (`pkg/msg/Type`), on `topic` at `log_ns`; the topic's
    /// channel and schema are added on its first message.
    pub fn write<T: Serialize>(
        &mut self,
        topic: &str,
        ty: &'static str,
        log_ns: u64,
        msg: &T,
    ) -> Result<()> {
        let channel_id = match self.channels.get(topic) {
            Some(&(id, known)) if known == ty => id,
            Some(&(_, known)) => {
                return Err(failed(
                    &self.path,
                    format!("topic {topic} already holds {known}, not {ty}"),
                ));
            }
            None => {
                let text = definition(ty)
                    .ok_or_else(|| failed(&self.path, format!("no definition of {ty}")))?;
                let schema = self
                    .mcap
                    .add_schema(ty, "ros2msg", text.as_bytes())
                    .map_err(|e| failed(&self.path, e))?;
                let id = self
                    .mcap
                    .add_channel(schema, topic, "cdr", &BTreeMap::new())
                    .map_err(|e| failed(&self.path, e))?;
                self.channels.insert(topic.to_string(), (id, ty));
                id
            }
        };
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: log_ns,
            publish_time: log_ns,
        };
        self.mcap
            .write_to_known_channel(&header, &encode(msg))
            .map_err(|e| failed(&self.path, e))
    }

    /// Finishes the bag and puts it in place atomically.
    pub fn commit(mut self) -> Result<()> {
        self.mcap.finish().map_err(|e| failed(&self.path, e))?;
        let bytes = self.mcap.into_inner().into_inner();
        Ok(srnpb_core::write_atomic(&self.path, &bytes)?)
    }
}

/// The epoch nanoseconds of `t` seconds into `traj` (its `start_ns`, or the epoch).
pub fn stamp_ns(traj: &Trajectory, t: f64) -> i64 {
    traj.meta.start_ns.unwrap_or(0) + (t * 1e9).round() as i64
}

/// A ROS header at `ns` in `frame`; a stamp out of `int32` seconds' range is an error.
pub fn header(ns: i64, frame: &str) -> Result<Header> {
    Ok(Header {
        stamp: Time::from_nanos(ns)
            .ok_or_else(|| Error::Bag(format!("the time {ns} ns is out of a ROS stamp's range")))?,
        frame_id: frame.to_string(),
    })
}

/// The log time of a stamp (a bag's log times are unsigned).
pub fn log_time(ns: i64) -> u64 {
    u64::try_from(ns).unwrap_or(0)
}

/// The ground-plane pose at `x`, `y` facing `heading`.
pub fn ground_pose(x: f64, y: f64, heading: f64) -> Pose {
    Pose {
        position: super::msgs::Point { x, y, z: 0.0 },
        orientation: Quaternion::from_yaw(heading),
    }
}

/// The `nav_msgs/msg/Path` through the points `x`, `y` stamped `stamps_ns`, in `frame`, the
/// path's own stamp `at_ns`; each pose faces the direction of travel to the next.
pub fn nav_path(
    frame: &str,
    at_ns: i64,
    stamps_ns: &[i64],
    x: &[f64],
    y: &[f64],
) -> Result<NavPath> {
    let heading = travel_heading(x, y);
    let poses = (0..x.len().min(y.len()).min(stamps_ns.len()))
        .map(|i| {
            Ok(PoseStamped {
                header: header(stamps_ns[i], frame)?,
                pose: ground_pose(x[i], y[i], heading[i]),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(NavPath {
        header: header(at_ns, frame)?,
        poses,
    })
}

/// The frame a trajectory's poses are written in: its own, or `odom`.
pub fn frame_of(traj: &Trajectory) -> &str {
    traj.meta.frame.as_deref().unwrap_or("odom")
}

/// Writes `traj` under `prefix`: `{prefix}/pose` (`geometry_msgs/msg/PoseStamped`) and
/// `{prefix}/odom` (`nav_msgs/msg/Odometry`, child frame `base_link`), one message per sample.
pub fn write_trajectory(bag: &mut BagWriter, traj: &Trajectory, prefix: &str) -> Result<()> {
    let frame = frame_of(traj);
    let (pose_topic, odom_topic) = (format!("{prefix}/pose"), format!("{prefix}/odom"));
    for i in 0..traj.len() {
        let ns = stamp_ns(traj, traj.t[i]);
        let header = header(ns, frame)?;
        let pose = ground_pose(traj.x[i], traj.y[i], traj.heading[i]);
        bag.write(
            &pose_topic,
            "geometry_msgs/msg/PoseStamped",
            log_time(ns),
            &PoseStamped {
                header: header.clone(),
                pose,
            },
        )?;
        let odom = Odometry {
            header,
            child_frame_id: "base_link".into(),
            pose: PoseWithCovariance {
                pose,
                ..PoseWithCovariance::default()
            },
            ..Odometry::default()
        };
        bag.write(&odom_topic, "nav_msgs/msg/Odometry", log_time(ns), &odom)?;
    }
    Ok(())
}

impl Trajectory {
    /// Write the walk as an MCAP bag: `/walker/pose` and `/walker/odom` (see
    /// [`write_trajectory`]), atomically.
    pub fn write_bag(&self, path: impl AsRef<Path>) -> Result<()> {
        let mut bag = BagWriter::create(path.as_ref())?;
        write_trajectory(&mut bag, self, "/walker")?;
        bag.commit()
    }
}
