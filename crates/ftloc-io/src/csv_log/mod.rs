//! Wrench logs in CSV (the input format; user docs in `docs/locate.md`).
//!
//! # Format
//! * UTF-8 text, plain or compressed (gzip, zstd: recognised by the first
//!   bytes). Fields separated by `,`, `;` or tab (detected from the first
//!   line, or [`CsvOptions::delimiter`]). Lines starting with `#` and blank
//!   lines are ignored; the first other line is the header (or, with
//!   [`CsvOptions::columns`], the first data row); extra columns are
//!   ignored; fields may be quoted and padded with blanks. The headerless
//!   output of `ros2 topic echo --csv` for a `WrenchStamped` topic is
//!   recognised ([`columns::ROS2_ECHO_COLUMNS`]).
//! * Column names match case-insensitively, in any order
//!   ([`columns`] lists the aliases):
//!   time `t|time|timestamp` (s, or [`CsvOptions::time_unit`]), or the ROS 2
//!   stamp pair `sec,nanosec`, or `field.header.stamp` / `%time` (integer
//!   ns, `rostopic echo -p`; the header stamp is preferred), optional when a
//!   sample rate is given ([`CsvOptions::rate_hz`]);
//!   force `fx,fy,fz` | `force_x,..` | `field.wrench.force.x,..` | `wrench.force.x,..`;
//!   torque `tx,ty,tz` | `mx,my,mz` | `torque_x,..` | `field.wrench.torque.x,..` | `wrench.torque.x,..`;
//!   orientation (optional) `qw,qx,qy,qz`, the unit quaternion of
//!   `world_from_sensor`;
//!   motion (optional, [`columns::POSITION_PATTERNS`] etc.): the sensor
//!   position `px,py,pz` in the world (with the orientation: its pose),
//!   the accelerometer `ax,ay,az` (specific force, sensor frame) and the
//!   gyro `wx,wy,wz` (sensor frame), each group all three or none.
//! * Units: force N or mN, torque N·m or N·mm, time s, ms, us or ns,
//!   acceleration m/s² or g, angular velocity rad/s or deg/s, position m
//!   ([`CsvOptions`]); samples come out in SI.
//! * A row whose accelerometer and gyro cells are all empty has no IMU
//!   reading ([`ftloc_core::Sample::imu`] `None`); one whose position and
//!   orientation cells are all empty has no pose; the row is kept (this is
//!   how `ftloc convert` writes samples outside a motion stream's span).
//!
//! # Faults
//! Every fault is a [`LogError`](crate::error::LogError) naming file, line
//! and column and saying how to fix it: no header, header only, missing
//! columns, text where a number belongs, short rows, time that repeats or
//! goes back, bytes that are not UTF-8, a magnitude beyond any sensor
//! ([`MAX_FORCE_N`], [`MAX_TORQUE_NM`], [`MAX_SPECIFIC_FORCE_M_PER_S2`],
//! [`MAX_ANGULAR_VELOCITY_RAD_PER_S`], [`MAX_POSITION_M`]: a unit mistake),
//! a motion group with some of its columns only, a position without
//! orientation, a quaternion far from
//! unit length ([`QUATERNION_NORM_TOLERANCE`]), and, without a time unit, a
//! sample interval no sensor has ([`MAX_PLAUSIBLE_INTERVAL_SECS`]: a time
//! column in ms or ns read as seconds), with the unit it looks like.
//!
//! Missing values (an empty field, `NaN`, `inf`) are not fatal: such rows are
//! skipped and counted, with one warning at the end, unless more than
//! [`MAX_SKIPPED_FRACTION`] of the rows are skipped (then an error). Nor is a
//! last line cut short (a crash while logging): it is dropped with a
//! warning naming its line.
//!
//! ```
//! use ftloc_io::csv_log::{CsvLogReader, CsvOptions};
//!
//! let log = "# a comment\nt,fx,fy,fz,tx,ty,tz\n0.000,0,0,-5,0.5,0,0\n0.001,1,0,-5,0.5,-0.1,0\n";
//! let reader = CsvLogReader::from_reader("example.csv", log.as_bytes(), &CsvOptions::default())?;
//! let samples = reader.collect::<Result<Vec<_>, _>>()?;
//! assert_eq!(samples.len(), 2);
//! assert_eq!(samples[1].wrench.force.x, 1.0);
//! # Ok::<(), ftloc_io::error::LogError>(())
//! ```

pub mod columns;
mod decimal;
mod decompress;
mod reader;
mod record;
mod units;
mod warning;

pub use columns::{ColumnLayout, ImuColumns, TimeSource};
pub use decompress::Compression;
pub use reader::{
    CsvLogReader, HeaderSource, MAX_ANGULAR_VELOCITY_RAD_PER_S, MAX_FORCE_N, MAX_PLAUSIBLE_INTERVAL_SECS,
    MAX_PLAUSIBLE_SPECIFIC_FORCE_M_PER_S2, MAX_POSITION_M, MAX_SKIPPED_FRACTION, MAX_SPECIFIC_FORCE_M_PER_S2,
    MAX_TORQUE_NM, MIN_PLAUSIBLE_SPECIFIC_FORCE_M_PER_S2, QUATERNION_NORM_TOLERANCE, ReadStats, describe_delimiter,
};
pub use record::{DELIMITERS, MAX_RECORD_BYTES, detect_delimiter};
pub use units::{AccelUnit, ForceUnit, GyroUnit, STANDARD_GRAVITY_M_PER_S2, TimeUnit, TorqueUnit, UnknownUnit};
pub use warning::{CsvWarning, ImuGroup};

/// How to read a log: units, the layout of a headerless file, and, when it
/// has no time column, its rate.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CsvOptions {
    /// Unit of the torque columns.
    pub torque_unit: TorqueUnit,
    /// Unit of the force columns.
    pub force_unit: ForceUnit,
    /// Unit of the accelerometer columns (`ax,ay,az`; `--accel-unit`).
    pub accel_unit: AccelUnit,
    /// Unit of the gyro columns (`wx,wy,wz`; `--gyro-unit`).
    pub gyro_unit: GyroUnit,
    /// Sample rate (Hz) used for the times when the log has no time column:
    /// data row `i` (0-based, skipped rows included) is at `i / rate_hz`.
    /// Ignored (with a warning) when the log has a time column.
    pub rate_hz: Option<f64>,
    /// Unit of a `t|time|timestamp` column (`--time-unit`). `None`: seconds,
    /// and a median interval over the first rows longer than
    /// [`MAX_PLAUSIBLE_INTERVAL_SECS`] is refused as a likely unit mistake.
    /// `%time` and `field.header.stamp` are always ns, `sec,nanosec` always
    /// a stamp pair.
    pub time_unit: Option<TimeUnit>,
    /// The column names of a headerless file, in order (`--columns`);
    /// unknown names (such as `frame_id`) are ignored. `None`: the first
    /// line that is not a comment is the header.
    pub columns: Option<Vec<String>>,
    /// The field delimiter (`--delimiter`); `None`: detected among `,`, `;`
    /// and tab from the first line ([`detect_delimiter`]).
    pub delimiter: Option<u8>,
}
