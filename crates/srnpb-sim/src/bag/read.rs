//! Reading a recording out of an MCAP bag as it streams past: the container is read record by
//! record (memory bounded by a chunk, not the bag), and only the messages of the asked topics
//! are decoded.

use std::collections::BTreeSet;
use std::fs::File;
use std::io::Read;
use std::path::Path;

use mcap::records::Record;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use srnpb_core::Cancel;

use super::cdr::decode;
use super::msgs::{
    Odometry, POSE_TYPES, PointStamped, PoseStamped, PoseWithCovarianceStamped, Text, TfMessage,
};
use super::select::{BagQuery, Pose};
use crate::{Error, Result};

/// Longest record accepted outside a chunk, and most compressed chunk data buffered, bytes: a
/// damaged length field is refused instead of allocated (a camera frame is a few MB).
pub const MAX_RECORD: usize = 256 << 20;

/// Bytes asked of the file per read: the reader's own request may be a whole record's length.
const READ_SIZE: usize = 1 << 20;

/// What a pass over the bag gathered: the poses and label changes, and what was seen of the
/// rest for the messages of errors.
#[derive(Default)]
pub(crate) struct Gathered {
    /// The asked topic's poses, in file order.
    pub poses: Vec<Pose>,
    /// `(log time, label)` of each message on the label topic, in file order.
    pub labels: Vec<(u64, String)>,
    /// Every topic of the bag, with its message type.
    pub topics: BTreeSet<(String, String)>,
    /// For a TF topic: every `parent -> child` edge seen.
    pub edges: BTreeSet<(String, String)>,
    /// Whether the asked topic has a channel at all.
    pub topic_seen: bool,
}

/// Which decoder a channel's messages go to.
#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Skip,
    Pose(usize),
    Label,
}

/// Reads the bag at `path` once, gathering the messages `q` asks for.
pub(crate) fn gather(path: &Path, q: &BagQuery, cancel: &Cancel) -> Result<Gathered> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut file = File::open(path).map_err(io)?;
    gather_from(&mut file, q, cancel).map_err(|e| match e {
        Error::Bag(m) => Error::Bag(format!("{}: {m}", path.display())),
        other => other,
    })
}

/// [`gather`] from any byte source (the fuzzer reads from memory).
pub(crate) fn gather_from(src: &mut dyn Read, q: &BagQuery, cancel: &Cancel) -> Result<Gathered> {
    // A chunk's CRC is checked before any of its records is parsed: nothing of a damaged chunk
    // is decoded (its records are buffered, which a chunk's size bounds).
    let opts = LinearReaderOptions::default()
        .with_validate_chunk_crcs(true)
        .with_prevalidate_chunk_crcs(true)
        .with_validate_data_section_crc(true)
        .with_validate_summary_section_crc(true)
        .with_record_length_limit(MAX_RECORD);
    let mut reader = LinearReader::new_with_options(opts);
    let mut out = Gathered::default();
    // Channel id -> decoder, and schema id -> message type name.
    let mut kinds: Vec<Kind> = Vec::new();
    let mut schemas: Vec<Option<String>> = Vec::new();
    let mut records = 0usize;
    while let Some(event) = reader.next_event() {
        match event.map_err(container)? {
            LinearReadEvent::ReadRequest(need) => {
                let buf = reader.insert(need.clamp(1, READ_SIZE));
                let n = read_some(src, buf).map_err(|e| bag(format!("reading failed: {e}")))?;
                reader.notify_read(n);
            }
            LinearReadEvent::Record { opcode, data } => {
                cancel.check_at(records)?;
                records += 1;
                match mcap::parse_record(opcode, data).map_err(container)? {
                    Record::Schema { header, .. } => {
                        let id = usize::from(header.id);
                        if schemas.len() <= id {
                            schemas.resize(id + 1, None);
                        }
                        schemas[id] = Some(header.name);
                    }
                    Record::Channel(ch) => {
                        let ty = schemas
                            .get(usize::from(ch.schema_id))
                            .cloned()
                            .flatten()
                            .unwrap_or_default();
                        let kind = kind_of(q, &ch.topic, &ty, &ch.message_encoding)?;
                        out.topic_seen |= ch.topic == q.topic;
                        out.topics.insert((ch.topic, ty));
                        let id = usize::from(ch.id);
                        if kinds.len() <= id {
                            kinds.resize(id + 1, Kind::Skip);
                        }
                        kinds[id] = kind;
                    }
                    Record::Message { header, data } => {
                        let kind = kinds
                            .get(usize::from(header.channel_id))
                            .copied()
                            .unwrap_or(Kind::Skip);
                        match kind {
                            Kind::Skip => {}
                            Kind::Pose(ty) => {
                                take_pose(&mut out, q, ty, header.log_time, &data)?;
                            }
                            Kind::Label => {
                                let Text { data: label } = decode(&data).map_err(|e| {
                                    bag(format!(
                                        "label topic {}: a message is not a std_msgs/msg/String: \
                                         {e}",
                                        q.labels.as_deref().unwrap_or_default()
                                    ))
                                })?;
                                out.labels.push((header.log_time, label));
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
    }
    Ok(out)
}

/// Fills `buf` from `src` as far as one read goes, retrying interruptions.
fn read_some(src: &mut dyn Read, buf: &mut [u8]) -> std::io::Result<usize> {
    loop {
        match src.read(buf) {
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            other => return other,
        }
    }
}

fn bag(message: String) -> Error {
    Error::Bag(message)
}

/// The container's own errors, said as what they mean for the bag.
fn container(e: mcap::McapError) -> Error {
    use mcap::McapError as E;
    let what = match &e {
        E::UnexpectedEof | E::UnexpectedEoc => "the bag is truncated (it ends inside a record)",
        E::BadMagic => "not an MCAP bag (no MCAP magic; a .db3 bag needs `ros2 bag convert` first)",
        E::BadChunkCrc { .. } | E::BadDataCrc { .. } | E::BadSummaryCrc { .. } => {
            "the bag is damaged (a CRC does not match)"
        }
        _ => "the bag is damaged",
    };
    bag(format!("{what}: {e}"))
}

/// How a channel is read: the asked topic must carry one of the pose types, the label topic
/// `std_msgs/msg/String`, both CDR-encoded.
fn kind_of(q: &BagQuery, topic: &str, ty: &str, encoding: &str) -> Result<Kind> {
    let wanted = if topic == q.topic {
        match POSE_TYPES.iter().position(|&t| t == ty) {
            Some(i) => Kind::Pose(i),
            None => {
                return Err(bag(format!(
                    "topic {topic} holds {} messages; expected one of {}",
                    if ty.is_empty() { "untyped" } else { ty },
                    POSE_TYPES.join(", ")
                )));
            }
        }
    } else if q.labels.as_deref() == Some(topic) {
        if ty != "std_msgs/msg/String" {
            return Err(bag(format!(
                "label topic {topic} holds {ty} messages; expected std_msgs/msg/String"
            )));
        }
        Kind::Label
    } else {
        return Ok(Kind::Skip);
    };
    if encoding != "cdr" {
        return Err(bag(format!(
            "topic {topic} is encoded as {encoding:?}; expected \"cdr\" (a ROS 2 bag)"
        )));
    }
    Ok(wanted)
}

/// Decodes one message of the asked topic (type `POSE_TYPES[ty]`) into its poses.
fn take_pose(out: &mut Gathered, q: &BagQuery, ty: usize, log_ns: u64, data: &[u8]) -> Result<()> {
    let bad = |e: String| {
        bag(format!(
            "topic {}: a message is not a valid {}: {e}",
            q.topic, POSE_TYPES[ty]
        ))
    };
    let pose = |stamp: super::msgs::Time, frame: String, p: super::msgs::Point, yaw| Pose {
        stamp_ns: stamp.nanos(),
        log_ns,
        x: p.x,
        y: p.y,
        yaw,
        frame,
    };
    // The three pose messages carry a header and a pose, the heading in its quaternion.
    let oriented = |h: super::msgs::Header, p: super::msgs::Pose| {
        pose(h.stamp, h.frame_id, p.position, Some(p.orientation.yaw()))
    };
    let one = match ty {
        0 => {
            let m: PoseStamped = decode(data).map_err(bad)?;
            oriented(m.header, m.pose)
        }
        1 => {
            let m: PoseWithCovarianceStamped = decode(data).map_err(bad)?;
            oriented(m.header, m.pose.pose)
        }
        2 => {
            let m: Odometry = decode(data).map_err(bad)?;
            oriented(m.header, m.pose.pose)
        }
        3 => {
            let m: PointStamped = decode(data).map_err(bad)?;
            pose(m.header.stamp, m.header.frame_id, m.point, None)
        }
        _ => {
            let m: TfMessage = decode(data).map_err(bad)?;
            for tf in m.transforms {
                let (parent, child) = (tf.header.frame_id, tf.child_frame_id);
                if q.child_frame.as_deref() == Some(child.as_str())
                    && q.parent_frame.as_deref().is_none_or(|p| p == parent)
                {
                    let r = tf.transform.rotation.yaw();
                    out.poses.push(pose(
                        tf.header.stamp,
                        parent.clone(),
                        tf.transform.translation,
                        Some(r),
                    ));
                }
                out.edges.insert((parent, child));
            }
            return Ok(());
        }
    };
    out.poses.push(one);
    Ok(())
}
