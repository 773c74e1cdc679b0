//! What the CSV reader warns about: [`CsvWarning`], one variant per case,
//! its facts as fields and its text as [`std::fmt::Display`]. The texts
//! name the file (and line) but no command-line flag: the CLI adds its
//! flags' advice when it prints them.

use std::fmt;

use super::{AccelUnit, TimeUnit};

/// A warning of [`super::CsvLogReader`] (or of its header): the log is
/// read, but something in it is doubtful or was left out.
#[derive(Debug, Clone, PartialEq)]
pub enum CsvWarning {
    /// Several columns name one quantity; the first accepted name wins.
    DuplicateColumns {
        /// `file:line` of the header.
        place: String,
        /// The quantity (`force x`, `time`, ...).
        quantity: String,
        /// The columns, `N (name)`, the one used first.
        columns: Vec<String>,
    },
    /// Several time sources; the first in the order of preference wins.
    SeveralTimeSources {
        /// `file:line` of the header.
        place: String,
        /// The sources' column names, the one used first.
        sources: Vec<String>,
    },
    /// One IMU group (accelerometer or gyro) without the other: ignored.
    HalfImu {
        /// `file:line` of the header.
        place: String,
        /// The group found.
        found: ImuGroup,
        /// Its columns' names, joined by `,`.
        columns: String,
    },
    /// A time unit was given but the time source's unit is fixed (or the
    /// times come from the row number).
    TimeUnitIgnored {
        /// `file:line` of the header.
        place: String,
        /// The unit given.
        unit: TimeUnit,
        /// Where the times come from, for people.
        times_from: String,
        /// When the times come from the row number: the sample rate (Hz).
        rate_hz: Option<f64>,
    },
    /// A sample rate was given but a column gives the times.
    RateIgnored {
        /// `file:line` of the header.
        place: String,
        /// The time column(s), for people.
        times_from: String,
    },
    /// A compressed stream that breaks off (or is corrupt) part way: the
    /// rows before are used.
    CutShort {
        /// The file.
        file: String,
        /// What went wrong.
        reason: String,
        /// The last line read.
        line: u64,
        /// The rows read before.
        rows: u64,
    },
    /// Rows with a missing, NaN or infinite value, skipped and counted.
    SkippedRows {
        /// The file.
        file: String,
        /// Rows skipped.
        skipped: u64,
        /// Data rows in all.
        rows: u64,
        /// The first skipped row's line.
        first_line: u64,
        /// The first skipped row's column, `column N (name)`.
        first_column: String,
    },
    /// A ROS 1 header stamp of 0: the times come from the receive time.
    Unstamped {
        /// `file:line` of the first row.
        place: String,
        /// The stamp column's name.
        stamp: String,
        /// The receive-time column's name.
        receive_time: String,
    },
    /// The accelerometer's readings do not fit the unit they are read in.
    AccelUnitSuspect {
        /// `file:line` of the first accelerometer reading.
        place: String,
        /// The unit they were read in.
        read_as: AccelUnit,
        /// The median magnitude of the first readings (m/s²).
        median_m_per_s2: f64,
        /// How many readings the median is of.
        readings: usize,
    },
    /// The last line, without its line break, is incomplete: ignored.
    IncompleteLastLine {
        /// `file:line`.
        place: String,
        /// What is wrong with it (`3 of 7 fields`, `a broken number`).
        what: String,
    },
}

/// One of the two groups of an IMU reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImuGroup {
    /// `ax,ay,az`.
    Accelerometer,
    /// `wx,wy,wz`.
    Gyro,
}

impl CsvWarning {
    /// A stable snake_case name of the case, for machine-readable output.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::DuplicateColumns { .. } => "duplicate_columns",
            Self::SeveralTimeSources { .. } => "several_time_sources",
            Self::HalfImu { .. } => "half_imu",
            Self::TimeUnitIgnored { .. } => "time_unit_ignored",
            Self::RateIgnored { .. } => "rate_ignored",
            Self::CutShort { .. } => "input_cut_short",
            Self::SkippedRows { .. } => "skipped_rows",
            Self::Unstamped { .. } => "unstamped_messages",
            Self::AccelUnitSuspect { .. } => "accel_unit_suspect",
            Self::IncompleteLastLine { .. } => "incomplete_last_line",
        }
    }
}

impl fmt::Display for CsvWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::DuplicateColumns {
                place,
                quantity,
                columns,
            } => write!(
                f,
                "{place}: columns {} all name {quantity}; using column {}",
                columns.join(", "),
                columns.first().map_or("?", String::as_str)
            ),
            Self::SeveralTimeSources { place, sources } => write!(
                f,
                "{place}: columns {} all give the time; using {}",
                sources.join(" and "),
                sources.first().map_or("?", String::as_str)
            ),
            Self::HalfImu { place, found, columns } => match found {
                ImuGroup::Accelerometer => write!(
                    f,
                    "{place}: accelerometer columns {columns} but no gyro columns (wx,wy,wz): an IMU reading needs \
                     both, so they are ignored; add the gyro's wx,wy,wz (rad/s, or deg/s with the gyro unit set) \
                     to use them"
                ),
                ImuGroup::Gyro => write!(
                    f,
                    "{place}: gyro columns {columns} but no accelerometer columns (ax,ay,az): an IMU reading needs \
                     both, so they are ignored; add the accelerometer's ax,ay,az (m/s2, or g with the \
                     accelerometer unit set) to use them"
                ),
            },
            Self::TimeUnitIgnored {
                place,
                unit,
                times_from,
                ..
            } => write!(
                f,
                "{place}: the time unit {unit} is ignored: the times come from {times_from}"
            ),
            Self::RateIgnored { place, times_from } => {
                write!(
                    f,
                    "{place}: the sample rate is ignored because {times_from} gives the times"
                )
            }
            Self::CutShort {
                file,
                reason,
                line,
                rows,
            } => write!(f, "{file}: {reason} after line {line}: the {rows} rows before are used"),
            Self::SkippedRows {
                file,
                skipped,
                rows,
                first_line,
                first_column,
            } => write!(
                f,
                "{file}: skipped {skipped} of {rows} rows with missing, NaN or infinite values (first at line \
                 {first_line}, {first_column})"
            ),
            Self::Unstamped {
                place,
                stamp,
                receive_time,
            } => write!(
                f,
                "{place}: {stamp} is 0 (the messages are not stamped): the times come from {receive_time} (the \
                 receive time) instead"
            ),
            Self::AccelUnitSuspect {
                place,
                read_as,
                median_m_per_s2,
                readings,
            } => {
                let g = super::STANDARD_GRAVITY_M_PER_S2;
                match read_as {
                    AccelUnit::MetrePerSecondSquared => write!(
                        f,
                        "{place}: the accelerometer reads {median_m_per_s2:.3} m/s2 (median magnitude of the first \
                         {readings} readings), where one at rest reads {g} m/s2: the log may be in g"
                    ),
                    AccelUnit::StandardGravity => write!(
                        f,
                        "{place}: read in g the accelerometer gives {:.3} g (median magnitude of the first \
                         {readings} readings), where one at rest reads 1 g: the log may be in m/s2",
                        median_m_per_s2 / g
                    ),
                }
            }
            Self::IncompleteLastLine { place, what } => write!(
                f,
                "{place}: the last line is incomplete (no line break, and {what}): ignored, the log was probably \
                 cut short"
            ),
        }
    }
}
