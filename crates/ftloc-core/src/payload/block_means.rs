//! Block means of a free motion measured by an IMU: the rows of the payload
//! fit ([`super::dynamic`]) with no differentiator in them.
//!
//! # Why
//! The fit needs the angular acceleration `α`; an IMU gives `ω`. A
//! differentiator (the centred Savitzky-Golay filter of [`crate::motion`])
//! smooths: its `α̂` is `α` seen through a low-pass, while the torque it is
//! regressed against is not, so the inertia comes out too large by the
//! filter's attenuation of the motion's band (about `(M Δt)² ⟨α̈, α⟩ /
//! (10 ⟨α, α⟩)` for a half window `M Δt`: over 1 % for 0.5 s minimum-jerk
//! turns with a 50 ms window, measured by `scripts/indep_motion.py`).
//!
//! # Method
//! Filter both sides of `w = A(γ, ω, α) θ + n` alike, with a filter whose
//! effect on `α` is known exactly: the time average over a block
//! `[t₀, t₁]` of `block_secs`. `A` is linear in `α`,
//! `A(γ, ω, α) = A(γ, ω, 0) + Aα(α)`, and the mean of `α` over the block is
//! `(ω(t₁) − ω(t₀)) / (t₁ − t₀)` exactly, so
//!
//! ```text
//! mean(w) = [ mean(A(γ, ω, 0)) + Aα((ω₁ − ω₀) / (t₁ − t₀)) ] θ + mean(n)
//! ```
//!
//! holds for the block with no approximation but the trapezoidal rule of
//! the means (error `O(Δt² ẍ)`, 10⁻⁶ of the signal at 1 kHz). The products
//! in `A(γ, ω, 0)` (`[ω]×[ω]×`, `[ω]× L(ω)`) are formed per reading before
//! averaging. Blocks do not overlap, so their noise is independent: a
//! block's mean has the noise covariance `Σ / n_eff`, `n_eff = (Σ wⱼ)² /
//! Σ wⱼ²` for its trapezoidal weights `wⱼ`, and its `α` the noise
//! `2 σ_g² / (t₁ − t₀)²` from the gyro's white noise `σ_g` at the two ends,
//! which [`DynamicCalibration::push_mean`] corrects for (errors in
//! variables, as for the accelerometer). The gyro noise's second-order
//! effect on the products (`σ_g²` against `|ω|²`, 10⁻⁶) is not corrected.
//! A gap longer than `max_gap_secs` ends the block without a row; a last
//! block shorter than `block_secs` gives none.
//!
//! # From a pose
//! With the sensor's pose (`R = world_from_sensor`, origin `p`) instead of
//! an IMU, `γ = Rᵀ g − Rᵀ p̈` needs the second derivative of the position,
//! whose smoothing errs where the acceleration bends (the ends of a
//! minimum-jerk move). Integration by parts removes it from the block
//! mean: with the sensor-frame velocity `v = Rᵀ ṗ` and `Ṙ = R [ω]×`,
//!
//! ```text
//! mean(Rᵀ p̈) = (v(t₁) − v(t₀)) / (t₁ − t₀) + mean(ω × v)
//! ```
//!
//! so a block needs first derivatives only (`ω = 2 Im(q* q̇)` and `ṗ`), from
//! a short centred differentiator ([`PoseReadings`], 11 readings at 1 kHz)
//! whose error is negligible. Each reading contributes
//! `Rᵀ g − ω × v` to `mean(γ)`, the block's ends `−Δv / (t₁ − t₀)`. The
//! velocity's and the angular velocity's noise at the two ends go into the
//! row's errors-in-variables corrections as the gyro's does.
//!
//! # References
//! * M. Gautier, "Dynamic identification of robots with power model",
//!   ICRA 1997 (the same filter on the measurements and the regressor).
//! * W. A. Fuller, *Measurement Error Models*, Wiley 1987, ch. 2 (the
//!   corrected normal equations).

use nalgebra::{SMatrix, SVector, Vector3};

use super::dynamic::{DynamicCalibration, P, RowNoise};
use crate::motion::{Differentiator, Kinematics};
use crate::sample::{ImuReading, Sample};
use crate::wrench::Wrench;

/// What a block needs of one reading's motion (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionReading {
    /// The reading's part of the gravito-inertial acceleration `γ` (m/s²,
    /// sensor frame): the accelerometer's `−(a − g)` whole, or `Rᵀ g − ω × v`
    /// from a pose.
    pub gravito_inertial_part_in_sensor: Vector3<f64>,
    /// Angular velocity (rad/s, sensor frame).
    pub angular_velocity_in_sensor: Vector3<f64>,
    /// Velocity of the sensor origin in the sensor frame, `Rᵀ ṗ` (m/s);
    /// zero with an IMU (its `γ` needs no boundary term).
    pub velocity_in_sensor: Vector3<f64>,
}

impl MotionReading {
    /// The reading of an IMU at the sensor origin.
    pub fn from_imu(imu: &ImuReading) -> Self {
        Self {
            gravito_inertial_part_in_sensor: -imu.specific_force_in_sensor,
            angular_velocity_in_sensor: imu.angular_velocity_in_sensor,
            velocity_in_sensor: Vector3::zeros(),
        }
    }
}

/// White noise of a [`MotionReading`]'s parts, per axis (standard
/// deviations; zero: none).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReadingNoise {
    /// Of `gravito_inertial_part_in_sensor` (m/s²).
    pub gravito_inertial_sd: Vector3<f64>,
    /// Of `angular_velocity_in_sensor` (rad/s).
    pub angular_velocity_sd: Vector3<f64>,
    /// Of `velocity_in_sensor` (m/s).
    pub velocity_sd: Vector3<f64>,
}

/// One row of the fit: the means over a block.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockMean {
    /// Mean wrench reading `(f, τ)` (N, N·m).
    pub wrench: SVector<f64, 6>,
    /// Mean regressor, with the exact mean angular acceleration.
    pub regressor: SMatrix<f64, 6, P>,
    /// `(Σ wⱼ)² / Σ wⱼ²`: the block's noise is the reading's over this.
    pub information: f64,
    /// Variances of the noise in the row's regressor inputs.
    pub noise: RowNoise,
    /// Mean kinematics (for the excitation figures).
    pub kinematics: Kinematics,
    /// Readings in the block.
    pub samples: usize,
}

impl BlockMean {
    /// Adds this row to `fit` ([`DynamicCalibration::push_mean`]).
    pub fn push_into(&self, fit: &mut DynamicCalibration) {
        fit.push_mean(
            &self.wrench,
            &self.regressor,
            self.information,
            &self.noise,
            &self.kinematics,
            self.samples,
        );
    }
}

/// The reading of a block so far: the last one waits for its right-hand
/// half interval.
#[derive(Debug, Clone)]
struct Last {
    time_secs: f64,
    wrench: SVector<f64, 6>,
    regressor: SMatrix<f64, 6, P>,
    gamma: Vector3<f64>,
    omega: Vector3<f64>,
    velocity: Vector3<f64>,
    /// Trapezoidal weight gathered so far (its left half interval).
    weight: f64,
}

/// Running sums of a block.
#[derive(Debug, Clone)]
struct Sums {
    first_time_secs: f64,
    first_omega: Vector3<f64>,
    first_velocity: Vector3<f64>,
    wrench: SVector<f64, 6>,
    regressor: SMatrix<f64, 6, P>,
    gamma: Vector3<f64>,
    omega: Vector3<f64>,
    weight: f64,
    weight_sq: f64,
    samples: usize,
}

impl Sums {
    fn add(&mut self, r: &Last) {
        let w = r.weight;
        self.wrench += r.wrench * w;
        self.regressor += r.regressor * w;
        self.gamma += r.gamma * w;
        self.omega += r.omega * w;
        self.weight += w;
        self.weight_sq += w * w;
        self.samples += 1;
    }
}

/// Cuts a stream of readings with IMU data into block means (module docs);
/// O(1) per reading, no allocation.
#[derive(Debug, Clone)]
pub struct BlockMeans {
    block_secs: f64,
    max_gap_secs: f64,
    noise: ReadingNoise,
    /// `A(0, 0, 0)`: the regressor's constant (bias) columns.
    base: SMatrix<f64, 6, P>,
    sums: Option<Sums>,
    last: Option<Last>,
}

impl BlockMeans {
    /// Blocks of `block_secs`; a gap over `max_gap_secs` between readings
    /// drops the block it falls in; `noise` the readings' (for the
    /// errors-in-variables corrections).
    pub fn new(block_secs: f64, max_gap_secs: f64, noise: ReadingNoise) -> Self {
        let clean = |v: Vector3<f64>| v.map(|s| if s.is_finite() && s > 0.0 { s } else { 0.0 });
        Self {
            block_secs,
            max_gap_secs,
            noise: ReadingNoise {
                gravito_inertial_sd: clean(noise.gravito_inertial_sd),
                angular_velocity_sd: clean(noise.angular_velocity_sd),
                velocity_sd: clean(noise.velocity_sd),
            },
            base: DynamicCalibration::regressor(&Kinematics::at_rest(Vector3::zeros())),
            sums: None,
            last: None,
        }
    }

    /// Adds a reading; returns the block it completes, if any. A reading
    /// with a non-finite value is skipped; one that does not come after the
    /// previous by more than 0 and at most `max_gap_secs` starts a new block.
    pub fn push(&mut self, time_secs: f64, wrench: &Wrench, motion: &MotionReading) -> Option<BlockMean> {
        let y = wrench.to_vector();
        let gamma = motion.gravito_inertial_part_in_sensor;
        let omega = motion.angular_velocity_in_sensor;
        let velocity = motion.velocity_in_sensor;
        if !(time_secs.is_finite()
            && y.iter().all(|x| x.is_finite())
            && gamma.iter().all(|x| x.is_finite())
            && omega.iter().all(|x| x.is_finite())
            && velocity.iter().all(|x| x.is_finite()))
        {
            return None;
        }
        let k = Kinematics {
            gravito_inertial_in_sensor: gamma,
            angular_velocity_in_sensor: omega,
            angular_acceleration_in_sensor: Vector3::zeros(),
        };
        let mut reading = Last {
            time_secs,
            wrench: y,
            regressor: DynamicCalibration::regressor(&k),
            gamma,
            omega,
            velocity,
            weight: 0.0,
        };
        let Some(mut last) = self.last.take() else {
            self.start(reading);
            return None;
        };
        let dt = time_secs - last.time_secs;
        if !(dt > 0.0 && dt <= self.max_gap_secs) {
            self.start(reading);
            return None;
        }
        last.weight += dt / 2.0;
        reading.weight = dt / 2.0;
        let sums = self.sums.as_mut().expect("a block is open while a reading waits");
        sums.add(&last);
        // (A relative 1e-9 short of the length still closes: times like
        // `i · 1e-3` are not exact.)
        if time_secs - sums.first_time_secs < self.block_secs * (1.0 - 1e-9) {
            self.last = Some(reading);
            return None;
        }
        sums.add(&reading);
        let sums = self.sums.take().expect("open");
        Some(self.close(&sums, time_secs, &omega, &velocity))
    }

    fn start(&mut self, reading: Last) {
        self.sums = Some(Sums {
            first_time_secs: reading.time_secs,
            first_omega: reading.omega,
            first_velocity: reading.velocity,
            wrench: SVector::zeros(),
            regressor: SMatrix::zeros(),
            gamma: Vector3::zeros(),
            omega: Vector3::zeros(),
            weight: 0.0,
            weight_sq: 0.0,
            samples: 0,
        });
        self.last = Some(reading);
    }

    fn close(&self, s: &Sums, end_time_secs: f64, end_omega: &Vector3<f64>, end_velocity: &Vector3<f64>) -> BlockMean {
        let span = end_time_secs - s.first_time_secs;
        let alpha = (end_omega - s.first_omega) / span;
        let gamma_ends = -(end_velocity - s.first_velocity) / span;
        let ends = DynamicCalibration::regressor(&Kinematics {
            gravito_inertial_in_sensor: gamma_ends,
            angular_velocity_in_sensor: Vector3::zeros(),
            angular_acceleration_in_sensor: alpha,
        });
        let information = s.weight * s.weight / s.weight_sq;
        let square = |v: Vector3<f64>| v.component_mul(&v);
        let ends_var = 2.0 / (span * span);
        BlockMean {
            wrench: s.wrench / s.weight,
            regressor: s.regressor / s.weight + (ends - self.base),
            information,
            noise: RowNoise {
                gravito_inertial_var: square(self.noise.gravito_inertial_sd) / information
                    + square(self.noise.velocity_sd) * ends_var,
                angular_acceleration_var: square(self.noise.angular_velocity_sd) * ends_var,
            },
            kinematics: Kinematics {
                gravito_inertial_in_sensor: s.gamma / s.weight + gamma_ends,
                angular_velocity_in_sensor: s.omega / s.weight,
                angular_acceleration_in_sensor: alpha,
            },
            samples: s.samples,
        }
    }
}

/// Readings for [`BlockMeans`] from the sensor's pose: `ω = 2 Im(q* q̇)`
/// and `v = Rᵀ ṗ` by a short centred differentiator (first derivatives
/// only; module docs), each reading handed back with its motion
/// `half` readings late.
#[derive(Debug, Clone)]
pub struct PoseReadings {
    differentiator: Differentiator<7, Sample>,
    gravity_world: Vector3<f64>,
    last_quaternion: Option<nalgebra::Vector4<f64>>,
}

impl PoseReadings {
    /// A centred differentiator over `2 half + 1` readings.
    pub fn new(half: usize, gravity_world: Vector3<f64>) -> Self {
        Self {
            differentiator: Differentiator::new(half.max(1), half.max(1)),
            gravity_world,
            last_quaternion: None,
        }
    }

    /// Adds a sample (with `sensor_position_in_world` and
    /// `world_from_sensor`; `None` without them); returns an earlier one
    /// with its motion when its window is full.
    pub fn push(&mut self, sample: &Sample) -> Option<(Sample, MotionReading)> {
        let p = sample.sensor_position_in_world?;
        let x = crate::motion::pose_vector(&mut self.last_quaternion, &p, &sample.world_from_sensor?);
        let (d, s) = self.differentiator.push(sample.time_secs, x, *sample)?;
        Some((s, self.reading(&s, &d)))
    }

    /// The next of the last samples, at the end of the log.
    pub fn flush(&mut self) -> Option<(Sample, MotionReading)> {
        let (d, s) = self.differentiator.flush()?;
        Some((s, self.reading(&s, &d)))
    }

    fn reading(&self, s: &Sample, d: &crate::motion::Derivatives<7>) -> MotionReading {
        use nalgebra::{Quaternion, Vector4};
        let quat = |v: &SVector<f64, 7>| Quaternion::from(Vector4::new(v[3], v[4], v[5], v[6]));
        let q = quat(&d.value);
        let norm = q.norm().max(f64::MIN_POSITIVE);
        let omega = (q.conjugate() * quat(&d.first)).imag() * (2.0 / (norm * norm));
        let r = s.world_from_sensor.expect("a pose sample");
        let velocity = r.inverse_transform_vector(&Vector3::new(d.first[0], d.first[1], d.first[2]));
        MotionReading {
            gravito_inertial_part_in_sensor: r.inverse_transform_vector(&self.gravity_world) - omega.cross(&velocity),
            angular_velocity_in_sensor: omega,
            velocity_in_sensor: velocity,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::payload::Payload;
    use nalgebra::{Matrix3, UnitQuaternion};

    /// A tool turning about all three axes at three frequencies near
    /// `f_hz`: the reading is the payload model's, exact.
    fn reading(p: &Payload, t: f64, f_hz: f64) -> (Wrench, ImuReading) {
        let tau = 2.0 * std::f64::consts::PI;
        let (f1, f2, f3) = (f_hz, 1.37 * f_hz, 0.71 * f_hz);
        let (a1, a2, a3) = (2.5, 2.0, 1.5);
        let omega = Vector3::new(
            a1 * (tau * f1 * t).sin(),
            a2 * (tau * f2 * t + 1.0).sin(),
            a3 * (tau * f3 * t).cos(),
        );
        let alpha = Vector3::new(
            a1 * tau * f1 * (tau * f1 * t).cos(),
            a2 * tau * f2 * (tau * f2 * t + 1.0).cos(),
            -a3 * tau * f3 * (tau * f3 * t).sin(),
        );
        let (s, c) = (tau * 0.3 * t).sin_cos();
        let rot = UnitQuaternion::from_scaled_axis(Vector3::new(0.7 * s, 0.4 * c, 0.1 * t));
        let gamma = rot.inverse_transform_vector(&crate::payload::STANDARD_GRAVITY_WORLD)
            + Vector3::new(0.3 * c, 0.0, -0.2 * s);
        let k = Kinematics {
            gravito_inertial_in_sensor: gamma,
            angular_velocity_in_sensor: omega,
            angular_acceleration_in_sensor: alpha,
        };
        let w = p.inertial_wrench(&k);
        (
            w,
            ImuReading {
                specific_force_in_sensor: -gamma,
                angular_velocity_in_sensor: omega,
            },
        )
    }

    fn tool() -> Payload {
        Payload {
            mass_kg: 1.3,
            com_m: nalgebra::Point3::new(0.006, -0.004, 0.078),
            force_bias_n: Vector3::new(0.1, -0.2, 0.3),
            torque_bias_n_m: Vector3::new(0.01, 0.0, -0.02),
            gravity_world: crate::payload::STANDARD_GRAVITY_WORLD,
            inertia_kgm2: Some(Matrix3::new(
                2.0e-3, 1.0e-4, -5.0e-5, 1.0e-4, 1.6e-3, 2.0e-4, -5.0e-5, 2.0e-4, 2.4e-3,
            )),
        }
    }

    /// `θ = (m, m c, I_o (xx, xy, xz, yy, yz, zz), f_b, τ_b)`.
    fn theta(p: &Payload) -> SVector<f64, P> {
        let io = p.inertia_about_origin().expect("inertia");
        let mc = p.com_m.coords * p.mass_kg;
        let mut t = SVector::<f64, P>::zeros();
        t[0] = p.mass_kg;
        t.fixed_rows_mut::<3>(1).copy_from(&mc);
        for (i, (r, c)) in [(0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)].into_iter().enumerate() {
            t[4 + i] = io[(r, c)];
        }
        t.fixed_rows_mut::<3>(10).copy_from(&p.force_bias_n);
        t.fixed_rows_mut::<3>(13).copy_from(&p.torque_bias_n_m);
        t
    }

    #[test]
    fn a_block_mean_satisfies_the_model_exactly() {
        // Fast turns (2 Hz) and a long block (100 ms): a differentiator
        // would be off by percent, the block mean by the trapezoidal rule only.
        let p = tool();
        let theta = theta(&p);
        let mut blocks = BlockMeans::new(0.1, 0.01, ReadingNoise::default());
        let mut n = 0;
        for i in 0..2000 {
            let t = i as f64 * 1e-3;
            let (w, imu) = reading(&p, t, 2.0);
            if let Some(b) = blocks.push(t, &w, &MotionReading::from_imu(&imu)) {
                let predicted = b.regressor * theta;
                let err = (predicted - b.wrench).abs().max();
                assert!(err < 2e-5 * b.wrench.abs().max(), "block {n}: error {err:e}");
                assert_eq!(b.samples, 101);
                assert!((b.information - 100.0).abs() < 0.6, "{}", b.information);
                n += 1;
            }
        }
        assert_eq!(n, 2000 / 101);
    }

    #[test]
    fn a_gap_drops_its_block_and_starts_another() {
        let p = tool();
        let mut blocks = BlockMeans::new(0.05, 0.005, ReadingNoise::default());
        let mut starts = Vec::new();
        let mut t = 0.0;
        for i in 0..300 {
            t += if i == 120 { 0.02 } else { 1e-3 };
            let (w, imu) = reading(&p, t, 1.0);
            if let Some(b) = blocks.push(t, &w, &MotionReading::from_imu(&imu)) {
                starts.push(b.samples);
            }
        }
        // 0..119: two full blocks of 51, then 18 readings lost to the gap;
        // from 120: 180 readings make three blocks of 51.
        assert_eq!(starts, vec![51, 51, 51, 51, 51]);
    }

    #[test]
    fn the_fit_from_block_means_recovers_the_inertia() {
        let p = tool();
        let noise = crate::NoiseModel::isotropic(0.05, 0.001).expect("noise");
        let mut fit = DynamicCalibration::new(&noise, Vector3::new(0.0, 0.0, -9.80665)).expect("fit");
        let mut blocks = BlockMeans::new(0.05, 0.01, ReadingNoise::default());
        for i in 0..20_000 {
            let t = i as f64 * 1e-3;
            let (w, imu) = reading(&p, t, 1.3);
            if let Some(b) = blocks.push(t, &w, &MotionReading::from_imu(&imu)) {
                b.push_into(&mut fit);
            }
        }
        let r = fit.finish().expect("fit");
        let got = r
            .payload
            .inertia_kgm2
            .unwrap_or_else(|| panic!("{:?}", r.not_identified));
        let want = p.inertia_kgm2.expect("set");
        assert!((got - want).abs().max() < 1e-7, "{got} vs {want}");
        assert!((r.payload.mass_kg - 1.3).abs() < 1e-6);
    }

    /// A pose `R = Rz(a) Rx(b)`, `p` on a Lissajous curve, with exact
    /// kinematics: the sample (pose, the wrench of `p`) at `t`.
    fn pose_sample(p: &Payload, t: f64) -> Sample {
        let (ad, add) = (1.32 * (1.1 * t).cos(), -1.452 * (1.1 * t).sin());
        let a = 1.2 * (1.1 * t).sin();
        let (bd, bdd) = (-1.53 * (1.7 * t).sin(), -2.601 * (1.7 * t).cos());
        let b = 0.9 * (1.7 * t).cos();
        let rz = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a);
        let rx = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), b);
        let r = rz * rx;
        let (ez, ex) = (Vector3::z(), Vector3::x());
        let spin = rx.inverse_transform_vector(&(ez * ad));
        let omega = spin + ex * bd;
        let alpha = rx.inverse_transform_vector(&(ez * add)) - (ex * bd).cross(&spin) + ex * bdd;
        let pos = Vector3::new(0.2 * (0.8 * t).sin(), 0.15 * (1.3 * t).cos(), 0.1 * (0.5 * t).sin());
        let acc = Vector3::new(
            -0.128 * (0.8 * t).sin(),
            -0.2535 * (1.3 * t).cos(),
            -0.025 * (0.5 * t).sin(),
        );
        let gamma = r.inverse_transform_vector(&(p.gravity_world - acc));
        let w = p.inertial_wrench(&Kinematics {
            gravito_inertial_in_sensor: gamma,
            angular_velocity_in_sensor: omega,
            angular_acceleration_in_sensor: alpha,
        });
        let mut s = Sample::new(t, w).with_orientation(r);
        s.sensor_position_in_world = Some(nalgebra::Point3::from(pos));
        s
    }

    #[test]
    fn the_fit_from_a_pose_recovers_every_parameter() {
        let p = tool();
        let noise = crate::NoiseModel::isotropic(0.05, 0.001).expect("noise");
        let mut fit = DynamicCalibration::new(&noise, p.gravity_world).expect("fit");
        let mut readings = PoseReadings::new(5, p.gravity_world);
        let mut blocks = BlockMeans::new(0.1, 0.01, ReadingNoise::default());
        let mut take = |out: Option<(Sample, MotionReading)>, fit: &mut DynamicCalibration| {
            if let Some((s, r)) = out
                && let Some(b) = blocks.push(s.time_secs, &s.wrench, &r)
            {
                b.push_into(fit);
            }
        };
        for i in 0..30_000 {
            let s = pose_sample(&p, i as f64 * 1e-3);
            take(readings.push(&s), &mut fit);
        }
        while let Some(out) = readings.flush() {
            take(Some(out), &mut fit);
        }
        let r = fit.finish().expect("fit");
        let got = r
            .payload
            .inertia_kgm2
            .unwrap_or_else(|| panic!("{:?}", r.not_identified));
        let want = p.inertia_kgm2.expect("set");
        // First derivatives over 11 readings err by about the third
        // derivative times (5 ms)^2 / 10: 1e-5 of these slow motions.
        assert!((got - want).abs().max() < 1e-3 * want.abs().max(), "{got} vs {want}");
        assert!((r.payload.mass_kg - p.mass_kg).abs() < 1e-5, "{}", r.payload.mass_kg);
        assert!((r.payload.com_m - p.com_m).norm() < 1e-6, "{}", r.payload.com_m);
        assert!((r.payload.torque_bias_n_m - p.torque_bias_n_m).norm() < 1e-6);
    }
}
