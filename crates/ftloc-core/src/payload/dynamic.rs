//! Payload identification from a log of free motion (no contact) with its
//! kinematics: mass, centre of mass, inertia and the six biases by linear
//! least squares, and an honest "not identified" for what the motion does
//! not excite.
//!
//! # Model
//! Per sample, the reading is linear in `θ = (m, m c, I_o, f_b, τ_b)` (16
//! unknowns; [`super`]): `w = A(γ, ω, α) θ + n` with
//!
//! ```text
//! force rows:  [ γ   -[α]× - [ω]×[ω]×   0                 I  0 ]
//! torque rows: [ 0   -[γ]×              -(L(α) + [ω]× L(ω))  0  I ]
//! ```
//!
//! `L(v)` the 3×6 matrix with `I_o v = L(v) (Ixx, Ixy, Ixz, Iyy, Iyz, Izz)`.
//! The normal equations `Σ Aᵀ Σ⁻¹ A θ = Σ Aᵀ Σ⁻¹ w` (`Σ` the sensor's noise)
//! are accumulated sample by sample (O(1), no allocation).
//!
//! # Identifiability
//! The normal matrix is scaled to a unit diagonal and decomposed; its
//! eigenvectors with eigenvalues below [`NULL_EIGENVALUE`] of the largest
//! span what the motion does not excite. A parameter with a weight of
//! [`NULL_LOADING`] or more in that space is **not identified**, and so is
//! its whole group (the mass, the centre of mass, the inertia tensor, a
//! bias vector): it is left out (reported `null`, with the reason) and the
//! rest is solved without it. On top of that the inertia must be a
//! statistically clear identification: its largest principal moment at
//! least [`INERTIA_MIN_SIGMAS`] standard deviations above zero and no
//! principal moment clearly negative (the gyro's noise alone excites the
//! inertia columns enough to pass the eigenvalue test, and would give a
//! number of pure noise). Pure translation leaves the inertia out; a
//! wrist whose orientation relative to gravity never changes and whose
//! accelerations are small cannot separate the mass from the force bias.
//!
//! # Uncertainties
//! `Cov θ = s² N⁻¹` over the identified parameters, `s²` the reduced
//! chi-square of the fit (so model errors count, not only sensor noise);
//! `c = (m c)/m` and `I_c = I_o - m (|c|² I - c cᵀ)` by first-order
//! propagation (a numerical Jacobian).

use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, SMatrix, SVector, Vector3};

use super::Payload;
use crate::error::{CoreError, Result};
use crate::motion::Kinematics;
use crate::noise::NoiseModel;
use crate::wrench::{Wrench, skew};

/// Number of unknowns.
pub const P: usize = 16;

/// Eigenvalues of the unit-diagonal normal matrix below this fraction of
/// the largest are directions the motion does not excite.
pub const NULL_EIGENVALUE: f64 = 1e-7;

/// A parameter whose squared loading on the unexcited directions reaches
/// this is not identified.
pub const NULL_LOADING: f64 = 0.05;

/// A fitted inertia counts as identified only when its largest principal
/// moment is at least this many of its standard deviations (see
/// `inertia_doubt`).
pub const INERTIA_MIN_SIGMAS: f64 = 4.0;

/// Fewest samples [`DynamicCalibration::finish`] accepts.
pub const MIN_SAMPLES: usize = 50;

/// The parameter groups, with their indices in `θ`.
const GROUPS: [(Group, std::ops::Range<usize>); 5] = [
    (Group::Mass, 0..1),
    (Group::CentreOfMass, 1..4),
    (Group::Inertia, 4..10),
    (Group::ForceBias, 10..13),
    (Group::TorqueBias, 13..16),
];

/// A group of payload parameters that is identified or not as a whole.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Group {
    /// The mass.
    Mass,
    /// The centre of mass (`m c`).
    CentreOfMass,
    /// The inertia tensor.
    Inertia,
    /// The force bias.
    ForceBias,
    /// The torque bias.
    TorqueBias,
}

impl Group {
    /// The payload JSON field.
    pub fn field(&self) -> &'static str {
        match self {
            Group::Mass => "mass_kg",
            Group::CentreOfMass => "com_m",
            Group::Inertia => "inertia_kgm2",
            Group::ForceBias => "force_bias_n",
            Group::TorqueBias => "torque_bias_nm",
        }
    }
}

/// How much the log's motion excites the model.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Excitation {
    /// Largest angular velocity (rad/s).
    pub peak_angular_velocity_radps: f64,
    /// RMS angular acceleration (rad/s²).
    pub rms_angular_acceleration_radps2: f64,
    /// RMS of `γ - mean γ`: how much the gravito-inertial acceleration
    /// changes (m/s²).
    pub rms_gravito_inertial_change_mps2: f64,
    /// RMS spread (degrees) of the directions of `γ` about their mean, along
    /// their principal direction of spread (as the static calibration's
    /// gravity spread).
    pub gravity_direction_span_deg: f64,
}

/// The result of [`DynamicCalibration::finish`].
#[derive(Debug, Clone, PartialEq)]
pub struct DynamicFit {
    /// The identified payload; a group that is not identified holds 0
    /// (`inertia_kgm2: None`) and is listed in `not_identified`.
    pub payload: Payload,
    /// The groups the motion did not excite, each with the reason and what
    /// would excite it.
    pub not_identified: Vec<(Group, String)>,
    /// Standard deviation of the mass (kg).
    pub std_mass_kg: f64,
    /// Standard deviations of the centre of mass (m).
    pub std_com_m: Vector3<f64>,
    /// Standard deviations of the inertia about the centre of mass, per
    /// element (kg·m²).
    pub std_inertia_kgm2: Option<Matrix3<f64>>,
    /// Standard deviations of the force bias (N).
    pub std_force_bias_n: Vector3<f64>,
    /// Standard deviations of the torque bias (N·m).
    pub std_torque_bias_n_m: Vector3<f64>,
    /// Condition number of the unit-diagonal normal matrix of the identified
    /// parameters.
    pub condition_number: f64,
    /// RMS force residual per axis (N) of the rows (a reading's, or of a
    /// block mean's with [`DynamicCalibration::push_mean`]).
    pub residual_rms_force_n: f64,
    /// RMS torque residual per axis (N·m) of the rows.
    pub residual_rms_torque_n_m: f64,
    /// Readings used.
    pub samples: usize,
    /// The motion's excitation.
    pub excitation: Excitation,
}

/// Variances per axis of the noise in a row's regressor inputs
/// ([`DynamicCalibration::push_mean`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RowNoise {
    /// Of the gravito-inertial acceleration `γ` (m²/s⁴).
    pub gravito_inertial_var: Vector3<f64>,
    /// Of the angular acceleration `α` (rad²/s⁴).
    pub angular_acceleration_var: Vector3<f64>,
}

/// Accumulates free-motion samples (module docs); O(1) per sample.
#[derive(Debug, Clone)]
pub struct DynamicCalibration {
    weight: Matrix6<f64>,
    normal: SMatrix<f64, P, P>,
    rhs: SVector<f64, P>,
    yy: f64,
    /// Readings represented.
    samples: usize,
    /// Rows accumulated (a reading, or a filtered mean of many).
    rows: usize,
    /// Unweighted sums of the force rows and of the torque rows (for the
    /// residuals in units).
    unweighted: [(SMatrix<f64, P, P>, SVector<f64, P>, f64); 2],
    gamma_sum: Vector3<f64>,
    gamma_sq: f64,
    peak_w: f64,
    alpha_sq: f64,
    direction_sum: Vector3<f64>,
    direction_outer: Matrix3<f64>,
    gravity_world: Vector3<f64>,
    /// Standard deviation per axis of the noise in `γ` (m/s²), for the
    /// errors-in-variables correction (zero: none).
    gamma_noise_sd: Vector3<f64>,
    /// Rows added by [`Self::push`].
    reading_rows: usize,
    /// The expected normal-matrix term of the noise in the regressor of the
    /// rows of [`Self::push_mean`].
    row_noise_normal: SMatrix<f64, P, P>,
}

impl DynamicCalibration {
    /// A calibration weighted by the sensor's noise; the result's payload
    /// gets `gravity_world`.
    ///
    /// # Errors
    /// A noise covariance that cannot be inverted.
    pub fn new(noise: &NoiseModel, gravity_world: Vector3<f64>) -> Result<Self> {
        let weight = noise.covariance().try_inverse().ok_or(CoreError::NotPositiveDefinite {
            what: "noise covariance",
        })?;
        Ok(Self {
            weight,
            normal: SMatrix::zeros(),
            rhs: SVector::zeros(),
            yy: 0.0,
            samples: 0,
            rows: 0,
            unweighted: [(SMatrix::zeros(), SVector::zeros(), 0.0); 2],
            gamma_sum: Vector3::zeros(),
            gamma_sq: 0.0,
            peak_w: 0.0,
            alpha_sq: 0.0,
            direction_sum: Vector3::zeros(),
            direction_outer: Matrix3::zeros(),
            gravity_world,
            gamma_noise_sd: Vector3::zeros(),
            reading_rows: 0,
            row_noise_normal: SMatrix::zeros(),
        })
    }

    /// Declares the noise of the gravito-inertial acceleration `γ` the
    /// kinematics carry: standard deviation per sensor axis (m/s²), white
    /// and independent of the wrench noise (an accelerometer's).
    ///
    /// # Errors-in-variables correction
    /// `γ` enters the regressor linearly: `A(γ + δ) = A(γ) + Σₐ δₐ Gₐ`
    /// with `Gₐ = ∂A/∂γₐ` constant (the mass column of the force rows and
    /// the `-[γ]×` block of the torque rows). Noise in `γ` therefore adds
    /// `n Σₐ σₐ² Gₐᵀ W Gₐ` to the expected normal matrix (and nothing to the
    /// right-hand side), which shrinks the mass and the centre of mass
    /// towards zero by about `σ² / var(γ)`: 1 % for an accelerometer of
    /// 0.02 m/s² on a tool that only translates at 0.2 m/s² RMS, 10⁻⁵ when it
    /// tilts through gravity. [`Self::finish`] subtracts that term (Fuller,
    /// *Measurement Error Models*, Wiley 1987, ch. 2: the corrected normal
    /// equations).
    pub fn set_gravito_inertial_noise(&mut self, sd_per_axis: Vector3<f64>) {
        self.gamma_noise_sd = sd_per_axis.map(|s| if s.is_finite() && s > 0.0 { s } else { 0.0 });
    }

    /// `n Σₐ σₐ² Gₐᵀ W Gₐ` over the readings of [`Self::push`] (see
    /// [`Self::set_gravito_inertial_noise`]), plus the rows of [`Self::push_mean`].
    fn regressor_noise_normal(&self) -> SMatrix<f64, P, P> {
        let var = self.gamma_noise_sd.component_mul(&self.gamma_noise_sd);
        let correction = self.input_noise_normal(&var, &Vector3::zeros());
        correction * self.reading_rows as f64 + self.row_noise_normal
    }

    /// `Σₐ (σ²_γₐ GₐᵀWGₐ + σ²_αₐ HₐᵀWHₐ)` with the constant `Gₐ = ∂A/∂γₐ`,
    /// `Hₐ = ∂A/∂αₐ` ([`Self::regressor`] is linear in `γ` and `α`): the
    /// expected normal-matrix term of one reading's input noise.
    fn input_noise_normal(&self, gamma_var: &Vector3<f64>, alpha_var: &Vector3<f64>) -> SMatrix<f64, P, P> {
        let mut term = SMatrix::<f64, P, P>::zeros();
        let zero = Kinematics::at_rest(Vector3::zeros());
        let base = Self::regressor(&zero);
        for axis in 0..3 {
            for (var, alpha) in [(gamma_var[axis], false), (alpha_var[axis], true)] {
                if !(var.is_finite() && var > 0.0) {
                    continue;
                }
                let mut unit = zero;
                if alpha {
                    unit.angular_acceleration_in_sensor[axis] = 1.0;
                } else {
                    unit.gravito_inertial_in_sensor[axis] = 1.0;
                }
                let g = Self::regressor(&unit) - base;
                term += g.transpose() * self.weight * g * var;
            }
        }
        term
    }

    /// The 6×16 regressor of the module docs.
    pub fn regressor(k: &Kinematics) -> SMatrix<f64, 6, P> {
        let (g, w, a) = (
            k.gravito_inertial_in_sensor,
            k.angular_velocity_in_sensor,
            k.angular_acceleration_in_sensor,
        );
        let mut r = SMatrix::<f64, 6, P>::zeros();
        let (ax, wx, gx) = (skew(&a), skew(&w), skew(&g));
        let mc_force = -ax - wx * wx;
        let inertia = -(l_matrix(&a) + wx * l_matrix(&w));
        for i in 0..3 {
            r[(i, 0)] = g[i];
            r[(i, 10 + i)] = 1.0;
            r[(3 + i, 13 + i)] = 1.0;
            for j in 0..3 {
                r[(i, 1 + j)] = mc_force[(i, j)];
                r[(3 + i, 1 + j)] = -gx[(i, j)];
            }
            for j in 0..6 {
                r[(3 + i, 4 + j)] = inertia[(i, j)];
            }
        }
        r
    }

    /// Adds one sample: the raw reading (no contact) and its kinematics.
    pub fn push(&mut self, wrench: &Wrench, k: &Kinematics) {
        let y = wrench.to_vector();
        if !(y.iter().all(|x| x.is_finite()) && kinematics_finite(k)) {
            return;
        }
        self.accumulate(&y, &Self::regressor(k), 1.0, k);
        self.samples += 1;
        self.reading_rows += 1;
    }

    /// Adds one row that stands for `samples` readings: the time average
    /// `y` of their wrench and `a` of their regressor under one weighting
    /// (the same linear filter on both sides of `w = A θ + n`, so the model
    /// holds for the row exactly), with `information = (Σ wⱼ)² / Σ wⱼ²` for
    /// the filter's weights (the row's noise covariance is `Σ / information`
    /// for white noise `Σ`). `noise` holds the variances of the noise in the
    /// row's `γ` and `α`, corrected for as in
    /// [`Self::set_gravito_inertial_noise`] (which applies to [`Self::push`]
    /// only); `k` is the row's mean kinematics, for the excitation figures.
    /// [`super::block_means`] builds such rows.
    pub fn push_mean(
        &mut self,
        y: &SVector<f64, 6>,
        a: &SMatrix<f64, 6, P>,
        information: f64,
        noise: &RowNoise,
        k: &Kinematics,
        samples: usize,
    ) {
        if !(y.iter().all(|x| x.is_finite())
            && a.iter().all(|x| x.is_finite())
            && information.is_finite()
            && information > 0.0
            && kinematics_finite(k))
        {
            return;
        }
        self.accumulate(y, a, information, k);
        // Noise of variance `σₐ²` in the row's γ and α adds
        // `information σₐ² GₐᵀWGₐ` to the expected normal matrix.
        self.row_noise_normal +=
            self.input_noise_normal(&noise.gravito_inertial_var, &noise.angular_acceleration_var) * information;
        self.samples += samples;
    }

    /// One row `y = a θ` with weight `information Σ⁻¹` into the sums.
    fn accumulate(&mut self, y: &SVector<f64, 6>, a: &SMatrix<f64, 6, P>, information: f64, k: &Kinematics) {
        let weight = self.weight * information;
        let aw = a.transpose() * weight;
        self.normal += aw * a;
        self.rhs += aw * y;
        self.yy += y.dot(&(weight * y));
        self.rows += 1;
        for (kind, sums) in self.unweighted.iter_mut().enumerate() {
            let rows = a.fixed_rows::<3>(3 * kind);
            let yk = y.fixed_rows::<3>(3 * kind);
            sums.0 += rows.transpose() * rows;
            sums.1 += rows.transpose() * yk;
            sums.2 += yk.norm_squared();
        }
        let g = k.gravito_inertial_in_sensor;
        self.gamma_sum += g;
        self.gamma_sq += g.norm_squared();
        self.peak_w = self.peak_w.max(k.angular_velocity_in_sensor.norm());
        self.alpha_sq += k.angular_acceleration_in_sensor.norm_squared();
        if g.norm() > 0.0 {
            let u = g.normalize();
            self.direction_sum += u;
            self.direction_outer += u * u.transpose();
        }
    }

    /// Samples added so far.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The excitation of the samples so far.
    pub fn excitation(&self) -> Excitation {
        let n = self.rows.max(1) as f64;
        let mean = self.gamma_sum / n;
        let var = (self.gamma_sq / n - mean.norm_squared()).max(0.0);
        let u_mean = self.direction_sum / n;
        let scatter = self.direction_outer / n - u_mean * u_mean.transpose();
        let span = scatter
            .symmetric_eigenvalues()
            .max()
            .max(0.0)
            .sqrt()
            .min(1.0)
            .asin()
            .to_degrees();
        Excitation {
            peak_angular_velocity_radps: self.peak_w,
            rms_angular_acceleration_radps2: (self.alpha_sq / n).sqrt(),
            rms_gravito_inertial_change_mps2: var.sqrt(),
            gravity_direction_span_deg: span,
        }
    }

    /// The fit (module docs).
    ///
    /// # Errors
    /// [`CoreError::TooFewSamples`] below [`MIN_SAMPLES`];
    /// [`CoreError::Degenerate`] when nothing at all is identified or the
    /// fitted mass is significantly negative.
    pub fn finish(&self) -> Result<DynamicFit> {
        if self.samples < MIN_SAMPLES {
            return Err(CoreError::TooFewSamples {
                needed: MIN_SAMPLES,
                got: self.samples,
            });
        }
        if 6 * self.rows <= P {
            return Err(CoreError::Degenerate {
                reason: format!(
                    "{} rows of {} readings are too few for {P} unknowns: record a longer motion",
                    self.rows, self.samples
                ),
            });
        }
        let excitation = self.excitation();
        let mut identified = self.identified_groups();
        let mut demoted: Vec<(Group, String)> = Vec::new();
        loop {
            let (theta, cov, condition_number, rss) = self.solve_groups(&identified)?;
            if identified.contains(&Group::Inertia)
                && let Some(reason) = inertia_doubt(&theta, &cov, &excitation)
            {
                // Excited in name only (e.g. by the gyro's noise): solve again
                // without it.
                identified.retain(|g| *g != Group::Inertia);
                demoted.push((Group::Inertia, reason));
                continue;
            }
            return self.assemble(theta, cov, identified, &demoted, excitation, condition_number, rss);
        }
    }

    /// Least squares over the parameters of `groups`: `θ` (zero elsewhere),
    /// its covariance `s² N⁻¹`, the condition number of the unit-diagonal
    /// normal matrix and the weighted residual sum of squares.
    #[allow(clippy::type_complexity)]
    fn solve_groups(&self, groups: &[Group]) -> Result<(SVector<f64, P>, SMatrix<f64, P, P>, f64, f64)> {
        let keep: Vec<usize> = GROUPS
            .iter()
            .filter(|(g, _)| groups.contains(g))
            .flat_map(|(_, r)| r.clone())
            .collect();
        if keep.is_empty() {
            return Err(CoreError::Degenerate {
                reason: "the log's motion excites none of the payload parameters: move and tilt the tool".into(),
            });
        }
        let k = keep.len();
        let normal = self.normal - self.regressor_noise_normal();
        let n_red = DMatrix::from_fn(k, k, |i, j| normal[(keep[i], keep[j])]);
        let b_red = DVector::from_fn(k, |i, _| self.rhs[keep[i]]);
        let scale = DVector::from_fn(k, |i, _| n_red[(i, i)].max(f64::MIN_POSITIVE).sqrt());
        let n_scaled = DMatrix::from_fn(k, k, |i, j| n_red[(i, j)] / (scale[i] * scale[j]));
        let eig = n_scaled.clone().symmetric_eigen();
        let (l_max, l_min) = (eig.eigenvalues.max(), eig.eigenvalues.min());
        let inv_scaled = n_scaled.try_inverse().ok_or_else(|| CoreError::Degenerate {
            reason: "the payload least squares is singular: move and tilt the tool more".into(),
        })?;
        let inv = DMatrix::from_fn(k, k, |i, j| inv_scaled[(i, j)] / (scale[i] * scale[j]));
        let theta_red = &inv * &b_red;
        let mut theta = SVector::<f64, P>::zeros();
        for (i, &p) in keep.iter().enumerate() {
            theta[p] = theta_red[i];
        }
        // Weighted residual sum of squares from the normal equations.
        // The residuals at θ as they are (the γ noise is part of their
        // scatter, so it counts in s²).
        let rss = (self.yy - 2.0 * theta.dot(&self.rhs) + theta.dot(&(self.normal * theta))).max(0.0);
        let dof = (6 * self.rows).saturating_sub(k).max(1) as f64;
        let s2 = (rss / dof).max(f64::MIN_POSITIVE);
        let mut cov = SMatrix::<f64, P, P>::zeros();
        for (i, &p) in keep.iter().enumerate() {
            for (j, &q) in keep.iter().enumerate() {
                cov[(p, q)] = inv[(i, j)] * s2;
            }
        }
        Ok((theta, cov, l_max / l_min.max(f64::MIN_POSITIVE), rss))
    }

    /// The groups the motion excites (module docs).
    fn identified_groups(&self) -> Vec<Group> {
        let d = SVector::<f64, P>::from_fn(|i, _| self.normal[(i, i)]);
        let mut missing = [false; P];
        for (i, v) in d.iter().enumerate() {
            if v.is_nan() || *v <= 0.0 {
                missing[i] = true;
            }
        }
        let scaled = SMatrix::<f64, P, P>::from_fn(|i, j| {
            if missing[i] || missing[j] {
                if i == j { 1.0 } else { 0.0 }
            } else {
                self.normal[(i, j)] / (d[i] * d[j]).sqrt()
            }
        });
        let eig = scaled.symmetric_eigen();
        let l_max = eig.eigenvalues.max();
        let mut loading = [0.0; P];
        for (k, l) in eig.eigenvalues.iter().enumerate() {
            if *l < NULL_EIGENVALUE * l_max {
                let v = eig.eigenvectors.column(k);
                for (i, x) in v.iter().enumerate() {
                    loading[i] += x * x;
                }
            }
        }
        GROUPS
            .iter()
            .filter(|(_, r)| r.clone().all(|i| !missing[i] && loading[i] < NULL_LOADING))
            .map(|(g, _)| *g)
            .collect()
    }

    #[allow(clippy::too_many_arguments)]
    fn assemble(
        &self,
        theta: SVector<f64, P>,
        cov: SMatrix<f64, P, P>,
        identified: Vec<Group>,
        demoted: &[(Group, String)],
        excitation: Excitation,
        condition_number: f64,
        rss: f64,
    ) -> Result<DynamicFit> {
        let has = |g: Group| identified.contains(&g);
        let mass = theta[0];
        let std_mass = cov[(0, 0)].max(0.0).sqrt();
        if has(Group::Mass) && mass < 0.0 && mass.abs() > 3.0 * std_mass {
            return Err(CoreError::Degenerate {
                reason: format!(
                    "the fitted mass is negative ({mass:.4} kg): check the sign of the accelerometer (it reads +9.81 \
                     upward at rest) or of gravity_world"
                ),
            });
        }
        let mut not_identified = Vec::new();
        let reason = |g: Group| -> String {
            let e = &excitation;
            match g {
                Group::Inertia => format!(
                    "the log rotates too little to excite the inertia (peak angular velocity {:.2} rad/s, RMS angular \
                     acceleration {:.2} rad/s²): rotate the tool about all three axes",
                    e.peak_angular_velocity_radps, e.rms_angular_acceleration_radps2
                ),
                Group::Mass | Group::ForceBias => format!(
                    "the gravito-inertial acceleration hardly changes (RMS change {:.3} m/s², direction span {:.1}°), \
                     so the mass and the force bias cannot be separated: tilt the tool or accelerate it",
                    e.rms_gravito_inertial_change_mps2, e.gravity_direction_span_deg
                ),
                Group::CentreOfMass | Group::TorqueBias => format!(
                    "the direction of the gravito-inertial acceleration spans {:.1}° only, so the centre of mass and \
                     the torque bias cannot be separated: tilt the tool about two different axes",
                    e.gravity_direction_span_deg
                ),
            }
        };
        for (g, _) in GROUPS {
            if let Some((_, why)) = demoted.iter().find(|(d, _)| *d == g) {
                not_identified.push((g, why.clone()));
            } else if !has(g) {
                not_identified.push((g, reason(g)));
            }
        }
        let mc = Vector3::new(theta[1], theta[2], theta[3]);
        let mass_significant = has(Group::Mass) && mass.abs() > 3.0 * std_mass && mass.abs() > 1e-9;
        let com_known = has(Group::CentreOfMass) && mass_significant;
        if has(Group::CentreOfMass) && !mass_significant {
            not_identified.push((
                Group::CentreOfMass,
                "the mass is not significantly different from 0, so there is no centre of mass".into(),
            ));
        }
        let (com, std_com) = if com_known {
            let c = mc / mass;
            let j = |x: &SVector<f64, P>| Vector3::new(x[1], x[2], x[3]) / x[0];
            (c, propagate_std3(&theta, &cov, j))
        } else {
            (Vector3::zeros(), Vector3::repeat(f64::INFINITY))
        };
        let inertia_known = has(Group::Inertia) && com_known;
        let (inertia, std_inertia) = if inertia_known {
            let i = centre_inertia(&theta);
            (Some(i), Some(propagate_std33(&theta, &cov, centre_inertia)))
        } else {
            (None, None)
        };
        let v3 = |r: usize| Vector3::new(theta[r], theta[r + 1], theta[r + 2]);
        let s3 =
            |r: usize| Vector3::new(cov[(r, r)], cov[(r + 1, r + 1)], cov[(r + 2, r + 2)]).map(|v| v.max(0.0).sqrt());
        let payload = Payload {
            mass_kg: if has(Group::Mass) { mass.max(0.0) } else { 0.0 },
            com_m: com.into(),
            force_bias_n: if has(Group::ForceBias) {
                v3(10)
            } else {
                Vector3::zeros()
            },
            torque_bias_n_m: if has(Group::TorqueBias) {
                v3(13)
            } else {
                Vector3::zeros()
            },
            gravity_world: self.gravity_world,
            inertia_kgm2: inertia,
        };
        let n = self.rows.max(1) as f64;
        let _ = rss;
        Ok(DynamicFit {
            payload,
            not_identified,
            std_mass_kg: if has(Group::Mass) { std_mass } else { f64::INFINITY },
            std_com_m: std_com,
            std_inertia_kgm2: std_inertia,
            std_force_bias_n: s3(10),
            std_torque_bias_n_m: s3(13),
            condition_number,
            residual_rms_force_n: (self.residual_sq(&theta).0 / (3.0 * n)).sqrt(),
            residual_rms_torque_n_m: (self.residual_sq(&theta).1 / (3.0 * n)).sqrt(),
            samples: self.samples,
            excitation,
        })
    }

    /// Unweighted residual sums of squares (force, torque) at `theta`.
    fn residual_sq(&self, theta: &SVector<f64, P>) -> (f64, f64) {
        let rss = |(n, b, yy): &(SMatrix<f64, P, P>, SVector<f64, P>, f64)| {
            (yy - 2.0 * theta.dot(b) + theta.dot(&(n * theta))).max(0.0)
        };
        (rss(&self.unweighted[0]), rss(&self.unweighted[1]))
    }
}

/// The inertia about the centre of mass, `I_c = I_o - m (|c|² I - c cᵀ)`,
/// from the parameters `θ`.
/// Whether every component of `k` is finite.
fn kinematics_finite(k: &Kinematics) -> bool {
    k.gravito_inertial_in_sensor.iter().all(|x| x.is_finite())
        && k.angular_velocity_in_sensor.iter().all(|x| x.is_finite())
        && k.angular_acceleration_in_sensor.iter().all(|x| x.is_finite())
}

fn centre_inertia(x: &SVector<f64, P>) -> Matrix3<f64> {
    let io = Matrix3::new(x[4], x[5], x[6], x[5], x[7], x[8], x[6], x[8], x[9]);
    let m = x[0];
    let c = Vector3::new(x[1], x[2], x[3]) / m;
    io - m * (Matrix3::identity() * c.norm_squared() - c * c.transpose())
}

/// Why a fitted inertia is no identification (`None` when it is one): its
/// largest principal moment must stand [`INERTIA_MIN_SIGMAS`] of its
/// elements' largest standard deviation `s` above zero (a relative
/// uncertainty of 25 % at most), and no principal moment may lie more than
/// `3 s` below zero (a rigid body's are positive). Gyro noise alone "excites"
/// the inertia columns of the regressor enough to pass the eigenvalue test
/// of [`DynamicCalibration::identified_groups`]; this is the statistical
/// test on top.
fn inertia_doubt(theta: &SVector<f64, P>, cov: &SMatrix<f64, P, P>, e: &Excitation) -> Option<String> {
    if theta[0].abs() <= f64::MIN_POSITIVE {
        return Some("the mass is 0, so there is no centre of mass to take the inertia about".into());
    }
    let ic = centre_inertia(theta);
    let sd = propagate_std33(theta, cov, centre_inertia);
    let sd_max = (0..3).map(|i| sd[(i, i)]).fold(0.0, f64::max);
    let moments = ic.symmetric_eigenvalues();
    let (lo, hi) = (moments.min(), moments.max());
    let motion = format!(
        "peak angular velocity {:.2} rad/s, RMS angular acceleration {:.2} rad/s²",
        e.peak_angular_velocity_radps, e.rms_angular_acceleration_radps2
    );
    if !(hi.is_finite() && sd_max.is_finite() && sd_max > 0.0) {
        // The corrected normal matrix leaves nothing of the inertia: its
        // columns carried the gyro's noise only.
        Some(format!(
            "the rotation does not excite the inertia beyond the gyro's noise ({motion}): rotate the tool faster \
             and about all three axes"
        ))
    } else if hi < INERTIA_MIN_SIGMAS * sd_max {
        Some(format!(
            "the rotation determines the inertia too poorly (largest principal moment {hi:.2e} kg·m², standard \
             deviation {sd_max:.1e}; {motion}): rotate the tool faster and about all three axes"
        ))
    } else if lo < -3.0 * sd_max {
        Some(format!(
            "the fitted inertia is not that of a rigid body (principal moments {:.2e}, {:.2e}, {:.2e} kg·m², \
             standard deviation {sd_max:.1e}): the motion data or the model do not fit ({motion})",
            moments[0], moments[1], moments[2]
        ))
    } else {
        None
    }
}

/// `L(v)`: `I v = L(v) (Ixx, Ixy, Ixz, Iyy, Iyz, Izz)`.
fn l_matrix(v: &Vector3<f64>) -> SMatrix<f64, 3, 6> {
    SMatrix::<f64, 3, 6>::from_row_slice(&[
        v.x, v.y, v.z, 0.0, 0.0, 0.0, //
        0.0, v.x, 0.0, v.y, v.z, 0.0, //
        0.0, 0.0, v.x, 0.0, v.y, v.z,
    ])
}

/// Central-difference Jacobian of `f` at `theta`.
fn jacobian<const M: usize>(
    theta: &SVector<f64, P>,
    f: &dyn Fn(&SVector<f64, P>) -> SVector<f64, M>,
) -> SMatrix<f64, M, P> {
    let mut j = SMatrix::<f64, M, P>::zeros();
    for k in 0..P {
        let h = 1e-6 * theta[k].abs().max(1e-6);
        let (mut a, mut b) = (*theta, *theta);
        a[k] += h;
        b[k] -= h;
        let d = (f(&a) - f(&b)) / (2.0 * h);
        j.set_column(k, &d);
    }
    j
}

fn propagate_std3(
    theta: &SVector<f64, P>,
    cov: &SMatrix<f64, P, P>,
    f: impl Fn(&SVector<f64, P>) -> Vector3<f64>,
) -> Vector3<f64> {
    let j = jacobian::<3>(theta, &f);
    let c = j * cov * j.transpose();
    Vector3::new(c[(0, 0)], c[(1, 1)], c[(2, 2)]).map(|v| v.max(0.0).sqrt())
}

fn propagate_std33(
    theta: &SVector<f64, P>,
    cov: &SMatrix<f64, P, P>,
    f: impl Fn(&SVector<f64, P>) -> Matrix3<f64>,
) -> Matrix3<f64> {
    let g = |x: &SVector<f64, P>| SVector::<f64, 9>::from_iterator(f(x).iter().copied());
    let j = jacobian::<9>(theta, &g);
    let c = j * cov * j.transpose();
    Matrix3::from_iterator((0..9).map(|i| c[(i, i)].max(0.0).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::payload::STANDARD_GRAVITY_WORLD;
    use nalgebra::UnitQuaternion;

    fn tool() -> Payload {
        Payload {
            mass_kg: 1.2,
            com_m: nalgebra::Point3::new(0.01, -0.005, 0.07),
            force_bias_n: Vector3::new(0.3, -0.2, 0.5),
            torque_bias_n_m: Vector3::new(0.01, 0.02, -0.015),
            gravity_world: STANDARD_GRAVITY_WORLD,
            inertia_kgm2: Some(Matrix3::new(4e-3, 1e-4, -2e-4, 1e-4, 5e-3, 3e-4, -2e-4, 3e-4, 2e-3)),
        }
    }

    /// Noise-free kinematics of a tumbling tool.
    fn kinematics(i: usize, rotate: bool) -> Kinematics {
        let t = i as f64 * 0.002;
        let s = if rotate { 1.0 } else { 0.0 };
        let q = UnitQuaternion::from_euler_angles(0.8 * (1.3 * t).sin() * s, 0.6 * (0.9 * t).cos() * s, 0.5 * t * s);
        let w = Vector3::new(1.3 * (2.1 * t).cos(), -0.7 * (1.7 * t).sin(), 0.9 * (0.5 * t).cos()) * s;
        let alpha = Vector3::new(
            -2.73 * (2.1 * t).sin(),
            -1.19 * (1.7 * t).cos(),
            -0.45 * (0.5 * t).sin(),
        ) * s;
        let a_world = Vector3::new(0.8 * (3.0 * t).sin(), 0.5 * (2.0 * t).cos(), 0.3 * (4.0 * t).sin());
        Kinematics {
            gravito_inertial_in_sensor: q.inverse_transform_vector(&(STANDARD_GRAVITY_WORLD - a_world)),
            angular_velocity_in_sensor: w,
            angular_acceleration_in_sensor: alpha,
        }
    }

    #[test]
    fn every_parameter_of_a_tumbling_tool_is_recovered() {
        let noise = NoiseModel::isotropic(0.05, 0.002).unwrap();
        let mut cal = DynamicCalibration::new(&noise, STANDARD_GRAVITY_WORLD).unwrap();
        let p = tool();
        for i in 0..5000 {
            let k = kinematics(i, true);
            cal.push(&p.inertial_wrench(&k), &k);
        }
        let fit = cal.finish().unwrap();
        assert!(fit.not_identified.is_empty(), "{:?}", fit.not_identified);
        let q = fit.payload;
        assert!((q.mass_kg - p.mass_kg).abs() < 1e-9);
        assert!((q.com_m - p.com_m).norm() < 1e-9);
        assert!((q.inertia_kgm2.unwrap() - p.inertia_kgm2.unwrap()).norm() < 1e-9);
        assert!((q.force_bias_n - p.force_bias_n).norm() < 1e-9);
        assert!((q.torque_bias_n_m - p.torque_bias_n_m).norm() < 1e-9);
    }

    #[test]
    fn pure_translation_leaves_the_inertia_not_identified() {
        let noise = NoiseModel::isotropic(0.05, 0.002).unwrap();
        let mut cal = DynamicCalibration::new(&noise, STANDARD_GRAVITY_WORLD).unwrap();
        let p = tool();
        for i in 0..5000 {
            let k = kinematics(i, false);
            cal.push(&p.inertial_wrench(&k), &k);
        }
        let fit = cal.finish().unwrap();
        let missing: Vec<Group> = fit.not_identified.iter().map(|(g, _)| *g).collect();
        assert!(missing.contains(&Group::Inertia), "{missing:?}");
        assert!(fit.payload.inertia_kgm2.is_none());
        assert!(fit.not_identified.iter().any(|(_, r)| r.contains("rotate")));
    }

    /// A tool that only translates (0.3-0.8 m/s² of acceleration) under an
    /// accelerometer with 0.05 m/s² of noise: uncorrected, the mass shrinks
    /// by about σ²/var(γ) (≈ 2 % here, many of its sds); with the noise
    /// declared it is within its sd, and a gyro-noise "rotation" leaves the
    /// inertia out by the statistical test.
    #[test]
    fn accelerometer_noise_is_corrected_and_gyro_noise_is_no_inertia() {
        let noise = NoiseModel::isotropic(0.05, 0.002).unwrap();
        let p = tool();
        let sd = 0.05;
        let fit = |correct: bool| {
            let mut cal = DynamicCalibration::new(&noise, STANDARD_GRAVITY_WORLD).unwrap();
            if correct {
                cal.set_gravito_inertial_noise(Vector3::repeat(sd));
            }
            let mut rng = ftloc_seeded::SplitMix64::new(7);
            for i in 0..20_000 {
                let k = kinematics(i, false);
                let mut w = p.inertial_wrench(&k);
                w.force += Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.05;
                w.torque += Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.002;
                let mut measured = k;
                measured.gravito_inertial_in_sensor +=
                    Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * sd;
                measured.angular_velocity_in_sensor =
                    Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.002;
                measured.angular_acceleration_in_sensor =
                    Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.05;
                cal.push(&w, &measured);
            }
            cal.finish().unwrap()
        };
        let raw = fit(false);
        let corrected = fit(true);
        let z = |f: &DynamicFit| (f.payload.mass_kg - p.mass_kg) / f.std_mass_kg;
        assert!(
            z(&raw) < -6.0,
            "uncorrected mass {} ± {}",
            raw.payload.mass_kg,
            raw.std_mass_kg
        );
        assert!(
            z(&corrected).abs() < 4.0,
            "corrected {} ± {}",
            corrected.payload.mass_kg,
            corrected.std_mass_kg
        );
        for f in [&raw, &corrected] {
            assert!(f.payload.inertia_kgm2.is_none(), "{:?}", f.payload.inertia_kgm2);
            assert!(
                f.not_identified
                    .iter()
                    .any(|(g, r)| *g == Group::Inertia && r.contains("rotat"))
            );
        }
    }
}
