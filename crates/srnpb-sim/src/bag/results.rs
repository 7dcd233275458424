//! What recognition, forecasts and imitation conclude, written as a ROS 2 bag (`srnpb
//! recognise/forecast/imitate -o out.mcap`, Python's `write_recognition_bag`) whose topics a
//! robotics viewer shows without configuration, in the observed recording's frame and at its
//! stamps:
//!
//! | topic | type | what |
//! |---|---|---|
//! | `/srnpb/observed` | `geometry_msgs/msg/PoseStamped` | each row as srnpb saw it (after resampling), facing the direction of travel |
//! | `/srnpb/prediction` | `geometry_msgs/msg/PoseStamped` | recognise, forecast (the rows observed): the prediction of the next row, made at this one |
//! | `/srnpb/label` | `std_msgs/msg/String` | the label recognised (imitate: once, at the last observed row) |
//! | `/srnpb/confidence` | `std_msgs/msg/Float64` | the label's confidence, 0 to 1 |
//! | `/srnpb/pb` | `std_msgs/msg/Float64MultiArray` | the PB vector |
//! | `/srnpb/forecast` | `nav_msgs/msg/Path` | forecast: the steps after the observed rows |
//! | `/srnpb/plan`, `/srnpb/walked` | `nav_msgs/msg/Path` | imitate: walker B's plan and walk |

use std::path::{Path, PathBuf};

use srnpb_core::{Model, Sequence, Timed};

use super::msgs::{
    Float64, Float64MultiArray, MultiArrayDimension, MultiArrayLayout, PoseStamped, Text,
};
use super::write::{BagWriter, frame_of, ground_pose, header, log_time, nav_path};
use crate::{Error, Result, Trajectory};

/// Where a walk's results are placed in a bag: the frame of its poses and the stamp (ns since
/// the epoch) of its time zero.
#[derive(Clone, Debug)]
pub struct Origin {
    /// The frame.
    pub frame: String,
    /// The stamp of `t = 0`.
    pub start_ns: i64,
}

impl Origin {
    /// Where `traj` is: its frame and first stamp (read from a bag), else `odom` from the
    /// epoch.
    pub fn of(traj: &Trajectory) -> Origin {
        Origin {
            frame: frame_of(traj).to_string(),
            start_ns: traj.meta.start_ns.unwrap_or(0),
        }
    }
}

const POSE: &str = "geometry_msgs/msg/PoseStamped";

/// A result bag being written; nothing replaces the target before [`ResultBag::commit`].
pub struct ResultBag {
    bag: BagWriter,
    out: PathBuf,
    origin: Origin,
    /// The last observed row, written when the next shows which way it faced.
    pending: Option<(f64, [f64; 2])>,
    heading: f64,
}

impl ResultBag {
    /// Starts the bag at `path` for a walk placed at `origin`.
    pub fn create(path: &Path, origin: Origin) -> Result<ResultBag> {
        Ok(ResultBag {
            bag: BagWriter::create(path)?,
            out: path.to_path_buf(),
            origin,
            pending: None,
            heading: 0.0,
        })
    }

    /// The stamp (ns) of `t` seconds into the walk.
    pub fn stamp(&self, t: f64) -> i64 {
        self.origin.start_ns + (t * 1e9).round() as i64
    }

    fn pose(&mut self, topic: &str, t: f64, xy: [f64; 2], heading: f64) -> Result<()> {
        let ns = self.stamp(t);
        let msg = PoseStamped {
            header: header(ns, &self.origin.frame)?,
            pose: ground_pose(xy[0], xy[1], heading),
        };
        self.bag.write(topic, POSE, log_time(ns), &msg)
    }

    /// The observed row `xy` at `t` seconds, on `/srnpb/observed` (written once the next row,
    /// or the end, tells its heading).
    pub fn observed(&mut self, t: f64, xy: [f64; 2]) -> Result<()> {
        if let Some((t0, p)) = self.pending.take() {
            let (dx, dy) = (xy[0] - p[0], xy[1] - p[1]);
            if dx != 0.0 || dy != 0.0 {
                self.heading = dy.atan2(dx);
            }
            self.pose("/srnpb/observed", t0, p, self.heading)?;
        }
        self.pending = Some((t, xy));
        Ok(())
    }

    /// One recognition step at `t`: the prediction `pred` of the next row made at row `xy`, the
    /// PB vector, the label and its confidence.
    pub fn step(
        &mut self,
        t: f64,
        xy: [f64; 2],
        pred: [f64; 2],
        pb: &[f64],
        label: &str,
        confidence: f64,
    ) -> Result<()> {
        self.observed(t, xy)?;
        let heading = (pred[1] - xy[1]).atan2(pred[0] - xy[0]);
        self.pose("/srnpb/prediction", t, pred, heading)?;
        self.conclusion(t, label, Some(confidence), pb)
    }

    /// The label (and its confidence, if known) and the PB vector at `t`.
    pub fn conclusion(
        &mut self,
        t: f64,
        label: &str,
        confidence: Option<f64>,
        pb: &[f64],
    ) -> Result<()> {
        let log = log_time(self.stamp(t));
        let text = Text { data: label.into() };
        self.bag
            .write("/srnpb/label", "std_msgs/msg/String", log, &text)?;
        if let Some(c) = confidence {
            let msg = Float64 { data: c };
            self.bag
                .write("/srnpb/confidence", "std_msgs/msg/Float64", log, &msg)?;
        }
        let n = u32::try_from(pb.len()).unwrap_or(u32::MAX);
        let msg = Float64MultiArray {
            layout: MultiArrayLayout {
                dim: vec![MultiArrayDimension {
                    label: "pb".into(),
                    size: n,
                    stride: n,
                }],
                data_offset: 0,
            },
            data: pb.to_vec(),
        };
        let ty = "std_msgs/msg/Float64MultiArray";
        self.bag.write("/srnpb/pb", ty, log, &msg)
    }

    /// `seq` as a `nav_msgs/msg/Path` on `topic`, stamped at `at` seconds, its k-th pose at
    /// `at + (k + 1) * step`.
    /// A result that is not finite is an error, nothing written.
    pub fn path(&mut self, topic: &str, at: f64, step: f64, seq: &Sequence) -> Result<()> {
        if let Some(i) = seq.as_slice().iter().position(|v| !v.is_finite()) {
            return Err(Error::Bag(format!(
                "{}: not written: row {} of {topic} is not finite (the model's numbers overflow \
                 on this input; is the model file damaged, or the walk in another unit?)",
                self.out.display(),
                i / seq.dim().max(1)
            )));
        }
        let (x, y): (Vec<f64>, Vec<f64>) = (0..seq.len())
            .map(|k| (seq.row(k)[0], seq.row(k)[1]))
            .unzip();
        let stamps: Vec<i64> = (0..seq.len())
            .map(|k| self.stamp(at + (k + 1) as f64 * step))
            .collect();
        let at_ns = self.stamp(at);
        let msg = nav_path(&self.origin.frame, at_ns, &stamps, &x, &y)?;
        let ty = "nav_msgs/msg/Path";
        self.bag.write(topic, ty, log_time(at_ns), &msg)
    }

    /// Finishes the bag and puts it in place atomically.
    pub fn commit(mut self) -> Result<()> {
        if let Some((t, p)) = self.pending.take() {
            let heading = self.heading;
            self.pose("/srnpb/observed", t, p, heading)?;
        }
        self.bag.commit()
    }
}

/// The time (s) of row `i` of `walk`: its own, or the row's index for a walk without times.
pub fn time_of(walk: &Timed, i: usize) -> f64 {
    walk.times.as_ref().map_or(i as f64, |t| t[i])
}

/// The seconds between steps of results that continue `walk`: its own sample period, else the
/// model's, else one (as the rows of a walk without times are counted).
pub fn step_of(walk: &Timed, model: &Model) -> f64 {
    walk.period()
        .ok()
        .flatten()
        .or(model.sample_period())
        .unwrap_or(1.0)
}

impl ResultBag {
    /// The recognition `rec` of the first rows of `observed` (labels named by `labels`), step
    /// by step ([`ResultBag::step`]); the rows after them, if any, as observed only.
    pub fn recognition(
        &mut self,
        observed: &Timed,
        rec: &srnpb_core::Recognition,
        labels: &[String],
    ) -> Result<()> {
        let n_labels = labels.len();
        let steps = observed.seq.len().min(rec.labels.len());
        for t in 0..observed.seq.len() {
            let row = observed.seq.row(t);
            let (time, xy) = (time_of(observed, t), [row[0], row[1]]);
            if t >= steps {
                self.observed(time, xy)?;
                continue;
            }
            let (pred, label) = (rec.prediction.row(t), rec.labels[t]);
            self.step(
                time,
                xy,
                [pred[0], pred[1]],
                &rec.pb[t * rec.n_pb..(t + 1) * rec.n_pb],
                labels.get(label).map_or("", String::as_str),
                rec.confidence[t * n_labels + label],
            )?;
        }
        Ok(())
    }
}

/// Writes the recognition `rec` of the rows `observed` (labels named by `labels`) as a bag at
/// `path`: per step the observed pose, the prediction, the label, its confidence and the PB.
pub fn write_recognition(
    path: &Path,
    origin: Origin,
    observed: &Timed,
    rec: &srnpb_core::Recognition,
    labels: &[String],
) -> Result<()> {
    let mut bag = ResultBag::create(path, origin)?;
    bag.recognition(observed, rec, labels)?;
    bag.commit()
}
