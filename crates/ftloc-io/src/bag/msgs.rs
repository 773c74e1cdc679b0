//! The ROS 2 message types ftloc reads (`WrenchStamped`, `PoseStamped`,
//! `Imu`, `TFMessage`) and writes (`WrenchStamped`, `PointStamped`, `MarkerArray`), their
//! CDR layouts and their `ros2msg` schema texts (the definitions of ROS 2
//! Humble's `common_interfaces`, which Jazzy shares for these types).

use super::cdr::{CdrError, CdrReader, CdrWriter};

/// `geometry_msgs/msg/WrenchStamped`.
pub const WRENCH_STAMPED: &str = "geometry_msgs/msg/WrenchStamped";
/// `geometry_msgs/msg/Wrench` (no header: timed by the recording time).
pub const WRENCH: &str = "geometry_msgs/msg/Wrench";
/// `geometry_msgs/msg/PoseStamped`.
pub const POSE_STAMPED: &str = "geometry_msgs/msg/PoseStamped";
/// `sensor_msgs/msg/Imu`.
pub const IMU: &str = "sensor_msgs/msg/Imu";
/// `tf2_msgs/msg/TFMessage` (the type of `/tf` and `/tf_static`).
pub const TF_MESSAGE: &str = "tf2_msgs/msg/TFMessage";
/// `geometry_msgs/msg/PointStamped`.
pub const POINT_STAMPED: &str = "geometry_msgs/msg/PointStamped";
/// `visualization_msgs/msg/MarkerArray`.
pub const MARKER_ARRAY: &str = "visualization_msgs/msg/MarkerArray";
/// `geometry_msgs/msg/PoseWithCovarianceStamped`.
pub const POSE_WITH_COVARIANCE_STAMPED: &str = "geometry_msgs/msg/PoseWithCovarianceStamped";

/// The variance ftloc puts on the rotational diagonal of a contact's pose
/// covariance: a point has no orientation, and ROS drivers mark a pose
/// component they do not measure with a variance far beyond any real one
/// (as robot_localization expects; `-1` in element 0 is `sensor_msgs/Imu`'s
/// "no estimate at all", which would hide the position too).
pub const UNKNOWN_VARIANCE: f64 = 1e9;

const NS_PER_SEC: i64 = 1_000_000_000;

/// Whether the type name `found` (as a bag spells it) is the ROS 2 type
/// `expected` (`pkg/msg/Name`); the ROS 1 style `pkg/Name` is accepted too.
pub fn same_type(found: &str, expected: &str) -> bool {
    if found == expected {
        return true;
    }
    match (found.split_once('/'), expected.split_once("/msg/")) {
        (Some((pkg, name)), Some((epkg, ename))) => pkg == epkg && name == ename,
        _ => false,
    }
}

/// `builtin_interfaces/msg/Time`: seconds and nanoseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Time {
    /// Seconds (may be negative).
    pub sec: i32,
    /// Nanoseconds, normally in `[0, 1e9)`.
    pub nanosec: u32,
}

impl Time {
    /// The time in integer nanoseconds, `sec · 10⁹ + nanosec`.
    pub fn to_nanos(self) -> i64 {
        i64::from(self.sec) * NS_PER_SEC + i64::from(self.nanosec)
    }

    /// The time of `ns` nanoseconds, when it fits an `int32` of seconds
    /// (`nanosec` always in `[0, 1e9)`).
    pub fn from_nanos(ns: i64) -> Option<Self> {
        let sec = i32::try_from(ns.div_euclid(NS_PER_SEC)).ok()?;
        let nanosec = u32::try_from(ns.rem_euclid(NS_PER_SEC)).ok()?;
        Some(Self { sec, nanosec })
    }

    /// The nearest time to `secs` seconds, when finite and in range.
    pub fn from_secs(secs: f64) -> Option<Self> {
        let ns = (secs * 1e9).round();
        if !ns.is_finite() || ns.abs() > 9.0e18 {
            return None;
        }
        Self::from_nanos(ns as i64)
    }
}

/// Seconds of `ns` nanoseconds as `f64`. Exact (correctly rounded, as
/// parsing the decimal would give) for |ns| < 2⁵³ (104 days); beyond, the
/// error is a few ulps of the result.
pub fn nanos_to_secs(ns: i64) -> f64 {
    const EXACT: i64 = 1 << 53;
    if ns.abs() < EXACT {
        ns as f64 / 1e9
    } else {
        ns.div_euclid(NS_PER_SEC) as f64 + ns.rem_euclid(NS_PER_SEC) as f64 / 1e9
    }
}

/// `std_msgs/msg/Header` with the frame id borrowed from the message bytes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Header<'a> {
    /// `stamp`.
    pub stamp: Time,
    /// `frame_id`.
    pub frame_id: &'a str,
}

fn read_header<'a>(r: &mut CdrReader<'a>) -> Result<Header<'a>, CdrError> {
    let sec = r.read_i32("header.stamp.sec")?;
    let nanosec = r.read_u32("header.stamp.nanosec")?;
    let frame_id = r.read_string("header.frame_id")?;
    Ok(Header {
        stamp: Time { sec, nanosec },
        frame_id,
    })
}

fn write_header(w: &mut CdrWriter, stamp: Time, frame_id: &str) {
    w.write_i32(stamp.sec);
    w.write_u32(stamp.nanosec);
    w.write_string(frame_id);
}

/// A decoded `geometry_msgs/msg/WrenchStamped`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WrenchStamped<'a> {
    /// Its header.
    pub header: Header<'a>,
    /// `wrench.force` (N).
    pub force: [f64; 3],
    /// `wrench.torque` (N·m).
    pub torque: [f64; 3],
}

impl<'a> WrenchStamped<'a> {
    /// Decodes a CDR message (encapsulation header first).
    pub fn decode(message: &'a [u8]) -> Result<Self, CdrError> {
        let mut r = CdrReader::new(message)?;
        let header = read_header(&mut r)?;
        let force = r.read_f64_array::<3>("wrench.force")?;
        let torque = r.read_f64_array::<3>("wrench.torque")?;
        Ok(Self { header, force, torque })
    }

    /// Encodes the message in CDR with `writer`'s encapsulation.
    pub fn encode(&self, mut writer: CdrWriter) -> Vec<u8> {
        write_header(&mut writer, self.header.stamp, self.header.frame_id);
        for v in self.force.iter().chain(&self.torque) {
            writer.write_f64(*v);
        }
        writer.into_bytes()
    }
}

/// Decodes a CDR `geometry_msgs/msg/Wrench` (encapsulation header first):
/// `(force, torque)`.
pub fn decode_wrench(message: &[u8]) -> Result<([f64; 3], [f64; 3]), CdrError> {
    let mut r = CdrReader::new(message)?;
    let force = r.read_f64_array::<3>("force")?;
    let torque = r.read_f64_array::<3>("torque")?;
    Ok((force, torque))
}

/// A stamped orientation: from a `PoseStamped` (`pose.orientation`) or an
/// `Imu` (`orientation`), as a quaternion `[x, y, z, w]` (ROS order).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientationStamped<'a> {
    /// Its header.
    pub header: Header<'a>,
    /// `[x, y, z, w]`.
    pub xyzw: [f64; 4],
}

impl<'a> OrientationStamped<'a> {
    /// Decodes a `geometry_msgs/msg/PoseStamped`: header, `pose.position`
    /// (3 doubles), `pose.orientation` (x, y, z, w).
    pub fn decode_pose_stamped(message: &'a [u8]) -> Result<Self, CdrError> {
        let mut r = CdrReader::new(message)?;
        let header = read_header(&mut r)?;
        let _position = r.read_f64_array::<3>("pose.position")?;
        let xyzw = r.read_f64_array::<4>("pose.orientation")?;
        Ok(Self { header, xyzw })
    }

    /// Decodes a `sensor_msgs/msg/Imu`: header, `orientation`, then
    /// `orientation_covariance[9]`. Returns the orientation and the first
    /// covariance element (`-1` means "no orientation estimate").
    pub fn decode_imu(message: &'a [u8]) -> Result<(Self, f64), CdrError> {
        let mut r = CdrReader::new(message)?;
        let header = read_header(&mut r)?;
        let xyzw = r.read_f64_array::<4>("orientation")?;
        let covariance = r.read_f64_array::<9>("orientation_covariance")?;
        let _angular_velocity = r.read_f64_array::<3>("angular_velocity")?;
        let _angular_velocity_covariance = r.read_f64_array::<9>("angular_velocity_covariance")?;
        let _linear_acceleration = r.read_f64_array::<3>("linear_acceleration")?;
        let _linear_acceleration_covariance = r.read_f64_array::<9>("linear_acceleration_covariance")?;
        Ok((Self { header, xyzw }, covariance[0]))
    }
}

/// A decoded `geometry_msgs/msg/PoseStamped`: the pose of a frame in
/// `header.frame_id`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseStamped<'a> {
    /// Its header.
    pub header: Header<'a>,
    /// `pose.position` (m).
    pub position: [f64; 3],
    /// `pose.orientation` as `[x, y, z, w]` (ROS order).
    pub orientation_xyzw: [f64; 4],
}

impl<'a> PoseStamped<'a> {
    /// Decodes a CDR message (encapsulation header first).
    pub fn decode(message: &'a [u8]) -> Result<Self, CdrError> {
        let mut r = CdrReader::new(message)?;
        let header = read_header(&mut r)?;
        let position = r.read_f64_array::<3>("pose.position")?;
        let orientation_xyzw = r.read_f64_array::<4>("pose.orientation")?;
        Ok(Self {
            header,
            position,
            orientation_xyzw,
        })
    }
}

/// A decoded `sensor_msgs/msg/Imu`, every field.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Imu<'a> {
    /// Its header.
    pub header: Header<'a>,
    /// `orientation` as `[x, y, z, w]`.
    pub orientation_xyzw: [f64; 4],
    /// `orientation_covariance` (row major; element 0 is -1 when there is
    /// no orientation estimate).
    pub orientation_covariance: [f64; 9],
    /// `angular_velocity` (rad/s).
    pub angular_velocity: [f64; 3],
    /// `angular_velocity_covariance` (element 0 is -1 when there is none).
    pub angular_velocity_covariance: [f64; 9],
    /// `linear_acceleration` (m/s², specific force: +9.81 upward at rest).
    pub linear_acceleration: [f64; 3],
    /// `linear_acceleration_covariance` (element 0 is -1 when there is none).
    pub linear_acceleration_covariance: [f64; 9],
}

impl<'a> Imu<'a> {
    /// Decodes a CDR message (encapsulation header first).
    pub fn decode(message: &'a [u8]) -> Result<Self, CdrError> {
        let mut r = CdrReader::new(message)?;
        let header = read_header(&mut r)?;
        Ok(Self {
            header,
            orientation_xyzw: r.read_f64_array::<4>("orientation")?,
            orientation_covariance: r.read_f64_array::<9>("orientation_covariance")?,
            angular_velocity: r.read_f64_array::<3>("angular_velocity")?,
            angular_velocity_covariance: r.read_f64_array::<9>("angular_velocity_covariance")?,
            linear_acceleration: r.read_f64_array::<3>("linear_acceleration")?,
            linear_acceleration_covariance: r.read_f64_array::<9>("linear_acceleration_covariance")?,
        })
    }
}

/// One `geometry_msgs/msg/TransformStamped` of a `tf2_msgs/msg/TFMessage`:
/// the pose of `child_frame_id` in `header.frame_id` (`parent_from_child`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TransformStamped<'a> {
    /// Its header: the stamp and the parent frame.
    pub header: Header<'a>,
    /// The child frame.
    pub child_frame_id: &'a str,
    /// `transform.translation` (m): the child's origin in the parent frame.
    pub translation: [f64; 3],
    /// `transform.rotation` as `[x, y, z, w]`.
    pub rotation_xyzw: [f64; 4],
}

/// Bytes a `TransformStamped` takes at least in CDR: stamp (8), two empty
/// strings (5 each, with their NUL) and 7 doubles (56).
const MIN_TRANSFORM_BYTES: usize = 74;

/// Decodes a CDR `tf2_msgs/msg/TFMessage` (encapsulation header first),
/// calling `each` for its transforms in order.
pub fn decode_tf_message<'a>(message: &'a [u8], mut each: impl FnMut(TransformStamped<'a>)) -> Result<usize, CdrError> {
    let mut r = CdrReader::new(message)?;
    let count = r.read_sequence_len("transforms", MIN_TRANSFORM_BYTES)?;
    for _ in 0..count {
        let header = read_header(&mut r)?;
        let child_frame_id = r.read_string("child_frame_id")?;
        let translation = r.read_f64_array::<3>("transform.translation")?;
        let rotation_xyzw = r.read_f64_array::<4>("transform.rotation")?;
        each(TransformStamped {
            header,
            child_frame_id,
            translation,
            rotation_xyzw,
        });
    }
    Ok(count)
}

/// Encodes a `geometry_msgs/msg/PointStamped`.
pub fn encode_point_stamped(mut writer: CdrWriter, stamp: Time, frame_id: &str, point: [f64; 3]) -> Vec<u8> {
    write_header(&mut writer, stamp, frame_id);
    for v in point {
        writer.write_f64(v);
    }
    writer.into_bytes()
}

/// Encodes a `geometry_msgs/msg/PoseWithCovarianceStamped` of a point:
/// `pose.position = point`, identity orientation, and the 6x6 row-major
/// covariance over (x, y, z, rot x, rot y, rot z) with the point's 3x3
/// `covariance_m2` (m²) in its upper-left block, [`UNKNOWN_VARIANCE`] on
/// the rotational diagonal (a point has no orientation) and zeros elsewhere.
pub fn encode_point_with_covariance(
    mut writer: CdrWriter,
    stamp: Time,
    frame_id: &str,
    point: [f64; 3],
    covariance_m2: [[f64; 3]; 3],
) -> Vec<u8> {
    write_header(&mut writer, stamp, frame_id);
    for v in point.iter().chain(&[0.0, 0.0, 0.0, 1.0]) {
        writer.write_f64(*v);
    }
    for v in pose_covariance(covariance_m2) {
        writer.write_f64(v);
    }
    writer.into_bytes()
}

/// The 6x6 row-major pose covariance of a point (see
/// [`encode_point_with_covariance`]).
pub fn pose_covariance(covariance_m2: [[f64; 3]; 3]) -> [f64; 36] {
    let mut c = [0.0; 36];
    for (i, row) in covariance_m2.iter().enumerate() {
        c[i * 6..i * 6 + 3].copy_from_slice(row);
    }
    for k in 3..6 {
        c[k * 6 + k] = UNKNOWN_VARIANCE;
    }
    c
}

/// `visualization_msgs/msg/Marker` type constants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i32)]
pub enum MarkerType {
    /// `ARROW`: with two `points`, from the first to the second.
    Arrow = 0,
    /// `SPHERE`: an ellipsoid of diameters `scale`, oriented by `pose`.
    Sphere = 2,
    /// `LINE_STRIP`: a polyline through `points`, width `scale.x`.
    LineStrip = 4,
    /// `LINE_LIST`: a segment per pair of `points`, width `scale.x`.
    LineList = 5,
    /// `TEXT_VIEW_FACING`: `text` at `pose.position`, height `scale.z`.
    TextViewFacing = 9,
}

/// The fields of a `visualization_msgs/msg/Marker` that ftloc sets (action
/// is always `ADD`, the lifetime 0 (forever); texture and mesh fields empty).
#[derive(Debug, Clone, PartialEq)]
pub struct Marker {
    /// `header.stamp`.
    pub stamp: Time,
    /// `header.frame_id`.
    pub frame_id: String,
    /// `ns`.
    pub ns: String,
    /// `id`.
    pub id: i32,
    /// `type`.
    pub marker_type: MarkerType,
    /// `pose.position`.
    pub position: [f64; 3],
    /// `pose.orientation` as `[x, y, z, w]`.
    pub orientation_xyzw: [f64; 4],
    /// `scale`.
    pub scale: [f64; 3],
    /// `color` as RGBA in `[0, 1]`.
    pub color_rgba: [f32; 4],
    /// `points`.
    pub points: Vec<[f64; 3]>,
    /// `text`.
    pub text: String,
}

fn encode_marker(w: &mut CdrWriter, m: &Marker) {
    write_header(w, m.stamp, &m.frame_id);
    w.write_string(&m.ns);
    w.write_i32(m.id);
    w.write_i32(m.marker_type as i32);
    w.write_i32(0); // action ADD
    for v in m.position.iter().chain(&m.orientation_xyzw).chain(&m.scale) {
        w.write_f64(*v);
    }
    for v in m.color_rgba {
        w.write_f32(v);
    }
    w.write_i32(0); // lifetime.sec
    w.write_u32(0); // lifetime.nanosec
    w.write_u8(0); // frame_locked
    w.write_sequence_len(m.points.len());
    for p in &m.points {
        for v in p {
            w.write_f64(*v);
        }
    }
    w.write_sequence_len(0); // colors
    w.write_string(""); // texture_resource
    write_header(w, Time::default(), ""); // texture.header
    w.write_string(""); // texture.format
    w.write_sequence_len(0); // texture.data
    w.write_sequence_len(0); // uv_coordinates
    w.write_string(&m.text);
    w.write_string(""); // mesh_resource
    w.write_string(""); // mesh_file.filename
    w.write_sequence_len(0); // mesh_file.data
    w.write_u8(0); // mesh_use_embedded_materials
}

/// Encodes a `visualization_msgs/msg/MarkerArray`.
pub fn encode_marker_array(mut writer: CdrWriter, markers: &[Marker]) -> Vec<u8> {
    writer.write_sequence_len(markers.len());
    for m in markers {
        encode_marker(&mut writer, m);
    }
    writer.into_bytes()
}

const SEPARATOR: &str = "================================================================================\n";

const HEADER_DEFS: &str = "MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";
const TIME_DEF: &str = "MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
const VECTOR3_DEF: &str = "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
const POINT_DEF: &str = "MSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n";

/// The `ros2msg` schema text (the message definition followed by its
/// dependencies, each after a line of 80 `=` and `MSG: type`) of a type
/// ftloc writes.
pub fn schema_text(type_name: &str) -> Option<String> {
    let parts: Vec<&str> = match type_name {
        WRENCH_STAMPED => vec![
            "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n",
            HEADER_DEFS,
            TIME_DEF,
            "MSG: geometry_msgs/Wrench\ngeometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n",
            VECTOR3_DEF,
        ],
        POINT_STAMPED => vec![
            "std_msgs/Header header\ngeometry_msgs/Point point\n",
            HEADER_DEFS,
            TIME_DEF,
            POINT_DEF,
        ],
        POSE_WITH_COVARIANCE_STAMPED => vec![
            "std_msgs/Header header\ngeometry_msgs/PoseWithCovariance pose\n",
            HEADER_DEFS,
            TIME_DEF,
            "MSG: geometry_msgs/PoseWithCovariance\ngeometry_msgs/Pose pose\nfloat64[36] covariance\n",
            "MSG: geometry_msgs/Pose\ngeometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
            POINT_DEF,
            "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
        ],
        MARKER_ARRAY => vec![
            "visualization_msgs/Marker[] markers\n",
            concat!(
                "MSG: visualization_msgs/Marker\n",
                "int32 ARROW=0\nint32 CUBE=1\nint32 SPHERE=2\nint32 CYLINDER=3\nint32 LINE_STRIP=4\n",
                "int32 LINE_LIST=5\nint32 CUBE_LIST=6\nint32 SPHERE_LIST=7\nint32 POINTS=8\n",
                "int32 TEXT_VIEW_FACING=9\nint32 MESH_RESOURCE=10\nint32 TRIANGLE_LIST=11\n",
                "int32 ADD=0\nint32 MODIFY=0\nint32 DELETE=2\nint32 DELETEALL=3\n",
                "std_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n",
                "geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\n",
                "builtin_interfaces/Duration lifetime\nbool frame_locked\ngeometry_msgs/Point[] points\n",
                "std_msgs/ColorRGBA[] colors\nstring texture_resource\nsensor_msgs/CompressedImage texture\n",
                "visualization_msgs/UVCoordinate[] uv_coordinates\nstring text\nstring mesh_resource\n",
                "visualization_msgs/MeshFile mesh_file\nbool mesh_use_embedded_materials\n",
            ),
            HEADER_DEFS,
            TIME_DEF,
            "MSG: geometry_msgs/Pose\ngeometry_msgs/Point position\ngeometry_msgs/Quaternion orientation\n",
            POINT_DEF,
            "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
            VECTOR3_DEF,
            "MSG: std_msgs/ColorRGBA\nfloat32 r\nfloat32 g\nfloat32 b\nfloat32 a\n",
            "MSG: builtin_interfaces/Duration\nint32 sec\nuint32 nanosec\n",
            "MSG: sensor_msgs/CompressedImage\nstd_msgs/Header header\nstring format\nuint8[] data\n",
            "MSG: visualization_msgs/UVCoordinate\nfloat32 u\nfloat32 v\n",
            "MSG: visualization_msgs/MeshFile\nstring filename\nuint8[] data\n",
        ],
        _ => return None,
    };
    Some(parts.join(SEPARATOR))
}

#[cfg(test)]
mod tests {
    use super::super::cdr::Encapsulation;
    use super::*;

    /// The layout of a PoseWithCovarianceStamped, offset by offset (after
    /// the header: 7 doubles of pose, 36 of covariance).
    #[test]
    fn point_with_covariance_layout() {
        let cov = [[1e-8, 2e-9, 3e-9], [2e-9, 4e-8, 5e-9], [3e-9, 5e-9, 9e-8]];
        let m = encode_point_with_covariance(
            CdrWriter::new(Encapsulation::CDR_LE),
            Time { sec: 7, nanosec: 9 },
            "ft",
            [0.1, 0.2, 0.3],
            cov,
        );
        // 4 header + 8 stamp + 4 len + "ft\0" + 1 pad = 20 bytes, then doubles at body offset 16.
        let doubles: Vec<f64> = m[20..]
            .chunks_exact(8)
            .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
            .collect();
        assert_eq!(doubles.len(), 7 + 36);
        assert_eq!(doubles[..7], [0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0]);
        let c = &doubles[7..];
        for i in 0..6 {
            for j in 0..6 {
                let want = match (i, j) {
                    (i, j) if i < 3 && j < 3 => cov[i][j],
                    (i, j) if i == j => UNKNOWN_VARIANCE,
                    _ => 0.0,
                };
                assert_eq!(c[i * 6 + j], want, "({i}, {j})");
            }
        }
    }

    /// A WrenchStamped crafted byte by byte in big-endian CDR (independent of
    /// the encoder): stamp 12 s + 345 ns, frame "ft", force (1, -2, 3.5),
    /// torque (0.25, 0, -1e-3).
    #[test]
    fn decodes_a_hand_made_big_endian_wrench() {
        let mut m: Vec<u8> = vec![0x00, 0x00, 0x00, 0x00];
        m.extend_from_slice(&12i32.to_be_bytes()); // offset 0
        m.extend_from_slice(&345u32.to_be_bytes()); // 4
        m.extend_from_slice(&3u32.to_be_bytes()); // 8: "ft\0"
        m.extend_from_slice(b"ft\0"); // 12..15
        m.push(0); // pad to 16
        for v in [1.0f64, -2.0, 3.5, 0.25, 0.0, -1e-3] {
            m.extend_from_slice(&v.to_be_bytes());
        }
        let w = WrenchStamped::decode(&m).unwrap();
        assert_eq!(w.header.stamp, Time { sec: 12, nanosec: 345 });
        assert_eq!(w.header.frame_id, "ft");
        assert_eq!(w.force, [1.0, -2.0, 3.5]);
        assert_eq!(w.torque, [0.25, 0.0, -1e-3]);
        // The same message little endian, from the encoder.
        let le = w.encode(CdrWriter::new(Encapsulation::CDR_LE));
        assert_eq!(le.len(), m.len());
        assert_eq!(WrenchStamped::decode(&le).unwrap(), w);
        let be = w.encode(CdrWriter::new(Encapsulation::CDR_BE));
        assert_eq!(be, m);
    }

    #[test]
    fn frame_id_length_moves_the_double_alignment() {
        for frame in ["", "a", "ab", "abc", "abcd", "abcde", "abcdefgh"] {
            let w = WrenchStamped {
                header: Header {
                    stamp: Time { sec: -3, nanosec: 7 },
                    frame_id: frame,
                },
                force: [1.0, 2.0, 3.0],
                torque: [4.0, 5.0, 6.0],
            };
            let bytes = w.encode(CdrWriter::new(Encapsulation::CDR_LE));
            // 12 + len(frame)+1 rounded up to 8, then 48.
            let expected = 4 + (12 + frame.len() + 1).div_ceil(8) * 8 + 48;
            assert_eq!(bytes.len(), expected, "frame {frame:?}");
            assert_eq!(WrenchStamped::decode(&bytes).unwrap(), w);
            for cut in 0..bytes.len() {
                assert!(WrenchStamped::decode(&bytes[..cut]).is_err(), "cut at {cut}");
            }
        }
    }

    #[test]
    fn time_conversions() {
        assert_eq!(
            Time {
                sec: 1,
                nanosec: 203_000_000
            }
            .to_nanos(),
            1_203_000_000
        );
        assert_eq!(nanos_to_secs(1_203_000_000), "1.203".parse::<f64>().unwrap());
        assert_eq!(
            Time::from_nanos(-1),
            Some(Time {
                sec: -1,
                nanosec: 999_999_999
            })
        );
        assert_eq!(
            Time::from_secs(2.5),
            Some(Time {
                sec: 2,
                nanosec: 500_000_000
            })
        );
        assert_eq!(Time::from_secs(f64::NAN), None);
        assert_eq!(Time::from_secs(1e10), None);
        assert!((nanos_to_secs(1_700_000_000_123_456_789) - 1_700_000_000.123_456_7).abs() < 1e-6);
    }

    #[test]
    fn type_names_match_both_spellings() {
        assert!(same_type("geometry_msgs/msg/WrenchStamped", WRENCH_STAMPED));
        assert!(same_type("geometry_msgs/WrenchStamped", WRENCH_STAMPED));
        assert!(!same_type("geometry_msgs/msg/Wrench", WRENCH_STAMPED));
        assert!(!same_type("WrenchStamped", WRENCH_STAMPED));
    }
}
