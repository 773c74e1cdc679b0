//! Sensor models: what a real six-axis F/T sensor does to the true wrench.
//!
//! # Measurement model
//! For the true wrench `w(t)` on the tool (contact + gravity + inertia, sensor
//! frame) the reported sample is
//!
//! ```text
//! y = Q( sat( LP( (I + C) w + b + d t + n ) + spike ) )
//! ```
//!
//! with `C` a small cross-talk matrix (off-diagonal, within the force block
//! and within the torque block: the calibration matrix is never perfect),
//! `b` a constant bias (offset of the unloaded sensor), `d` a slow linear
//! drift, `n` white Gaussian noise with per-axis standard deviations, `LP`
//! an optional first-order low-pass (anti-alias) filter, `sat` the clamp to
//! the calibrated range, and `Q` the rounding to the interface's counts.
//!
//! # Presets (datasheet figures)
//! ATI publishes a per-axis "resolution" for each calibration; it is treated
//! here as the one-sigma noise of one sample (see `docs/simulator.md` for why).
//!
//! | preset  | calibration   | range F (x,y / z) N | range T N·m | noise F N | noise T N·m  | counts          | default rate |
//! |---------|---------------|---------------------|-------------|-----------|--------------|-----------------|--------------|
//! | nano17  | SI-25-0.25    | 25 / 35             | 0.25        | 1/320     | 1/64000      | 1e6 per N, N·m  | 1000 Hz      |
//! | mini45  | SI-145-5      | 145 / 290           | 5           | 1/16      | 1/752        | 1e6 per N, N·m  | 1000 Hz      |
//! | gamma   | SI-130-10     | 130 / 400           | 10          | 1/40      | 1/800        | 1e6 per N, N·m  | 1000 Hz      |
//! | ft300   | Robotiq FT 300| 300 / 300           | 30          | 0.1       | 0.005 (z 0.003) | 100 per N, 1000 per N·m | 100 Hz |
//!
//! ATI counts are those of the Net F/T (counts per unit 1 000 000, RDT over
//! UDP, up to 7000 Hz); the FT 300 streams 16-bit integers `F·100` and
//! `M·1000` at 100 Hz.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};

/// The settings of one sensor: datasheet figures plus the error model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorModel {
    /// Preset name (`nano17`, `mini45`, `gamma`, `ft300`) or a custom label.
    pub name: String,
    /// What the preset stands for (model and calibration).
    pub description: String,
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// One-sigma white noise per force axis (N).
    pub force_noise_std_n: Vector3<f64>,
    /// One-sigma white noise per torque axis (N·m).
    #[serde(rename = "torque_noise_std_nm")]
    pub torque_noise_std_n_m: Vector3<f64>,
    /// Output counts per newton (the quantisation step is its inverse); 0 for none.
    pub counts_per_force: f64,
    /// Output counts per newton-metre; 0 for none.
    pub counts_per_torque: f64,
    /// Calibrated range per force axis (N): values saturate at `±range`.
    pub force_range_n: Vector3<f64>,
    /// Calibrated range per torque axis (N·m).
    #[serde(rename = "torque_range_nm")]
    pub torque_range_n_m: Vector3<f64>,
    /// Largest off-diagonal cross-talk coefficient (fraction, e.g. 0.001);
    /// each coefficient is drawn uniformly in `±cross_talk` per run.
    pub cross_talk: f64,
    /// One-sigma spread of the constant force bias drawn per run (N); 0 for none.
    pub bias_force_std_n: f64,
    /// One-sigma spread of the constant torque bias drawn per run (N·m).
    #[serde(rename = "bias_torque_std_nm")]
    pub bias_torque_std_n_m: f64,
    /// Largest drift rate per force axis (N/s), drawn uniformly in `±` per run.
    pub drift_force_n_per_s: f64,
    /// Largest drift rate per torque axis (N·m/s).
    pub drift_torque_nm_per_s: f64,
    /// Cut-off of the first-order low-pass filter (Hz), `None` for none.
    pub low_pass_hz: Option<f64>,
    /// Seed of this unit's cross-talk matrix (a property of one physical
    /// sensor's calibration); `None`: drawn anew from each run's seed.
    #[serde(default)]
    pub unit_seed: Option<u64>,
}

/// The names of the sensor presets.
pub const SENSOR_PRESETS: [&str; 4] = ["nano17", "mini45", "gamma", "ft300"];

impl SensorModel {
    /// A sensor preset by name (see the module table).
    ///
    /// # Errors
    /// [`SimError::UnknownSensor`] for another name.
    pub fn preset(name: &str) -> Result<Self> {
        let lower = name.to_ascii_lowercase();
        let model = match lower.as_str() {
            "nano17" => Self::ati(
                "nano17",
                "ATI Nano17, calibration SI-25-0.25 (Net F/T)",
                Vector3::new(25.0, 25.0, 35.0),
                0.25,
                1.0 / 320.0,
                1.0 / 64_000.0,
            ),
            "mini45" => Self::ati(
                "mini45",
                "ATI Mini45, calibration SI-145-5 (Net F/T)",
                Vector3::new(145.0, 145.0, 290.0),
                5.0,
                1.0 / 16.0,
                1.0 / 752.0,
            ),
            "gamma" => Self::ati(
                "gamma",
                "ATI Gamma, calibration SI-130-10 (Net F/T)",
                Vector3::new(130.0, 130.0, 400.0),
                10.0,
                1.0 / 40.0,
                1.0 / 800.0,
            ),
            "ft300" => {
                let force_std = 0.1;
                let torque_std = Vector3::new(0.005, 0.005, 0.003);
                Self {
                    name: "ft300".into(),
                    description: "Robotiq FT 300 (Modbus stream, 100 Hz, F*100 and M*1000 as 16-bit integers)".into(),
                    rate_hz: 100.0,
                    force_noise_std_n: Vector3::repeat(force_std),
                    torque_noise_std_n_m: torque_std,
                    counts_per_force: 100.0,
                    counts_per_torque: 1000.0,
                    force_range_n: Vector3::repeat(300.0),
                    torque_range_n_m: Vector3::repeat(30.0),
                    cross_talk: 0.001,
                    bias_force_std_n: 0.01 * 300.0,
                    bias_torque_std_n_m: 0.01 * 30.0,
                    drift_force_n_per_s: 0.05 * force_std,
                    drift_torque_nm_per_s: 0.05 * torque_std.x,
                    low_pass_hz: None,
                    unit_seed: None,
                }
            }
            _ => {
                return Err(SimError::UnknownSensor {
                    name: name.to_string(),
                    known: SENSOR_PRESETS.join(", "),
                });
            }
        };
        Ok(model)
    }

    fn ati(
        name: &str,
        description: &str,
        force_range_n: Vector3<f64>,
        torque_range_n_m: f64,
        force_std_n: f64,
        torque_std_n_m: f64,
    ) -> Self {
        Self {
            name: name.into(),
            description: description.into(),
            rate_hz: 1000.0,
            force_noise_std_n: Vector3::repeat(force_std_n),
            torque_noise_std_n_m: Vector3::repeat(torque_std_n_m),
            counts_per_force: 1_000_000.0,
            counts_per_torque: 1_000_000.0,
            force_range_n,
            torque_range_n_m: Vector3::repeat(torque_range_n_m),
            cross_talk: 0.001,
            // 1 % of the x range: the offset of an unloaded, un-tared sensor.
            bias_force_std_n: 0.01 * force_range_n.x,
            bias_torque_std_n_m: 0.01 * torque_range_n_m,
            // 5 % of the noise per second: a slow thermal drift.
            drift_force_n_per_s: 0.05 * force_std_n,
            drift_torque_nm_per_s: 0.05 * torque_std_n_m,
            low_pass_hz: None,
            unit_seed: None,
        }
    }

    /// The same sensor with no bias, drift or cross-talk (an ideal
    /// calibration: only noise, range and quantisation remain).
    pub fn ideal_calibration(mut self) -> Self {
        self.cross_talk = 0.0;
        self.bias_force_std_n = 0.0;
        self.bias_torque_std_n_m = 0.0;
        self.drift_force_n_per_s = 0.0;
        self.drift_torque_nm_per_s = 0.0;
        self
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] naming the field at fault.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &'static str, value: String, reason: &'static str| {
            Err(SimError::InvalidSetting { field, value, reason })
        };
        if !(self.rate_hz.is_finite() && (MIN_RATE_HZ..=MAX_RATE_HZ).contains(&self.rate_hz)) {
            return bad("rate_hz", self.rate_hz.to_string(), RATE_REASON);
        }
        let positive = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite() && *x > 0.0);
        if !positive(&self.force_noise_std_n) || !positive(&self.torque_noise_std_n_m) {
            return bad(
                "noise_std",
                format!("{:?} / {:?}", self.force_noise_std_n, self.torque_noise_std_n_m),
                "noise standard deviations must be finite and > 0",
            );
        }
        if !positive(&self.force_range_n) || !positive(&self.torque_range_n_m) {
            return bad("range", String::new(), "ranges must be finite and > 0");
        }
        for (field, v) in [
            ("counts_per_force", self.counts_per_force),
            ("counts_per_torque", self.counts_per_torque),
            ("bias_force_std_n", self.bias_force_std_n),
            ("bias_torque_std_nm", self.bias_torque_std_n_m),
            ("drift_force_n_per_s", self.drift_force_n_per_s),
            ("drift_torque_nm_per_s", self.drift_torque_nm_per_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(field, v.to_string(), "must be finite and >= 0");
            }
        }
        if !(self.cross_talk.is_finite() && (0.0..0.1).contains(&self.cross_talk)) {
            return bad("cross_talk", self.cross_talk.to_string(), "must be in [0, 0.1)");
        }
        if let Some(fc) = self.low_pass_hz
            && !(fc.is_finite() && fc > 0.0 && fc < 0.5 * self.rate_hz)
        {
            return bad(
                "low_pass_hz",
                fc.to_string(),
                "must be > 0 and below half the sample rate",
            );
        }
        Ok(())
    }

    /// The coefficient `a` of the low-pass `y_k = a y_(k-1) + (1 - a) x_k`
    /// (`a = exp(-2π fc / rate)`), 0 without a filter.
    pub fn low_pass_coefficient(&self) -> f64 {
        match self.low_pass_hz {
            Some(fc) => libm::exp(-2.0 * std::f64::consts::PI * fc / self.rate_hz),
            None => 0.0,
        }
    }

    /// Standard deviations (force N, torque N·m) of the reported noise: the
    /// white noise, reduced by the low-pass filter by `√((1-a)/(1+a))`, plus
    /// the rounding error of the quantisation (variance `step²/12`).
    pub fn effective_noise_std(&self) -> (Vector3<f64>, Vector3<f64>) {
        let a = self.low_pass_coefficient();
        let filter_gain = ((1.0 - a) / (1.0 + a)).sqrt();
        let combine = |std: &Vector3<f64>, counts: f64| {
            let q = if counts > 0.0 {
                1.0 / (12.0 * counts * counts)
            } else {
                0.0
            };
            std.map(|s| ((s * filter_gain).powi(2) + q).sqrt())
        };
        (
            combine(&self.force_noise_std_n, self.counts_per_force),
            combine(&self.torque_noise_std_n_m, self.counts_per_torque),
        )
    }

    /// The effective noise as a core [`ftloc_core::NoiseModel`] (per-axis,
    /// independent), the model the estimators should be given.
    ///
    /// # Errors
    /// Never for a validated model.
    pub fn noise_model(&self) -> Result<ftloc_core::NoiseModel> {
        let (f, m) = self.effective_noise_std();
        ftloc_core::NoiseModel::per_axis(f, m).map_err(SimError::Core)
    }
}

/// Lowest accepted sample rate (Hz).
pub const MIN_RATE_HZ: f64 = 10.0;
/// Highest accepted sample rate (Hz).
pub const MAX_RATE_HZ: f64 = 20_000.0;
const RATE_REASON: &str = "the sample rate must be between 10 and 20000 Hz (real sensors: 100 Hz to 7 kHz)";

/// The error terms drawn for one run: the "instance" of a sensor model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorInstance {
    /// Constant force bias (N).
    pub bias_force_n: Vector3<f64>,
    /// Constant torque bias (N·m).
    #[serde(rename = "bias_torque_nm")]
    pub bias_torque_n_m: Vector3<f64>,
    /// Force drift rate (N/s).
    pub drift_force_n_per_s: Vector3<f64>,
    /// Torque drift rate (N·m/s).
    pub drift_torque_nm_per_s: Vector3<f64>,
    /// `I + C` applied to the force (rows: reported axes; JSON row by row).
    #[serde(with = "rows")]
    pub force_gain: Matrix3<f64>,
    /// `I + C` applied to the torque (JSON row by row).
    #[serde(with = "rows")]
    pub torque_gain: Matrix3<f64>,
}

impl SensorInstance {
    /// Draws bias, drift and cross-talk from `rng`.
    pub fn draw(model: &SensorModel, rng: &mut crate::rng::Rng) -> Self {
        let normal3 = |rng: &mut crate::rng::Rng, s: f64| Vector3::new(rng.normal(), rng.normal(), rng.normal()) * s;
        let uniform3 = |rng: &mut crate::rng::Rng, s: f64| {
            Vector3::new(
                rng.uniform_range(-s, s),
                rng.uniform_range(-s, s),
                rng.uniform_range(-s, s),
            )
        };
        let gain = |rng: &mut crate::rng::Rng| {
            let mut g = Matrix3::identity();
            for r in 0..3 {
                for c in 0..3 {
                    if r != c {
                        g[(r, c)] = rng.uniform_range(-model.cross_talk, model.cross_talk);
                    }
                }
            }
            g
        };
        let bias_force_n = normal3(rng, model.bias_force_std_n);
        let bias_torque_n_m = normal3(rng, model.bias_torque_std_n_m);
        let drift_force_n_per_s = uniform3(rng, model.drift_force_n_per_s);
        let drift_torque_nm_per_s = uniform3(rng, model.drift_torque_nm_per_s);
        let mut unit_rng = model
            .unit_seed
            .map(|s| crate::rng::Rng::stream(s, "sensor-unit/cross-talk"));
        let gain_rng = unit_rng.as_mut().unwrap_or(rng);
        let force_gain = gain(gain_rng);
        let torque_gain = gain(gain_rng);
        Self {
            bias_force_n,
            bias_torque_n_m,
            drift_force_n_per_s,
            drift_torque_nm_per_s,
            force_gain,
            torque_gain,
        }
    }
}

/// Serialises a 3×3 matrix as three rows.
mod rows {
    use nalgebra::Matrix3;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(m: &Matrix3<f64>, s: S) -> Result<S::Ok, S::Error> {
        let rows: [[f64; 3]; 3] = std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)]));
        rows.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Matrix3<f64>, D::Error> {
        let rows = <[[f64; 3]; 3]>::deserialize(d)?;
        Ok(Matrix3::from_fn(|r, c| rows[r][c]))
    }
}

/// Rounds `x` to the interface's counts: `round(x · counts) / counts`
/// (division rather than multiplication by the step, so that 0.35 N prints
/// as `0.35`).
pub fn quantise(x: f64, counts_per_unit: f64) -> f64 {
    if counts_per_unit > 0.0 {
        (x * counts_per_unit).round() / counts_per_unit
    } else {
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_is_valid() {
        for name in SENSOR_PRESETS {
            SensorModel::preset(name).unwrap().validate().unwrap();
        }
        assert!(matches!(
            SensorModel::preset("nano18"),
            Err(SimError::UnknownSensor { name, .. }) if name == "nano18"
        ));
    }

    #[test]
    fn quantisation_gives_short_decimals() {
        assert_eq!(quantise(0.35012, 100.0).to_string(), "0.35");
        assert_eq!(quantise(-1.2344, 1000.0).to_string(), "-1.234");
    }
}
