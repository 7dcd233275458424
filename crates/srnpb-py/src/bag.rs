//! `read_bag`: recordings from a ROS 2 bag (MCAP), read by srnpb-sim's bag reader.

use std::path::PathBuf;

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use srnpb_sim::bag::{BagQuery, BagWriter, write_trajectory};

use crate::args::{Real, real};
use crate::cancel::detached;
use crate::errors::format_error;
use crate::sim::Trajectory;

/// Read a recording from the topic `topic` of the MCAP bag at `path`: a `Trajectory` (times in
/// seconds from the first pose; `meta["frame"]` and `meta["start_ns"]`, the first stamp in
/// nanoseconds since the epoch). The topic holds geometry_msgs/msg/PoseStamped,
/// PoseWithCovarianceStamped, PointStamped, nav_msgs/msg/Odometry (heading from the
/// quaternion) or tf2_msgs/msg/TFMessage (with `child_frame`, and `parent_frame` when the frame
/// has several parents). `start`, `end`: seconds after the topic's first pose. With `labels`, a
/// std_msgs/msg/String topic holding the current label: a dict label -> list of Trajectory, one
/// per stretch of one label, in time order, which `srnpb.train` takes as it is (times and all).
/// The same reader as `srnpb train bag.mcap --topic ...`. Releases the GIL. Raises FormatError
/// for a damaged bag, a foreign message type, a missing topic or frame; FileNotFoundError.
#[pyfunction]
#[pyo3(signature = (path, *, topic, child_frame=None, parent_frame=None, labels=None, start=None, end=None))]
#[allow(clippy::too_many_arguments)]
pub fn read_bag(
    py: Python<'_>,
    path: PathBuf,
    topic: String,
    child_frame: Option<String>,
    parent_frame: Option<String>,
    labels: Option<String>,
    start: Option<Real>,
    end: Option<Real>,
) -> PyResult<Py<PyAny>> {
    let labelled = labels.is_some();
    let q = BagQuery {
        topic,
        child_frame,
        parent_frame,
        labels,
        start: real(start),
        end: real(end),
    };
    let recordings = detached(py, |c| srnpb_sim::bag::read_bag(&path, &q, c))?;
    if !labelled {
        let one = recordings
            .into_iter()
            .next()
            .ok_or_else(|| format_error(format!("{}: no recording", path.display())))?;
        return Ok(Py::new(py, Trajectory(one.trajectory))?.into_any());
    }
    let out = PyDict::new(py);
    for r in recordings {
        let label = r.label.unwrap_or_default();
        let list = match out.get_item(&label)? {
            Some(list) => list.cast_into::<PyList>()?,
            None => {
                let list = PyList::empty(py);
                out.set_item(&label, &list)?;
                list
            }
        };
        list.append(Trajectory(r.trajectory))?;
    }
    Ok(out.into_any().unbind())
}

/// Write walks as one MCAP bag, atomically: `walks` maps a topic prefix to a `Trajectory`,
/// written as `{prefix}/pose` (geometry_msgs/msg/PoseStamped) and `{prefix}/odom`
/// (nav_msgs/msg/Odometry) in the trajectory's frame (`meta["frame"]`, else "odom"), stamped
/// from `meta["start_ns"]` (else the epoch); the message definitions are embedded. What
/// `srnpb simulate -o walk.mcap` writes for one walk under "/walker". Releases the GIL.
#[pyfunction]
pub fn write_bag(
    py: Python<'_>,
    path: PathBuf,
    walks: std::collections::BTreeMap<String, PyRef<'_, Trajectory>>,
) -> PyResult<()> {
    let walks: Vec<(String, srnpb_sim::Trajectory)> =
        walks.into_iter().map(|(p, t)| (p, t.0.clone())).collect();
    detached(py, |_| {
        let mut bag = BagWriter::create(&path)?;
        for (prefix, traj) in &walks {
            write_trajectory(&mut bag, traj, prefix)?;
        }
        bag.commit()
    })
}
