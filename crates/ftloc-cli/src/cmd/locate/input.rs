//! Opening a wrench log for `ftloc locate` and `ftloc calibrate`: a CSV file
//! (plain, `.gz` or `.zst`; `-` for standard input), or a ROS 2 bag (folder,
//! `.mcap`, `.db3`).

use std::io::Read;
use std::path::{Path, PathBuf};

use super::arrays::{ARRAYS_NAME, ArrayInput};
use crate::exit::FileError;
use anyhow::Context as _;
use ftloc_core::Sample;
use ftloc_io::bag::{BagOptions, MotionTopic};
use ftloc_io::csv_log::{
    AccelUnit, CsvLogReader, CsvOptions, ForceUnit, GyroUnit, HeaderSource, TimeUnit, TorqueUnit, describe_delimiter,
};
use ftloc_io::read_ahead::ReadAhead;

/// The name standard input goes by in messages.
pub const STDIN_NAME: &str = "<stdin>";

/// The input flags shared by `locate` and `calibrate`.
#[derive(Debug, Clone, clap::Args)]
pub struct InputArgs {
    /// Unit of the torque columns: Nm or Nmm.
    #[arg(long, value_name = "UNIT", default_value = "Nm")]
    pub torque_unit: String,
    /// Unit of the force columns: N or mN.
    #[arg(long, value_name = "UNIT", default_value = "N")]
    pub force_unit: String,
    /// Unit of the accelerometer columns ax,ay,az: m/s2 (default) or g.
    #[arg(long, value_name = "UNIT")]
    pub accel_unit: Option<String>,
    /// Unit of the gyro columns wx,wy,wz: rad/s (default) or deg/s.
    #[arg(long, value_name = "UNIT")]
    pub gyro_unit: Option<String>,
    /// Sample rate (Hz) of a log without a time column.
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub rate: Option<String>,
    /// Unit of a t/time/timestamp column: s (default), ms, us or ns. Without it, a sample interval
    /// over 0.2 s is refused as a likely unit mistake.
    #[arg(long, value_name = "UNIT")]
    pub time_unit: Option<String>,
    /// The column names of a headerless CSV, in order, e.g. t,fx,fy,fz,tx,ty,tz
    /// (unknown names such as frame_id are skipped).
    #[arg(long, value_name = "NAME,...", allow_hyphen_values = true)]
    pub columns: Option<String>,
    /// CSV field delimiter: one character, or tab (default: detected among , ; and tab).
    #[arg(long, value_name = "C", allow_hyphen_values = true)]
    pub delimiter: Option<String>,
    /// ROS 2 bag input: the WrenchStamped topic (default: the bag's only one).
    #[arg(long, value_name = "NAME")]
    pub topic: Option<String>,
    /// ROS 2 bag input: a PoseStamped or Imu topic giving the sensor orientation.
    #[arg(long, value_name = "NAME")]
    pub orientation_topic: Option<String>,
    /// ROS 2 bag input: the sensor_msgs/msg/Imu topic giving the sensor's acceleration and angular
    /// velocity (default: the bag's only Imu topic; none: no IMU).
    #[arg(long, value_name = "NAME")]
    pub imu_topic: Option<String>,
    /// ROS 2 bag input: the PoseStamped topic giving the sensor's pose in the world (default: the bag's
    /// only PoseStamped topic, unless --orientation-topic or --world-frame is given; none: no pose).
    #[arg(long, value_name = "NAME")]
    pub pose_topic: Option<String>,
    /// ROS 2 bag input: the sensor pose from /tf and /tf_static, as the chain from this world-fixed frame
    /// to --sensor-frame.
    #[arg(long, value_name = "NAME")]
    pub world_frame: Option<String>,
    /// ROS 2 bag input: the sensor's frame in /tf (default with --world-frame: the wrench messages'
    /// header.frame_id).
    #[arg(long, value_name = "NAME")]
    pub sensor_frame: Option<String>,
    /// ROS 2 bag input: times from the recording (log) time instead of header.stamp.
    #[arg(long)]
    pub use_record_time: bool,
}

impl InputArgs {
    /// The CSV reading options, checked.
    pub fn csv_options(&self) -> anyhow::Result<CsvOptions> {
        let torque_unit: TorqueUnit = self.torque_unit.parse().context("--torque-unit")?;
        let force_unit: ForceUnit = self.force_unit.parse().context("--force-unit")?;
        let accel_unit: AccelUnit = match &self.accel_unit {
            Some(text) => text.parse().context("--accel-unit")?,
            None => AccelUnit::default(),
        };
        let gyro_unit: GyroUnit = match &self.gyro_unit {
            Some(text) => text.parse().context("--gyro-unit")?,
            None => GyroUnit::default(),
        };
        let rate_hz = match &self.rate {
            None => None,
            Some(text) => Some(parse_positive(
                text,
                "--rate",
                "the sample rate in Hz, e.g. --rate 1000",
            )?),
        };
        let time_unit = match &self.time_unit {
            None => None,
            Some(text) => Some(text.parse::<TimeUnit>().context("--time-unit")?),
        };
        let columns = self
            .columns
            .as_ref()
            .map(|text| text.split(',').map(|n| n.trim().to_owned()).collect::<Vec<_>>());
        let delimiter = match &self.delimiter {
            None => None,
            Some(text) => Some(parse_delimiter(text)?),
        };
        Ok(CsvOptions {
            torque_unit,
            force_unit,
            accel_unit,
            gyro_unit,
            rate_hz,
            time_unit,
            columns,
            delimiter,
        })
    }

    /// Whether any flag that only a CSV log takes was given.
    fn csv_only_flags(&self) -> Vec<&'static str> {
        let mut flags = Vec::new();
        if self.rate.is_some() {
            flags.push("--rate");
        }
        if self.time_unit.is_some() {
            flags.push("--time-unit");
        }
        if self.columns.is_some() {
            flags.push("--columns");
        }
        if self.delimiter.is_some() {
            flags.push("--delimiter");
        }
        if self.accel_unit.is_some() {
            flags.push("--accel-unit");
        }
        if self.gyro_unit.is_some() {
            flags.push("--gyro-unit");
        }
        flags
    }

    /// The flags that only a ROS 2 bag takes, when given.
    fn bag_only_flags(&self) -> Vec<&'static str> {
        [
            (self.topic.is_some(), "--topic"),
            (self.orientation_topic.is_some(), "--orientation-topic"),
            (self.imu_topic.is_some(), "--imu-topic"),
            (self.pose_topic.is_some(), "--pose-topic"),
            (self.world_frame.is_some(), "--world-frame"),
            (self.sensor_frame.is_some(), "--sensor-frame"),
            (self.use_record_time, "--use-record-time"),
        ]
        .into_iter()
        .filter_map(|(given, flag)| given.then_some(flag))
        .collect()
    }

    /// The bag reading options of these flags.
    pub fn bag_options(&self) -> BagOptions {
        BagOptions {
            topic: self.topic.clone(),
            orientation_topic: self.orientation_topic.clone(),
            imu_topic: MotionTopic::from_flag(self.imu_topic.as_deref()),
            pose_topic: MotionTopic::from_flag(self.pose_topic.as_deref()),
            world_frame: self.world_frame.clone(),
            sensor_frame: self.sensor_frame.clone(),
            use_record_time: self.use_record_time,
        }
    }
}

/// `--delimiter`: one ASCII character, or `tab` / `\t`.
fn parse_delimiter(text: &str) -> anyhow::Result<u8> {
    match text {
        "tab" | "TAB" | "\\t" | "\t" => Ok(b'\t'),
        _ if text.len() == 1 && text.is_ascii() => Ok(text.as_bytes()[0]),
        _ => anyhow::bail!(
            "--delimiter {text:?} is not one character; give the character that separates the fields, e.g. --delimiter ';' or --delimiter tab"
        ),
    }
}

/// A finite number > 0 from a flag's text, or a one-line error naming the flag.
pub fn parse_positive(text: &str, flag: &str, what: &str) -> anyhow::Result<f64> {
    match text.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => anyhow::bail!("{flag} {text:?} is not a positive number; give {what}"),
    }
}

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

/// Whether `path` is to be read as a ROS 2 bag: a folder, or a `.mcap` or
/// `.db3` file.
pub fn is_bag(path: &Path) -> bool {
    path.is_dir()
        || path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("mcap") || e.eq_ignore_ascii_case("db3"))
}

/// Whether `path` is `-`: standard input.
pub fn is_stdin(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// Opens `path`: standard input for `-` (a CSV log), a ROS 2 bag when
/// [`is_bag`], else a CSV wrench log (plain, gzip or zstd).
pub fn open(path: &Path, args: &InputArgs) -> anyhow::Result<Input<'static>> {
    let csv = args.csv_options()?;
    if !is_stdin(path) && is_bag(path) {
        return open_bag(path, args).map(Input::Bag);
    }
    let bag_flags = args.bag_only_flags();
    if !bag_flags.is_empty() {
        anyhow::bail!(
            "{}: {} {} to ROS 2 bags (a folder, .mcap or .db3), not to a CSV log; drop {}",
            display_name(path),
            bag_flags.join(", "),
            if bag_flags.len() == 1 { "applies" } else { "apply" },
            if bag_flags.len() == 1 { "it" } else { "them" }
        );
    }
    let reader = if is_stdin(path) {
        let stdin: Box<dyn Read + Send> = Box::new(std::io::stdin());
        CsvLogReader::from_reader(STDIN_NAME, stdin, &csv)?
    } else {
        let name = path.display().to_string();
        if path.is_dir() {
            // A folder without metadata.yaml is caught by the bag reader; this is
            // only reached without the ros2 feature.
            return Err(FileError {
                kind: std::io::ErrorKind::IsADirectory,
                message: format!("{name}: cannot open: it is a directory, not a CSV file; check the path"),
            }
            .into());
        }
        let file = std::fs::File::open(path).map_err(|e| FileError {
            kind: e.kind(),
            message: format!("{name}: cannot open: {e}; check the path and that the file is readable"),
        })?;
        let file: Box<dyn Read + Send> = Box::new(file);
        CsvLogReader::from_reader(name, file, &csv)?
    };
    Ok(Input::Csv(Box::new(CsvInput::new(reader))))
}

/// The reader of a CSV log.
type CsvReader = CsvLogReader<Box<dyn Read + Send>>;

/// A reader of samples: on this thread until the first sample is asked
/// for, then ahead of its user on a thread of its own ([`ReadAhead`]:
/// reading overlaps detection and the estimators), and back here when the
/// stream ends, with its warnings and the description of what was read.
pub struct Staged<I, E> {
    stage: Stage<I, E>,
    /// Where the reader's last sample came from (a CSV log's line).
    position: fn(&I) -> u64,
    /// The positions of the samples of the last batch.
    positions: Vec<u64>,
}

enum Stage<I, E> {
    /// Not started (or no thread could be started): read here.
    Here(Box<I>),
    /// Read on the reader's thread; the reader is back once it has ended.
    Ahead(ReadAhead<I, E>),
    /// Moving from one stage to the other.
    Moving,
}

impl<I, E> Staged<I, E>
where
    I: Iterator<Item = Result<Sample, E>> + Send + 'static,
    E: Send + 'static,
{
    fn new(reader: I, position: fn(&I) -> u64) -> Self {
        Self {
            stage: Stage::Here(Box::new(reader)),
            position,
            positions: Vec::new(),
        }
    }

    /// The position of sample `index` of the last batch.
    fn batch_position(&self, index: usize) -> u64 {
        self.positions.get(index).copied().unwrap_or_else(|| self.position())
    }

    /// The reader, when it is on this thread (before the first sample and
    /// after the last).
    fn reader(&self) -> Option<&I> {
        match &self.stage {
            Stage::Here(r) => Some(r),
            Stage::Ahead(a) => a.finish(),
            Stage::Moving => None,
        }
    }

    /// The position of the last sample returned.
    fn position(&self) -> u64 {
        match &self.stage {
            Stage::Here(r) => (self.position)(r),
            Stage::Ahead(a) => a.position(),
            Stage::Moving => 0,
        }
    }

    /// Starts reading ahead, unless it has started or no thread can be
    /// started.
    fn start(&mut self) {
        if let Stage::Here(_) = self.stage
            && let Stage::Here(reader) = std::mem::replace(&mut self.stage, Stage::Moving)
        {
            self.stage = match ReadAhead::spawn(*reader, self.position) {
                Ok(ahead) => Stage::Ahead(ahead),
                // No thread: read on this one.
                Err((_, reader)) => Stage::Here(reader),
            };
        }
    }

    fn next(&mut self) -> Option<Result<Sample, E>> {
        self.start();
        self.positions.clear();
        match &mut self.stage {
            Stage::Here(r) => r.next(),
            Stage::Ahead(a) => a.next(),
            Stage::Moving => None,
        }
    }

    /// The next samples (at least one) into `out`, or the error of the next
    /// one; `None` at the end.
    fn next_batch(&mut self, out: &mut Vec<Sample>) -> Option<Result<(), E>> {
        self.start();
        match &mut self.stage {
            Stage::Ahead(a) => a.next_batch(out, &mut self.positions),
            _ => {
                let item = self.next();
                batch_of_one(item, out)
            }
        }
    }
}

/// One item of a sample stream as a batch of one sample in `out` (for
/// the readers that run on this thread).
fn batch_of_one<E>(item: Option<Result<Sample, E>>, out: &mut Vec<Sample>) -> Option<Result<(), E>> {
    out.clear();
    match item? {
        Ok(sample) => {
            out.push(sample);
            Some(Ok(()))
        }
        Err(e) => Some(Err(e)),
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
    let csv_flags = args.csv_only_flags();
    if !csv_flags.is_empty() {
        anyhow::bail!(
            "{}: {} {} to CSV logs; a bag has its own stamps and message layout: drop {}",
            path.display(),
            csv_flags.join(", "),
            if csv_flags.len() == 1 { "applies" } else { "apply" },
            if csv_flags.len() == 1 { "it" } else { "them" }
        );
    }
    let options = args.bag_options();
    let samples = ftloc_io::bag::open(path, &options).map_err(|e| match &e {
        // The kind kept for callers that tell a missing file from bad data.
        ftloc_io::bag::BagError::Io { error, .. } => anyhow::Error::new(FileError {
            kind: error.kind(),
            message: one_line(&e),
        }),
        _ => anyhow::anyhow!(one_line(&e)),
    })?;
    Ok(BagInput {
        path: path.to_path_buf(),
        orientation: samples.has_orientation(),
        motion: samples.motion(),
        samples: Staged::new(samples, |_| 0),
        use_record_time: args.use_record_time,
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

    /// The reader's warnings (one line each); a CSV log's once it is read
    /// to its end.
    pub fn warnings(&self) -> Vec<String> {
        match self {
            Self::Csv(c) => c.reader.reader().map(|r| r.warnings().to_vec()).unwrap_or_default(),
            Self::Bag(b) => b.samples.reader().map(|r| r.warnings()).unwrap_or_default(),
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

/// Prints warnings on stderr, one line each.
pub fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("ftloc: warning: {}", w.replace('\n', " "));
    }
}
