//! The error type of ftloc's input readers: every fault names the place
//! (file, line, column) and says how to fix it, on one line.
//!
//! Display format: `PLACE: PROBLEM; FIX`, where `PLACE` is
//! `file:line, column N (name)` with the parts that are known.

use std::fmt;

use thiserror::Error;

/// Where in an input a fault was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Place {
    /// The input's name (its path, or a label such as `<stdin>`).
    pub path: String,
    /// 1-based line number, when the fault is on one line.
    pub line: Option<u64>,
    /// The column at fault, when there is one (boxed: keeps errors small).
    pub column: Option<Box<ColumnRef>>,
}

/// A CSV column: its 1-based position and its header name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ColumnRef {
    /// 1-based position in the row.
    pub index: usize,
    /// Its name in the header line.
    pub name: String,
}

impl Place {
    /// The whole input `path`, no line.
    pub fn file(path: impl Into<String>) -> Self {
        Self {
            path: path.into(),
            line: None,
            column: None,
        }
    }

    /// Line `line` of `path`.
    pub fn line(path: impl Into<String>, line: u64) -> Self {
        Self {
            path: path.into(),
            line: Some(line),
            column: None,
        }
    }

    /// This place narrowed to column `index` (1-based) named `name`.
    pub fn with_column(mut self, index: usize, name: impl Into<String>) -> Self {
        self.column = Some(Box::new(ColumnRef {
            index,
            name: name.into(),
        }));
        self
    }
}

impl fmt::Display for Place {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.path)?;
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
        }
        if let Some(column) = &self.column {
            write!(f, ", column {} ({})", column.index, column.name)?;
        }
        Ok(())
    }
}

/// Why a wrench log (or another input file) cannot be read.
///
/// Each message is one line: the place, what is wrong, and what to do.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LogError {
    /// The file cannot be opened (missing, a directory, no permission).
    #[error("{place}: cannot open: {reason}; check the path and that the file is readable")]
    Open {
        /// The file.
        place: Place,
        /// The operating system's reason.
        reason: String,
        /// The operating system's error kind (`NotFound`, `PermissionDenied`,
        /// `IsADirectory`, ...), for callers that map it to their own errors.
        kind: std::io::ErrorKind,
    },
    /// Reading failed in the middle of the file.
    #[error("{place}: read failed: {reason}; check that the file is complete and readable")]
    Read {
        /// Where reading stopped.
        place: Place,
        /// The operating system's reason.
        reason: String,
    },
    /// The input is not UTF-8 text.
    #[error(
        "{place}: not UTF-8 text (binary data?); give a UTF-8 CSV wrench log with a header line such as `t,fx,fy,fz,tx,ty,tz`"
    )]
    NotUtf8 {
        /// Where the first invalid byte is.
        place: Place,
    },
    /// No header line: the file is empty, or has only comments and blank lines.
    #[error(
        "{place}: the file is empty (no header line); a wrench log starts with a header such as `t,fx,fy,fz,tx,ty,tz` followed by one row per sample"
    )]
    Empty {
        /// The file.
        place: Place,
    },
    /// A header but no data rows.
    #[error("{place}: the log has a header but no data rows; add one row per sample below the header")]
    NoData {
        /// The header line.
        place: Place,
    },
    /// The header lacks columns that are needed.
    #[error(
        "{place}: no column for {missing}; found columns [{found}]; accepted names (any case, any order): {accepted}"
    )]
    MissingColumns {
        /// The header line.
        place: Place,
        /// The quantities without a column (e.g. `fz, time`).
        missing: String,
        /// The header's column names.
        found: String,
        /// The names that would have been accepted.
        accepted: Box<str>,
    },
    /// The first line looks like data: the header is missing.
    #[error(
        "{place}: the first line is numbers, not a header; add a header line such as `t,fx,fy,fz,tx,ty,tz` above the data, or name the columns of the headerless file with --columns (e.g. --columns t,fx,fy,fz,tx,ty,tz)"
    )]
    HeaderIsData {
        /// The first line.
        place: Place,
    },
    /// Some but not all quaternion columns are present.
    #[error(
        "{place}: orientation columns incomplete: found {found}, missing {missing}; give all of qw,qx,qy,qz or none"
    )]
    PartialOrientation {
        /// The header line.
        place: Place,
        /// The quaternion columns found.
        found: String,
        /// The ones missing.
        missing: String,
    },
    /// Some but not all columns of a three-axis group (position,
    /// accelerometer, gyro) are present.
    #[error("{place}: {group} columns incomplete: found {found}, missing {missing}; give all three ({names}) or none")]
    PartialGroup {
        /// The header line.
        place: Place,
        /// `"position"`, `"accelerometer"` or `"gyro"`.
        group: &'static str,
        /// The group's columns found, as named in the header.
        found: Box<str>,
        /// The ones missing, spelt like the ones found.
        missing: Box<str>,
        /// The group's short names (`ax,ay,az`).
        names: &'static str,
    },
    /// Position columns without the orientation columns that make them a pose.
    #[error(
        "{place}: position columns {found} but no orientation columns (qw,qx,qy,qz): the sensor's pose needs both; add qw,qx,qy,qz (the unit quaternion of world_from_sensor) or remove the position columns"
    )]
    PositionWithoutOrientation {
        /// The header line.
        place: Place,
        /// The position columns, as named in the header.
        found: String,
    },
    /// A motion value (acceleration, angular velocity, position) beyond
    /// any plausible one: a unit mistake.
    #[error("{place}: {quantity} {value:e} {unit} is beyond any plausible value (limit {limit:e} {unit}); {fix}")]
    AbsurdMotion {
        /// The field.
        place: Place,
        /// `"acceleration"`, `"angular velocity"` or `"position"`.
        quantity: &'static str,
        /// The value after unit conversion.
        value: f64,
        /// The SI unit.
        unit: &'static str,
        /// The limit.
        limit: f64,
        /// What to check.
        fix: &'static str,
    },
    /// A field that must be a number is not one.
    #[error(
        "{place}: {text:?} is not a number; write a decimal number such as -1.25 (an empty field or NaN marks a missing value)"
    )]
    NotNumeric {
        /// The field.
        place: Place,
        /// The field's text (shortened).
        text: String,
    },
    /// A row with fewer fields than the columns that are read.
    #[error("{place}: row has {got} fields, the header has {expected}; complete the row or delete it")]
    ShortRow {
        /// The row.
        place: Place,
        /// Fields in the row.
        got: usize,
        /// Fields the header names.
        expected: usize,
    },
    /// Time does not increase from one row to the next.
    #[error(
        "{place}: time {time} {how} the previous row's ({previous}, line {previous_line}); sort the rows by time and remove duplicated rows"
    )]
    TimeNotIncreasing {
        /// The row.
        place: Place,
        /// This row's time, as written.
        time: String,
        /// The previous row's time, as written.
        previous: String,
        /// The previous row's line.
        previous_line: u64,
        /// `"repeats"` or `"is before"`.
        how: &'static str,
    },
    /// A value far beyond any force/torque sensor's range: a unit mistake.
    #[error(
        "{place}: {quantity} {value:e} {unit} is beyond any force/torque sensor (limit {limit:e} {unit}); check --force-unit/--torque-unit and that the column holds {quantity} in the stated unit"
    )]
    AbsurdMagnitude {
        /// The field.
        place: Place,
        /// `"force"` or `"torque"`.
        quantity: &'static str,
        /// The value after unit conversion.
        value: f64,
        /// The SI unit.
        unit: &'static str,
        /// The limit.
        limit: f64,
    },
    /// A quaternion that is zero or far from unit length.
    #[error(
        "{place}: orientation quaternion (qw,qx,qy,qz) has norm {norm:.6}, not 1; write the unit quaternion of world_from_sensor (|q| within {tolerance} of 1)"
    )]
    BadQuaternion {
        /// The row.
        place: Place,
        /// Its norm.
        norm: f64,
        /// Accepted deviation of the norm from 1.
        tolerance: f64,
    },
    /// A time column whose sample interval no force/torque sensor has: most
    /// likely a column in ms, us or ns read as seconds.
    #[error(
        "{place}: the time advances by {step} per row (median of the first rows): read as seconds that is {rate_hz} Hz, slower than any force/torque sensor logs; {looks_like} (or --time-unit s if the log really is in seconds)"
    )]
    ImplausibleInterval {
        /// The time column, at the row where the check was made.
        place: Place,
        /// The median interval, as written in the column.
        step: Box<str>,
        /// The rate it gives in seconds.
        rate_hz: Box<str>,
        /// The unit it looks like and the flag to pass.
        looks_like: Box<str>,
    },
    /// Too many rows had to be skipped for the rest to be trusted.
    #[error(
        "{place}: {skipped} of {rows} rows have missing, NaN or infinite values (first at line {first_line}, {first_column}); at most {max_percent}% may be skipped: repair the log or drop those rows"
    )]
    TooManyBadRows {
        /// The file.
        place: Place,
        /// Rows skipped.
        skipped: u64,
        /// Data rows in total.
        rows: u64,
        /// First skipped row's line.
        first_line: u64,
        /// First skipped row's bad column.
        first_column: String,
        /// The limit, in percent.
        max_percent: f64,
    },
    /// An option of the reader is invalid.
    #[error("{place}: {problem}; {fix}")]
    BadOption {
        /// The input it applies to.
        place: Place,
        /// What is wrong.
        problem: String,
        /// What to do.
        fix: String,
    },
    /// Any other fault with a place, a problem and a fix (for readers of
    /// other formats).
    #[error("{place}: {problem}; {fix}")]
    Invalid {
        /// Where.
        place: Place,
        /// What is wrong.
        problem: String,
        /// What to do.
        fix: String,
    },
}

impl LogError {
    /// The place of the fault.
    pub fn place(&self) -> &Place {
        match self {
            Self::Open { place, .. }
            | Self::Read { place, .. }
            | Self::NotUtf8 { place }
            | Self::Empty { place }
            | Self::NoData { place }
            | Self::MissingColumns { place, .. }
            | Self::HeaderIsData { place }
            | Self::PartialOrientation { place, .. }
            | Self::PartialGroup { place, .. }
            | Self::PositionWithoutOrientation { place, .. }
            | Self::AbsurdMotion { place, .. }
            | Self::NotNumeric { place, .. }
            | Self::ShortRow { place, .. }
            | Self::TimeNotIncreasing { place, .. }
            | Self::AbsurdMagnitude { place, .. }
            | Self::BadQuaternion { place, .. }
            | Self::TooManyBadRows { place, .. }
            | Self::ImplausibleInterval { place, .. }
            | Self::BadOption { place, .. }
            | Self::Invalid { place, .. } => place,
        }
    }
}
