//! What is asked of a bag (topic, TF frames, label topic, time range) and how the gathered poses
//! become recordings: sorted by stamp, cut by time and by label, times relative to the first.

use std::path::Path;

use srnpb_core::Cancel;

use super::read::{Gathered, gather};
use crate::csv::travel_heading;
use crate::{Error, Metadata, Recording, Result, Trajectory};

/// Which recording to read from a bag.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BagQuery {
    /// The topic of the poses (`/robot2/odom`, or `/tf` with [`Self::child_frame`]).
    pub topic: String,
    /// On a `tf2_msgs/msg/TFMessage` topic: the frame whose position is the recording.
    pub child_frame: Option<String>,
    /// On a TF topic: the frame it is placed in (None: whichever, if there is one).
    pub parent_frame: Option<String>,
    /// A `std_msgs/msg/String` topic holding the current label: the recording is cut where it
    /// changes, each piece labelled by it (poses before the first label, or under an empty
    /// one, are left out).
    pub labels: Option<String>,
    /// Seconds after the topic's first pose where the recording starts.
    pub start: Option<f64>,
    /// Seconds after the topic's first pose where it ends (inclusive).
    pub end: Option<f64>,
}

/// One pose as read: its stamp (ns, the log time where the header's is zero), where, which
/// way (None for a point), in which frame.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Pose {
    pub stamp_ns: i64,
    pub log_ns: u64,
    pub x: f64,
    pub y: f64,
    pub yaw: Option<f64>,
    pub frame: String,
}

/// Reads the recordings `q` asks for from the MCAP bag at `path`: one, or with a label topic one
/// per labelled stretch (`id` `topic[k]`, `label` the label), in time order.
pub fn read_bag(path: &Path, q: &BagQuery, cancel: &Cancel) -> Result<Vec<Recording>> {
    check(q)?;
    let got = gather(path, q, cancel)?;
    recordings(got, q, &path.display().to_string())
        .map_err(|e| Error::Bag(format!("{}: {e}", path.display())))
}

/// [`read_bag`] from bytes in memory (for the fuzzer and tests).
pub fn read_bag_bytes(bytes: &[u8], q: &BagQuery) -> Result<Vec<Recording>> {
    check(q)?;
    let got = super::read::gather_from(&mut &bytes[..], q, &Cancel::NEVER)?;
    recordings(got, q, "bag").map_err(Error::Bag)
}

fn check(q: &BagQuery) -> Result<()> {
    let bad = |m: &str| Err(Error::Bag(m.to_string()));
    if q.topic.is_empty() {
        return bad("no topic given: name the topic of the poses (e.g. --topic /robot/odom)");
    }
    if q.parent_frame.is_some() && q.child_frame.is_none() {
        return bad("a parent frame without a child frame: name the frame to follow");
    }
    for (name, v) in [("start", q.start), ("end", q.end)] {
        if v.is_some_and(|v| !v.is_finite()) {
            return Err(Error::Bag(format!("the time range's {name} is not finite")));
        }
    }
    if let (Some(a), Some(b)) = (q.start, q.end)
        && a > b
    {
        return Err(Error::Bag(format!(
            "the time range ends ({b} s) before it starts ({a} s)"
        )));
    }
    Ok(())
}

/// The gathered poses as recordings; errors say what is missing (without the file's name).
fn recordings(
    mut got: Gathered,
    q: &BagQuery,
    source: &str,
) -> std::result::Result<Vec<Recording>, String> {
    if !got.topic_seen {
        let topics: Vec<String> = got
            .topics
            .iter()
            .map(|(t, ty)| format!("{t} ({ty})"))
            .collect();
        return Err(format!(
            "no topic {} in the bag (its topics: {})",
            q.topic,
            if topics.is_empty() {
                "none".into()
            } else {
                topics.join(", ")
            }
        ));
    }
    if let Some(labels) = &q.labels
        && !got.topics.iter().any(|(t, _)| t == labels)
    {
        return Err(format!("no label topic {labels} in the bag"));
    }
    let is_tf = got
        .topics
        .iter()
        .any(|(t, ty)| t == &q.topic && ty == "tf2_msgs/msg/TFMessage");
    if is_tf && q.child_frame.is_none() {
        return Err(format!(
            "topic {} holds TF messages: name the child frame to follow (its edges: {})",
            q.topic,
            edges(&got)
        ));
    }
    let mut poses = std::mem::take(&mut got.poses);
    if poses.is_empty() {
        return Err(match &q.child_frame {
            Some(child) if is_tf => format!(
                "topic {} has no transform of frame {child}{} (its edges, parent -> child: {})",
                q.topic,
                q.parent_frame
                    .as_ref()
                    .map(|p| format!(" in frame {p}"))
                    .unwrap_or_default(),
                edges(&got)
            ),
            _ => format!("topic {} has no messages", q.topic),
        });
    }
    if is_tf && q.parent_frame.is_none() {
        let parents: std::collections::BTreeSet<&str> =
            poses.iter().map(|p| p.frame.as_str()).collect();
        if parents.len() > 1 {
            return Err(format!(
                "frame {} has several parents on {} ({}): name one",
                q.child_frame.as_deref().unwrap_or_default(),
                q.topic,
                parents.into_iter().collect::<Vec<_>>().join(", ")
            ));
        }
    }
    for p in &mut poses {
        if p.stamp_ns == 0 {
            p.stamp_ns = i64::try_from(p.log_ns).unwrap_or(i64::MAX);
        }
    }
    // Stable: poses of one stamp stay in file order for the error below.
    poses.sort_by_key(|p| p.stamp_ns);
    if let Some(w) = poses.windows(2).find(|w| w[0].stamp_ns == w[1].stamp_ns) {
        return Err(format!(
            "topic {}: two poses share the stamp {} ns (times must increase)",
            q.topic, w[0].stamp_ns
        ));
    }
    let first = poses[0].stamp_ns;
    let secs = |ns: i64| (ns - first) as f64 / 1e9;
    poses.retain(|p| {
        let t = secs(p.stamp_ns);
        q.start.is_none_or(|a| t >= a) && q.end.is_none_or(|b| t <= b)
    });
    if poses.is_empty() {
        return Err(format!(
            "topic {}: no poses in the time range {}..{} s",
            q.topic,
            q.start.map(|v| v.to_string()).unwrap_or_default(),
            q.end.map(|v| v.to_string()).unwrap_or_default()
        ));
    }
    let source = format!("{source} {}", q.topic);
    let Some(label_topic) = &q.labels else {
        return Ok(vec![Recording {
            id: q.topic.clone(),
            label: None,
            trajectory: trajectory(&poses, &source),
        }]);
    };
    let mut labels = got.labels;
    labels.sort_by_key(|l| l.0);
    let mut out = Vec::new();
    let mut run: Vec<Pose> = Vec::new();
    let mut current: Option<&str> = None;
    let mut next = 0;
    // Each pose takes the label last published at or before its log time.
    let mut by_log: Vec<&Pose> = poses.iter().collect();
    by_log.sort_by_key(|p| p.log_ns);
    for p in by_log {
        let before = current;
        while next < labels.len() && labels[next].0 <= p.log_ns {
            current = Some(labels[next].1.as_str()).filter(|l| !l.is_empty());
            next += 1;
        }
        if before != current || current.is_none() {
            flush(&mut out, &mut run, before, &source, &q.topic);
        }
        if current.is_some() {
            run.push(p.clone());
        }
    }
    flush(&mut out, &mut run, current, &source, &q.topic);
    if out.is_empty() {
        return Err(format!(
            "label topic {label_topic}: no pose of {} falls under a label",
            q.topic
        ));
    }
    Ok(out)
}

/// Ends a labelled stretch: its poses become a recording.
fn flush(
    out: &mut Vec<Recording>,
    run: &mut Vec<Pose>,
    label: Option<&str>,
    source: &str,
    topic: &str,
) {
    if let (false, Some(label)) = (run.is_empty(), label) {
        run.sort_by_key(|p| p.stamp_ns);
        out.push(Recording {
            id: format!("{topic}[{}]", out.len()),
            label: Some(label.to_string()),
            trajectory: trajectory(run, source),
        });
    }
    run.clear();
}

/// The poses (sorted, distinct stamps) as a trajectory whose `t` counts from the first.
fn trajectory(poses: &[Pose], source: &str) -> Trajectory {
    let start = poses[0].stamp_ns;
    let t = poses
        .iter()
        .map(|p| (p.stamp_ns - start) as f64 / 1e9)
        .collect();
    let x: Vec<f64> = poses.iter().map(|p| p.x).collect();
    let y: Vec<f64> = poses.iter().map(|p| p.y).collect();
    let heading = if poses.iter().all(|p| p.yaw.is_some()) {
        unwrap(poses.iter().map(|p| p.yaw.unwrap_or_default()))
    } else {
        travel_heading(&x, &y)
    };
    Trajectory {
        t,
        x,
        y,
        heading,
        meta: Metadata {
            version: crate::VERSION.to_string(),
            source: Some(source.to_string()),
            frame: Some(poses[0].frame.clone()).filter(|f| !f.is_empty()),
            start_ns: Some(start),
            ..Metadata::default()
        },
    }
}

/// Angles in (-pi, pi] made continuous: each differs from the one before by less than pi.
fn unwrap(angles: impl Iterator<Item = f64>) -> Vec<f64> {
    use std::f64::consts::{PI, TAU};
    let mut out: Vec<f64> = Vec::new();
    for a in angles {
        out.push(match out.last() {
            None => a,
            Some(&last) => last + ((a - last + PI).rem_euclid(TAU) - PI),
        });
    }
    out
}

fn edges(got: &Gathered) -> String {
    if got.edges.is_empty() {
        return "none".into();
    }
    got.edges
        .iter()
        .map(|(p, c)| format!("{p} -> {c}"))
        .collect::<Vec<_>>()
        .join(", ")
}
