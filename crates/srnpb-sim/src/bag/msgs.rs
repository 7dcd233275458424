//! The ROS 2 messages srnpb reads and writes, as serde structs the `cdr` crate encodes, and
//! their `ros2msg` definitions (embedded in written bags so that viewers decode them).
//!
//! Field order is the wire order: CDR has no field names, so a struct here must list the fields
//! exactly as the `.msg` file does.

use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Whole seconds.
    pub sec: i32,
    /// Nanoseconds past `sec`.
    pub nanosec: u32,
}

impl Time {
    /// Nanoseconds since the epoch; a negative `sec` counts back from it.
    pub fn nanos(self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }

    /// The stamp of `nanos` (None past the year 2038 or before 1901, which `int32` seconds
    /// cannot hold).
    pub fn from_nanos(nanos: i64) -> Option<Time> {
        Some(Time {
            sec: i32::try_from(nanos.div_euclid(1_000_000_000)).ok()?,
            nanosec: nanos.rem_euclid(1_000_000_000) as u32,
        })
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// When the data was taken.
    pub stamp: Time,
    /// The frame the data is in.
    pub frame_id: String,
}

/// `geometry_msgs/msg/Point` (and `Vector3`, which has the same fields).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Metres.
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// Vector part, x.
    pub x: f64,
    /// Vector part, y.
    pub y: f64,
    /// Vector part, z.
    pub z: f64,
    /// Scalar part.
    pub w: f64,
}

impl Default for Quaternion {
    /// The identity, as ROS 2 defaults it.
    fn default() -> Quaternion {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl Quaternion {
    /// The rotation about z by `yaw` radians.
    pub fn from_yaw(yaw: f64) -> Quaternion {
        let (s, c) = (yaw / 2.0).sin_cos();
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: s,
            w: c,
        }
    }

    /// The heading of the rotated x axis in the ground plane, radians in (-pi, pi]: the yaw of
    /// a Z-Y-X decomposition, which stays right for a tilted robot.
    pub fn yaw(&self) -> f64 {
        let Quaternion { x, y, z, w } = *self;
        (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
    }
}

/// `geometry_msgs/msg/Pose`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Where.
    pub position: Point,
    /// Which way.
    pub orientation: Quaternion,
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The pose in that frame.
    pub pose: Pose,
}

/// A row-major 6 x 6 covariance (`float64[36]` on the wire: CDR writes fixed arrays without a
/// length, so nested arrays of 6 lay out as the 36 numbers, and serde derives them).
pub type Covariance = [[f64; 6]; 6];

/// `geometry_msgs/msg/PoseWithCovariance`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovariance {
    /// The pose.
    pub pose: Pose,
    /// Its uncertainty (x, y, z, rotations about x, y, z).
    pub covariance: Covariance,
}

/// `geometry_msgs/msg/PoseWithCovarianceStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseWithCovarianceStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The pose.
    pub pose: PoseWithCovariance,
}

/// `geometry_msgs/msg/Twist`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Metres per second.
    pub linear: Point,
    /// Radians per second.
    pub angular: Point,
}

/// `geometry_msgs/msg/TwistWithCovariance`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TwistWithCovariance {
    /// The velocity.
    pub twist: Twist,
    /// Its uncertainty.
    pub covariance: Covariance,
}

/// `nav_msgs/msg/Odometry`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Odometry {
    /// Stamp and the frame of the pose.
    pub header: Header,
    /// The frame of the twist.
    pub child_frame_id: String,
    /// The pose.
    pub pose: PoseWithCovariance,
    /// The velocity.
    pub twist: TwistWithCovariance,
}

/// `geometry_msgs/msg/PointStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The point.
    pub point: Point,
}

/// `geometry_msgs/msg/Transform`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// The child frame's origin in the parent frame.
    pub translation: Point,
    /// The child frame's rotation in the parent frame.
    pub rotation: Quaternion,
}

/// `geometry_msgs/msg/TransformStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// The frame placed.
    pub child_frame_id: String,
    /// Where it is.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// Edges of the frame tree.
    pub transforms: Vec<TransformStamped>,
}

/// `std_msgs/msg/String`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Text {
    /// The text.
    pub data: String,
}

/// `std_msgs/msg/Float64`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64 {
    /// The number.
    pub data: f64,
}

/// `std_msgs/msg/MultiArrayDimension`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayDimension {
    /// Name of the dimension.
    pub label: String,
    /// Its length.
    pub size: u32,
    /// Stride.
    pub stride: u32,
}

/// `std_msgs/msg/MultiArrayLayout`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MultiArrayLayout {
    /// Dimensions.
    pub dim: Vec<MultiArrayDimension>,
    /// Padding elements at the front of `data`.
    pub data_offset: u32,
}

/// `std_msgs/msg/Float64MultiArray`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Float64MultiArray {
    /// Layout of `data`.
    pub layout: MultiArrayLayout,
    /// The numbers.
    pub data: Vec<f64>,
}

/// `nav_msgs/msg/Path`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NavPath {
    /// Stamp and frame.
    pub header: Header,
    /// The poses along the path.
    pub poses: Vec<PoseStamped>,
}

const TIME: &str = "int32 sec\nuint32 nanosec\n";
const HEADER: &str = "builtin_interfaces/Time stamp\nstring frame_id\n";
const POINT: &str = "float64 x\nfloat64 y\nfloat64 z\n";
const QUATERNION: &str = "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n";
const POSE: &str = "Point position\nQuaternion orientation\n";
const POSE_STAMPED: &str = "std_msgs/Header header\nPose pose\n";
const POSE_COV: &str = "Pose pose\nfloat64[36] covariance\n";
const TWIST: &str = "Vector3 linear\nVector3 angular\n";
const TWIST_COV: &str = "Twist twist\nfloat64[36] covariance\n";
const DIM: &str = "string label\nuint32 size\nuint32 stride\n";
const LAYOUT: &str = "MultiArrayDimension[] dim\nuint32 data_offset\n";

/// The `ros2msg` definition of `name` (`pkg/msg/Type`) as rosbag2 embeds it: the message's own
/// fields, then each type it uses after a line of `=` and `MSG: pkg/Type`; None for a type not
/// listed here.
pub fn definition(name: &str) -> Option<String> {
    let (own, deps): (&str, &[(&str, &str)]) = match name {
        "geometry_msgs/msg/PoseStamped" => (POSE_STAMPED, &[HDR, TM, PS, PT, QT]),
        "geometry_msgs/msg/PoseWithCovarianceStamped" => (
            "std_msgs/Header header\nPoseWithCovariance pose\n",
            &[
                HDR,
                TM,
                ("geometry_msgs/PoseWithCovariance", POSE_COV),
                PS,
                PT,
                QT,
            ],
        ),
        "nav_msgs/msg/Odometry" => (
            "std_msgs/Header header\nstring child_frame_id\n\
             geometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
            &[
                HDR,
                TM,
                ("geometry_msgs/PoseWithCovariance", POSE_COV),
                PS,
                PT,
                QT,
                ("geometry_msgs/TwistWithCovariance", TWIST_COV),
                ("geometry_msgs/Twist", TWIST),
                ("geometry_msgs/Vector3", POINT),
            ],
        ),
        "geometry_msgs/msg/PointStamped" => {
            ("std_msgs/Header header\nPoint point\n", &[HDR, TM, PT])
        }
        "tf2_msgs/msg/TFMessage" => (
            "geometry_msgs/TransformStamped[] transforms\n",
            &[
                (
                    "geometry_msgs/TransformStamped",
                    "std_msgs/Header header\nstring child_frame_id\nTransform transform\n",
                ),
                HDR,
                TM,
                (
                    "geometry_msgs/Transform",
                    "Vector3 translation\nQuaternion rotation\n",
                ),
                ("geometry_msgs/Vector3", POINT),
                QT,
            ],
        ),
        "nav_msgs/msg/Path" => (
            "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
            &[
                HDR,
                TM,
                ("geometry_msgs/PoseStamped", POSE_STAMPED),
                PS,
                PT,
                QT,
            ],
        ),
        "std_msgs/msg/String" => ("string data\n", &[]),
        "std_msgs/msg/Float64" => ("float64 data\n", &[]),
        "std_msgs/msg/Float64MultiArray" => (
            "MultiArrayLayout layout\nfloat64[] data\n",
            &[
                ("std_msgs/MultiArrayLayout", LAYOUT),
                ("std_msgs/MultiArrayDimension", DIM),
            ],
        ),
        _ => return None,
    };
    let mut text = own.to_string();
    for (dep, fields) in deps {
        text.push_str(SEPARATOR);
        text.push_str(&format!("MSG: {dep}\n{fields}"));
    }
    Some(text)
}

const SEPARATOR: &str =
    "================================================================================\n";
const HDR: (&str, &str) = ("std_msgs/Header", HEADER);
const TM: (&str, &str) = ("builtin_interfaces/Time", TIME);
const PS: (&str, &str) = ("geometry_msgs/Pose", POSE);
const PT: (&str, &str) = ("geometry_msgs/Point", POINT);
const QT: (&str, &str) = ("geometry_msgs/Quaternion", QUATERNION);

/// The message types a recording can be read from.
pub const POSE_TYPES: [&str; 5] = [
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseWithCovarianceStamped",
    "nav_msgs/msg/Odometry",
    "geometry_msgs/msg/PointStamped",
    "tf2_msgs/msg/TFMessage",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_round_trips_through_the_quaternion() {
        for yaw in [0.0, 0.5, -2.0, 3.0] {
            assert!((Quaternion::from_yaw(yaw).yaw() - yaw).abs() < 1e-12);
        }
    }

    #[test]
    fn stamps_convert_both_ways() {
        let t = Time {
            sec: -2,
            nanosec: 5,
        };
        assert_eq!(Time::from_nanos(t.nanos()), Some(t));
        assert_eq!(Time::from_nanos(i64::MAX), None);
    }

    #[test]
    fn every_type_has_a_definition() {
        for name in POSE_TYPES {
            assert!(definition(name).is_some(), "{name}");
        }
    }
}
