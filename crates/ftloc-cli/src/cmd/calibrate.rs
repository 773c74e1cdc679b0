//! `ftloc calibrate FILE`: identify the payload (mass, centre of mass, force
//! and torque bias) from a log of static poses with orientation columns, or
//! (mass, centre of mass, inertia and biases) from a log of free motion with
//! IMU or pose columns ([`motion`]).
//!
//! `--from auto` (the default) takes the free-motion path when the log
//! carries an IMU (`ax..az` with `wx..wz`) or a pose (`px..pz` with
//! `qw..qz`), and static poses otherwise; `--from static-poses` or
//! `--from free-motion` forces one.
//!
//! The static stretches are found in one streaming pass
//! ([`ftloc_core::payload::StaticPoseFinder`]); the 10-unknown linear least
//! squares is solved by [`ftloc_core::payload::calibrate`], which refuses
//! when the poses cannot determine the payload. `--format json` (the
//! default) prints the payload JSON (docs/locate.md) with an extra `"fit"`
//! object (conditioning, residuals, standard deviations); the whole output
//! loads as it is with `ftloc locate --payload`.

use std::path::PathBuf;

use anyhow::Context as _;
use ftloc_core::payload::{self, StaticPose, StaticPoseConfig, StaticPoseFinder};
use ftloc_io::payload_json::{CalibrationJson, MotionCalibrationJson};
use nalgebra::Vector3;

pub mod motion;

use crate::input::{self, InputArgs, parse_positive};
use crate::output;

/// Arguments of `ftloc calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// The log of static poses: CSV with qw,qx,qy,qz columns, or a ROS 2 bag.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Which calibration: auto (free motion when the log has IMU or pose columns, else static poses),
    /// static-poses or free-motion.
    #[arg(long, value_name = "KIND", default_value = "auto")]
    pub from: String,
    /// Free motion: with an IMU the length (s) of the blocks the log is averaged over (default 0.1),
    /// with a pose only the window that differentiates it (default 0.03).
    #[arg(long, value_name = "SECS", allow_hyphen_values = true)]
    pub motion_window_secs: Option<String>,
    /// Output: json (the payload JSON, default) or table (a report for people).
    #[arg(long, value_name = "FORMAT", default_value = "json")]
    pub format: String,
    /// Gravity in the world frame, m/s^2, as GX,GY,GZ.
    #[arg(
        long,
        value_name = "GX,GY,GZ",
        default_value = "0,0,-9.80665",
        allow_hyphen_values = true
    )]
    pub gravity: String,
    /// Shortest still stretch (s) taken as a pose (default: no minimum; --min-pose-samples decides).
    #[arg(long, value_name = "SECS", allow_hyphen_values = true)]
    pub min_pose_secs: Option<String>,
    /// Fewest samples averaged per pose, after --settle-secs (the pose's mean then has 1/sqrt(N) of the
    /// sensor noise).
    #[arg(long, value_name = "N", default_value = "50")]
    pub min_pose_samples: String,
    /// The first part (s) of each still stretch is not averaged (vibration after the motion stops).
    #[arg(long, value_name = "SECS", allow_hyphen_values = true, default_value = "0.1")]
    pub settle_secs: String,
    /// Largest force change (N) within one still stretch.
    #[arg(long, value_name = "N", allow_hyphen_values = true, default_value = "0.5")]
    pub force_tolerance: String,
    /// Largest torque change (N*m) within one still stretch.
    #[arg(long, value_name = "NM", allow_hyphen_values = true, default_value = "0.05")]
    pub torque_tolerance: String,
    /// The input flags shared with `locate` (units, CSV layout, bag topics).
    #[command(flatten)]
    pub input: InputArgs,
}

/// The checked settings of `ftloc calibrate`'s flags.
#[derive(Debug, Clone, Copy)]
pub struct CalibrateSettings {
    /// Gravity in the world frame (m/s²).
    pub gravity_world: Vector3<f64>,
    /// `--format table` instead of json.
    pub table: bool,
    /// How the static poses are found.
    pub poses: StaticPoseConfig,
    /// `--from`: `None` for auto, `Some(true)` for free motion.
    pub free_motion: Option<bool>,
    /// `--motion-window-secs`.
    pub window_secs: Option<f64>,
}

/// What a calibration found: the JSON object `--format json` prints, and
/// the report `--format table` prints.
#[derive(Debug, Clone)]
pub enum Calibration {
    /// From static poses.
    StaticPoses {
        /// The payload JSON with its `fit`.
        json: CalibrationJson,
        /// The report for people.
        table: String,
    },
    /// From free motion (IMU or pose).
    FreeMotion {
        /// The payload JSON with its `fit`.
        json: MotionCalibrationJson,
        /// The report for people.
        table: String,
    },
}

impl Calibration {
    /// The JSON object on one line (the same values as the pretty output).
    ///
    /// # Errors
    /// Only if serialisation fails (it does not for these types).
    pub fn json_string(&self) -> serde_json::Result<String> {
        match self {
            Self::StaticPoses { json, .. } => serde_json::to_string(json),
            Self::FreeMotion { json, .. } => serde_json::to_string(json),
        }
    }

    /// Prints the table or the pretty JSON on stdout; a closed pipe is no error.
    ///
    /// # Errors
    /// An output that cannot be written ([`crate::exit::RuntimeFailure`]).
    pub fn print(&self, table: bool) -> anyhow::Result<()> {
        match self {
            Self::StaticPoses { json, table: text } => print_result(json, table.then(|| text.clone())),
            Self::FreeMotion { json, table: text } => print_result(json, table.then(|| text.clone())),
        }
    }
}

/// Runs the command.
pub fn run(args: CalibrateArgs) -> anyhow::Result<()> {
    let settings = settings(&args)?;
    let source = input::open(&args.file, &args.input)?;
    calibrate(&settings, source, &mut |w| output::print_warnings(w))?.print(settings.table)
}

/// The checked settings of the flags.
///
/// # Errors
/// A flag whose value is not valid, naming it and the fix.
pub fn settings(args: &CalibrateArgs) -> anyhow::Result<CalibrateSettings> {
    let gravity_world = parse_vector3(&args.gravity, "--gravity")?;
    if gravity_world.norm() <= 0.0 {
        anyhow::bail!(
            "--gravity {:?} is zero; give gravity in the world frame, e.g. 0,0,-9.80665",
            args.gravity
        );
    }
    let table = match args.format.to_ascii_lowercase().as_str() {
        "json" => false,
        "table" => true,
        other => anyhow::bail!("--format {other:?} is unknown; use --format json or table"),
    };
    let min_samples: usize = args
        .min_pose_samples
        .trim()
        .parse()
        .ok()
        .filter(|n| *n >= 1)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--min-pose-samples {:?} is not a whole number >= 1; give the fewest samples per pose, e.g. 50",
                args.min_pose_samples
            )
        })?;
    let settle_secs: f64 = args
        .settle_secs
        .trim()
        .parse()
        .ok()
        .filter(|v: &f64| v.is_finite() && *v >= 0.0)
        .ok_or_else(|| {
            anyhow::anyhow!(
                "--settle-secs {:?} is not a duration >= 0 s, e.g. 0.1",
                args.settle_secs
            )
        })?;
    let config = StaticPoseConfig {
        min_duration_secs: match &args.min_pose_secs {
            Some(t) => parse_positive(t, "--min-pose-secs", "a duration in seconds")?,
            None => 0.0,
        },
        min_samples,
        settle_secs,
        force_tolerance_n: parse_positive(&args.force_tolerance, "--force-tolerance", "a force in N")?,
        torque_tolerance_n_m: parse_positive(&args.torque_tolerance, "--torque-tolerance", "a torque in N*m")?,
        ..StaticPoseConfig::default()
    };

    let free_motion = match args.from.to_ascii_lowercase().as_str() {
        "auto" => None,
        "static-poses" | "static" => Some(false),
        "free-motion" | "motion" => Some(true),
        other => anyhow::bail!("--from {other:?} is unknown; use --from auto, static-poses or free-motion"),
    };
    let window_secs = args
        .motion_window_secs
        .as_deref()
        .map(|w| parse_positive(w, "--motion-window-secs", "a duration in seconds"))
        .transpose()?;
    Ok(CalibrateSettings {
        gravity_world,
        table,
        poses: config,
        free_motion,
        window_secs,
    })
}

/// Identifies the payload from `source`: free motion or static poses as
/// `settings` and the log's columns say. `on_warning` gets the reader's
/// warnings once the log is read (before a failed fit's error).
///
/// # Errors
/// A log that cannot be read, lacks the columns a calibration needs, or
/// cannot determine the payload.
pub fn calibrate(
    settings: &CalibrateSettings,
    mut source: input::Input<'_>,
    on_warning: &mut dyn FnMut(&[crate::warning::Warning]),
) -> anyhow::Result<Calibration> {
    let CalibrateSettings {
        gravity_world,
        poses: config,
        free_motion,
        window_secs,
        ..
    } = *settings;
    let name = source.name();
    let motion = source.motion();
    let has_motion = motion.imu || motion.pose;
    match free_motion {
        Some(true) if !has_motion => anyhow::bail!(
            "{name}: --from free-motion needs motion data, and the log has no IMU columns (ax,ay,az with wx,wy,wz) nor a pose (px,py,pz with qw,qx,qy,qz); add them, or calibrate from static poses"
        ),
        Some(true) => return motion::calibrate(source, gravity_world, window_secs, on_warning),
        None if has_motion => {
            return motion::calibrate(source, gravity_world, window_secs, on_warning);
        }
        _ => {}
    }
    if !source.has_orientation() {
        anyhow::bail!(
            "{name}: calibration needs the sensor orientation at each pose, and {}; {}",
            source.orientation_missing(),
            source.orientation_fix()
        );
    }
    let mut finder = StaticPoseFinder::new(config).context("invalid pose-finding settings")?;
    let mut poses: Vec<StaticPose> = Vec::new();
    for sample in source.by_ref() {
        poses.extend(finder.push(&sample?));
    }
    poses.extend(finder.finish());
    on_warning(&source.warnings());

    let short = finder.short_stretches();
    let fit = payload::calibrate(&poses, gravity_world).map_err(|e| {
        anyhow::anyhow!(
            "{name}: cannot identify the payload from {} static pose(s): {e}{}",
            poses.len(),
            short_stretches_hint(&short, &config)
        )
    })?;
    let json = CalibrationJson::from(&fit);
    let table = report(&name, &json, &poses);
    Ok(Calibration::StaticPoses { json, table })
}

/// Prints `table` when given, else `json` (pretty, one trailing newline); a
/// closed pipe is no error.
fn print_result(json: &impl serde::Serialize, table: Option<String>) -> anyhow::Result<()> {
    match table {
        Some(text) => output::write_stdout(|out| out.write_all(text.as_bytes())),
        None => output::print_json(json),
    }
}

/// What the still stretches that were too short for a pose looked like, and
/// which flags would take them ("" when there were none).
fn short_stretches_hint(short: &ftloc_core::payload::ShortStretches, config: &StaticPoseConfig) -> String {
    if short.count == 0 {
        return String::new();
    }
    let (d0, d1) = short.duration_secs;
    let (a0, a1) = short.averaged;
    let mut fix = Vec::new();
    if a1 < config.min_samples {
        fix.push(format!("--min-pose-samples {}", a1.max(1)));
        if config.settle_secs > 0.0 {
            fix.push(format!("--settle-secs {:.2}", (0.5 * config.settle_secs).max(0.0)));
        }
    }
    if config.min_duration_secs > 0.0 && d1 < config.min_duration_secs {
        fix.push(format!("--min-pose-secs {:.2}", d1));
    }
    format!(
        " (also found {} still stretch(es) too short for a pose: {:.2}-{:.2} s, {}-{} samples after the {} s settling \
         time, {} needed{})",
        short.count,
        d0,
        d1,
        a0,
        a1,
        config.settle_secs,
        config.min_samples,
        if fix.is_empty() {
            String::new()
        } else {
            format!("; to take them: {}", fix.join(" or "))
        }
    )
}

/// `"x,y,z"` (also blank- or semicolon-separated, brackets allowed).
fn parse_vector3(text: &str, flag: &str) -> anyhow::Result<Vector3<f64>> {
    let parts: Vec<&str> = text
        .trim_matches(|c| c == '[' || c == ']')
        .split(|c: char| c == ',' || c == ';' || c.is_whitespace())
        .filter(|p| !p.is_empty())
        .collect();
    let values: Option<Vec<f64>> = parts
        .iter()
        .map(|p| p.parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect();
    match values {
        Some(v) if v.len() == 3 => Ok(Vector3::new(v[0], v[1], v[2])),
        _ => anyhow::bail!("{flag} {text:?} is not three numbers; write it as X,Y,Z, e.g. {flag} 0,0,-9.80665"),
    }
}

fn report(name: &str, json: &CalibrationJson, poses: &[StaticPose]) -> String {
    let p = &json.payload;
    let f = &json.fit;
    let mm = |v: [f64; 3]| format!("{:.2} {:.2} {:.2}", v[0] * 1e3, v[1] * 1e3, v[2] * 1e3);
    let vec = |v: Option<[f64; 3]>, digits: usize| {
        v.map_or("-".to_owned(), |v| {
            format!("{:.digits$} {:.digits$} {:.digits$}", v[0], v[1], v[2])
        })
    };
    let mut s = format!("{name}: payload identified from {} static poses\n", f.poses);
    s += &format!(
        "  mass            {} kg ± {:.4}\n",
        p.mass_kg.map_or("-".to_owned(), |m| format!("{m:.4}")),
        f.std_mass_kg
    );
    s += &format!(
        "  centre of mass  {} mm (sensor) ± {}\n",
        p.com_m.map_or("-".to_owned(), mm),
        f.std_com_m.map_or("-".to_owned(), mm)
    );
    s += &format!(
        "  force bias      {} N ± {}\n",
        vec(p.force_bias_n, 4),
        vec(Some(f.std_force_bias_n), 4)
    );
    s += &format!(
        "  torque bias     {} N*m ± {}\n",
        vec(p.torque_bias_n_m, 5),
        vec(Some(f.std_torque_bias_n_m), 5)
    );
    s += &format!(
        "  fit             condition number {:.1}, rms residual {:.4} N / {:.5} N*m, gravity spread {:.3}\n",
        f.condition_number, f.residual_rms_force_n, f.residual_rms_torque_n_m, f.gravity_spread
    );
    s += "  poses (t_start..t_end s, samples):";
    for pose in poses {
        s += &format!(" {:.2}..{:.2} ({})", pose.start_secs, pose.end_secs, pose.samples);
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vectors_parse_in_several_spellings() {
        for text in ["0,0,-9.81", "[0, 0, -9.81]", "0 0 -9.81", "0;0;-9.81"] {
            assert_eq!(
                parse_vector3(text, "--gravity").unwrap(),
                Vector3::new(0.0, 0.0, -9.81),
                "{text}"
            );
        }
        for text in ["0,0", "a,b,c", "0,0,nan", ""] {
            assert!(parse_vector3(text, "--gravity").is_err(), "{text}");
        }
    }
}
