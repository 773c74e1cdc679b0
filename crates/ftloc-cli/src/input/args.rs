//! The input flags of the commands that read a log: [`InputArgs`] (`locate`,
//! `calibrate`: units, CSV layout and the bag flags) and [`BagArgs`] (the
//! bag flags alone, also `convert`'s), declared once and flattened where
//! they are used.

use anyhow::Context as _;
use ftloc_io::bag::{BagOptions, MotionTopic};
use ftloc_io::csv_log::{AccelUnit, CsvOptions, ForceUnit, GyroUnit, TimeUnit, TorqueUnit};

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
    /// The flags that only a ROS 2 bag takes.
    #[command(flatten)]
    pub bag: BagArgs,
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
    pub(crate) fn csv_only_flags(&self) -> Vec<&'static str> {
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
}

/// The flags that only a ROS 2 bag takes (`locate`, `calibrate`, `convert`).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct BagArgs {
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

impl BagArgs {
    /// The flags given, by name.
    pub fn given(&self) -> Vec<&'static str> {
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
    pub fn options(&self) -> BagOptions {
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
