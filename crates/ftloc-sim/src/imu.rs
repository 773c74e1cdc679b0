//! An inertial measurement unit at the sensor origin, as in F/T sensors
//! that carry one (Bota Systems' sensors do): what its accelerometer and
//! gyro report, in the sensor frame, for the wrist's motion.
//!
//! # Model
//! With `R = world_from_sensor`, the origin's acceleration `a` and the
//! angular velocity `ω` (sensor axes) of [`crate::motion::PoseState`], and
//! gravity `g_w` (world frame):
//!
//! ```text
//! accelerometer = a − Rᵀ g_w + n_a,          n_a ~ N(0, σ_a² I)
//! gyro          = ω + b_g + n_g,             n_g ~ N(0, σ_g² I)
//! ```
//!
//! the **specific force** (it reads `+9.81 m/s²` upward at rest, as
//! `sensor_msgs/Imu` does) and the body rate, with white Gaussian noise,
//! independent per axis and per sample, and an optional constant gyro bias
//! `b_g` (zero by default). One reading per wrench sample, at the same
//! instant.
//!
//! # Default figures
//! `σ_a = 0.02 m/s²` and `σ_g = 0.002 rad/s` per sample: the order of a
//! MEMS IMU read at about 1 kHz behind a ~100 Hz digital low-pass (noise
//! densities near 150–200 µg/√Hz and 0.01 °/s/√Hz, typical of the
//! industrial MEMS parts in wrist sensors). A unit's own figures can be set
//! in [`ImuModel`].

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use ftloc_core::ImuReading;

use crate::error::{Result, SimError};
use crate::rng::Rng;

/// Default accelerometer noise, one sigma per axis and sample (m/s²).
pub const ACCEL_NOISE_STD_MPS2: f64 = 0.02;
/// Default gyro noise, one sigma per axis and sample (rad/s).
pub const GYRO_NOISE_STD_RADPS: f64 = 0.002;

/// The IMU's error model (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ImuModel {
    /// Accelerometer white noise, one sigma per axis (m/s²).
    pub accel_noise_std_mps2: f64,
    /// Gyro white noise, one sigma per axis (rad/s).
    pub gyro_noise_std_radps: f64,
    /// Constant gyro bias (rad/s, sensor axes); zero by default.
    #[serde(default)]
    pub gyro_bias_radps: [f64; 3],
}

impl Default for ImuModel {
    /// [`ACCEL_NOISE_STD_MPS2`], [`GYRO_NOISE_STD_RADPS`], no bias.
    fn default() -> Self {
        Self {
            accel_noise_std_mps2: ACCEL_NOISE_STD_MPS2,
            gyro_noise_std_radps: GYRO_NOISE_STD_RADPS,
            gyro_bias_radps: [0.0; 3],
        }
    }
}

impl ImuModel {
    /// Whether this is the default model (for serialisation).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// The same model with a constant gyro bias (rad/s, sensor axes).
    pub fn with_gyro_bias(mut self, bias_radps: Vector3<f64>) -> Self {
        self.gyro_bias_radps = bias_radps.into();
        self
    }

    /// Checks the values.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] for a negative or non-finite figure.
    pub fn validate(&self) -> Result<()> {
        let ok = [self.accel_noise_std_mps2, self.gyro_noise_std_radps]
            .iter()
            .all(|x| x.is_finite() && *x >= 0.0)
            && self.gyro_bias_radps.iter().all(|x| x.is_finite());
        if ok {
            Ok(())
        } else {
            Err(SimError::InvalidSetting {
                field: "imu",
                value: format!("{self:?}"),
                reason: "noise figures must be finite and >= 0, the gyro bias finite",
            })
        }
    }

    /// The noise-free reading for the state (module docs; the bias
    /// included, no noise).
    pub fn ideal(
        &self,
        world_from_sensor: &UnitQuaternion<f64>,
        accel_in_sensor: &Vector3<f64>,
        omega_in_sensor: &Vector3<f64>,
        gravity_world: &Vector3<f64>,
    ) -> ImuReading {
        ImuReading {
            specific_force_in_sensor: accel_in_sensor - world_from_sensor.inverse_transform_vector(gravity_world),
            angular_velocity_in_sensor: omega_in_sensor + Vector3::from(self.gyro_bias_radps),
        }
    }

    /// The ideal reading plus one draw of the noise from `rng` (three
    /// accelerometer deviates, then three gyro deviates).
    pub fn measure(&self, ideal: &ImuReading, rng: &mut Rng) -> ImuReading {
        let mut a = ideal.specific_force_in_sensor;
        for k in 0..3 {
            a[k] += self.accel_noise_std_mps2 * rng.normal();
        }
        let mut w = ideal.angular_velocity_in_sensor;
        for k in 0..3 {
            w[k] += self.gyro_noise_std_radps * rng.normal();
        }
        ImuReading {
            specific_force_in_sensor: a,
            angular_velocity_in_sensor: w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dmath::quat_wxyz;

    #[test]
    fn at_rest_the_accelerometer_reads_one_g_upward() {
        let imu = ImuModel::default();
        let g = Vector3::new(0.0, 0.0, -9.80665);
        // Sensor z pointing down: world up is sensor -z.
        let down = quat_wxyz([0.0, 1.0, 0.0, 0.0]);
        let r = imu.ideal(&down, &Vector3::zeros(), &Vector3::zeros(), &g);
        assert_eq!(r.specific_force_in_sensor, Vector3::new(0.0, 0.0, -9.80665));
        assert_eq!(
            down.transform_vector(&r.specific_force_in_sensor),
            Vector3::new(0.0, 0.0, 9.80665)
        );
        // Accelerating upward at 1 m/s² reads more.
        let up_in_sensor = down.inverse_transform_vector(&Vector3::z());
        let r = imu.ideal(&down, &up_in_sensor, &Vector3::zeros(), &g);
        assert!((down.transform_vector(&r.specific_force_in_sensor).z - 10.80665).abs() < 1e-12);
    }

    #[test]
    fn the_gyro_bias_adds_to_the_rate() {
        let imu = ImuModel::default().with_gyro_bias(Vector3::new(0.01, 0.0, -0.02));
        let r = imu.ideal(
            &UnitQuaternion::identity(),
            &Vector3::zeros(),
            &Vector3::new(1.0, 2.0, 3.0),
            &Vector3::zeros(),
        );
        assert_eq!(r.angular_velocity_in_sensor, Vector3::new(1.01, 2.0, 2.98));
        assert!(!imu.is_default());
        assert!(ImuModel::default().is_default());
    }
}
