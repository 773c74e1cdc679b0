//! The streaming CSV wrench log reader.

use std::fs::File;
use std::io::Read;
use std::path::Path;

use ftloc_core::sample::ImuReading;
use ftloc_core::{Sample, Wrench};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

use super::CsvOptions;
use super::columns::{ColumnLayout, ROS2_ECHO_COLUMNS, TimeSource, printable};
use super::decompress::Decompressed;
use super::record::{MAX_RECORD_BYTES, Record, RecordError, RecordReader, delimiter_name, detect_delimiter};
use super::units::TimeUnit;
use super::warning::CsvWarning;
use crate::error::{LogError, Place};

/// Largest force component (N) accepted; beyond it a unit mistake is assumed.
pub const MAX_FORCE_N: f64 = 1e5;
/// Largest torque component (N·m) accepted; beyond it a unit mistake is assumed.
pub const MAX_TORQUE_NM: f64 = 1e5;
/// Largest accelerometer component (m/s², about 200 g) accepted; beyond it a
/// unit mistake is assumed (a log in mg read as m/s² reads 9807 at rest).
pub const MAX_SPECIFIC_FORCE_M_PER_S2: f64 = 2000.0;
/// Largest gyro component (rad/s, about 5700 deg/s: beyond any IMU's range)
/// accepted; beyond it a unit mistake is assumed.
pub const MAX_ANGULAR_VELOCITY_RAD_PER_S: f64 = 100.0;
/// Largest position component (m) accepted: a sanity limit, far beyond any
/// robot's workspace.
pub const MAX_POSITION_M: f64 = 1e4;
/// Accelerometer readings whose median magnitude is checked against the
/// unit (the first ones of the log).
const ACCEL_READINGS_CHECKED: usize = 64;
/// The check needs at least this many readings.
const MIN_ACCEL_READINGS_CHECKED: usize = 8;
/// A median specific force (m/s²) below this over the first readings looks
/// like a log in g read as m/s² (an accelerometer reads 9.81 at rest, and a
/// robot's wrist does not fall freely).
pub const MIN_PLAUSIBLE_SPECIFIC_FORCE_M_PER_S2: f64 = 3.0;
/// A median specific force (m/s²) above this over the first readings, read
/// with `--accel-unit g`, looks like a log in m/s² (about 3 g sustained).
pub const MAX_PLAUSIBLE_SPECIFIC_FORCE_M_PER_S2: f64 = 30.0;
/// Largest accepted `| |q| - 1 |` of an orientation quaternion before it is
/// normalised.
pub const QUATERNION_NORM_TOLERANCE: f64 = 0.05;
/// Largest fraction of data rows that may be skipped for missing, NaN or
/// infinite values before the log is refused.
pub const MAX_SKIPPED_FRACTION: f64 = 0.05;

/// Without `--time-unit`, a median sample interval longer than this (s) in
/// a `t|time|timestamp` column is taken for a unit mistake (no
/// force/torque sensor logs below 5 Hz; a column in ms at 1 kHz reads as 1 s).
pub const MAX_PLAUSIBLE_INTERVAL_SECS: f64 = 0.2;
/// Sample intervals judged by the plausibility check: the first ones.
const INTERVALS_CHECKED: usize = 16;
/// The check needs at least this many intervals (a shorter log is not judged).
const MIN_INTERVALS_CHECKED: usize = 10;
/// Sample rates (Hz) a force/torque log plausibly has, for the suggestion of
/// a time unit.
const PLAUSIBLE_RATES_HZ: (f64, f64) = (10.0, 50_000.0);

const READ_BUFFER_BYTES: usize = 1 << 16;

/// Where the column names came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HeaderSource {
    /// The header line of the file, at this line.
    Line(u64),
    /// `--columns` (a headerless file).
    Columns,
    /// Recognised: the headerless output of `ros2 topic echo --csv` for a
    /// `WrenchStamped` topic ([`ROS2_ECHO_COLUMNS`]).
    Ros2Echo,
}

/// Counts of what the reader has seen so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ReadStats {
    /// Data rows (not comments, blank lines or the header).
    pub rows: u64,
    /// Samples returned.
    pub samples: u64,
    /// Rows skipped for missing, NaN or infinite values.
    pub skipped: u64,
    /// Bytes consumed from the input.
    pub bytes: u64,
}

/// The time of the previous row, as read, to check that time increases.
#[derive(Debug, Clone, Copy)]
enum PreviousTime {
    None,
    /// In seconds, and as written (in the column's unit).
    Seconds(f64, f64),
    /// The integer stamp (ns) and its value in seconds.
    Nanoseconds(i64, f64),
}

/// Streams the [`Sample`]s of a CSV wrench log (format: `docs/locate.md`).
///
/// The header is read and checked by [`open`](Self::open) /
/// [`from_reader`](Self::from_reader); rows are parsed one at a time as the
/// iterator is advanced, so memory stays flat whatever the log's length.
/// Units are converted to SI (N, N·m), and time to seconds. Gzip and
/// zstd data are recognised by their first bytes and decompressed on the
/// fly.
///
/// The iterator yields `Err` at most once and then ends. Rows with a missing
/// (empty), NaN or infinite value are skipped and counted; at the end a
/// warning is added ([`warnings`](Self::warnings)), or an error is returned
/// when more than [`MAX_SKIPPED_FRACTION`] of the rows were skipped. A last
/// line cut short (no line break, and too few fields or a broken number) is
/// dropped with a warning, as is the rest of a compressed stream that
/// breaks off.
#[derive(Debug)]
pub struct CsvLogReader<R: Read> {
    reader: RecordReader<Decompressed<R>>,
    record: Record,
    /// The current row is a plain row ([`RecordReader::read_plain`]): its
    /// values are in `plain_values`, not in `record`'s fields.
    plain: bool,
    /// Whether rows may be read as plain rows: the time is a decimal
    /// column or the row number (integer stamps take the general path).
    plain_allowed: bool,
    /// The values of the current plain row, by column.
    plain_values: Vec<f64>,
    /// The current record is a data row not processed yet (headerless files).
    pending: bool,
    path: String,
    layout: ColumnLayout,
    header: HeaderSource,
    delimiter: u8,
    force_scale: f64,
    torque_scale: f64,
    /// m/s² per unit of the accelerometer columns.
    accel_scale: f64,
    accel_unit: super::AccelUnit,
    gyro_unit: super::GyroUnit,
    /// rad/s per unit of the gyro columns.
    gyro_scale: f64,
    /// Seconds per unit of a `Seconds` time column.
    time_scale: f64,
    /// The first times of a `Seconds` column, for the interval check;
    /// `None` once it is done (or not wanted).
    interval_check: Option<Vec<f64>>,
    /// The magnitudes (m/s²) of the first accelerometer readings, for the
    /// unit check; `None` once it is done.
    accel_check: Option<Vec<f64>>,
    /// The line of the first accelerometer reading.
    first_accel_line: u64,
    rate_hz: Option<f64>,
    previous_time: PreviousTime,
    previous_line: u64,
    stats: ReadStats,
    first_skipped: Option<(u64, String)>,
    warnings: Vec<CsvWarning>,
    done: bool,
}

impl CsvLogReader<File> {
    /// Opens the log at `path` (plain, gzip or zstd) and reads its header.
    pub fn open(path: impl AsRef<Path>, options: &CsvOptions) -> Result<Self, LogError> {
        let path = path.as_ref();
        let name = path.display().to_string();
        if path.is_dir() {
            return Err(LogError::Open {
                place: Place::file(name),
                reason: "it is a directory, not a CSV file".into(),
                kind: std::io::ErrorKind::IsADirectory,
            });
        }
        let file = File::open(path).map_err(|e| LogError::Open {
            place: Place::file(name.clone()),
            reason: e.to_string(),
            kind: e.kind(),
        })?;
        Self::from_reader(name, file, options)
    }
}

impl<R: Read> CsvLogReader<R> {
    /// Reads the header of a log coming from `input`, named `name` in messages.
    pub fn from_reader(name: impl Into<String>, input: R, options: &CsvOptions) -> Result<Self, LogError> {
        let path = name.into();
        let bad_option = |problem: String, fix: &str| LogError::BadOption {
            place: Place::file(path.clone()),
            problem,
            fix: fix.into(),
        };
        if let Some(rate) = options.rate_hz
            && !(rate.is_finite() && rate > 0.0)
        {
            return Err(bad_option(
                format!("--rate {rate} is not a positive sample rate"),
                "give the sample rate in Hz, e.g. --rate 1000",
            ));
        }
        if let Some(d) = options.delimiter
            && (matches!(d, b'"' | b'#' | b'\n' | b'\r' | b'.' | b'-' | b'+')
                || d.is_ascii_alphanumeric()
                || !d.is_ascii())
        {
            return Err(bad_option(
                format!("--delimiter {:?} cannot separate fields", d as char),
                "give one character that is not part of a number, a quote or '#', e.g. --delimiter ';' or --delimiter tab",
            ));
        }
        if let Some(names) = &options.columns
            && names.iter().all(|n| n.trim().is_empty())
        {
            return Err(bad_option(
                "--columns names no column".into(),
                "name the file's columns in order, e.g. --columns t,fx,fy,fz,tx,ty,tz",
            ));
        }
        let input = Decompressed::sniff(input).map_err(|e| LogError::Read {
            place: Place::file(path.clone()),
            reason: e.to_string(),
        })?;
        let mut reader = RecordReader::new(input, READ_BUFFER_BYTES, options.delimiter.unwrap_or(b','));
        let mut record = Record::default();
        let first_line = loop {
            let more = reader.read(&mut record).map_err(|e| record_error(&path, e))?;
            if !more {
                if let Some(failure) = reader.get_ref().failure() {
                    return Err(LogError::Read {
                        place: Place::file(path),
                        reason: failure.to_owned(),
                    });
                }
                return Err(LogError::Empty {
                    place: Place::file(path),
                });
            }
            if !record.is_comment_or_blank() {
                break record.line;
            }
        };
        let place = Place::line(path.clone(), first_line);
        if record.raw().contains(&b'\r') {
            return Err(LogError::Invalid {
                place,
                problem: "lines end with a lone carriage return (CR)".into(),
                fix: "convert the file's line ends to LF or CRLF".into(),
            });
        }
        let delimiter = match options.delimiter {
            Some(d) => d,
            None => {
                let d = detect_delimiter(record.raw(), options.columns.is_some());
                if d != b',' {
                    reader
                        .set_delimiter(d, &mut record)
                        .map_err(|e| record_error(&path, e))?;
                }
                d
            }
        };
        let fields = header_names(&record, &path, first_line)?;
        let (names, header) = match &options.columns {
            Some(names) => (
                names.iter().map(|n| n.trim().to_owned()).collect::<Vec<_>>(),
                HeaderSource::Columns,
            ),
            None if is_ros2_echo_row(&fields) => (
                ROS2_ECHO_COLUMNS.iter().map(|n| (*n).to_owned()).collect(),
                HeaderSource::Ros2Echo,
            ),
            None if looks_like_data(&fields) => return Err(LogError::HeaderIsData { place }),
            None => (fields, HeaderSource::Line(first_line)),
        };
        let column_place = match header {
            HeaderSource::Line(_) => place.clone(),
            _ => Place::file(format!("{path}: --columns")),
        };
        let nanosecond_column = options.time_unit == Some(TimeUnit::Nanosecond);
        let (layout, mut warnings) = ColumnLayout::resolve(
            &names,
            options.rate_hz.is_some(),
            nanosecond_column,
            if header == HeaderSource::Columns {
                &column_place
            } else {
                &place
            },
        )?;
        if header == HeaderSource::Columns {
            let read: Vec<usize> = layout
                .time
                .columns()
                .into_iter()
                .chain(layout.force)
                .chain(layout.torque)
                .collect();
            let text = read.iter().filter(|&&i| field_f64(record.field(i)).is_err()).count();
            if text * 2 > read.len() {
                return Err(LogError::Invalid {
                    place,
                    problem: format!(
                        "this line looks like a header ({}) but --columns names the columns of a headerless file",
                        printable(&String::from_utf8_lossy(record.raw()), 60)
                    ),
                    fix: "drop --columns to use the file's header, or delete the header line".into(),
                });
            }
        }
        // Whether `--time-unit` applies: the time is a `t|time|timestamp` column.
        let seconds_column = match layout.time {
            TimeSource::Seconds(_) => true,
            TimeSource::Nanoseconds(i) => nanosecond_column && layout_is_seconds_name(&layout, i),
            _ => false,
        };
        if let Some(unit) = options.time_unit
            && !seconds_column
        {
            warnings.push(CsvWarning::TimeUnitIgnored {
                place: place.to_string(),
                unit,
                times_from: match (layout.time, options.rate_hz) {
                    (TimeSource::Rate, Some(hz)) => format!("the row number at {hz} Hz"),
                    _ => time_text(&layout, options.rate_hz),
                },
                rate_hz: options.rate_hz.filter(|_| matches!(layout.time, TimeSource::Rate)),
            });
        }
        if options.rate_hz.is_some() && !matches!(layout.time, TimeSource::Rate) {
            warnings.push(CsvWarning::RateIgnored {
                place: place.to_string(),
                times_from: time_text(&layout, None),
            });
        }
        let time_scale = match options.time_unit {
            Some(unit) if unit != TimeUnit::Nanosecond => unit.to_seconds(),
            _ => 1.0,
        };
        let layout_has_imu = layout.imu.is_some();
        let interval_check = (options.time_unit.is_none() && matches!(layout.time, TimeSource::Seconds(_)))
            .then(|| Vec::with_capacity(INTERVALS_CHECKED + 1));
        let pending = header != HeaderSource::Line(first_line);
        // (A receive-time fallback exists only for integer stamps.)
        let plain_allowed = matches!(layout.time, TimeSource::Seconds(_) | TimeSource::Rate);
        Ok(Self {
            reader,
            record,
            plain: false,
            plain_allowed,
            plain_values: Vec::with_capacity(super::decimal::MAX_PLAIN_FIELDS),
            pending,
            path,
            layout,
            header,
            delimiter,
            force_scale: options.force_unit.to_newton(),
            torque_scale: options.torque_unit.to_newton_metre(),
            accel_scale: options.accel_unit.to_metre_per_second_squared(),
            accel_unit: options.accel_unit,
            gyro_unit: options.gyro_unit,
            gyro_scale: options.gyro_unit.to_radian_per_second(),
            time_scale,
            interval_check,
            accel_check: layout_has_imu.then(|| Vec::with_capacity(ACCEL_READINGS_CHECKED)),
            first_accel_line: 0,
            rate_hz: options.rate_hz,
            previous_time: PreviousTime::None,
            previous_line: 0,
            stats: ReadStats::default(),
            first_skipped: None,
            warnings,
            done: false,
        })
    }

    /// Where the column names came from.
    pub fn header_source(&self) -> &HeaderSource {
        &self.header
    }

    /// The field delimiter (given or detected).
    pub fn delimiter(&self) -> u8 {
        self.delimiter
    }

    /// How the input is compressed: `Some("gzip")`, `Some("zstd")` or `None`.
    pub fn compression(&self) -> Option<&'static str> {
        self.reader.get_ref().compression().name()
    }

    /// Where the times come from, for people: `column t (s)`, `columns
    /// sec,nanosec (ROS 2 stamp)`, `column field.header.stamp (ns, the
    /// messages' stamps)`, `row number at --rate 1000 Hz`.
    pub fn time_description(&self) -> String {
        match self.layout.time {
            TimeSource::Seconds(i) => format!("column {} ({})", self.layout.name(i), self.seconds_unit()),
            _ => time_text(&self.layout, self.rate_hz),
        }
    }

    /// The header names of the time column(s), joined by `,`; `None` with
    /// `--rate`.
    pub fn time_column(&self) -> Option<String> {
        let columns = self.layout.time.columns();
        (!columns.is_empty()).then(|| {
            columns
                .iter()
                .map(|&i| self.layout.name(i))
                .collect::<Vec<_>>()
                .join(",")
        })
    }

    /// The unit of the time column as read: `s`, `ms`, `us` or `ns`
    /// (`None` with `--rate`).
    pub fn time_unit(&self) -> Option<&'static str> {
        match self.layout.time {
            TimeSource::Seconds(_) => Some(self.seconds_unit()),
            TimeSource::Nanoseconds(_) => Some("ns"),
            TimeSource::SecNanosec(..) => Some("s,ns"),
            TimeSource::Rate => None,
        }
    }

    fn seconds_unit(&self) -> &'static str {
        TimeUnit::ALL
            .iter()
            .find(|u| u.to_seconds() == self.time_scale)
            .map_or("s", |u| u.as_str())
    }

    /// The columns found in the header.
    pub fn layout(&self) -> &ColumnLayout {
        &self.layout
    }

    /// Whether the log has orientation (`qw,qx,qy,qz`) columns.
    pub fn has_orientation(&self) -> bool {
        self.layout.orientation.is_some()
    }

    /// The unit the accelerometer columns are read in (`m/s2`, `g`).
    pub fn accel_unit(&self) -> super::AccelUnit {
        self.accel_unit
    }

    /// The unit the gyro columns are read in (`rad/s`, `deg/s`).
    pub fn gyro_unit(&self) -> super::GyroUnit {
        self.gyro_unit
    }

    /// The motion inputs the log's columns give: an IMU (`ax..az` with
    /// `wx..wz`), a pose (`px..pz` with `qw..qz`).
    pub fn motion(&self) -> crate::motion::MotionInputs {
        crate::motion::MotionInputs {
            imu: self.layout.imu.is_some(),
            pose: self.layout.position.is_some(),
        }
    }

    /// The input's name, as used in messages.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The line of the last record read (for messages about a sample).
    pub fn line(&self) -> u64 {
        self.record.line
    }

    /// What has been read so far.
    pub fn stats(&self) -> ReadStats {
        self.stats
    }

    /// Warnings so far (duplicate columns, an ignored sample rate, skipped
    /// rows). The skipped-rows warning is added when the log ends.
    pub fn warnings(&self) -> &[CsvWarning] {
        &self.warnings
    }

    fn place(&self, line: u64, column: usize) -> Place {
        Place::line(self.path.clone(), line).with_column(column + 1, self.layout.name(column))
    }

    /// The end of the input: checks the counts.
    fn finish(&mut self) -> Option<LogError> {
        let stats = self.stats;
        let failure = self.reader.get_ref().failure().map(str::to_owned);
        if stats.rows == 0 {
            if let Some(reason) = failure {
                return Some(LogError::Read {
                    place: Place::file(self.path.clone()),
                    reason,
                });
            }
            return Some(match self.header {
                HeaderSource::Line(line) => LogError::NoData {
                    place: Place::line(self.path.clone(), line),
                },
                _ => LogError::Empty {
                    place: Place::file(self.path.clone()),
                },
            });
        }
        if let Some(reason) = failure {
            self.warnings.push(CsvWarning::CutShort {
                file: self.path.clone(),
                reason,
                line: self.record.line,
                rows: stats.rows,
            });
        }
        if let Some(e) = self.check_intervals() {
            return Some(e);
        }
        self.check_accel_unit();
        if stats.skipped == 0 {
            return None;
        }
        let (first_line, first_column) = self.first_skipped.clone().unwrap_or((0, String::new()));
        if stats.samples == 0 || stats.skipped as f64 > MAX_SKIPPED_FRACTION * stats.rows as f64 {
            return Some(LogError::TooManyBadRows {
                place: Place::file(self.path.clone()),
                skipped: stats.skipped,
                rows: stats.rows,
                first_line,
                first_column,
                max_percent: MAX_SKIPPED_FRACTION * 100.0,
            });
        }
        self.warnings.push(CsvWarning::SkippedRows {
            file: self.path.clone(),
            skipped: stats.skipped,
            rows: stats.rows,
            first_line,
            first_column,
        });
        None
    }

    /// Parses the current record (a data row at `line`): `Ok(None)` when it
    /// is skipped (a missing value, counted). The steps: the row's shape,
    /// the time (first: it must increase even across skipped rows), the
    /// wrench, the pose, the IMU.
    fn parse_row(&mut self, line: u64) -> Result<Option<Sample>, LogError> {
        self.check_row(line)?;
        self.fall_back_to_receive_time(line);
        let Some(time_secs) = self.row_time(line)? else {
            return Ok(None);
        };
        let Some(wrench) = self.row_wrench(line)? else {
            return Ok(None);
        };
        let Some((world_from_sensor, sensor_position_in_world)) = self.row_pose(line)? else {
            return Ok(None);
        };
        let Some(imu) = self.row_imu(line)? else {
            return Ok(None);
        };
        self.note_accel(line, imu.as_ref());
        Ok(Some(Sample {
            time_secs,
            wrench,
            world_from_sensor,
            sensor_position_in_world,
            imu,
        }))
    }

    /// A skipped row (counted): `None` for a step's result.
    fn skipped<T>(&mut self, line: u64, column: usize) -> Option<T> {
        self.skip(line, column);
        None
    }

    /// The current record has the fields the layout reads, in UTF-8.
    fn check_row(&self, line: u64) -> Result<(), LogError> {
        let record = &self.record;
        let fields = if self.plain {
            self.plain_values.len()
        } else {
            record.len()
        };
        if fields < self.layout.needed_fields {
            return Err(LogError::ShortRow {
                place: Place::line(self.path.clone(), line),
                got: fields,
                expected: self.layout.names.len().max(self.layout.needed_fields),
            });
        }
        // ASCII is UTF-8, and checked many times faster (a plain row is ASCII).
        if !self.plain && !record.raw().is_ascii() && std::str::from_utf8(record.raw()).is_err() {
            let column = record
                .fields()
                .position(|f| std::str::from_utf8(f).is_err())
                .unwrap_or(0);
            return Err(LogError::NotUtf8 {
                place: self.place(line, column),
            });
        }
        Ok(())
    }

    /// Unstamped ROS 1 messages (`field.header.stamp` 0 in the first row):
    /// the times come from the receive time `%time` instead, with a warning.
    fn fall_back_to_receive_time(&mut self, line: u64) {
        let record = &self.record;
        if self.stats.samples == 0
            && matches!(self.previous_time, PreviousTime::None)
            && let (TimeSource::Nanoseconds(i), Some(fallback)) = (self.layout.time, self.layout.time_fallback)
            && field_nanos(record.field(i)) == Ok(Some(0))
        {
            // Unstamped ROS 1 messages: the receive time is all there is.
            self.warnings.push(CsvWarning::Unstamped {
                place: format!("{}:{line}", self.path),
                stamp: self.layout.name(i).to_owned(),
                receive_time: self.layout.name(fallback).to_owned(),
            });
            self.layout.time = TimeSource::Nanoseconds(fallback);
            self.layout.time_fallback = None;
        }
    }

    /// The row's time in seconds, checked to increase; `None`: skipped.
    fn row_time(&mut self, line: u64) -> Result<Option<f64>, LogError> {
        let row_index = self.stats.rows - 1;
        let time_secs = match self.layout.time {
            TimeSource::Rate => row_index as f64 / self.rate_hz.unwrap_or(1.0),
            TimeSource::Seconds(i) => match self.cell_f64(i) {
                Err(()) => return Err(self.not_numeric(line, i)),
                Ok(Some(raw)) if raw.is_finite() => {
                    let t = raw * self.time_scale;
                    if let PreviousTime::Seconds(prev, prev_raw) = self.previous_time
                        && t <= prev
                    {
                        return Err(self.time_error(line, i, format!("{raw}"), format!("{prev_raw}"), t == prev));
                    }
                    self.previous_time = PreviousTime::Seconds(t, raw);
                    self.previous_line = line;
                    if let Some(times) = &mut self.interval_check {
                        times.push(raw);
                        if times.len() > INTERVALS_CHECKED
                            && let Some(e) = self.check_intervals()
                        {
                            return Err(e);
                        }
                    }
                    t
                }
                Ok(_) => return Ok(self.skipped(line, i)),
            },
            TimeSource::Nanoseconds(i) => match field_nanos(self.record.field(i)) {
                Err(()) => return Err(self.not_numeric(line, i)),
                Ok(Some(ns)) => self.nanosecond_time(line, i, ns, false)?,
                Ok(None) => return Ok(self.skipped(line, i)),
            },
            TimeSource::SecNanosec(si, ni) => {
                let record = &self.record;
                let (sec, nanosec) = match (field_integer(record.field(si)), field_integer(record.field(ni))) {
                    (Err(()), _) => return Err(self.not_integer(line, si, "whole seconds of the stamp")),
                    (_, Err(())) => return Err(self.not_integer(line, ni, "nanoseconds of the stamp")),
                    (Ok(None), _) => return Ok(self.skipped(line, si)),
                    (_, Ok(None)) => return Ok(self.skipped(line, ni)),
                    (Ok(Some(s)), Ok(Some(n))) => (s, n),
                };
                if !(0..1_000_000_000).contains(&nanosec) {
                    return Err(LogError::Invalid {
                        place: self.place(line, ni),
                        problem: format!("nanosec {nanosec} is outside 0..999999999"),
                        fix: "give the stamp's nanoseconds part (0 to 999999999) in this column".into(),
                    });
                }
                let Some(ns) = sec.checked_mul(1_000_000_000).and_then(|s| s.checked_add(nanosec)) else {
                    return Err(LogError::Invalid {
                        place: self.place(line, si),
                        problem: format!("sec {sec} is beyond any stamp"),
                        fix: "give the stamp's whole seconds in this column".into(),
                    });
                };
                self.nanosecond_time(line, si, ns, true)?
            }
        };

        Ok(Some(time_secs))
    }

    /// The row's wrench in SI units, checked against the plausible
    /// magnitudes; `None`: skipped.
    fn row_wrench(&mut self, line: u64) -> Result<Option<Wrench>, LogError> {
        let mut values = [0.0f64; 6];
        let columns = [
            self.layout.force[0],
            self.layout.force[1],
            self.layout.force[2],
            self.layout.torque[0],
            self.layout.torque[1],
            self.layout.torque[2],
        ];
        for (k, (&column, value)) in columns.iter().zip(values.iter_mut()).enumerate() {
            let (scale, limit, quantity, unit) = if k < 3 {
                (self.force_scale, MAX_FORCE_N, "force", "N")
            } else {
                (self.torque_scale, MAX_TORQUE_NM, "torque", "N*m")
            };
            match self.cell_f64(column) {
                Err(()) => return Err(self.not_numeric(line, column)),
                Ok(Some(v)) if v.is_finite() => {
                    let si = v * scale;
                    if si.abs() > limit {
                        return Err(LogError::AbsurdMagnitude {
                            place: self.place(line, column),
                            quantity,
                            value: si,
                            unit,
                            limit,
                        });
                    }
                    *value = si;
                }
                Ok(_) => return Ok(self.skipped(line, column)),
            }
        }

        Ok(Some(Wrench::new(
            Vector3::new(values[0], values[1], values[2]),
            Vector3::new(values[3], values[4], values[5]),
        )))
    }

    /// The row's orientation and position, each when the log has its
    /// columns and the row its cells; `None`: skipped.
    #[allow(clippy::type_complexity)]
    fn row_pose(
        &mut self,
        line: u64,
    ) -> Result<Option<(Option<UnitQuaternion<f64>>, Option<nalgebra::Point3<f64>>)>, LogError> {
        // A row with every pose cell empty has no pose (a converted bag's
        // sample outside the pose stream); with orientation columns alone an
        // empty cell is a missing value, as it always was.
        let no_pose = match (self.layout.position, self.layout.orientation) {
            (Some(p), Some(q)) => self.all_empty(&p) && self.all_empty(&q),
            _ => false,
        };
        let world_from_sensor = match self.layout.orientation {
            None => None,
            Some(_) if no_pose => None,
            Some(columns) => {
                let q = match self.cells(line, &columns)? {
                    Cells::Values(q) => q,
                    Cells::Empty => return Ok(self.skipped(line, columns[0])),
                    Cells::Missing(column) => return Ok(self.skipped(line, column)),
                };
                let quaternion = Quaternion::new(q[0], q[1], q[2], q[3]);
                let norm = quaternion.norm();
                if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE {
                    return Err(LogError::BadQuaternion {
                        place: self.place(line, columns[0]),
                        norm,
                        tolerance: QUATERNION_NORM_TOLERANCE,
                    });
                }
                Some(UnitQuaternion::from_quaternion(quaternion))
            }
        };

        let sensor_position_in_world = match self.layout.position {
            None => None,
            Some(_) if no_pose => None,
            Some(columns) => match self.cells(line, &columns)? {
                Cells::Empty => None,
                Cells::Missing(column) => return Ok(self.skipped(line, column)),
                Cells::Values(p) => Some(self.checked(line, &columns, p, 1.0, Motion::Position)?.into()),
            },
        };

        Ok(Some((world_from_sensor, sensor_position_in_world)))
    }

    /// The row's IMU reading, when the log has IMU columns and the row its
    /// cells; `None`: skipped.
    fn row_imu(&mut self, line: u64) -> Result<Option<Option<ImuReading>>, LogError> {
        let imu = match self.layout.imu {
            None => None,
            Some(columns) => match (self.cells(line, &columns.accel)?, self.cells(line, &columns.gyro)?) {
                (Cells::Empty, Cells::Empty) => None,
                (Cells::Missing(column), _) | (_, Cells::Missing(column)) => return Ok(self.skipped(line, column)),
                (Cells::Empty, _) => return Ok(self.skipped(line, columns.accel[0])),
                (_, Cells::Empty) => return Ok(self.skipped(line, columns.gyro[0])),
                (Cells::Values(a), Cells::Values(w)) => Some(ImuReading {
                    specific_force_in_sensor: self.checked(line, &columns.accel, a, self.accel_scale, Motion::Accel)?,
                    angular_velocity_in_sensor: self.checked(line, &columns.gyro, w, self.gyro_scale, Motion::Gyro)?,
                }),
            },
        };

        Ok(Some(imu))
    }

    /// Keeps the first readings' accelerometer magnitudes, to check the
    /// accelerometer's unit once there are enough.
    fn note_accel(&mut self, line: u64, imu: Option<&ImuReading>) {
        if let (Some(reading), Some(magnitudes)) = (imu, &mut self.accel_check) {
            if magnitudes.is_empty() {
                self.first_accel_line = line;
            }
            magnitudes.push(reading.specific_force_in_sensor.norm());
            if magnitudes.len() >= ACCEL_READINGS_CHECKED {
                self.check_accel_unit();
            }
        }
    }

    /// Whether every one of `columns` is empty in the current row.
    fn all_empty(&self, columns: &[usize]) -> bool {
        if self.plain {
            // A plain row has no empty field: only columns past its end are.
            return columns.iter().all(|&c| c >= self.plain_values.len());
        }
        columns.iter().all(|&c| trim_ascii(self.record.field(c)).is_empty())
    }

    /// Field `column` of the current row as a decimal ([`field_f64`]),
    /// from the plain row's values when it is one.
    #[inline]
    fn cell_f64(&self, column: usize) -> Result<Option<f64>, ()> {
        if self.plain {
            Ok(self.plain_values.get(column).copied())
        } else {
            field_f64(self.record.field(column))
        }
    }

    /// The current row's numbers in `columns`: all empty, all finite, or
    /// the first missing (empty, NaN, infinite) one; text is an error.
    fn cells<const N: usize>(&self, line: u64, columns: &[usize; N]) -> Result<Cells<N>, LogError> {
        if self.all_empty(columns) {
            return Ok(Cells::Empty);
        }
        let mut values = [0.0f64; N];
        for (&column, value) in columns.iter().zip(values.iter_mut()) {
            match self.cell_f64(column) {
                Err(()) => return Err(self.not_numeric(line, column)),
                Ok(Some(v)) if v.is_finite() => *value = v,
                Ok(_) => return Ok(Cells::Missing(column)),
            }
        }
        Ok(Cells::Values(values))
    }

    /// Three motion values scaled to SI, each within its plausible range.
    fn checked(
        &self,
        line: u64,
        columns: &[usize; 3],
        values: [f64; 3],
        scale: f64,
        motion: Motion,
    ) -> Result<Vector3<f64>, LogError> {
        let (quantity, unit, limit, fix) = motion.limits();
        let mut out = Vector3::zeros();
        for (k, (&column, value)) in columns.iter().zip(values).enumerate() {
            let si = value * scale;
            if si.abs() > limit {
                return Err(LogError::AbsurdMotion {
                    place: self.place(line, column),
                    quantity,
                    value: si,
                    unit,
                    limit,
                    fix,
                });
            }
            out[k] = si;
        }
        Ok(out)
    }

    /// The time of an integer nanosecond stamp (`pair`: from a `sec,nanosec`
    /// pair), checked to increase.
    fn nanosecond_time(&mut self, line: u64, column: usize, ns: i64, pair: bool) -> Result<f64, LogError> {
        // As a bag's stamps are converted: a converted bag gives the same times.
        let secs = crate::bag::msgs::nanos_to_secs(ns);
        if let PreviousTime::Nanoseconds(prev, prev_secs) = self.previous_time
            && (ns <= prev || secs <= prev_secs)
        {
            // Distinct stamps closer than the resolution of f64 seconds at
            // this epoch (about 240 ns in 2024) count as repeated.
            let text = |ns: i64| {
                if pair {
                    format!("{}.{:09} s", ns.div_euclid(1_000_000_000), ns.rem_euclid(1_000_000_000))
                } else {
                    format!("{ns} ns")
                }
            };
            return Err(self.time_error(line, column, text(ns), text(prev), ns >= prev));
        }
        self.previous_time = PreviousTime::Nanoseconds(ns, secs);
        self.previous_line = line;
        Ok(secs)
    }

    /// Without `--time-unit`: refuses a `t` column whose median interval over
    /// the first rows is longer than any sensor's, naming the unit it looks
    /// like.
    fn check_intervals(&mut self) -> Option<LogError> {
        let times = self.interval_check.take()?;
        if times.len() < MIN_INTERVALS_CHECKED + 1 {
            return None;
        }
        let mut steps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_by(f64::total_cmp);
        let step = steps[steps.len() / 2];
        if step <= MAX_PLAUSIBLE_INTERVAL_SECS {
            return None;
        }
        let column = match self.layout.time {
            TimeSource::Seconds(i) => i,
            _ => return None,
        };
        let log_distance = |rate: f64| (rate.log10() - 3.0).abs();
        let suggestion = TimeUnit::ALL[1..]
            .iter()
            .map(|u| (*u, 1.0 / (step * u.to_seconds())))
            .filter(|(_, rate)| (PLAUSIBLE_RATES_HZ.0..=PLAUSIBLE_RATES_HZ.1).contains(rate))
            .min_by(|a, b| log_distance(a.1).total_cmp(&log_distance(b.1)));
        let looks_like = match suggestion {
            Some((unit, rate)) => format!(
                "it looks like {} ({} Hz): pass --time-unit {unit}",
                unit.name(),
                round_rate(rate)
            ),
            None => "give its unit with --time-unit s|ms|us|ns".to_owned(),
        };
        Some(LogError::ImplausibleInterval {
            place: Place::line(self.path.clone(), self.record.line).with_column(column + 1, self.layout.name(column)),
            step: step_text(step).into(),
            rate_hz: round_rate(1.0 / step).into(),
            looks_like: looks_like.into(),
        })
    }

    /// A warning when the first accelerometer readings' median magnitude
    /// does not fit their unit (a log in g read as m/s², or the reverse).
    fn check_accel_unit(&mut self) {
        let Some(mut magnitudes) = self.accel_check.take() else {
            return;
        };
        if magnitudes.len() < MIN_ACCEL_READINGS_CHECKED {
            return;
        }
        magnitudes.sort_by(f64::total_cmp);
        let median = magnitudes[magnitudes.len() / 2];
        let place = format!("{}:{}", self.path, self.first_accel_line);
        let suspect = match self.accel_unit {
            super::AccelUnit::MetrePerSecondSquared => median < MIN_PLAUSIBLE_SPECIFIC_FORCE_M_PER_S2,
            super::AccelUnit::StandardGravity => median > MAX_PLAUSIBLE_SPECIFIC_FORCE_M_PER_S2,
        };
        if suspect {
            self.warnings.push(CsvWarning::AccelUnitSuspect {
                place,
                read_as: self.accel_unit,
                median_m_per_s2: median,
                readings: magnitudes.len(),
            });
        }
    }

    fn not_integer(&self, line: u64, column: usize, what: &str) -> LogError {
        let text = String::from_utf8_lossy(self.record.field(column));
        LogError::Invalid {
            place: self.place(line, column),
            problem: format!("{:?} is not a whole number", printable(text.trim(), 40)),
            fix: format!("write the {what} as an integer, as ROS 2 stamps are"),
        }
    }

    fn skip(&mut self, line: u64, column: usize) -> Option<Sample> {
        self.stats.skipped += 1;
        if self.first_skipped.is_none() {
            self.first_skipped = Some((line, format!("column {} ({})", column + 1, self.layout.name(column))));
        }
        None
    }

    fn not_numeric(&self, line: u64, column: usize) -> LogError {
        let text = String::from_utf8_lossy(self.record.field(column));
        LogError::NotNumeric {
            place: self.place(line, column),
            text: printable(text.trim(), 40),
        }
    }

    fn time_error(&self, line: u64, column: usize, time: String, previous: String, repeats: bool) -> LogError {
        LogError::TimeNotIncreasing {
            place: self.place(line, column),
            time,
            previous,
            previous_line: self.previous_line,
            how: if repeats { "repeats" } else { "is before" },
        }
    }
}

impl<R: Read> Iterator for CsvLogReader<R> {
    type Item = Result<Sample, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        loop {
            self.plain = false;
            let more = if std::mem::take(&mut self.pending) {
                true
            } else if self.plain_allowed && self.reader.read_plain(&mut self.plain_values, &mut self.record) {
                self.plain = true;
                true
            } else {
                match self.reader.read(&mut self.record) {
                    Ok(more) => more,
                    Err(e) => {
                        self.done = true;
                        return Some(Err(record_error(&self.path, e)));
                    }
                }
            };
            self.stats.bytes = self.reader.bytes();
            if !more {
                self.done = true;
                return self.finish().map(Err);
            }
            if !self.plain && self.record.is_comment_or_blank() {
                continue;
            }
            self.stats.rows += 1;
            let line = self.record.line;
            match self.parse_row(line) {
                Ok(Some(sample)) => {
                    self.stats.samples += 1;
                    return Some(Ok(sample));
                }
                Ok(None) => continue,
                Err(e @ (LogError::ShortRow { .. } | LogError::NotNumeric { .. })) if !self.record.terminated => {
                    // The last line, without its line break: a log cut short.
                    self.stats.rows -= 1;
                    self.warnings.push(CsvWarning::IncompleteLastLine {
                        place: format!("{}:{line}", self.path),
                        what: match e {
                            LogError::ShortRow { got, expected, .. } => format!("{got} of {expected} fields"),
                            _ => "a broken number".to_owned(),
                        },
                    });
                }
                Err(e) => {
                    self.done = true;
                    return Some(Err(e));
                }
            }
        }
    }
}

/// The cells of a group of columns in one row.
enum Cells<const N: usize> {
    /// Every cell empty: no reading at this row.
    Empty,
    /// Every cell a finite number.
    Values([f64; N]),
    /// This column's cell is empty, NaN or infinite (and not all are empty).
    Missing(usize),
}

/// The kinds of motion column, with their units and limits.
#[derive(Debug, Clone, Copy)]
enum Motion {
    Accel,
    Gyro,
    Position,
}

impl Motion {
    /// Quantity, SI unit, limit and what to check when it is exceeded.
    fn limits(self) -> (&'static str, &'static str, f64, &'static str) {
        match self {
            Self::Accel => (
                "acceleration",
                "m/s2",
                MAX_SPECIFIC_FORCE_M_PER_S2,
                "check --accel-unit (m/s2 or g) and that the column holds the accelerometer's specific force",
            ),
            Self::Gyro => (
                "angular velocity",
                "rad/s",
                MAX_ANGULAR_VELOCITY_RAD_PER_S,
                "check --gyro-unit (rad/s or deg/s) and that the column holds the gyro's angular velocity",
            ),
            Self::Position => ("position", "m", MAX_POSITION_M, "give the sensor position in metres"),
        }
    }
}

fn header_names(record: &Record, path: &str, line: u64) -> Result<Vec<String>, LogError> {
    record
        .fields()
        .enumerate()
        .map(|(i, field)| {
            std::str::from_utf8(field)
                .map(str::to_owned)
                .map_err(|_| LogError::NotUtf8 {
                    place: Place::line(path.to_owned(), line).with_column(i + 1, "header"),
                })
        })
        .collect()
}

fn record_error(path: &str, error: RecordError) -> LogError {
    match error {
        RecordError::Io(e) if e.kind() == std::io::ErrorKind::InvalidData => LogError::NotUtf8 {
            place: Place::file(path),
        },
        RecordError::Io(e) => LogError::Read {
            place: Place::file(path),
            reason: e.to_string(),
        },
        RecordError::TooLong(line) => LogError::Invalid {
            place: Place::line(path, line),
            problem: format!(
                "a line longer than {} MiB (binary data, or no line breaks?)",
                MAX_RECORD_BYTES >> 20
            ),
            fix: "give a CSV wrench log with one sample per line".into(),
        },
        RecordError::UnclosedQuote(line) => LogError::Invalid {
            place: Place::line(path, line),
            problem: "a quote (\") opened here is never closed".into(),
            fix: "close the quoted field or remove the stray quote".into(),
        },
    }
}

/// Whether a headerless first line is `ros2 topic echo --csv` of a
/// `WrenchStamped`: `sec,nanosec,frame_id,fx,fy,fz,tx,ty,tz`.
fn is_ros2_echo_row(fields: &[String]) -> bool {
    let unsigned = |f: &str| !f.is_empty() && f.bytes().all(|b| b.is_ascii_digit());
    fields.len() == ROS2_ECHO_COLUMNS.len()
        && unsigned(fields[0].trim())
        && unsigned(fields[1].trim())
        && fields[1].trim().len() <= 9
        && fields[3..].iter().all(|f| f.trim().parse::<f64>().is_ok())
}

/// Whether a first line is data rather than a header: every field a number,
/// or numbers in most of at least two fields.
fn looks_like_data(fields: &[String]) -> bool {
    let filled: Vec<&str> = fields.iter().map(|f| f.trim()).filter(|f| !f.is_empty()).collect();
    let numbers = filled.iter().filter(|f| f.parse::<f64>().is_ok()).count();
    !filled.is_empty() && (numbers == filled.len() || (numbers >= 2 && numbers * 2 > filled.len()))
}

/// Where the times come from, for messages.
fn time_text(layout: &ColumnLayout, rate_hz: Option<f64>) -> String {
    match layout.time {
        TimeSource::Seconds(i) => format!("column {}", layout.name(i)),
        TimeSource::Nanoseconds(i) => {
            let name = layout.name(i);
            let what = match name.to_ascii_lowercase().as_str() {
                "%time" => ", the receive time",
                "field.header.stamp" => ", the messages' stamps",
                _ => "",
            };
            format!("column {name} (integer ns{what})")
        }
        TimeSource::SecNanosec(s, n) => format!("columns {},{} (ROS 2 stamp)", layout.name(s), layout.name(n)),
        TimeSource::Rate => match rate_hz {
            Some(hz) => format!("the row number at --rate {hz} Hz"),
            None => "the row number".to_owned(),
        },
    }
}

fn layout_is_seconds_name(layout: &ColumnLayout, index: usize) -> bool {
    let name = layout
        .name(index)
        .trim_start_matches('\u{feff}')
        .trim()
        .to_ascii_lowercase();
    super::columns::TIME_SECONDS_ALIASES.contains(&name.as_str())
}

/// A rate for messages: whole Hz above 10, else three significant digits.
fn round_rate(rate: f64) -> String {
    if rate >= 10.0 {
        format!("{rate:.0}")
    } else {
        format!("{rate:.3}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_owned()
    }
}

/// A sample interval as written in the column.
fn step_text(step: f64) -> String {
    let s = format!("{step:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_owned()
}

/// A delimiter for descriptions (`,`, `;`, `tab`).
pub fn describe_delimiter(delimiter: u8) -> String {
    delimiter_name(delimiter)
}

fn trim_ascii(bytes: &[u8]) -> &[u8] {
    bytes.trim_ascii()
}

/// A decimal field: `Ok(None)` when empty (a missing value), `Err` when it is
/// not a number. NaN and infinities parse (and are skipped by the caller).
fn field_f64(bytes: &[u8]) -> Result<Option<f64>, ()> {
    let bytes = trim_ascii(bytes);
    if bytes.is_empty() {
        return Ok(None);
    }
    super::decimal::parse_f64(bytes).map(Some).ok_or(())
}

/// An integer field (the halves of a ROS 2 stamp): `Ok(None)` when empty.
fn field_integer(bytes: &[u8]) -> Result<Option<i64>, ()> {
    let bytes = trim_ascii(bytes);
    if bytes.is_empty() {
        return Ok(None);
    }
    let text = std::str::from_utf8(bytes).map_err(|_| ())?;
    text.parse::<i64>().map(Some).map_err(|_| ())
}

/// An integer nanosecond field (`%time`); a decimal one is accepted and
/// rounded. `Ok(None)` when empty or NaN.
fn field_nanos(bytes: &[u8]) -> Result<Option<i64>, ()> {
    let bytes = trim_ascii(bytes);
    if bytes.is_empty() {
        return Ok(None);
    }
    let text = std::str::from_utf8(bytes).map_err(|_| ())?;
    if let Ok(ns) = text.parse::<i64>() {
        return Ok(Some(ns));
    }
    let x = text.parse::<f64>().map_err(|_| ())?;
    if x.is_finite() && x.abs() < 9.0e18 {
        Ok(Some(x.round() as i64))
    } else {
        Ok(None)
    }
}

#[cfg(test)]
mod plain_row_tests;
