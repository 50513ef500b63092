//! The ROS 2 message types a Waymark bag holds, as serde structs whose field order is the
//! message definition's, so that `cdr` encodes them as ROS 2 does (XCDR1, little-endian, each
//! primitive aligned to its size from the start of the payload). Their `ros2msg` schemas, in the
//! concatenated form rosbag2 and MCAP use, come from [`schema`]. The definitions are ROS 2
//! Humble's (`std_msgs`, `geometry_msgs`, `sensor_msgs`, `nav_msgs`, `tf2_msgs`,
//! `visualization_msgs`, `rcl_interfaces`, `builtin_interfaces`). They are only written here;
//! reading them back is `cdr_read`'s, which checks every length before allocating.

use serde::ser::SerializeTuple as _;
use serde::{Serialize, Serializer};

/// `builtin_interfaces/Time` (also the layout of `builtin_interfaces/Duration`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Time {
    pub sec: i32,
    pub nanosec: u32,
}

impl Time {
    /// A stamp in nanoseconds (since the log's origin).
    pub fn from_ns(ns: u64) -> Self {
        Self { sec: (ns / 1_000_000_000) as i32, nanosec: (ns % 1_000_000_000) as u32 }
    }

    /// Nanoseconds, `None` before the origin.
    pub fn to_ns(self) -> Option<u64> {
        let sec = u64::try_from(self.sec).ok()?;
        Some(sec * 1_000_000_000 + u64::from(self.nanosec))
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Header {
    pub stamp: Time,
    pub frame_id: String,
}

impl Header {
    /// A header stamped `stamp_ns` (since the log's origin) in `frame`.
    pub fn at(stamp_ns: u64, frame: &str) -> Self {
        Self { stamp: Time::from_ns(stamp_ns), frame_id: frame.to_string() }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Self::yaw(0.0)
    }
}

impl Quaternion {
    /// A rotation about z by `yaw_rad` (REP-103: counter-clockwise seen from above).
    pub fn yaw(yaw_rad: f64) -> Self {
        let half = 0.5 * yaw_rad;
        Self { x: 0.0, y: 0.0, z: half.sin(), w: half.cos() }
    }

    /// The rotation's yaw, rad.
    pub fn to_yaw(self) -> f64 {
        (2.0 * (self.w * self.z + self.x * self.y)).atan2(1.0 - 2.0 * (self.y * self.y + self.z * self.z))
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Twist {
    pub linear: Vector3,
    pub angular: Vector3,
}

/// A fixed array of 36 (a 6×6 covariance, row-major): a tuple in CDR, no length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Covariance6(pub [f64; 36]);

impl Default for Covariance6 {
    fn default() -> Self {
        Self([0.0; 36])
    }
}

impl Serialize for Covariance6 {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut t = s.serialize_tuple(36)?;
        for x in &self.0 {
            t.serialize_element(x)?;
        }
        t.end()
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct PoseWithCovariance {
    pub pose: Pose,
    pub covariance: Covariance6,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct TwistWithCovariance {
    pub twist: Twist,
    pub covariance: Covariance6,
}

/// `nav_msgs/Odometry`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Odometry {
    pub header: Header,
    pub child_frame_id: String,
    pub pose: PoseWithCovariance,
    pub twist: TwistWithCovariance,
}

/// `sensor_msgs/JointState`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct JointState {
    pub header: Header,
    pub name: Vec<String>,
    pub position: Vec<f64>,
    pub velocity: Vec<f64>,
    pub effort: Vec<f64>,
}

/// `sensor_msgs/Imu`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Imu {
    pub header: Header,
    pub orientation: Quaternion,
    pub orientation_covariance: [f64; 9],
    pub angular_velocity: Vector3,
    pub angular_velocity_covariance: [f64; 9],
    pub linear_acceleration: Vector3,
    pub linear_acceleration_covariance: [f64; 9],
}

/// `sensor_msgs/Range`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Range {
    pub header: Header,
    pub radiation_type: u8,
    pub field_of_view: f32,
    pub min_range: f32,
    pub max_range: f32,
    pub range: f32,
}

/// `sensor_msgs/Range.ULTRASOUND`.
pub const ULTRASOUND: u8 = 0;

/// `std_msgs/UInt32`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct UInt32 {
    pub data: u32,
}

/// `geometry_msgs/TwistStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TwistStamped {
    pub header: Header,
    pub twist: Twist,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Transform {
    pub translation: Vector3,
    pub rotation: Quaternion,
}

/// `geometry_msgs/TransformStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TransformStamped {
    pub header: Header,
    pub child_frame_id: String,
    pub transform: Transform,
}

/// `tf2_msgs/TFMessage`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct TfMessage {
    pub transforms: Vec<TransformStamped>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct PoseStamped {
    pub header: Header,
    pub pose: Pose,
}

/// `nav_msgs/Path`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Path {
    pub header: Header,
    pub poses: Vec<PoseStamped>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct ColorRgba {
    pub r: f32,
    pub g: f32,
    pub b: f32,
    pub a: f32,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct CompressedImage {
    pub header: Header,
    pub format: String,
    pub data: Vec<u8>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct UvCoordinate {
    pub u: f32,
    pub v: f32,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MeshFile {
    pub filename: String,
    pub data: Vec<u8>,
}

/// `visualization_msgs/Marker` (Humble's, with the texture and mesh fields).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Marker {
    pub header: Header,
    pub ns: String,
    pub id: i32,
    #[serde(rename = "type")]
    pub kind: i32,
    pub action: i32,
    pub pose: Pose,
    pub scale: Vector3,
    pub color: ColorRgba,
    pub lifetime: Time,
    pub frame_locked: bool,
    pub points: Vec<Vector3>,
    pub colors: Vec<ColorRgba>,
    pub texture_resource: String,
    pub texture: CompressedImage,
    pub uv_coordinates: Vec<UvCoordinate>,
    pub text: String,
    pub mesh_resource: String,
    pub mesh_file: MeshFile,
    pub mesh_use_embedded_materials: bool,
}

/// `Marker` types used here.
pub mod marker {
    pub const CUBE: i32 = 1;
    pub const CYLINDER: i32 = 3;
    pub const LINE_STRIP: i32 = 4;
    pub const TEXT_VIEW_FACING: i32 = 9;
}

/// `visualization_msgs/MarkerArray`.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct MarkerArray {
    pub markers: Vec<Marker>,
}

/// `rcl_interfaces/Log` (what `/rosout` carries).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Log {
    pub stamp: Time,
    pub level: u8,
    pub name: String,
    pub msg: String,
    pub file: String,
    pub function: String,
    pub line: u32,
}

/// `rcl_interfaces/Log` levels.
pub mod level {
    pub const INFO: u8 = 20;
    pub const WARN: u8 = 30;
    pub const ERROR: u8 = 40;
}

/// CDR bytes of a message (with its 4-byte encapsulation header).
pub fn encode<T: Serialize>(message: &T) -> Result<Vec<u8>, cdr::Error> {
    let mut out = Vec::new();
    encode_into(&mut out, message)?;
    Ok(out)
}

/// CDR bytes of a message into `out` (cleared first), so that one buffer serves every message.
pub fn encode_into<T: Serialize>(out: &mut Vec<u8>, message: &T) -> Result<(), cdr::Error> {
    out.clear();
    cdr::serialize_into::<_, _, _, cdr::CdrLe>(out, message, cdr::Infinite)
}

/// Which definition each type has, and the types it uses (by ROS name, `pkg/Type`).
const DEFINITIONS: &[(&str, &str, &[&str])] = &[
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n", &[]),
    ("builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n", &[]),
    ("std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n", &["builtin_interfaces/Time"]),
    ("std_msgs/UInt32", "uint32 data\n", &[]),
    ("std_msgs/ColorRGBA", "float32 r\nfloat32 g\nfloat32 b\nfloat32 a\n", &[]),
    ("geometry_msgs/Vector3", "float64 x\nfloat64 y\nfloat64 z\n", &[]),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n", &[]),
    ("geometry_msgs/Quaternion", "float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n", &[]),
    (
        "geometry_msgs/Pose",
        "geometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
        &["geometry_msgs/Point", "geometry_msgs/Quaternion"],
    ),
    (
        "geometry_msgs/Twist",
        "geometry_msgs/Vector3 linear\ngeometry_msgs/Vector3 angular\n",
        &["geometry_msgs/Vector3"],
    ),
    (
        "geometry_msgs/PoseWithCovariance",
        "geometry_msgs/Pose pose\nfloat64[36] covariance\n",
        &["geometry_msgs/Pose"],
    ),
    (
        "geometry_msgs/TwistWithCovariance",
        "geometry_msgs/Twist twist\nfloat64[36] covariance\n",
        &["geometry_msgs/Twist"],
    ),
    (
        "geometry_msgs/TwistStamped",
        "std_msgs/Header header\ngeometry_msgs/Twist twist\n",
        &["std_msgs/Header", "geometry_msgs/Twist"],
    ),
    (
        "geometry_msgs/Transform",
        "geometry_msgs/Vector3 translation\ngeometry_msgs/Quaternion rotation\n",
        &["geometry_msgs/Vector3", "geometry_msgs/Quaternion"],
    ),
    (
        "geometry_msgs/TransformStamped",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/Transform transform\n",
        &["std_msgs/Header", "geometry_msgs/Transform"],
    ),
    (
        "geometry_msgs/PoseStamped",
        "std_msgs/Header header\ngeometry_msgs/Pose pose\n",
        &["std_msgs/Header", "geometry_msgs/Pose"],
    ),
    ("tf2_msgs/TFMessage", "geometry_msgs/TransformStamped[] transforms\n", &["geometry_msgs/TransformStamped"]),
    (
        "nav_msgs/Odometry",
        "std_msgs/Header header\nstring child_frame_id\ngeometry_msgs/PoseWithCovariance pose\ngeometry_msgs/TwistWithCovariance twist\n",
        &["std_msgs/Header", "geometry_msgs/PoseWithCovariance", "geometry_msgs/TwistWithCovariance"],
    ),
    (
        "nav_msgs/Path",
        "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n",
        &["std_msgs/Header", "geometry_msgs/PoseStamped"],
    ),
    (
        "sensor_msgs/JointState",
        "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n",
        &["std_msgs/Header"],
    ),
    (
        "sensor_msgs/Imu",
        "std_msgs/Header header\ngeometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\ngeometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\ngeometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n",
        &["std_msgs/Header", "geometry_msgs/Quaternion", "geometry_msgs/Vector3"],
    ),
    (
        "sensor_msgs/Range",
        "uint8 ULTRASOUND=0\nuint8 INFRARED=1\nstd_msgs/Header header\nuint8 radiation_type\nfloat32 field_of_view\nfloat32 min_range\nfloat32 max_range\nfloat32 range\n",
        &["std_msgs/Header"],
    ),
    (
        "sensor_msgs/CompressedImage",
        "std_msgs/Header header\nstring format\nuint8[] data\n",
        &["std_msgs/Header"],
    ),
    ("visualization_msgs/UVCoordinate", "float32 u\nfloat32 v\n", &[]),
    ("visualization_msgs/MeshFile", "string filename\nuint8[] data\n", &[]),
    (
        "visualization_msgs/Marker",
        "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\nint32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\nint32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\nint32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\nstd_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\ngeometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\nvisualization_msgs/UVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\nvisualization_msgs/MeshFile mesh_file\nbool mesh_use_embedded_materials\n",
        &[
            "std_msgs/Header",
            "geometry_msgs/Pose",
            "geometry_msgs/Vector3",
            "std_msgs/ColorRGBA",
            "builtin_interfaces/Duration",
            "geometry_msgs/Point",
            "sensor_msgs/CompressedImage",
            "visualization_msgs/UVCoordinate",
            "visualization_msgs/MeshFile",
        ],
    ),
    ("visualization_msgs/MarkerArray", "visualization_msgs/Marker[] markers\n", &["visualization_msgs/Marker"]),
    (
        "rcl_interfaces/Log",
        "byte DEBUG=10\nbyte INFO=20\nbyte WARN=30\nbyte ERROR=40\nbyte FATAL=50\nbuiltin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\nstring function\nuint32 line\n",
        &["builtin_interfaces/Time"],
    ),
];

fn definition(name: &str) -> Option<(&'static str, &'static [&'static str])> {
    DEFINITIONS.iter().find(|(n, _, _)| *n == name).map(|(_, text, deps)| (*text, *deps))
}

/// The `ros2msg` schema of `type_name` (`sensor_msgs/msg/Imu`): its definition, then each type
/// it uses, depth first, once, after a line of 80 `=` and `MSG: pkg/Type`.
pub fn schema(type_name: &str) -> String {
    let short = type_name.replace("/msg/", "/");
    let mut out = String::new();
    let mut seen = vec![short.clone()];
    if let Some((text, deps)) = definition(&short) {
        out.push_str(text);
        append_dependencies(deps, &mut seen, &mut out);
    }
    out
}

fn append_dependencies(deps: &[&str], seen: &mut Vec<String>, out: &mut String) {
    for dep in deps {
        if seen.iter().any(|s| s == dep) {
            continue;
        }
        seen.push(dep.to_string());
        if let Some((text, inner)) = definition(dep) {
            out.push_str(&"=".repeat(80));
            out.push_str("\nMSG: ");
            out.push_str(dep);
            out.push('\n');
            out.push_str(text);
            append_dependencies(inner, seen, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cdr_layout_by_hand() {
        // Header { stamp 1 s 2 ns, "ab" } then uint32 7: 4 B encapsulation, then 1 (i32), 2 (u32),
        // length 3 (u32) "ab\0", one byte of padding to 4, then 7.
        #[derive(Serialize)]
        struct Probe {
            header: Header,
            data: u32,
        }
        let bytes = encode(&Probe {
            header: Header { stamp: Time { sec: 1, nanosec: 2 }, frame_id: "ab".into() },
            data: 7,
        })
        .unwrap();
        assert_eq!(bytes, [0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 3, 0, 0, 0, b'a', b'b', 0, 0, 7, 0, 0, 0]);
        // A float64 after a string of 1 + 1 bytes is aligned to 8 from the payload's start.
        #[derive(Serialize)]
        struct Aligned {
            s: String,
            x: f64,
        }
        let bytes = encode(&Aligned { s: "a".into(), x: 1.0 }).unwrap();
        assert_eq!(bytes.len(), 4 + 8 + 8);
        assert_eq!(&bytes[12..], &1.0f64.to_le_bytes());
    }

    #[test]
    fn messages_round_trip() {
        let odom = Odometry {
            header: Header { stamp: Time::from_ns(1_500_000_000), frame_id: "map".into() },
            child_frame_id: "base_link".into(),
            pose: PoseWithCovariance {
                pose: Pose {
                    position: Vector3 { x: 1.0, y: -2.0, z: 0.0 },
                    orientation: Quaternion::yaw(0.3),
                },
                covariance: Covariance6(core::array::from_fn(|i| i as f64)),
            },
            twist: TwistWithCovariance::default(),
        };
        let back = super::super::cdr_read::odometry(&encode(&odom).unwrap()).unwrap();
        assert_eq!(back, odom);
        assert!((back.pose.pose.orientation.to_yaw() - 0.3).abs() < 1e-15);
        assert_eq!(Time::from_ns(1_500_000_000), Time { sec: 1, nanosec: 500_000_000 });
    }

    #[test]
    fn schemas_list_each_dependency_once() {
        let s = schema("nav_msgs/msg/Odometry");
        assert!(s.starts_with("std_msgs/Header header\n"));
        assert_eq!(s.matches("MSG: geometry_msgs/Vector3\n").count(), 1);
        assert_eq!(s.matches("MSG: ").count(), 9);
        assert!(schema("visualization_msgs/msg/MarkerArray").contains("MSG: visualization_msgs/MeshFile\n"));
    }
}
