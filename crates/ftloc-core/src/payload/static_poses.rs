//! Static poses: the still stretches of a log, and the payload identified
//! from them (the model of [`super`]; the 10 unknowns of a tool at rest).

use nalgebra::{DMatrix, DVector, Matrix3, SymmetricEigen, UnitQuaternion, Vector3, Vector4, Vector6};

use super::{MAX_CONDITION_NUMBER, MIN_GRAVITY_SPREAD, Payload};
use crate::error::{CoreError, Result, ensure_finite};
use crate::noise::NoiseModel;
use crate::sample::Sample;
use crate::wrench::{Wrench, skew};

/// The result of [`calibrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PayloadFit {
    /// The identified payload.
    pub payload: Payload,
    /// Number of poses used.
    pub poses: usize,
    /// Condition number of the column-normalised 10-unknown design matrix
    /// (1 is perfect; large means poorly separated unknowns).
    pub condition_number: f64,
    /// RMS force residual per axis (N).
    pub residual_rms_force_n: f64,
    /// RMS torque residual per axis (N·m).
    pub residual_rms_torque_n_m: f64,
    /// Standard deviation of the mass (kg).
    pub std_mass_kg: f64,
    /// Standard deviations of the centre of mass (m); infinite when the mass
    /// is not significantly different from 0 (no centre of mass then).
    pub std_com_m: Vector3<f64>,
    /// Standard deviations of the force bias (N).
    pub std_force_bias_n: Vector3<f64>,
    /// Standard deviations of the torque bias (N·m).
    pub std_torque_bias_n_m: Vector3<f64>,
    /// RMS spread of the gravity directions along their second principal
    /// direction (fraction of `|g|`; see [`MIN_GRAVITY_SPREAD`]).
    pub gravity_spread: f64,
}

/// One static stretch of a log: the mean wrench at a fixed orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticPose {
    /// Mean wrench over the stretch (after its settling time).
    pub wrench: Wrench,
    /// Mean orientation over the stretch.
    pub world_from_sensor: UnitQuaternion<f64>,
    /// Number of samples averaged.
    pub samples: usize,
    /// Time (s) of the stretch's first sample.
    pub start_secs: f64,
    /// Time (s) of the stretch's last sample.
    pub end_secs: f64,
}

/// How [`find_static_poses`] recognises a static stretch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticPoseConfig {
    /// Shortest stretch (s) reported as a pose. Default 0 (the samples
    /// decide: `min_samples`).
    pub min_duration_secs: f64,
    /// Fewest samples averaged (after `settle_secs`) for a pose: its mean's
    /// noise is then `Σ/n`, 0.14 σ per axis at the default 50, against the
    /// signal of a tilt (`m |g| sin θ`, newtons). Default 50 (0.15 s in all
    /// at 1 kHz, 0.6 s at 100 Hz).
    pub min_samples: usize,
    /// The first part of each stretch (s) is not averaged (vibration after
    /// the motion stops). Default 0.1 s.
    pub settle_secs: f64,
    /// Largest rotation (degrees) from the stretch's first orientation.
    /// Default 0.5°.
    pub max_rotation_deg: f64,
    /// Largest distance (N) of a sample's force from the stretch's running
    /// mean. Default 0.5 N.
    pub force_tolerance_n: f64,
    /// Largest distance (N·m) of a sample's torque from the stretch's running
    /// mean. Default 0.05 N·m.
    pub torque_tolerance_n_m: f64,
}

impl Default for StaticPoseConfig {
    fn default() -> Self {
        Self {
            min_duration_secs: 0.0,
            min_samples: 50,
            settle_secs: 0.1,
            max_rotation_deg: 0.5,
            force_tolerance_n: 0.5,
            torque_tolerance_n_m: 0.05,
        }
    }
}

impl StaticPoseConfig {
    /// The defaults with the wrench tolerances set to 6 times the RMS norm
    /// of the noise (`6 √tr Σf`, `6 √tr Σm`).
    pub fn for_noise(noise: &NoiseModel) -> Self {
        Self {
            force_tolerance_n: 6.0 * noise.force_covariance().trace().sqrt(),
            torque_tolerance_n_m: 6.0 * noise.torque_covariance().trace().sqrt(),
            ..Self::default()
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] naming the bad setting.
    pub fn validate(&self) -> Result<()> {
        for (name, v, positive) in [
            ("min_duration_secs", self.min_duration_secs, false),
            ("settle_secs", self.settle_secs, false),
            ("max_rotation_deg", self.max_rotation_deg, true),
            ("force_tolerance_n", self.force_tolerance_n, true),
            ("torque_tolerance_nm", self.torque_tolerance_n_m, true),
        ] {
            if !(v.is_finite() && (v > 0.0 || (!positive && v == 0.0))) {
                return Err(CoreError::InvalidConfig {
                    name,
                    value: v.to_string(),
                    reason: if positive {
                        "must be finite and > 0"
                    } else {
                        "must be finite and >= 0"
                    },
                });
            }
        }
        if self.settle_secs >= self.min_duration_secs && self.min_duration_secs > 0.0 {
            return Err(CoreError::InvalidConfig {
                name: "settle_secs",
                value: self.settle_secs.to_string(),
                reason: "must be shorter than min_duration_secs",
            });
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy)]
struct Stretch {
    start_secs: f64,
    end_secs: f64,
    anchor: UnitQuaternion<f64>,
    count: usize,
    mean: Vector6<f64>,
    averaged: usize,
    sum_wrench: Vector6<f64>,
    sum_quaternion: Vector4<f64>,
}

impl Stretch {
    fn start(sample: &Sample, q: UnitQuaternion<f64>) -> Self {
        let mut s = Self {
            start_secs: sample.time_secs,
            end_secs: sample.time_secs,
            anchor: q,
            count: 0,
            mean: Vector6::zeros(),
            averaged: 0,
            sum_wrench: Vector6::zeros(),
            sum_quaternion: Vector4::zeros(),
        };
        s.add(sample, q, 0.0);
        s
    }

    fn add(&mut self, sample: &Sample, q: UnitQuaternion<f64>, settle_secs: f64) {
        let v = sample.wrench.to_vector();
        self.count += 1;
        self.mean += (v - self.mean) / self.count as f64;
        self.end_secs = sample.time_secs;
        if sample.time_secs - self.start_secs >= settle_secs {
            self.averaged += 1;
            self.sum_wrench += v;
            let mut c = q.into_inner().coords;
            if c.dot(&self.anchor.into_inner().coords) < 0.0 {
                c = -c;
            }
            self.sum_quaternion += c;
        }
    }

    fn fits(&self, sample: &Sample, q: &UnitQuaternion<f64>, config: &StaticPoseConfig) -> bool {
        let v = sample.wrench.to_vector();
        let d = v - self.mean;
        self.anchor.angle_to(q).to_degrees() <= config.max_rotation_deg
            && d.fixed_rows::<3>(0).norm() <= config.force_tolerance_n
            && d.fixed_rows::<3>(3).norm() <= config.torque_tolerance_n_m
    }

    fn pose(&self, config: &StaticPoseConfig) -> Option<StaticPose> {
        if self.end_secs - self.start_secs < config.min_duration_secs
            || self.averaged == 0
            || self.averaged < config.min_samples
        {
            return None;
        }
        let q = nalgebra::Quaternion::from(self.sum_quaternion / self.averaged as f64);
        Some(StaticPose {
            wrench: Wrench::from_vector(&(self.sum_wrench / self.averaged as f64)),
            world_from_sensor: UnitQuaternion::try_new(q, 1e-12).unwrap_or(self.anchor),
            samples: self.averaged,
            start_secs: self.start_secs,
            end_secs: self.end_secs,
        })
    }
}

/// Stretches of fewer samples are motion, not still stretches worth
/// reporting.
const MIN_STILL_SAMPLES: usize = 10;

/// The still stretches too short to be poses (for the message of a
/// refusal).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ShortStretches {
    /// How many.
    pub count: usize,
    /// Shortest and longest duration (s).
    pub duration_secs: (f64, f64),
    /// Fewest and most samples.
    pub samples: (usize, usize),
    /// Fewest and most samples after the settling time.
    pub averaged: (usize, usize),
}

impl ShortStretches {
    fn add(&mut self, s: &Stretch) {
        let d = s.end_secs - s.start_secs;
        if self.count == 0 {
            self.duration_secs = (d, d);
            self.samples = (s.count, s.count);
            self.averaged = (s.averaged, s.averaged);
        } else {
            self.duration_secs = (self.duration_secs.0.min(d), self.duration_secs.1.max(d));
            self.samples = (self.samples.0.min(s.count), self.samples.1.max(s.count));
            self.averaged = (self.averaged.0.min(s.averaged), self.averaged.1.max(s.averaged));
        }
        self.count += 1;
    }
}

/// Streaming static-pose finder: push samples in time order, get each pose
/// when its stretch ends. Memory is O(1).
///
/// A stretch continues while the orientation stays within
/// `max_rotation_deg` of its first sample and the wrench within the
/// tolerances of the stretch's running mean; the sample that breaks it
/// starts the next. A stretch with `min_samples` after its first
/// `settle_secs` (and at least `min_duration_secs` long) is a pose; its mean
/// skips those first `settle_secs`. The still stretches too short for a pose
/// are counted ([`StaticPoseFinder::short_stretches`]) so that a refusal can
/// say what was found. Samples without orientation end
/// the current stretch; non-finite samples are ignored.
#[derive(Debug, Clone)]
pub struct StaticPoseFinder {
    config: StaticPoseConfig,
    current: Option<Stretch>,
    short: ShortStretches,
    samples_with_orientation: usize,
    samples_seen: usize,
}

impl StaticPoseFinder {
    /// A finder with these settings.
    ///
    /// # Errors
    /// Invalid settings.
    pub fn new(config: StaticPoseConfig) -> Result<Self> {
        config.validate()?;
        Ok(Self {
            config,
            current: None,
            short: ShortStretches::default(),
            samples_with_orientation: 0,
            samples_seen: 0,
        })
    }

    /// The still stretches seen that were too short for a pose.
    pub fn short_stretches(&self) -> ShortStretches {
        self.short
    }

    /// The pose of an ended stretch, or the stretch counted as too short.
    fn end_stretch(&mut self, s: Stretch) -> Option<StaticPose> {
        let pose = s.pose(&self.config);
        if pose.is_none() && s.count >= MIN_STILL_SAMPLES {
            self.short.add(&s);
        }
        pose
    }

    /// Feeds one sample; returns the pose whose stretch it ended, if any.
    pub fn push(&mut self, sample: &Sample) -> Option<StaticPose> {
        let finite = sample.time_secs.is_finite() && sample.wrench.to_vector().iter().all(|x| x.is_finite());
        if !finite {
            return None;
        }
        self.samples_seen += 1;
        let Some(q) = sample
            .world_from_sensor
            .filter(|q| q.coords.iter().all(|x| x.is_finite()))
        else {
            return self.current.take().and_then(|s| self.end_stretch(s));
        };
        self.samples_with_orientation += 1;
        match &mut self.current {
            Some(s) if sample.time_secs > s.end_secs && s.fits(sample, &q, &self.config) => {
                s.add(sample, q, self.config.settle_secs);
                None
            }
            _ => {
                let done = self.current.take().and_then(|s| self.end_stretch(s));
                self.current = Some(Stretch::start(sample, q));
                done
            }
        }
    }

    /// Ends the log: the last stretch's pose, if long enough.
    pub fn finish(&mut self) -> Option<StaticPose> {
        self.current.take().and_then(|s| self.end_stretch(s))
    }

    /// Finite samples seen, and how many of them had an orientation.
    pub fn counts(&self) -> (usize, usize) {
        (self.samples_seen, self.samples_with_orientation)
    }
}

/// The static poses of a whole log (see [`StaticPoseFinder`]).
///
/// # Errors
/// Invalid settings, or [`CoreError::MissingOrientation`] when no sample has
/// an orientation.
pub fn find_static_poses(samples: &[Sample], config: &StaticPoseConfig) -> Result<Vec<StaticPose>> {
    let mut finder = StaticPoseFinder::new(*config)?;
    let mut poses = Vec::new();
    for s in samples {
        poses.extend(finder.push(s));
    }
    poses.extend(finder.finish());
    if finder.counts().1 == 0 {
        return Err(CoreError::MissingOrientation {
            time_secs: samples.first().map_or(0.0, |s| s.time_secs),
        });
    }
    Ok(poses)
}

/// Solution of one linear least-squares block.
struct BlockFit {
    theta: DVector<f64>,
    covariance: DMatrix<f64>,
    rss: f64,
    singular_min: f64,
    singular_max: f64,
}

fn solve_block(a: &DMatrix<f64>, b: &DVector<f64>) -> Result<BlockFit> {
    let (rows, cols) = a.shape();
    // Column normalisation: the condition number then measures how well the
    // unknowns separate, not their units.
    let scale = DVector::from_iterator(cols, a.column_iter().map(|c| c.norm().max(f64::MIN_POSITIVE)));
    let mut an = a.clone();
    for (j, mut c) in an.column_iter_mut().enumerate() {
        c /= scale[j];
    }
    let svd = nalgebra::SVD::try_new(an, true, true, 1e-15, 1000).ok_or_else(|| CoreError::Degenerate {
        reason: "the payload least squares did not converge".to_string(),
    })?;
    let s_max = svd.singular_values.max();
    let s_min = svd.singular_values.min();
    if !(s_min > 0.0 && s_max / s_min <= MAX_CONDITION_NUMBER) {
        return Err(CoreError::Degenerate {
            reason: format!(
                "the poses do not separate the payload unknowns (condition number {:.2e}); \
                 add poses with more different orientations",
                s_max / s_min
            ),
        });
    }
    let (Some(u), Some(v_t)) = (&svd.u, &svd.v_t) else {
        return Err(CoreError::Degenerate {
            reason: "the payload least squares did not converge".to_string(),
        });
    };
    let inv_s = svd.singular_values.map(|s| 1.0 / s);
    let theta_n = v_t.transpose() * inv_s.component_mul(&(u.transpose() * b));
    let residual = b - a * theta_n.component_div(&scale);
    let rss = residual.norm_squared();
    let dof = rows.saturating_sub(cols).max(1) as f64;
    let s2 = rss / dof;
    let v = v_t.transpose();
    let mut cov_n = DMatrix::zeros(cols, cols);
    for k in 0..cols {
        let col = v.column(k);
        cov_n += (inv_s[k] * inv_s[k]) * (col * col.transpose());
    }
    let mut covariance = cov_n * s2;
    for i in 0..cols {
        for j in 0..cols {
            covariance[(i, j)] /= scale[i] * scale[j];
        }
    }
    Ok(BlockFit {
        theta: theta_n.component_div(&scale),
        covariance,
        rss,
        singular_min: s_min,
        singular_max: s_max,
    })
}

/// Identifies the payload from static poses: the 10-unknown linear least
/// squares of the module docs.
///
/// # Errors
/// [`CoreError::TooFewSamples`] for fewer than 3 poses;
/// [`CoreError::Degenerate`] when the gravity directions do not span two
/// dimensions (all poses alike, or gravity differences collinear), when the
/// design is ill-conditioned, or when the fitted mass is significantly
/// negative (a sign convention problem); [`CoreError::NonFinite`] for
/// non-finite input.
pub fn calibrate(poses: &[StaticPose], gravity_world: Vector3<f64>) -> Result<PayloadFit> {
    check_inputs(poses, &gravity_world)?;
    let n = poses.len();
    let gravity: Vec<Vector3<f64>> = poses
        .iter()
        .map(|p| p.world_from_sensor.inverse_transform_vector(&gravity_world))
        .collect();
    let spread = gravity_spread(&gravity, gravity_world.norm())?;
    let (force, torque) = solve_force_and_torque(poses, &gravity)?;
    let (mass_kg, com_m, std_mass, std_com_m) = mass_and_centre(&force, &torque)?;
    Ok(payload_fit(
        &force,
        &torque,
        gravity_world,
        n,
        spread,
        (mass_kg, com_m, std_mass, std_com_m),
    ))
}

/// Finite input, gravity not zero, at least 3 poses.
fn check_inputs(poses: &[StaticPose], gravity_world: &Vector3<f64>) -> Result<()> {
    ensure_finite(gravity_world, "gravity_world")?;
    let g_norm = gravity_world.norm();
    if g_norm.is_nan() || g_norm <= 0.0 {
        return Err(CoreError::InvalidConfig {
            name: "gravity_world",
            value: format!("{gravity_world:?}"),
            reason: "gravity must not be zero",
        });
    }
    let n = poses.len();
    if n < 3 {
        return Err(CoreError::Degenerate {
            reason: format!(
                "{n} static pose(s) found; at least 3 with different orientations are needed \
                 (6-12 in practice): hold the tool still at more orientations"
            ),
        });
    }
    for p in poses {
        p.wrench.check_finite()?;
        ensure_finite(&p.world_from_sensor.coords, "pose orientation")?;
    }
    Ok(())
}

/// The RMS spreads of the gravity directions (sensor frame), largest
/// first; an error when they do not span two dimensions.
fn gravity_spread(gravity: &[Vector3<f64>], g_norm: f64) -> Result<Vector3<f64>> {
    let n = gravity.len();
    // Spread of the gravity directions.
    let mean_dir: Vector3<f64> = gravity.iter().map(|g| g / g_norm).sum::<Vector3<f64>>() / n as f64;
    let scatter: Matrix3<f64> = gravity
        .iter()
        .map(|g| {
            let d = g / g_norm - mean_dir;
            d * d.transpose()
        })
        .sum::<Matrix3<f64>>()
        / n as f64;
    let mut spread = SymmetricEigen::new(scatter).eigenvalues.map(|l| l.max(0.0).sqrt());
    spread.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
    if spread[0] < MIN_GRAVITY_SPREAD {
        return Err(CoreError::Degenerate {
            reason: format!(
                "all {n} poses have nearly the same orientation relative to gravity (RMS spread {:.1}°); \
                 mass and bias cannot be separated: tilt the tool differently between poses",
                spread[0].asin().to_degrees()
            ),
        });
    }
    if spread[1] < MIN_GRAVITY_SPREAD {
        return Err(CoreError::Degenerate {
            reason: format!(
                "the gravity directions of the {n} poses lie nearly on one line (second spread {:.1}°, \
                 at least {:.1}° needed), so the centre of mass is not fixed: \
                 add poses tilted about another axis",
                spread[1].asin().to_degrees(),
                MIN_GRAVITY_SPREAD.asin().to_degrees()
            ),
        });
    }
    Ok(spread)
}

/// The two linear least squares of the module docs: force = m g + bias
/// (4 unknowns), torque = (m c) × g + bias (6 unknowns).
fn solve_force_and_torque(poses: &[StaticPose], gravity: &[Vector3<f64>]) -> Result<(BlockFit, BlockFit)> {
    let n = poses.len();
    let mut a_f = DMatrix::zeros(3 * n, 4);
    let mut b_f = DVector::zeros(3 * n);
    let mut a_t = DMatrix::zeros(3 * n, 6);
    let mut b_t = DVector::zeros(3 * n);
    for (i, (p, g)) in poses.iter().zip(gravity).enumerate() {
        let gx = skew(g);
        for r in 0..3 {
            let row = 3 * i + r;
            a_f[(row, 0)] = g[r];
            a_f[(row, 1 + r)] = 1.0;
            b_f[row] = p.wrench.force[r];
            for c in 0..3 {
                a_t[(row, c)] = -gx[(r, c)];
            }
            a_t[(row, 3 + r)] = 1.0;
            b_t[row] = p.wrench.torque[r];
        }
    }
    Ok((solve_block(&a_f, &b_f)?, solve_block(&a_t, &b_t)?))
}

/// The mass, the centre of mass and their standard deviations from the
/// fits (no centre of mass when the mass is not significant); an error
/// for a significantly negative mass.
fn mass_and_centre(force: &BlockFit, torque: &BlockFit) -> Result<(f64, Vector3<f64>, f64, Vector3<f64>)> {
    let mass = force.theta[0];
    let std_mass = force.covariance[(0, 0)].max(0.0).sqrt();
    let mc = Vector3::new(torque.theta[0], torque.theta[1], torque.theta[2]);
    let cov_mc = torque.covariance.fixed_view::<3, 3>(0, 0).into_owned();
    let significant = mass.abs() > 3.0 * std_mass && mass.abs() > 1e-9;
    if mass < 0.0 && significant {
        return Err(CoreError::Degenerate {
            reason: format!(
                "the fitted mass is negative ({mass:.4} kg): check the sign of gravity_world and that \
                 the orientation columns are world_from_sensor"
            ),
        });
    }
    let (mass_kg, com_m, std_com_m) = if significant {
        let com = mc / mass;
        let cov = cov_mc / (mass * mass) + com * com.transpose() * (std_mass * std_mass / (mass * mass));
        let std = Vector3::new(cov[(0, 0)], cov[(1, 1)], cov[(2, 2)]).map(|v| v.max(0.0).sqrt());
        (mass, com, std)
    } else {
        (mass.max(0.0), Vector3::zeros(), Vector3::repeat(f64::INFINITY))
    };
    Ok((mass_kg, com_m, std_mass, std_com_m))
}

/// The payload and the fit's quality.
fn payload_fit(
    force: &BlockFit,
    torque: &BlockFit,
    gravity_world: Vector3<f64>,
    n: usize,
    spread: Vector3<f64>,
    (mass_kg, com_m, std_mass, std_com_m): (f64, Vector3<f64>, f64, Vector3<f64>),
) -> PayloadFit {
    let diag = |c: &DMatrix<f64>, from: usize| {
        Vector3::new(c[(from, from)], c[(from + 1, from + 1)], c[(from + 2, from + 2)]).map(|v| v.max(0.0).sqrt())
    };
    let payload = Payload {
        mass_kg,
        com_m: com_m.into(),
        force_bias_n: Vector3::new(force.theta[1], force.theta[2], force.theta[3]),
        torque_bias_n_m: Vector3::new(torque.theta[3], torque.theta[4], torque.theta[5]),
        gravity_world,
        // Static poses do not excite the inertia.
        inertia_kgm2: None,
    };
    let s_max = force.singular_max.max(torque.singular_max);
    let s_min = force.singular_min.min(torque.singular_min);
    PayloadFit {
        payload,
        poses: n,
        condition_number: s_max / s_min,
        residual_rms_force_n: (force.rss / (3 * n) as f64).sqrt(),
        residual_rms_torque_n_m: (torque.rss / (3 * n) as f64).sqrt(),
        std_mass_kg: std_mass,
        std_com_m,
        std_force_bias_n: diag(&force.covariance, 1),
        std_torque_bias_n_m: diag(&torque.covariance, 3),
        gravity_spread: spread[1],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::payload::STANDARD_GRAVITY_WORLD;
    use approx::assert_relative_eq;

    fn payload() -> Payload {
        Payload {
            mass_kg: 0.85,
            com_m: nalgebra::Point3::new(0.004, -0.003, 0.065),
            force_bias_n: Vector3::new(0.1, -0.2, 0.3),
            torque_bias_n_m: Vector3::new(0.01, 0.0, -0.02),
            gravity_world: STANDARD_GRAVITY_WORLD,
            inertia_kgm2: None,
        }
    }

    fn pose(p: &Payload, q: UnitQuaternion<f64>) -> StaticPose {
        StaticPose {
            wrench: p.wrench_in_sensor(&q),
            world_from_sensor: q,
            samples: 100,
            start_secs: 0.0,
            end_secs: 1.0,
        }
    }

    #[test]
    fn noise_free_poses_give_the_payload_back_exactly() {
        let p = payload();
        let poses: Vec<_> = [(0.0, 0.0, 0.0), (0.8, 0.0, 0.0), (0.0, 0.9, 0.0), (0.5, -0.6, 1.0)]
            .iter()
            .map(|&(r, pi, y)| pose(&p, UnitQuaternion::from_euler_angles(r, pi, y)))
            .collect();
        let fit = calibrate(&poses, STANDARD_GRAVITY_WORLD).unwrap();
        assert_relative_eq!(fit.payload.mass_kg, p.mass_kg, epsilon = 1e-10);
        assert_relative_eq!(fit.payload.com_m, p.com_m, epsilon = 1e-10);
        assert_relative_eq!(fit.payload.force_bias_n, p.force_bias_n, epsilon = 1e-10);
        assert_relative_eq!(fit.payload.torque_bias_n_m, p.torque_bias_n_m, epsilon = 1e-10);
        assert!(fit.condition_number.is_finite() && fit.condition_number >= 1.0);
    }

    #[test]
    fn compensation_removes_the_gravity_wrench() {
        let p = payload();
        let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7);
        let contact = Wrench::from_point_force(&nalgebra::Point3::new(0.0, 0.01, 0.15), &Vector3::new(1.0, 0.0, -3.0));
        let mut s = Sample::new(1.0, contact + p.wrench_in_sensor(&q));
        s.world_from_sensor = Some(q);
        let w = p.compensate(&s).unwrap();
        assert_relative_eq!(w.force, contact.force, epsilon = 1e-12);
        assert_relative_eq!(w.torque, contact.torque, epsilon = 1e-12);
        s.world_from_sensor = None;
        assert!(matches!(p.compensate(&s), Err(CoreError::MissingOrientation { .. })));
    }

    #[test]
    fn degenerate_pose_sets_are_refused() {
        let p = payload();
        let two: Vec<_> = [0.0, 0.8]
            .iter()
            .map(|&r| pose(&p, UnitQuaternion::from_euler_angles(r, 0.0, 0.0)))
            .collect();
        assert!(matches!(
            calibrate(&two, STANDARD_GRAVITY_WORLD),
            Err(CoreError::Degenerate { .. })
        ));
        // Rotations about gravity only: the same gravity direction in S.
        let yaw: Vec<_> = [0.0, 1.0, 2.0, 3.0]
            .iter()
            .map(|&y| pose(&p, UnitQuaternion::from_euler_angles(0.0, 0.0, y)))
            .collect();
        assert!(matches!(
            calibrate(&yaw, STANDARD_GRAVITY_WORLD),
            Err(CoreError::Degenerate { .. })
        ));
        // Two distinct gravity directions, repeated: differences collinear.
        let line: Vec<_> = [0.0, 0.8, 0.0, 0.8]
            .iter()
            .map(|&r| pose(&p, UnitQuaternion::from_euler_angles(r, 0.0, 0.0)))
            .collect();
        assert!(matches!(
            calibrate(&line, STANDARD_GRAVITY_WORLD),
            Err(CoreError::Degenerate { .. })
        ));
    }

    #[test]
    fn static_stretches_are_found_and_motion_splits_them() {
        let mut samples = Vec::new();
        let p = payload();
        let rate = 100.0;
        // 1 s still, 0.5 s rotating, 1 s still.
        for i in 0..250 {
            let t = i as f64 / rate;
            let angle = if t < 1.0 {
                0.0
            } else if t < 1.5 {
                (t - 1.0) * 2.0
            } else {
                1.0
            };
            let q = UnitQuaternion::from_euler_angles(angle, 0.0, 0.0);
            let mut s = Sample::new(t, p.wrench_in_sensor(&q));
            s.world_from_sensor = Some(q);
            samples.push(s);
        }
        let poses = find_static_poses(&samples, &StaticPoseConfig::default()).unwrap();
        assert_eq!(poses.len(), 2, "{poses:?}");
        assert!(poses[0].end_secs < 1.0 + 0.02 && poses[1].start_secs >= 1.49);
        let no_orientation: Vec<_> = samples.iter().map(|s| Sample::new(s.time_secs, s.wrench)).collect();
        assert!(find_static_poses(&no_orientation, &StaticPoseConfig::default()).is_err());
    }
}
