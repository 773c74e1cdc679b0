//! A wrench log that is already in memory, as columns of numbers (the
//! Python module's numpy arrays): read sample by sample with the checks the
//! CSV reader applies to a row, so that `locate` and `calibrate` take it
//! as they take a file.

use ftloc_core::sample::ImuReading;
use ftloc_core::{Sample, Wrench};
use ftloc_io::csv_log::{MAX_FORCE_N, MAX_TORQUE_NM, QUATERNION_NORM_TOLERANCE};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The columns of an in-memory log, row-major: row `i` of `wrench` is
/// `wrench[6 i..6 i + 6]` (fx, fy, fz in N, tx, ty, tz in N·m).
#[derive(Debug, Clone, Copy)]
pub struct ArrayLog<'a> {
    /// Times (s), strictly increasing, one per row.
    pub t: &'a [f64],
    /// fx, fy, fz, tx, ty, tz per row (N, N·m), 6 values per row.
    pub wrench: &'a [f64],
    /// qw, qx, qy, qz per row (unit quaternion of `world_from_sensor`).
    pub orientation: Option<&'a [f64]>,
    /// px, py, pz per row: the sensor origin in the world (m).
    pub position: Option<&'a [f64]>,
    /// ax, ay, az per row: the accelerometer (m/s², specific force).
    pub accel: Option<&'a [f64]>,
    /// wx, wy, wz per row: the gyro (rad/s).
    pub gyro: Option<&'a [f64]>,
}

/// A quaternion norm this close to 1 is unit up to rounding (a few ulps).
const UNIT_NORM_ROUNDING: f64 = 4.0 * f64::EPSILON;

/// The name an in-memory log goes by in messages and in the JSON's `log.file`.
pub const ARRAYS_NAME: &str = "<arrays>";

/// An [`ArrayLog`] being read (see [`ArrayInput::new`]).
#[derive(Debug, Clone)]
pub struct ArrayInput<'a> {
    log: ArrayLog<'a>,
    next: usize,
    previous_time: f64,
}

impl<'a> ArrayInput<'a> {
    /// Checks the columns' lengths against the number of rows of `t`.
    ///
    /// # Errors
    /// A column whose length is not its width times the rows of `t`, an
    /// accelerometer without a gyro or the reverse, a position without an
    /// orientation.
    pub fn new(log: ArrayLog<'a>) -> anyhow::Result<Self> {
        let rows = log.t.len();
        let check = |name: &str, values: Option<&[f64]>, width: usize, columns: &str| -> anyhow::Result<()> {
            match values {
                Some(v) if v.len() != rows * width => anyhow::bail!(
                    "{ARRAYS_NAME}: {name} has {} values, not {width} per time ({rows} times); give {name} with shape \
                     ({rows}, {width}): {columns}",
                    v.len()
                ),
                _ => Ok(()),
            }
        };
        check("wrench", Some(log.wrench), 6, "fx, fy, fz, tx, ty, tz")?;
        check("orientation", log.orientation, 4, "qw, qx, qy, qz")?;
        check("position", log.position, 3, "px, py, pz")?;
        check("accel", log.accel, 3, "ax, ay, az")?;
        check("gyro", log.gyro, 3, "wx, wy, wz")?;
        if log.accel.is_some() != log.gyro.is_some() {
            anyhow::bail!(
                "{ARRAYS_NAME}: an IMU needs both accel (ax, ay, az) and gyro (wx, wy, wz); give both or neither"
            );
        }
        if log.position.is_some() && log.orientation.is_none() {
            anyhow::bail!(
                "{ARRAYS_NAME}: a position needs the orientation too (the pose is both); give orientation \
                 (qw, qx, qy, qz) or drop position"
            );
        }
        Ok(Self {
            log,
            next: 0,
            previous_time: f64::NEG_INFINITY,
        })
    }

    /// Whether the rows carry the sensor orientation.
    pub fn has_orientation(&self) -> bool {
        self.log.orientation.is_some()
    }

    /// The motion inputs the rows carry.
    pub fn motion(&self) -> ftloc_io::motion::MotionInputs {
        ftloc_io::motion::MotionInputs {
            imu: self.log.accel.is_some(),
            pose: self.log.position.is_some() && self.log.orientation.is_some(),
        }
    }

    /// The row read last (0-based), for messages.
    pub fn row(&self) -> usize {
        self.next.saturating_sub(1)
    }

    /// The sample of row `i`, checked as the CSV reader checks a row (finite
    /// numbers, increasing times, plausible magnitudes, unit quaternions).
    fn sample(&mut self, i: usize) -> anyhow::Result<Sample> {
        let time_secs = self.log.t[i];
        if !time_secs.is_finite() {
            anyhow::bail!("{ARRAYS_NAME}: t[{i}] is {time_secs}; give finite times (drop the rows with NaN first)");
        }
        if time_secs <= self.previous_time {
            anyhow::bail!(
                "{ARRAYS_NAME}: t[{i}] = {time_secs} s is not after t[{}] = {} s; times must increase strictly \
                 (sort the rows by time and drop repeated times)",
                i - 1,
                self.previous_time
            );
        }
        self.previous_time = time_secs;
        const WRENCH: [&str; 6] = ["fx", "fy", "fz", "tx", "ty", "tz"];
        let w = &self.log.wrench[6 * i..6 * i + 6];
        for (k, (&v, name)) in w.iter().zip(WRENCH).enumerate() {
            let (limit, unit) = if k < 3 {
                (MAX_FORCE_N, "N")
            } else {
                (MAX_TORQUE_NM, "N*m")
            };
            if !v.is_finite() {
                anyhow::bail!(
                    "{ARRAYS_NAME}: wrench[{i}, {k}] ({name}) is {v}; give finite values (drop the rows with NaN first)"
                );
            }
            if v.abs() > limit {
                anyhow::bail!(
                    "{ARRAYS_NAME}: wrench[{i}, {k}] ({name}) is {v} {unit}, beyond any sensor's range ({limit:e} {unit}); \
                     check the units (N and N*m)"
                );
            }
        }
        let wrench = Wrench::new(Vector3::new(w[0], w[1], w[2]), Vector3::new(w[3], w[4], w[5]));
        let world_from_sensor = match self.log.orientation {
            None => None,
            Some(q) => {
                let q = &q[4 * i..4 * i + 4];
                let quaternion = Quaternion::new(q[0], q[1], q[2], q[3]);
                let norm = quaternion.norm();
                if (norm - 1.0).abs() > QUATERNION_NORM_TOLERANCE || norm.is_nan() {
                    anyhow::bail!(
                        "{ARRAYS_NAME}: orientation[{i}] has norm {norm}, not 1 (within {QUATERNION_NORM_TOLERANCE}); give \
                         the unit quaternion qw, qx, qy, qz of world_from_sensor"
                    );
                }
                // A quaternion that is unit to rounding (read_log's output:
                // normalised once already) is kept as it is, so that it
                // locates exactly as the file it was read from; normalising
                // again could move its last bits.
                Some(if (norm - 1.0).abs() <= UNIT_NORM_ROUNDING {
                    UnitQuaternion::new_unchecked(quaternion)
                } else {
                    UnitQuaternion::from_quaternion(quaternion)
                })
            }
        };
        let vector = |name: &str, values: Option<&[f64]>| -> anyhow::Result<Option<Vector3<f64>>> {
            let Some(values) = values else { return Ok(None) };
            let v = &values[3 * i..3 * i + 3];
            if let Some(k) = v.iter().position(|x| !x.is_finite()) {
                anyhow::bail!(
                    "{ARRAYS_NAME}: {name}[{i}, {k}] is {}; give finite values (drop the rows with NaN first)",
                    v[k]
                );
            }
            Ok(Some(Vector3::new(v[0], v[1], v[2])))
        };
        let sensor_position_in_world = vector("position", self.log.position)?.map(nalgebra::Point3::from);
        let imu = match (vector("accel", self.log.accel)?, vector("gyro", self.log.gyro)?) {
            (Some(a), Some(w)) => Some(ImuReading {
                specific_force_in_sensor: a,
                angular_velocity_in_sensor: w,
            }),
            _ => None,
        };
        Ok(Sample {
            time_secs,
            wrench,
            world_from_sensor,
            sensor_position_in_world,
            imu,
        })
    }
}

impl Iterator for ArrayInput<'_> {
    type Item = anyhow::Result<Sample>;

    fn next(&mut self) -> Option<Self::Item> {
        let i = self.next;
        if i >= self.log.t.len() {
            return None;
        }
        self.next += 1;
        Some(self.sample(i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log<'a>(t: &'a [f64], wrench: &'a [f64]) -> ArrayLog<'a> {
        ArrayLog {
            t,
            wrench,
            orientation: None,
            position: None,
            accel: None,
            gyro: None,
        }
    }

    #[test]
    fn rows_become_samples_and_bad_rows_are_named() {
        let t = [0.0, 0.001];
        let w = [1.0, 2.0, 3.0, 0.1, 0.2, 0.3, 1.0, 2.0, 3.0, 0.1, 0.2, f64::NAN];
        let mut input = ArrayInput::new(log(&t, &w)).unwrap();
        let first = input.next().unwrap().unwrap();
        assert_eq!(first.wrench.force, Vector3::new(1.0, 2.0, 3.0));
        assert_eq!(first.wrench.torque, Vector3::new(0.1, 0.2, 0.3));
        let err = input.next().unwrap().unwrap_err().to_string();
        assert!(err.contains("wrench[1, 5] (tz) is NaN"), "{err}");
        assert!(input.next().is_none());
    }

    #[test]
    fn shapes_and_times_are_checked() {
        let err = ArrayInput::new(log(&[0.0, 1.0], &[0.0; 6])).unwrap_err().to_string();
        assert!(err.contains("wrench has 6 values, not 6 per time (2 times)"), "{err}");
        let mut input = ArrayInput::new(log(&[1.0, 1.0], &[0.0; 12])).unwrap();
        assert!(input.next().unwrap().is_ok());
        let err = input.next().unwrap().unwrap_err().to_string();
        assert!(err.contains("t[1] = 1 s is not after t[0] = 1 s"), "{err}");
    }
}
