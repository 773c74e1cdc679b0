//! Seeded support for the unit tests: a deterministic generator and
//! Gaussian wrench noise drawn from a [`NoiseModel`] (the integration tests
//! have their own copy in `tests/common`, which cannot be shared with them).

use nalgebra::{Cholesky, Matrix6, Point3, Vector3, Vector6};

use crate::noise::NoiseModel;
use crate::wrench::Wrench;

/// SplitMix64 (Steele, Lea, Flood 2014): deterministic, good enough for tests.
pub(crate) struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed ^ 0xD1B5_4A32_D192_ED03)
    }

    /// Uniform in [0, 1).
    pub(crate) fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal (Box–Muller).
    pub(crate) fn gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.uniform(); // (0, 1]
        let u2 = self.uniform();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
}

/// Adds noise `N(0, Σ)` of a noise model to exact wrenches.
pub(crate) struct NoiseSampler {
    factor: Matrix6<f64>,
}

impl NoiseSampler {
    /// The sampler of `noise` (its covariance is positive definite by construction).
    pub(crate) fn new(noise: &NoiseModel) -> Self {
        let factor = Cholesky::new(*noise.covariance())
            .expect("a noise model's covariance is positive definite")
            .l();
        Self { factor }
    }

    /// `w` plus one draw of the noise.
    pub(crate) fn add(&self, rng: &mut Rng, w: &Wrench) -> Wrench {
        let z = Vector6::from_fn(|_, _| rng.gaussian());
        Wrench::from_vector(&(w.to_vector() + self.factor * z))
    }

    /// Every wrench of `ws` plus its own draw.
    pub(crate) fn add_all(&self, rng: &mut Rng, ws: &[Wrench]) -> Vec<Wrench> {
        ws.iter().map(|w| self.add(rng, w)).collect()
    }
}

/// The noise-free wrenches of point forces `forces` at `point`.
pub(crate) fn exact_wrenches(point: &Point3<f64>, forces: &[Vector3<f64>]) -> Vec<Wrench> {
    forces.iter().map(|f| Wrench::from_point_force(point, f)).collect()
}
