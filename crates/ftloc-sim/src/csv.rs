//! Writing a simulated log in the CONTRACT wrench-log CSV format.
//!
//! Plain CSV that every reader takes with its default call (pandas,
//! polars, pyarrow, numpy): the header first (`t,fx,fy,fz,tx,ty,tz`, aliases
//! for the `renamed-columns` scenario, plus `qw,qx,qy,qz` when orientation
//! is simulated, `px,py,pz` for the position and `ax,ay,az,wx,wy,wz` for
//! the IMU when the scenario writes them), then one row per sample; no
//! comment line. What the log is
//! (scenario, seed, sensor, units) goes beside it: [`sidecar`] is the JSON
//! that `ftloc simulate` writes as `wrench.meta.json`, and `truth.json`
//! has everything.
//! Numbers are written in Rust's shortest round-trip form (`{}` of `f64`):
//! parsing them gives back exactly the simulated `f64`, on any machine.

use std::fmt::Write as _;
use std::io::Write;

use crate::error::Result;
use crate::scenario::{OutputFormat, OutputTorqueUnit};
use crate::simulate::orientation_wxyz;
use crate::truth::Truth;
use ftloc_core::{ImuReading, Sample};
use nalgebra::Vector3;

/// Streams samples into a CSV log.
pub struct CsvWriter<W: Write> {
    out: W,
    format: OutputFormat,
    counts_per_torque: f64,
    line: String,
}

impl<W: Write> CsvWriter<W> {
    /// Writes the header line.
    ///
    /// # Errors
    /// When writing fails.
    pub fn new(mut out: W, truth: &Truth) -> Result<Self> {
        let format = truth.settings.output;
        writeln!(out, "{}", format.columns().join(","))?;
        Ok(Self {
            out,
            format,
            counts_per_torque: truth.settings.sensor.counts_per_torque,
            line: String::with_capacity(256),
        })
    }

    /// Writes one sample (SI units in; the torque is converted to the
    /// output unit).
    ///
    /// # Errors
    /// When writing fails.
    pub fn write(&mut self, sample: &Sample) -> Result<()> {
        let line = &mut self.line;
        line.clear();
        let w = &sample.wrench;
        let torque = |x: f64| match self.format.torque_unit {
            OutputTorqueUnit::Nm => x,
            // Re-round on the N·mm grid so that k/1e6 N·m prints as k/1e3 N·mm.
            OutputTorqueUnit::Nmm if self.counts_per_torque >= 1000.0 => {
                let c = self.counts_per_torque / 1000.0;
                (x * 1000.0 * c).round() / c
            }
            OutputTorqueUnit::Nmm => x * 1000.0,
        };
        // Writing into a String cannot fail.
        let _ = write!(
            line,
            "{},{},{},{},{},{},{}",
            sample.time_secs,
            w.force.x,
            w.force.y,
            w.force.z,
            torque(w.torque.x),
            torque(w.torque.y),
            torque(w.torque.z)
        );
        if self.format.orientation_columns {
            let q = orientation_wxyz(sample).unwrap_or([1.0, 0.0, 0.0, 0.0]);
            let _ = write!(line, ",{},{},{},{}", q[0], q[1], q[2], q[3]);
        }
        if self.format.position_columns {
            let p = sample.sensor_position_in_world.unwrap_or_default();
            let _ = write!(line, ",{},{},{}", p.x, p.y, p.z);
        }
        if self.format.imu_columns {
            let imu = sample.imu.unwrap_or(ImuReading {
                specific_force_in_sensor: Vector3::zeros(),
                angular_velocity_in_sensor: Vector3::zeros(),
            });
            let (a, w) = (imu.specific_force_in_sensor, imu.angular_velocity_in_sensor);
            let _ = write!(line, ",{},{},{},{},{},{}", a.x, a.y, a.z, w.x, w.y, w.z);
        }
        line.push('\n');
        self.out.write_all(line.as_bytes())?;
        Ok(())
    }

    /// Flushes and returns the inner writer.
    ///
    /// # Errors
    /// When flushing fails.
    pub fn finish(mut self) -> Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// The provenance of a simulated log, for a sidecar JSON beside the CSV:
/// which columns hold what in which unit, and where it came from.
///
/// `{"csv": FILE, "written_by": "ftloc-sim VERSION", "columns": [{"name",
/// "unit", "quantity"}...], "source": {"kind": "simulation", "scenario",
/// "seed", "sensor", "rate_hz", "samples", "truth": "truth.json"}}`.
pub fn sidecar(truth: &Truth, csv_file_name: &str) -> serde_json::Value {
    let torque_unit = match truth.settings.output.torque_unit {
        OutputTorqueUnit::Nm => "N*m",
        OutputTorqueUnit::Nmm => "N*mm",
    };
    let columns: Vec<serde_json::Value> = truth
        .columns
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let (quantity, unit) = match (i, name.as_str()) {
                (0, _) => ("time", "s"),
                (1..=3, _) => ("force", "N"),
                (4..=6, _) => ("torque", torque_unit),
                (_, "px" | "py" | "pz") => ("position of the sensor origin in the world", "m"),
                (_, "ax" | "ay" | "az") => (
                    "accelerometer at the sensor origin, sensor frame (specific force: +9.81 upward at rest)",
                    "m/s^2",
                ),
                (_, "wx" | "wy" | "wz") => ("gyro, sensor frame (angular velocity)", "rad/s"),
                _ => ("orientation world_from_sensor (unit quaternion w, x, y, z)", "1"),
            };
            serde_json::json!({"name": name, "unit": unit, "quantity": quantity})
        })
        .collect();
    serde_json::json!({
        "csv": csv_file_name,
        "written_by": concat!("ftloc-sim ", env!("CARGO_PKG_VERSION")),
        "columns": columns,
        "source": {
            "kind": "simulation",
            "scenario": truth.scenario,
            "seed": truth.seed,
            "sensor": truth.settings.sensor.name,
            "rate_hz": truth.rate_hz,
            "samples": truth.samples_written,
            "truth": "truth.json",
        },
    })
}

/// Writes a whole simulated log to `out`.
///
/// # Errors
/// When writing fails.
pub fn write_csv<W: Write>(out: W, samples: &[Sample], truth: &Truth) -> Result<W> {
    let mut w = CsvWriter::new(out, truth)?;
    for s in samples {
        w.write(s)?;
    }
    w.finish()
}
