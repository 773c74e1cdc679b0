//! Opening a wrench log for `ftloc locate` and `ftloc calibrate`: a CSV file
//! (plain, `.gz` or `.zst`; `-` for standard input), or a ROS 2 bag (folder,
//! `.mcap`, `.db3`); the flags that say how ([`args`]), the reader ahead on
//! a thread of its own ([`staged`]) and the Python module's arrays
//! ([`arrays`]).

use std::io::Read;
use std::path::{Path, PathBuf};

use crate::exit::FileError;
use crate::warning::Warning;
use ftloc_core::Sample;
use ftloc_io::csv_log::{CsvLogReader, HeaderSource, describe_delimiter};

pub mod args;
pub mod arrays;
pub mod staged;

pub use args::{BagArgs, InputArgs, parse_positive};
use arrays::{ARRAYS_NAME, ArrayInput};
use staged::{Staged, batch_of_one};

/// The reader of a CSV log.
type CsvReader = CsvLogReader<Box<dyn Read + Send>>;

/// The name standard input goes by in messages.
pub const STDIN_NAME: &str = "<stdin>";

/// An open log, read sample by sample.
pub enum Input<'a> {
    /// A CSV wrench log (a file or standard input).
    Csv(Box<CsvInput>),
    /// A ROS 2 bag.
    Bag(BagInput),
    /// Columns already in memory (the Python module's arrays).
    Arrays(Box<ArrayInput<'a>>),
}

/// A ROS 2 bag being read (see [`open`]).
pub struct BagInput {
    path: PathBuf,
    samples: Staged<ftloc_io::bag::BagSamples, ftloc_io::bag::BagError>,
    /// Whether the samples carry the orientation.
    orientation: bool,
    /// The motion inputs read.
    motion: ftloc_io::motion::MotionInputs,
    use_record_time: bool,
}

/// Whether `path` is to be read as a ROS 2 bag: the io crate's test
/// ([`ftloc_io::bag::is_bag_path`]: a folder with `metadata.yaml`, a `.mcap`
/// or a `.db3` file).
pub fn is_bag(path: &Path) -> bool {
    ftloc_io::bag::is_bag_path(path)
}

/// Whether `path` is `-`: standard input.
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Opens `path`: standard input for `-` (a CSV log), a ROS 2 bag when
/// [`is_bag`], else a CSV wrench log (plain, gzip or zstd). A folder that
/// is not a bag (no `metadata.yaml`) is refused with the bag reader's own
/// message.
pub fn open(path: &Path, args: &InputArgs) -> anyhow::Result<Input<'static>> {
    let csv = args.csv_options()?;
    if !is_stdin(path) {
        if is_bag(path) {
            return open_bag(path, args).map(Input::Bag);
        }
        if path.is_dir() {
            return Err(bag_error(ftloc_io::bag::BagError::folder_without_metadata(path)));
        }
    }
    refuse_flags(
        &args.bag.given(),
        &display_name(path),
        "to ROS 2 bags (a folder, .mcap or .db3), not to a CSV log; ",
    )?;
    let reader = if is_stdin(path) {
        let stdin: Box<dyn Read + Send> = Box::new(std::io::stdin());
        CsvLogReader::from_reader(STDIN_NAME, stdin, &csv)?
    } else {
        let name = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|e| FileError {
            kind: e.kind(),
            message: format!("{name}: cannot open: {e}; check the path and that the file is readable"),
        })?;
        let file: Box<dyn Read + Send> = Box::new(file);
        CsvLogReader::from_reader(name, file, &csv)?
    };
    Ok(Input::Csv(Box::new(CsvInput::new(reader))))
}

/// Refuses `flags` (given, but for the other kind of input) with one line:
/// `NAME: --a, --b apply TO_WHAT drop them` (`to_what` ends in its separator).
fn refuse_flags(flags: &[&str], name: &str, to_what: &str) -> anyhow::Result<()> {
    if flags.is_empty() {
        return Ok(());
    }
    let one = flags.len() == 1;
    anyhow::bail!(
        "{name}: {} {} {to_what}drop {}",
        flags.join(", "),
        if one { "applies" } else { "apply" },
        if one { "it" } else { "them" }
    )
}

/// A bag reader's error as the CLI's: one line, and a [`FileError`] of the
/// same kind when it is about a file (for callers that tell a missing file
/// from bad data).
fn bag_error(e: ftloc_io::bag::BagError) -> anyhow::Error {
    match &e {
        ftloc_io::bag::BagError::Io { error, .. } => anyhow::Error::new(FileError {
            kind: error.kind(),
            message: one_line(&e),
        }),
        _ => anyhow::anyhow!(one_line(&e)),
    }
}

/// A CSV log being read ([`Staged`]).
pub struct CsvInput {
    /// The input's name for messages.
    path: String,
    /// Whether the log has orientation columns.
    orientation: bool,
    /// The motion inputs of its columns.
    motion: ftloc_io::motion::MotionInputs,
    reader: Staged<CsvReader, ftloc_io::error::LogError>,
}

impl CsvInput {
    fn new(reader: CsvReader) -> Self {
        Self {
            path: reader.path().to_owned(),
            orientation: reader.has_orientation(),
            motion: reader.motion(),
            reader: Staged::new(reader, CsvLogReader::line),
        }
    }
}

/// A path for messages: `<stdin>` for `-`.
pub fn display_name(path: &Path) -> String {
    if is_stdin(path) {
        STDIN_NAME.to_owned()
    } else {
        path.display().to_string()
    }
}

fn open_bag(path: &Path, args: &InputArgs) -> anyhow::Result<BagInput> {
    refuse_flags(
        &args.csv_only_flags(),
        &path.display().to_string(),
        "to CSV logs; a bag has its own stamps and message layout: ",
    )?;
    let samples = ftloc_io::bag::open(path, &args.bag.options()).map_err(bag_error)?;
    Ok(BagInput {
        path: path.to_path_buf(),
        orientation: samples.has_orientation(),
        motion: samples.motion(),
        samples: Staged::new(samples, |_| 0),
        use_record_time: args.bag.use_record_time,
    })
}

/// An error and its sources on one line, each cause once (a cause whose text
/// the message already contains is not repeated).
fn one_line(error: &dyn std::error::Error) -> String {
    let mut line = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let text = cause.to_string();
        if !line.contains(&text) {
            line.push_str(": ");
            line.push_str(&text);
        }
        source = cause.source();
    }
    line.replace('\n', " ")
}

impl Input<'_> {
    /// The input's name for messages.
    pub fn name(&self) -> String {
        match self {
            Self::Csv(c) => c.path.clone(),
            Self::Bag(b) => b.path.display().to_string(),
            Self::Arrays(_) => ARRAYS_NAME.to_owned(),
        }
    }

    /// Whether the samples carry the sensor orientation.
    pub fn has_orientation(&self) -> bool {
        match self {
            Self::Csv(c) => c.orientation,
            Self::Bag(b) => b.orientation,
            Self::Arrays(a) => a.has_orientation(),
        }
    }

    /// The motion inputs the samples carry (IMU, pose).
    pub fn motion(&self) -> ftloc_io::motion::MotionInputs {
        match self {
            Self::Csv(c) => c.motion,
            Self::Bag(b) => b.motion,
            Self::Arrays(a) => a.motion(),
        }
    }

    /// Why there is no orientation (for messages).
    pub fn orientation_missing(&self) -> &'static str {
        match self {
            Self::Csv(_) => "the log has no qw,qx,qy,qz columns",
            Self::Bag(_) => "no orientation topic was given (nor a pose topic or /tf frames)",
            Self::Arrays(_) => "no orientation was given",
        }
    }

    /// How to give the orientation (for messages).
    pub fn orientation_fix(&self) -> &'static str {
        match self {
            Self::Csv(_) => "add the columns qw,qx,qy,qz (unit quaternion of world_from_sensor)",
            Self::Bag(_) => {
                "give --orientation-topic NAME (a PoseStamped or Imu topic), --pose-topic NAME, or the /tf chain with --world-frame NAME --sensor-frame NAME"
            }
            Self::Arrays(_) => "give the orientation (qw, qx, qy, qz of world_from_sensor per sample)",
        }
    }

    /// The next samples (at least one) into `out`, in place of that many
    /// calls of `next`; the error of the next one; `None` at the end.
    pub fn next_batch(&mut self, out: &mut Vec<Sample>) -> Option<anyhow::Result<()>> {
        match self {
            Self::Csv(c) => c.reader.next_batch(out).map(|r| r.map_err(anyhow::Error::from)),
            Self::Bag(b) => b
                .samples
                .next_batch(out)
                .map(|r| r.map_err(|e| anyhow::anyhow!(one_line(&e)))),
            Self::Arrays(a) => batch_of_one(a.next(), out),
        }
    }

    /// Where sample `index` of the last batch of [`Self::next_batch`]
    /// came from, for messages (`file:line`).
    pub fn batch_position(&self, index: usize) -> String {
        match self {
            Self::Csv(c) => format!("{}:{}", c.path, c.reader.batch_position(index)),
            _ => self.position(),
        }
    }

    /// Where the last sample came from, for messages (`file:line`).
    pub fn position(&self) -> String {
        match self {
            Self::Csv(c) => format!("{}:{}", c.path, c.reader.position()),
            Self::Bag(b) => b.path.display().to_string(),
            Self::Arrays(a) => format!("{ARRAYS_NAME} row {}", a.row()),
        }
    }

    /// The sensor frame of the samples: a bag's `header.frame_id` when every
    /// message read has the same one, else `None` (a CSV log, mixed or
    /// empty frame ids). Complete once the input is read to its end.
    pub fn frame_id(&self) -> Option<String> {
        match self {
            Self::Csv(_) | Self::Arrays(_) => None,
            Self::Bag(b) => b.samples.reader().and_then(|r| r.frame_id()).map(str::to_owned),
        }
    }

    /// The frame id of the first wrench messages, before the samples are
    /// read (a bag's, read ahead here: its first sample is kept for the
    /// pass); `None` for a CSV log or arrays, or when they have none.
    /// [`Self::frame_id`] at the end says whether all messages share it.
    pub fn first_frame_id(&mut self) -> Option<String> {
        match self {
            Self::Csv(_) | Self::Arrays(_) => None,
            Self::Bag(b) => {
                b.samples.look_ahead();
                b.samples.reader().and_then(|r| r.frame_id()).map(str::to_owned)
            }
        }
    }

    /// What the input is, for the provenance of the output; a CSV log's
    /// once it is read to its end or before its first sample (the times of
    /// unstamped messages come from another column, found while reading).
    pub fn description(&self) -> InputDescription {
        let motion = self.motion().name();
        match self {
            Self::Csv(c) => match c.reader.reader() {
                Some(r) => csv_description(r, motion),
                None => InputDescription {
                    format: "csv".to_owned(),
                    time: "being read".to_owned(),
                    time_column: None,
                    time_unit: None,
                    delimiter: None,
                    motion,
                    motion_sources: Vec::new(),
                    header: None,
                },
            },
            Self::Bag(b) => InputDescription {
                format: "ros2 bag".to_owned(),
                time: if b.use_record_time {
                    "the recording time (--use-record-time)".to_owned()
                } else {
                    "the messages' header.stamp".to_owned()
                },
                time_column: Some(if b.use_record_time { "log_time" } else { "header.stamp" }.to_owned()),
                time_unit: Some("s"),
                delimiter: None,
                header: None,
                motion,
                motion_sources: {
                    let mut sources = Vec::new();
                    let reader = b.samples.reader();
                    if let Some(topic) = reader.and_then(|r| r.imu_topic()) {
                        sources.push(format!("IMU: topic {topic}"));
                    }
                    if let Some(pose) = reader.and_then(|r| r.pose_source()) {
                        sources.push(format!("pose: {pose}"));
                    }
                    sources
                },
            },
            Self::Arrays(a) => InputDescription {
                format: "arrays".to_owned(),
                time: "the array t (s)".to_owned(),
                time_column: Some("t".to_owned()),
                time_unit: Some("s"),
                delimiter: None,
                header: None,
                motion,
                motion_sources: {
                    let mut sources = Vec::new();
                    if a.motion().imu {
                        sources.push("IMU: arrays accel (m/s2), gyro (rad/s)".to_owned());
                    }
                    if a.motion().pose {
                        sources.push("pose: arrays position (m), orientation".to_owned());
                    }
                    sources
                },
            },
        }
    }

    /// The reader's warnings, with the CLI's flags in their advice; a CSV
    /// log's once it is read to its end.
    pub fn warnings(&self) -> Vec<Warning> {
        match self {
            Self::Csv(c) => c
                .reader
                .reader()
                .map(|r| r.warnings().iter().map(Warning::from).collect())
                .unwrap_or_default(),
            Self::Bag(b) => b
                .samples
                .reader()
                .map(|r| r.warnings().iter().map(Warning::from).collect())
                .unwrap_or_default(),
            Self::Arrays(_) => Vec::new(),
        }
    }
}

/// What a CSV log is, for the provenance of the output.
fn csv_description(r: &CsvReader, motion: Option<&'static str>) -> InputDescription {
    InputDescription {
        format: match r.compression() {
            Some(c) => format!("csv+{c}"),
            None => "csv".to_owned(),
        },
        time: r.time_description(),
        time_column: r.time_column(),
        time_unit: r.time_unit(),
        delimiter: Some(describe_delimiter(r.delimiter())),
        motion,
        motion_sources: motion_columns(r),
        header: Some(match r.header_source() {
            HeaderSource::Line(line) => format!("line {line}"),
            HeaderSource::Columns => "--columns".to_owned(),
            HeaderSource::Ros2Echo => {
                "none: recognised as `ros2 topic echo --csv` (sec,nanosec,frame_id,fx,fy,fz,tx,ty,tz)".to_owned()
            }
        }),
    }
}

/// The motion columns of a CSV log, for people (`IMU: columns ax,ay,az
/// (m/s2), wx,wy,wz (rad/s)`).
fn motion_columns<R: Read>(r: &CsvLogReader<R>) -> Vec<String> {
    let layout = r.layout();
    let names = |columns: &[usize]| columns.iter().map(|&i| layout.name(i)).collect::<Vec<_>>().join(",");
    let mut out = Vec::new();
    if let Some(imu) = layout.imu {
        out.push(format!(
            "IMU: columns {} ({}), {} ({})",
            names(&imu.accel),
            r.accel_unit(),
            names(&imu.gyro),
            r.gyro_unit()
        ));
    }
    if let (Some(p), Some(q)) = (layout.position, layout.orientation) {
        out.push(format!("pose: columns {} (m), {}", names(&p), names(&q)));
    }
    out
}

/// What an input is: its format and where its times come from.
#[derive(Debug, Clone, PartialEq)]
pub struct InputDescription {
    /// `csv`, `csv+gzip`, `csv+zstd` or `ros2 bag`.
    pub format: String,
    /// Where the times come from, for people (`column t (s)`).
    pub time: String,
    /// The time column(s) (`t`, `sec,nanosec`); `None` with `--rate`.
    pub time_column: Option<String>,
    /// The unit of the time column as read.
    pub time_unit: Option<&'static str>,
    /// CSV: the field delimiter (`,`, `;`, `tab`).
    pub delimiter: Option<String>,
    /// CSV: where the column names came from (`line 2`, `--columns`, ...).
    pub header: Option<String>,
    /// The motion inputs found: `imu`, `pose`, `imu+pose`, or `None`.
    pub motion: Option<&'static str>,
    /// Where each motion input comes from, for people (`IMU: topic /imu`).
    pub motion_sources: Vec<String>,
}

impl Iterator for Input<'_> {
    type Item = anyhow::Result<Sample>;

    fn next(&mut self) -> Option<Self::Item> {
        match self {
            Self::Csv(c) => c.reader.next().map(|s| s.map_err(anyhow::Error::from)),
            Self::Bag(b) => b.samples.next().map(|s| s.map_err(|e| anyhow::anyhow!(one_line(&e)))),
            Self::Arrays(a) => a.next(),
        }
    }
}
