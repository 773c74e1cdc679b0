//! `ftloc convert BAG --to csv`: a ROS 2 bag's wrenches as the CONTRACT
//! wrench log CSV (`t,t_ns,fx,fy,fz,tx,ty,tz`; `qw,qx,qy,qz` with an
//! orientation or a pose; `px,py,pz` with a pose; `ax,ay,az,wx,wy,wz` with
//! an IMU), so any tool can read them; `--list-topics` prints the bag's
//! topics. User docs: docs/ros2.md.
//!
//! Plain CSV, the header first, no comment line: the default call of
//! pandas, polars, pyarrow and numpy reads it. With `--out FILE.csv` the
//! provenance (bag, topic, time source, frame, units) goes to the sidecar
//! `FILE.meta.json` ([`crate::sidecar`]).
//!
//! Times are exact: `t_ns` is the integer nanoseconds of `header.stamp` (or
//! the recording time), and `t` the same time in seconds written as its
//! exact decimal (`1700000000.123456789`), which an `f64` cannot hold for
//! epoch stamps but the text can; `ftloc locate` reads `t_ns` when present.
//! Other numbers are written in the shortest form that reads back to the
//! same `f64`, so `ftloc locate` gives the same contacts from the CSV as
//! from the bag. A sample whose orientation is unknown (outside the
//! orientation topic's coverage) gets empty `q` cells, which the CSV reader
//! skips and counts; one outside the IMU's or the pose's span gets empty
//! motion cells, which the CSV reader reads back as no reading (the same
//! sample as from the bag).

use std::io::Write;
use std::path::{Path, PathBuf};

use ftloc_core::Sample;
use ftloc_io::bag;

use crate::input::BagArgs;
use crate::output;
use crate::warning::Warning;

/// Arguments of `ftloc convert`.
#[derive(Debug, clap::Args)]
pub struct ConvertArgs {
    /// The ROS 2 bag: a rosbag2 folder (with metadata.yaml), a .mcap or a .db3 file.
    #[arg(value_name = "BAG")]
    pub bag: PathBuf,
    /// Output format: csv (the wrench log CSV that `ftloc locate` reads; docs/locate.md).
    #[arg(long, value_name = "FORMAT", default_value = "csv")]
    pub to: String,
    /// Output file (default: stdout).
    #[arg(long, short, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// The bag's topics and times (the same flags as `locate`'s for a bag).
    #[command(flatten)]
    pub bag_args: BagArgs,
    /// Print the bag's topics (name, type, message count) and exit.
    #[arg(long)]
    pub list_topics: bool,
}

/// Runs the command.
pub fn run(args: ConvertArgs) -> anyhow::Result<()> {
    if args.list_topics {
        let topics = bag::list_topics(&args.bag)?;
        let lines: Vec<String> = topics
            .iter()
            .map(|t| format!("{}\t{}\t{}", t.name, t.type_name, t.message_count))
            .collect();
        return output::write_stdout(|w| {
            writeln!(w, "topic\ttype\tmessages")?;
            for line in &lines {
                writeln!(w, "{line}")?;
            }
            Ok(())
        });
    }
    if !args.to.eq_ignore_ascii_case("csv") {
        anyhow::bail!("--to {:?} is not a known format; use --to csv", args.to);
    }
    let options = args.bag_args.options();
    // Open (and so check topics) before creating the output file.
    let mut samples = bag::open(&args.bag, &options)?;
    let motion = samples.motion();
    let columns = Columns {
        orientation: samples.has_orientation(),
        position: motion.pose,
        imu: motion.imu,
    };
    let mut without_orientation = 0u64;
    let mut rows = 0u64;
    let mut error: Option<bag::BagError> = None;
    let result = output::write_to(args.out.as_deref(), |w| {
        writeln!(w, "{}", columns.header().join(","))?;
        while let Some(sample) = samples.next() {
            match sample {
                Ok(s) => {
                    if columns.orientation && s.world_from_sensor.is_none() {
                        without_orientation += 1;
                    }
                    let time_ns = samples.last_time_ns().unwrap_or_default();
                    write_row(w, time_ns, &s, &columns)?;
                    rows += 1;
                }
                Err(e) => {
                    error = Some(e);
                    break;
                }
            }
        }
        Ok(())
    });
    if let Some(e) = error {
        if let Some(out) = &args.out {
            let _ = std::fs::remove_file(out);
        }
        return Err(e.into());
    }
    result?;
    if let Some(out) = &args.out {
        crate::sidecar::write(out, &provenance(&args, &samples, rows, &columns, out))?;
    }
    let mut warnings: Vec<Warning> = samples.warnings().iter().map(Warning::from).collect();
    if without_orientation > 0 && samples.orientation_topic().is_some() {
        warnings.push(Warning::new(
            "outside_orientation_span",
            format!(
                "{}: {without_orientation} samples are outside the orientation topic's coverage; their qw,qx,qy,qz \
                 cells are empty",
                args.bag.display()
            ),
        ));
    }
    if without_orientation > 0 && motion.pose {
        warnings.push(Warning::new(
            "samples_without_pose",
            "the samples without a pose have empty qw..qz and px..pz cells: `ftloc locate` reads them as samples \
             without a pose",
        ));
    }
    output::print_warnings(&warnings);
    Ok(())
}

/// The optional column groups of the converted CSV.
struct Columns {
    /// `qw,qx,qy,qz`.
    orientation: bool,
    /// `px,py,pz`.
    position: bool,
    /// `ax,ay,az,wx,wy,wz`.
    imu: bool,
}

impl Columns {
    fn header(&self) -> Vec<&'static str> {
        let mut names = vec!["t", "t_ns", "fx", "fy", "fz", "tx", "ty", "tz"];
        if self.orientation {
            names.extend(["qw", "qx", "qy", "qz"]);
        }
        if self.position {
            names.extend(["px", "py", "pz"]);
        }
        if self.imu {
            names.extend(["ax", "ay", "az", "wx", "wy", "wz"]);
        }
        names
    }
}

/// The sidecar JSON of a converted bag (docs/ros2.md, "CSV from a bag").
fn provenance(
    args: &ConvertArgs,
    samples: &bag::BagSamples,
    rows: u64,
    with: &Columns,
    out: &Path,
) -> serde_json::Value {
    let column =
        |name: &str, unit: &str, quantity: &str| serde_json::json!({"name": name, "unit": unit, "quantity": quantity});
    let time = if args.bag_args.use_record_time {
        "recording time"
    } else {
        "header.stamp"
    };
    let mut columns = vec![
        column("t", "s", &format!("time ({time}), exact decimal")),
        column("t_ns", "ns", &format!("time ({time}), integer nanoseconds")),
    ];
    for axis in ["x", "y", "z"] {
        columns.push(column(&format!("f{axis}"), "N", "force"));
    }
    for axis in ["x", "y", "z"] {
        columns.push(column(&format!("t{axis}"), "N*m", "torque about the sensor origin"));
    }
    if with.orientation {
        for q in ["qw", "qx", "qy", "qz"] {
            columns.push(column(q, "1", "orientation world_from_sensor (unit quaternion)"));
        }
    }
    if with.position {
        for axis in ["x", "y", "z"] {
            columns.push(column(&format!("p{axis}"), "m", "sensor origin in the world"));
        }
    }
    if with.imu {
        for axis in ["x", "y", "z"] {
            columns.push(column(
                &format!("a{axis}"),
                "m/s2",
                "accelerometer, specific force (sensor frame)",
            ));
        }
        for axis in ["x", "y", "z"] {
            columns.push(column(
                &format!("w{axis}"),
                "rad/s",
                "gyro, angular velocity (sensor frame)",
            ));
        }
    }
    serde_json::json!({
        "csv": out.file_name().map(|n| n.to_string_lossy().into_owned()),
        "written_by": concat!("ftloc convert ", env!("CARGO_PKG_VERSION")),
        "columns": columns,
        "source": {
            "kind": "ros2 bag",
            "bag": args.bag.display().to_string(),
            "topic": samples.topic(),
            "orientation_topic": samples.orientation_topic(),
            "imu_topic": samples.imu_topic(),
            "pose": samples.pose_source(),
            "time": time,
            "frame_id": samples.frame_id(),
            "samples": rows,
        },
    })
}

/// `ns` nanoseconds as the exact decimal number of seconds (`-0.5`,
/// `1700000000.123456789`, `2`): no digit more than needed, none lost.
fn exact_seconds(ns: i64) -> String {
    let sign = if ns < 0 { "-" } else { "" };
    let abs = ns.unsigned_abs();
    let (secs, frac) = (abs / 1_000_000_000, abs % 1_000_000_000);
    if frac == 0 {
        return format!("{sign}{secs}");
    }
    let digits = format!("{frac:09}");
    format!("{sign}{secs}.{}", digits.trim_end_matches('0'))
}

fn write_row(w: &mut dyn Write, time_ns: i64, s: &Sample, with: &Columns) -> std::io::Result<()> {
    let (f, m) = (s.wrench.force, s.wrench.torque);
    write!(
        w,
        "{},{time_ns},{},{},{},{},{},{}",
        exact_seconds(time_ns),
        f.x,
        f.y,
        f.z,
        m.x,
        m.y,
        m.z
    )?;
    if with.orientation {
        match s.world_from_sensor {
            Some(q) => write!(w, ",{},{},{},{}", q.w, q.i, q.j, q.k)?,
            None => write!(w, ",,,,")?,
        }
    }
    if with.position {
        match s.sensor_position_in_world {
            Some(p) => write!(w, ",{},{},{}", p.x, p.y, p.z)?,
            None => write!(w, ",,,")?,
        }
    }
    if with.imu {
        match s.imu {
            Some(imu) => {
                let (a, g) = (imu.specific_force_in_sensor, imu.angular_velocity_in_sensor);
                write!(w, ",{},{},{},{},{},{}", a.x, a.y, a.z, g.x, g.y, g.z)?;
            }
            None => write!(w, ",,,,,,")?,
        }
    }
    writeln!(w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_seconds_keeps_every_nanosecond() {
        assert_eq!(exact_seconds(1_700_000_000_123_456_789), "1700000000.123456789");
        assert_eq!(exact_seconds(2_000_000_000), "2");
        assert_eq!(exact_seconds(1_203_000_000), "1.203");
        assert_eq!(exact_seconds(-500_000_000), "-0.5");
        assert_eq!(exact_seconds(-1), "-0.000000001");
        assert_eq!(exact_seconds(0), "0");
    }
}
