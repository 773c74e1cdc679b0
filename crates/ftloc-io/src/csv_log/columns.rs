//! Resolving the header line to the columns ftloc reads.
//!
//! Names match case-insensitively after trimming blanks (and a UTF-8 byte
//! order mark). For each quantity the aliases are tried in the order listed
//! in [`TIME_SECONDS_ALIASES`] etc.; when two columns name the same quantity
//! the first alias wins and a warning says so.

use super::warning::{CsvWarning, ImuGroup};
use crate::error::{LogError, Place};

/// Header names of a time column in seconds (or in `--time-unit`).
pub const TIME_SECONDS_ALIASES: [&str; 3] = ["t", "time", "timestamp"];
/// Header names of the seconds half of a ROS 2 stamp pair.
pub const STAMP_SEC_ALIASES: [&str; 3] = ["sec", "header.stamp.sec", "stamp.sec"];
/// Header names of the nanoseconds half of a ROS 2 stamp pair.
pub const STAMP_NANOSEC_ALIASES: [&str; 3] = ["nanosec", "header.stamp.nanosec", "stamp.nanosec"];
/// Header name of the message's own stamp in `rostopic echo -p` (integer
/// nanoseconds): preferred to the receive time `%time`, as bags use
/// `header.stamp`.
pub const HEADER_STAMP_ALIASES: [&str; 1] = ["field.header.stamp"];
/// Header names of a time column in integer nanoseconds (`rostopic echo -p`
/// receive time).
pub const TIME_NANOSECONDS_ALIASES: [&str; 1] = ["%time"];
/// Header name of the exact integer-nanosecond time that `ftloc convert`
/// writes beside `t`; when present it is used instead of any seconds column.
pub const TIME_EXACT_NANOSECONDS: &str = "t_ns";
/// Patterns of force column names; `{}` is the axis `x`, `y` or `z`.
pub const FORCE_PATTERNS: [&str; 4] = ["f{}", "force_{}", "field.wrench.force.{}", "wrench.force.{}"];
/// Patterns of torque column names; `{}` is the axis `x`, `y` or `z`.
pub const TORQUE_PATTERNS: [&str; 5] = ["t{}", "m{}", "torque_{}", "field.wrench.torque.{}", "wrench.torque.{}"];
/// Orientation column names, in the order w, x, y, z.
pub const ORIENTATION_NAMES: [&str; 4] = ["qw", "qx", "qy", "qz"];
/// Patterns of orientation column names; `{}` is the component `w`, `x`,
/// `y` or `z` (`rostopic echo -p` and `ros2 topic echo` names of a
/// `PoseStamped` or `TransformStamped` too).
pub const ORIENTATION_PATTERNS: [&str; 5] = [
    "q{}",
    "field.pose.orientation.{}",
    "pose.orientation.{}",
    "field.transform.rotation.{}",
    "transform.rotation.{}",
];
/// Patterns of the sensor position's column names (m, world frame); `{}` is
/// the axis.
pub const POSITION_PATTERNS: [&str; 9] = [
    "p{}",
    "pos_{}",
    "position_{}",
    "field.pose.position.{}",
    "pose.position.{}",
    "position.{}",
    "field.position.{}",
    "field.transform.translation.{}",
    "transform.translation.{}",
];
/// Patterns of the accelerometer's column names (specific force, sensor
/// frame); `{}` is the axis.
pub const ACCEL_PATTERNS: [&str; 6] = [
    "a{}",
    "acc_{}",
    "accel_{}",
    "acceleration_{}",
    "field.linear_acceleration.{}",
    "linear_acceleration.{}",
];
/// Patterns of the gyro's column names (angular velocity, sensor frame);
/// `{}` is the axis.
pub const GYRO_PATTERNS: [&str; 5] = [
    "w{}",
    "gyro_{}",
    "gyr_{}",
    "field.angular_velocity.{}",
    "angular_velocity.{}",
];
/// The columns of `ros2 topic echo --csv` for a `geometry_msgs/msg/WrenchStamped`
/// topic, which writes no header: the stamp, the frame id, force, torque.
pub const ROS2_ECHO_COLUMNS: [&str; 9] = ["sec", "nanosec", "frame_id", "fx", "fy", "fz", "tx", "ty", "tz"];

const AXES: [&str; 3] = ["x", "y", "z"];

/// How the time of each row is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeSource {
    /// A decimal column in seconds, milliseconds or microseconds (0-based
    /// index; the unit is the reader's `--time-unit`).
    Seconds(usize),
    /// A column of integer nanoseconds (0-based index): `%time`,
    /// `field.header.stamp`, or a `t` column with `--time-unit ns`.
    Nanoseconds(usize),
    /// A ROS 2 stamp: whole seconds and nanoseconds in two columns (0-based
    /// indices).
    SecNanosec(usize, usize),
    /// No time column: row `i` (0-based, counting every data row) is at `i / rate_hz`.
    Rate,
}

impl TimeSource {
    /// The columns read for the time.
    pub fn columns(&self) -> Vec<usize> {
        match *self {
            Self::Seconds(i) | Self::Nanoseconds(i) => vec![i],
            Self::SecNanosec(s, n) => vec![s, n],
            Self::Rate => Vec::new(),
        }
    }
}

/// The IMU columns of a log (0-based indices into a row).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ImuColumns {
    /// Accelerometer x, y, z (specific force, sensor frame).
    pub accel: [usize; 3],
    /// Gyro x, y, z (angular velocity, sensor frame).
    pub gyro: [usize; 3],
}

/// The columns of a wrench log (0-based indices into a row).
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnLayout {
    /// Where the time comes from.
    pub time: TimeSource,
    /// Force x, y, z.
    pub force: [usize; 3],
    /// Torque x, y, z.
    pub torque: [usize; 3],
    /// Quaternion w, x, y, z of `world_from_sensor`, when present.
    pub orientation: Option<[usize; 4]>,
    /// The sensor origin's position x, y, z in the world, when present
    /// (always with `orientation`).
    pub position: Option<[usize; 3]>,
    /// Accelerometer and gyro, when both groups are present.
    pub imu: Option<ImuColumns>,
    /// With `field.header.stamp` as the time: the `%time` column (receive
    /// time) to fall back on when the messages are not stamped (stamp 0).
    pub time_fallback: Option<usize>,
    /// The header names as written (trimmed).
    pub names: Vec<String>,
    /// Fields a row needs: one more than the largest index read.
    pub needed_fields: usize,
}

impl ColumnLayout {
    /// The header name of column `index` (0-based).
    pub fn name(&self, index: usize) -> &str {
        self.names.get(index).map_or("?", String::as_str)
    }

    /// Resolves a header. `has_rate` tells whether `--rate` may stand in for a
    /// missing time column; `nanosecond_column` whether a `t|time|timestamp`
    /// column holds integer nanoseconds (`--time-unit ns`). Returns the layout
    /// and warnings (duplicates, several time sources).
    ///
    /// The steps: the time source, force and torque (all three required),
    /// the optional groups (orientation, position, IMU; each all or
    /// nothing), then the fields a row needs.
    pub(crate) fn resolve(
        header: &[String],
        has_rate: bool,
        nanosecond_column: bool,
        place: &Place,
    ) -> Result<(Self, Vec<CsvWarning>), LogError> {
        let mut finder = Finder::new(header, place);
        let mut missing: Vec<String> = Vec::new();
        let time = finder.time(has_rate, nanosecond_column, &mut missing);
        let force = finder.axes(&FORCE_PATTERNS, "force", &mut missing);
        let torque = finder.axes(&TORQUE_PATTERNS, "torque", &mut missing);
        let hits = OptionalHits {
            orientation: finder.group(&ORIENTATION_PATTERNS, &["w", "x", "y", "z"], "orientation"),
            position: finder.group(&POSITION_PATTERNS, &AXES, "position"),
            accel: finder.group(&ACCEL_PATTERNS, &AXES, "accelerometer"),
            gyro: finder.group(&GYRO_PATTERNS, &AXES, "gyro"),
        };
        finder.warnings.extend(time.warning);
        let (Some(source), Some(force), Some(torque)) = (time.source, force, torque) else {
            return Err(missing_columns(
                header,
                place,
                missing,
                time.source.is_none(),
                force,
                torque,
            ));
        };
        let optional = hits.resolve(header, place, &mut finder.warnings)?;
        let layout = Self::new(header, source, force, torque, optional, time.fallback);
        Ok((layout, finder.warnings))
    }

    /// The layout of these columns, with the fields a row needs.
    fn new(
        header: &[String],
        time: TimeSource,
        force: [usize; 3],
        torque: [usize; 3],
        optional: OptionalColumns,
        time_fallback: Option<usize>,
    ) -> Self {
        let OptionalColumns {
            orientation,
            position,
            imu,
        } = optional;
        let time_columns = time.columns();
        let needed_fields = force
            .iter()
            .chain(&torque)
            .chain(orientation.iter().flatten())
            .chain(position.iter().flatten())
            .chain(imu.iter().flat_map(|i| i.accel.iter().chain(&i.gyro)))
            .chain(time_columns.iter())
            .max()
            .map_or(0, |m| m + 1);
        Self {
            time,
            force,
            torque,
            orientation,
            position,
            imu,
            time_fallback,
            names: header.iter().map(|h| h.trim().to_owned()).collect(),
            needed_fields,
        }
    }
}

/// The error of a header without the time, force or torque columns: what
/// is missing, what the header has, which names are accepted.
fn missing_columns(
    header: &[String],
    place: &Place,
    mut missing: Vec<String>,
    no_time: bool,
    force: Option<[usize; 3]>,
    torque: Option<[usize; 3]>,
) -> LogError {
    let mut accepted: Vec<&str> = Vec::new();
    if no_time {
        if missing.is_empty() {
            missing.insert(0, "time".to_owned());
        }
        accepted.push(
            "time: t|time|timestamp (s, or --time-unit) or sec,nanosec (ROS 2 stamp) or field.header.stamp / %time (ns), or pass --rate HZ",
        );
    }
    if force.is_none() {
        accepted.push("force: fx,fy,fz | force_x,force_y,force_z | field.wrench.force.x,.. | wrench.force.x,..");
    }
    if torque.is_none() {
        accepted.push(
            "torque: tx,ty,tz | mx,my,mz | torque_x,torque_y,torque_z | field.wrench.torque.x,.. | wrench.torque.x,..",
        );
    }
    LogError::MissingColumns {
        place: place.clone(),
        missing: missing.join(", "),
        found: found_list(header),
        accepted: accepted.join("; ").into(),
    }
}

/// Finds columns by their names, in one header, and collects the warnings
/// about names given twice.
struct Finder<'a> {
    header: &'a [String],
    /// The names, [`normalise`]d.
    lower: Vec<String>,
    place: &'a Place,
    warnings: Vec<CsvWarning>,
}

/// The time source a header gives.
struct TimeChoice {
    /// The one used; `None` without a time column and without `--rate`.
    source: Option<TimeSource>,
    /// With `field.header.stamp`: the `%time` column to fall back on.
    fallback: Option<usize>,
    /// When several columns give the time.
    warning: Option<CsvWarning>,
}

impl<'a> Finder<'a> {
    fn new(header: &'a [String], place: &'a Place) -> Self {
        Self {
            header,
            lower: header.iter().map(|h| normalise(h)).collect(),
            place,
            warnings: Vec::new(),
        }
    }

    /// The first column named by one of `aliases` (in alias order); a
    /// warning when several are.
    fn find(&mut self, what: &str, aliases: &[String]) -> Option<usize> {
        let hits: Vec<usize> = aliases
            .iter()
            .flat_map(|a| {
                self.lower
                    .iter()
                    .enumerate()
                    .filter(move |(_, h)| *h == a)
                    .map(|(i, _)| i)
            })
            .collect();
        if hits.len() > 1 {
            let list: Vec<String> = hits
                .iter()
                .map(|&i| format!("{} ({})", i + 1, self.header[i].trim()))
                .collect();
            self.warnings.push(CsvWarning::DuplicateColumns {
                place: self.place.to_string(),
                quantity: what.to_owned(),
                columns: list,
            });
        }
        hits.first().copied()
    }

    /// [`Self::find`] with `&str` aliases.
    fn find_any(&mut self, what: &str, aliases: &[&str]) -> Option<usize> {
        let owned: Vec<String> = aliases.iter().map(|s| (*s).to_owned()).collect();
        self.find(what, &owned)
    }

    /// The time source. In order of preference: `t_ns`, a seconds column, a
    /// ROS 2 stamp pair, the ROS 1 header stamp (with `%time` to fall back
    /// on), `%time`; else `--rate`. Half a stamp pair goes to `missing`.
    fn time(&mut self, has_rate: bool, nanosecond_column: bool, missing: &mut Vec<String>) -> TimeChoice {
        let secs = self.find_any("time", &TIME_SECONDS_ALIASES);
        let stamp_sec = self.find_any("stamp seconds", &STAMP_SEC_ALIASES);
        let stamp_nanosec = self.find_any("stamp nanoseconds", &STAMP_NANOSEC_ALIASES);
        let header_stamp = self.find_any("header stamp", &HEADER_STAMP_ALIASES);
        let receive_time = self.find_any("receive time", &TIME_NANOSECONDS_ALIASES);
        let header = self.header;
        let mut sources: Vec<(TimeSource, String)> = Vec::new();
        // `t_ns` (exact integer nanoseconds, as `ftloc convert` writes it
        // beside `t`) wins over the seconds column it duplicates.
        let exact_nanos = self.find_any("time", &[TIME_EXACT_NANOSECONDS]);
        if let Some(i) = exact_nanos {
            sources.push((TimeSource::Nanoseconds(i), header[i].trim().to_owned()));
        }
        if let Some(i) = secs.filter(|_| exact_nanos.is_none()) {
            let source = if nanosecond_column {
                TimeSource::Nanoseconds(i)
            } else {
                TimeSource::Seconds(i)
            };
            sources.push((source, header[i].trim().to_owned()));
        }
        if let Some((s, n)) = stamp_sec.zip(stamp_nanosec) {
            sources.push((
                TimeSource::SecNanosec(s, n),
                format!("{},{}", header[s].trim(), header[n].trim()),
            ));
        }
        if let Some(i) = header_stamp.or(receive_time) {
            sources.push((TimeSource::Nanoseconds(i), header[i].trim().to_owned()));
        }
        let fallback = if header_stamp.is_some()
            && matches!(sources.first(), Some((TimeSource::Nanoseconds(i), _)) if Some(*i) == header_stamp)
        {
            receive_time
        } else {
            None
        };
        let warning = (sources.len() > 1).then(|| CsvWarning::SeveralTimeSources {
            place: self.place.to_string(),
            sources: sources.iter().map(|(_, n)| n.clone()).collect(),
        });
        let source = match sources.first() {
            Some((source, _)) => Some(*source),
            None if has_rate => Some(TimeSource::Rate),
            None => None,
        };
        if source.is_none() && (stamp_sec.is_some() || stamp_nanosec.is_some()) {
            missing.push(if stamp_sec.is_some() {
                "time (nanosec, the other half of the sec,nanosec stamp)".to_owned()
            } else {
                "time (sec, the other half of the sec,nanosec stamp)".to_owned()
            });
        }
        TimeChoice {
            source,
            fallback,
            warning,
        }
    }

    /// The x, y, z columns of a required quantity; each axis not found goes
    /// to `missing`.
    fn axes(&mut self, patterns: &[&str], quantity: &str, missing: &mut Vec<String>) -> Option<[usize; 3]> {
        let mut out = [0usize; 3];
        let mut ok = true;
        for (k, axis) in AXES.iter().enumerate() {
            let aliases: Vec<String> = patterns.iter().map(|p| p.replace("{}", axis)).collect();
            match self.find(&format!("{quantity} {axis}"), &aliases) {
                Some(i) => out[k] = i,
                None => {
                    ok = false;
                    missing.push(format!("{quantity} {axis}"));
                }
            }
        }
        ok.then_some(out)
    }

    /// Per component of an optional group: its column and the pattern that
    /// named it.
    fn group(&mut self, patterns: &[&str], components: &[&str], quantity: &str) -> GroupHits {
        components
            .iter()
            .map(|c| {
                let aliases: Vec<String> = patterns.iter().map(|p| p.replace("{}", c)).collect();
                self.find(&format!("{quantity} {c}"), &aliases).map(|i| {
                    let pattern = aliases.iter().position(|a| *a == self.lower[i]).unwrap_or(0);
                    (i, pattern)
                })
            })
            .collect()
    }
}

/// What the optional groups' names found.
struct OptionalHits {
    orientation: GroupHits,
    position: GroupHits,
    accel: GroupHits,
    gyro: GroupHits,
}

/// The optional groups a log has, each complete.
struct OptionalColumns {
    orientation: Option<[usize; 4]>,
    position: Option<[usize; 3]>,
    imu: Option<ImuColumns>,
}

impl OptionalHits {
    /// Each group all or nothing (half a group is an error, naming what is
    /// there and what is missing); a position needs the orientation; an
    /// accelerometer without a gyro (or the other way round) is ignored,
    /// with a warning.
    fn resolve(
        &self,
        header: &[String],
        place: &Place,
        warnings: &mut Vec<CsvWarning>,
    ) -> Result<OptionalColumns, LogError> {
        let orientation = complete::<4>(&self.orientation).map_err(|(found, _)| LogError::PartialOrientation {
            place: place.clone(),
            found: names_of(header, &found),
            missing: missing_names(&ORIENTATION_PATTERNS, &["w", "x", "y", "z"], &self.orientation),
        })?;
        let three = |hits: &GroupHits, patterns: &[&str], group: &'static str| {
            complete::<3>(hits).map_err(|(found, _)| LogError::PartialGroup {
                place: place.clone(),
                group,
                found: names_of(header, &found).into(),
                missing: missing_names(patterns, &AXES, hits).into(),
                names: group_names(patterns),
            })
        };
        let position = three(&self.position, &POSITION_PATTERNS, "position")?;
        let accel = three(&self.accel, &ACCEL_PATTERNS, "accelerometer")?;
        let gyro = three(&self.gyro, &GYRO_PATTERNS, "gyro")?;
        if let Some(p) = position
            && orientation.is_none()
        {
            return Err(LogError::PositionWithoutOrientation {
                place: place.clone(),
                found: names_of(header, &p),
            });
        }
        let imu = imu_columns(accel, gyro, header, place, warnings);
        Ok(OptionalColumns {
            orientation,
            position,
            imu,
        })
    }
}

/// The IMU of both groups; one alone is ignored, with a warning saying
/// what to add.
fn imu_columns(
    accel: Option<[usize; 3]>,
    gyro: Option<[usize; 3]>,
    header: &[String],
    place: &Place,
    warnings: &mut Vec<CsvWarning>,
) -> Option<ImuColumns> {
    match (accel, gyro) {
        (Some(accel), Some(gyro)) => Some(ImuColumns { accel, gyro }),
        (None, None) => None,
        (Some(accel), None) => {
            warnings.push(CsvWarning::HalfImu {
                place: place.to_string(),
                found: ImuGroup::Accelerometer,
                columns: names_of(header, &accel),
            });
            None
        }
        (None, Some(gyro)) => {
            warnings.push(CsvWarning::HalfImu {
                place: place.to_string(),
                found: ImuGroup::Gyro,
                columns: names_of(header, &gyro),
            });
            None
        }
    }
}

/// Per component of a group: the column and the index of the pattern that named it.
type GroupHits = Vec<Option<(usize, usize)>>;

/// All `N` columns of a group, or none (`Ok(None)`); `Err((found, missing
/// component indices))` when only some are there.
#[allow(clippy::type_complexity)]
fn complete<const N: usize>(hits: &GroupHits) -> Result<Option<[usize; N]>, (Vec<usize>, Vec<usize>)> {
    let found: Vec<usize> = hits.iter().flatten().map(|(i, _)| *i).collect();
    if found.is_empty() {
        return Ok(None);
    }
    if found.len() == N {
        let mut out = [0usize; N];
        out.copy_from_slice(&found);
        return Ok(Some(out));
    }
    let missing = hits
        .iter()
        .enumerate()
        .filter(|(_, h)| h.is_none())
        .map(|(k, _)| k)
        .collect();
    Err((found, missing))
}

/// The header names of `columns`, joined by `,`.
fn names_of(header: &[String], columns: &[usize]) -> String {
    columns
        .iter()
        .map(|&i| printable(header[i].trim(), 40))
        .collect::<Vec<_>>()
        .join(",")
}

/// The missing components of a group, spelt like the first column found
/// (`az` beside `ax,ay`; `field.linear_acceleration.z` beside its siblings).
fn missing_names(patterns: &[&str], components: &[&str], hits: &GroupHits) -> String {
    let pattern = hits.iter().flatten().map(|(_, p)| *p).next().unwrap_or(0);
    components
        .iter()
        .zip(hits)
        .filter(|(_, h)| h.is_none())
        .map(|(c, _)| patterns[pattern].replace("{}", c))
        .collect::<Vec<_>>()
        .join(",")
}

/// The short names of a group (`ax,ay,az`), from its first pattern.
fn group_names(patterns: &[&str]) -> &'static str {
    match patterns.first().copied() {
        Some("a{}") => "ax,ay,az",
        Some("w{}") => "wx,wy,wz",
        Some("p{}") => "px,py,pz",
        _ => "x,y,z",
    }
}

/// Lower-cased, trimmed, byte-order mark removed.
fn normalise(name: &str) -> String {
    name.trim_start_matches('\u{feff}').trim().to_ascii_lowercase()
}

/// The header's names for an error message: escaped, shortened, at most 24.
fn found_list(header: &[String]) -> String {
    const MAX_NAMES: usize = 24;
    let mut names: Vec<String> = header.iter().take(MAX_NAMES).map(|h| printable(h.trim(), 32)).collect();
    if header.len() > MAX_NAMES {
        names.push(format!("... {} more", header.len() - MAX_NAMES));
    }
    names.join(", ")
}

/// `text` shortened to `max_chars` characters with control characters escaped,
/// so that it stays on one line.
pub(crate) fn printable(text: &str, max_chars: usize) -> String {
    let mut out = String::new();
    for (k, c) in text.chars().enumerate() {
        if k == max_chars {
            out.push('…');
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(s: &str) -> Vec<String> {
        s.split(',').map(str::to_owned).collect()
    }

    fn place() -> Place {
        Place::line("log.csv", 1)
    }

    #[test]
    fn plain_names_in_any_order_and_case() {
        let (l, w) = ColumnLayout::resolve(&header("Fz,TX,fy,extra,FX,ty,tz, time "), false, false, &place()).unwrap();
        assert_eq!(l.time, TimeSource::Seconds(7));
        assert_eq!(l.force, [4, 2, 0]);
        assert_eq!(l.torque, [1, 5, 6]);
        assert_eq!(l.orientation, None);
        assert_eq!(l.needed_fields, 8);
        assert!(w.is_empty());
    }

    #[test]
    fn rostopic_layout() {
        let h = header(
            "%time,field.header.seq,field.header.stamp,field.header.frame_id,field.wrench.force.x,field.wrench.force.y,\
             field.wrench.force.z,field.wrench.torque.x,field.wrench.torque.y,field.wrench.torque.z",
        );
        let (l, w) = ColumnLayout::resolve(&h, false, false, &place()).unwrap();
        // The message's header stamp, not the receive time, as for bags.
        assert_eq!(l.time, TimeSource::Nanoseconds(2));
        assert_eq!(l.time_fallback, Some(0));
        assert_eq!(l.force, [4, 5, 6]);
        assert_eq!(l.torque, [7, 8, 9]);
        assert!(w.is_empty(), "{w:?}");
        let (l, _) = ColumnLayout::resolve(&header("%time,fx,fy,fz,tx,ty,tz"), false, false, &place()).unwrap();
        assert_eq!(l.time, TimeSource::Nanoseconds(0));
        assert_eq!(l.time_fallback, None);
    }

    #[test]
    fn ros2_stamp_pair() {
        let h = header("sec,nanosec,frame_id,wrench.force.x,wrench.force.y,wrench.force.z,tx,ty,tz");
        let (l, w) = ColumnLayout::resolve(&h, false, false, &place()).unwrap();
        assert_eq!(l.time, TimeSource::SecNanosec(0, 1));
        assert_eq!(l.force, [3, 4, 5]);
        assert!(w.is_empty(), "{w:?}");
        let err = ColumnLayout::resolve(&header("sec,fx,fy,fz,tx,ty,tz"), false, false, &place()).unwrap_err();
        assert!(err.to_string().contains("nanosec"), "{err}");
        // A seconds column wins over the pair, with a warning.
        let (l, w) = ColumnLayout::resolve(&header("t,sec,nanosec,fx,fy,fz,tx,ty,tz"), false, false, &place()).unwrap();
        assert_eq!(l.time, TimeSource::Seconds(0));
        assert_eq!(w.len(), 1, "{w:?}");
        // --time-unit ns reads `t` as integer nanoseconds.
        let (l, _) = ColumnLayout::resolve(&header("t,fx,fy,fz,tx,ty,tz"), false, true, &place()).unwrap();
        assert_eq!(l.time, TimeSource::Nanoseconds(0));
    }

    #[test]
    fn moment_names_and_orientation() {
        let (l, _) = ColumnLayout::resolve(
            &header("timestamp,force_x,force_y,force_z,mx,my,mz,qw,qx,qy,qz"),
            false,
            false,
            &place(),
        )
        .unwrap();
        assert_eq!(l.torque, [4, 5, 6]);
        assert_eq!(l.orientation, Some([7, 8, 9, 10]));
    }

    #[test]
    fn exact_nanoseconds_are_preferred_over_seconds() {
        let (l, w) = ColumnLayout::resolve(&header("t,t_ns,fx,fy,fz,tx,ty,tz"), false, false, &place()).unwrap();
        assert_eq!(l.time, TimeSource::Nanoseconds(1));
        assert!(w.is_empty(), "{w:?}");
    }

    #[test]
    fn rate_stands_in_for_time() {
        let h = header("fx,fy,fz,tx,ty,tz");
        assert!(matches!(
            ColumnLayout::resolve(&h, false, false, &place()),
            Err(LogError::MissingColumns { .. })
        ));
        let (l, _) = ColumnLayout::resolve(&h, true, false, &place()).unwrap();
        assert_eq!(l.time, TimeSource::Rate);
    }

    #[test]
    fn missing_columns_are_listed_with_accepted_names() {
        let err = ColumnLayout::resolve(&header("t,fx,fy,tx,ty,tz"), false, false, &place()).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("force z"), "{msg}");
        assert!(msg.contains("found columns [t, fx, fy, tx, ty, tz]"), "{msg}");
        assert!(msg.contains("force_x"), "{msg}");
        assert!(!msg.contains("torque_x"), "{msg}");
    }

    #[test]
    fn partial_orientation_is_an_error() {
        let err = ColumnLayout::resolve(&header("t,fx,fy,fz,tx,ty,tz,qw,qx"), false, false, &place()).unwrap_err();
        assert!(matches!(err, LogError::PartialOrientation { .. }), "{err}");
    }

    #[test]
    fn motion_groups_and_their_aliases() {
        let (l, w) = ColumnLayout::resolve(
            &header("t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz,px,py,pz,qw,qx,qy,qz"),
            false,
            false,
            &place(),
        )
        .unwrap();
        assert_eq!(
            l.imu,
            Some(ImuColumns {
                accel: [7, 8, 9],
                gyro: [10, 11, 12]
            })
        );
        assert_eq!(l.position, Some([13, 14, 15]));
        assert_eq!(l.orientation, Some([16, 17, 18, 19]));
        assert_eq!(l.needed_fields, 20);
        assert!(w.is_empty(), "{w:?}");
        // rostopic echo -p of merged Imu and PoseStamped topics
        let h = header(
            "%time,field.wrench.force.x,field.wrench.force.y,field.wrench.force.z,field.wrench.torque.x,\
             field.wrench.torque.y,field.wrench.torque.z,field.linear_acceleration.x,field.linear_acceleration.y,\
             field.linear_acceleration.z,field.angular_velocity.x,field.angular_velocity.y,field.angular_velocity.z,\
             field.pose.position.x,field.pose.position.y,field.pose.position.z,field.pose.orientation.x,\
             field.pose.orientation.y,field.pose.orientation.z,field.pose.orientation.w",
        );
        let (l, w) = ColumnLayout::resolve(&h, false, false, &place()).unwrap();
        assert_eq!(l.imu.map(|i| i.accel), Some([7, 8, 9]));
        assert_eq!(l.imu.map(|i| i.gyro), Some([10, 11, 12]));
        assert_eq!(l.position, Some([13, 14, 15]));
        // w, x, y, z whatever the file's order
        assert_eq!(l.orientation, Some([19, 16, 17, 18]));
        assert!(w.is_empty(), "{w:?}");
        // ros2 topic echo style and common spellings
        for (names, imu, position) in [
            (
                "t,fx,fy,fz,tx,ty,tz,linear_acceleration.x,linear_acceleration.y,linear_acceleration.z,\
                 angular_velocity.x,angular_velocity.y,angular_velocity.z",
                true,
                false,
            ),
            (
                "t,fx,fy,fz,tx,ty,tz,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z,pos_x,pos_y,pos_z,qw,qx,qy,qz",
                true,
                true,
            ),
            (
                "t,fx,fy,fz,tx,ty,tz,accel_x,accel_y,accel_z,gyr_x,gyr_y,gyr_z",
                true,
                false,
            ),
            (
                "t,fx,fy,fz,tx,ty,tz,pose.position.x,pose.position.y,pose.position.z,pose.orientation.w,\
                 pose.orientation.x,pose.orientation.y,pose.orientation.z",
                false,
                true,
            ),
            (
                "t,fx,fy,fz,tx,ty,tz,position.x,position.y,position.z,qw,qx,qy,qz",
                false,
                true,
            ),
        ] {
            let (l, w) = ColumnLayout::resolve(&header(names), false, false, &place()).unwrap();
            assert_eq!(l.imu.is_some(), imu, "{names}");
            assert_eq!(l.position.is_some(), position, "{names}");
            assert!(w.is_empty(), "{names}: {w:?}");
        }
    }

    #[test]
    fn partial_motion_groups_name_the_missing_columns() {
        let err =
            ColumnLayout::resolve(&header("t,fx,fy,fz,tx,ty,tz,ax,ay,wx,wy,wz"), false, false, &place()).unwrap_err();
        assert!(
            matches!(
                err,
                LogError::PartialGroup {
                    group: "accelerometer",
                    ..
                }
            ),
            "{err}"
        );
        let msg = err.to_string();
        assert!(msg.contains("found ax,ay, missing az"), "{msg}");
        assert!(msg.contains("give all three (ax,ay,az) or none"), "{msg}");
        // spelt like the columns found
        let err = ColumnLayout::resolve(
            &header("t,fx,fy,fz,tx,ty,tz,field.angular_velocity.x,field.angular_velocity.z"),
            false,
            false,
            &place(),
        )
        .unwrap_err();
        assert!(err.to_string().contains("missing field.angular_velocity.y"), "{err}");
        let err = ColumnLayout::resolve(&header("t,fx,fy,fz,tx,ty,tz,px,pz,qw,qx,qy,qz"), false, false, &place())
            .unwrap_err();
        assert!(err.to_string().contains("position columns incomplete"), "{err}");
        // a position needs the orientation
        let err = ColumnLayout::resolve(&header("t,fx,fy,fz,tx,ty,tz,px,py,pz"), false, false, &place()).unwrap_err();
        assert!(matches!(err, LogError::PositionWithoutOrientation { .. }), "{err}");
        assert!(err.to_string().contains("add qw,qx,qy,qz"), "{err}");
        // a partial orientation in ROS names
        let err = ColumnLayout::resolve(
            &header("t,fx,fy,fz,tx,ty,tz,pose.orientation.x,pose.orientation.w"),
            false,
            false,
            &place(),
        )
        .unwrap_err();
        assert!(
            err.to_string()
                .contains("missing pose.orientation.y,pose.orientation.z"),
            "{err}"
        );
    }

    #[test]
    fn one_imu_group_alone_is_ignored_with_a_warning() {
        let (l, w) = ColumnLayout::resolve(&header("t,fx,fy,fz,tx,ty,tz,ax,ay,az"), false, false, &place()).unwrap();
        assert_eq!(l.imu, None);
        assert_eq!(l.needed_fields, 7);
        assert_eq!(w.len(), 1);
        assert!(w[0].to_string().contains("no gyro columns"), "{w:?}");
        let (l, w) = ColumnLayout::resolve(&header("t,fx,fy,fz,tx,ty,tz,wx,wy,wz"), false, false, &place()).unwrap();
        assert_eq!(l.imu, None);
        assert!(w[0].to_string().contains("no accelerometer columns"), "{w:?}");
    }

    #[test]
    fn duplicates_warn_and_take_the_first_alias() {
        let (l, w) = ColumnLayout::resolve(&header("t,force_x,fx,fy,fz,tx,ty,tz"), false, false, &place()).unwrap();
        assert_eq!(l.force[0], 2);
        assert_eq!(w.len(), 1);
        assert!(w[0].to_string().contains("force x"), "{w:?}");
    }
}
