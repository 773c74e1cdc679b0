//! Seeded support for the unit tests: the workspace's generator
//! ([`ftloc_seeded::SplitMix64`]) seeded as these tests always were, and
//! Gaussian wrench noise drawn from a [`NoiseModel`] (the integration tests
//! have their own in `tests/common`, which cannot be shared with them).

use std::ops::{Deref, DerefMut};

use ftloc_seeded::SplitMix64;
use nalgebra::{Cholesky, Matrix6, Point3, Vector3, Vector6};

use crate::error::{CoreError, Result};
use crate::noise::NoiseModel;
use crate::wrench::Wrench;

/// The seeded generator of the unit tests: a [`SplitMix64`] (all its draws,
/// through `Deref`) from the state `seed ^ 0xD1B5_4A32_D192_ED03`, so that a
/// test's data do not change with the move to the shared generator.
pub(crate) struct Rng(SplitMix64);

impl Rng {
    /// A generator from a seed.
    pub(crate) fn new(seed: u64) -> Self {
        Self(SplitMix64::new(seed ^ 0xD1B5_4A32_D192_ED03))
    }
}

impl Deref for Rng {
    type Target = SplitMix64;
    fn deref(&self) -> &SplitMix64 {
        &self.0
    }
}

impl DerefMut for Rng {
    fn deref_mut(&mut self) -> &mut SplitMix64 {
        &mut self.0
    }
}

/// The name of the setting that `result` refuses: panics unless it is a
/// [`CoreError::InvalidConfig`] (an accepted setting, or another error, is a
/// failed test).
pub(crate) fn refused<T>(result: Result<T>) -> &'static str {
    match result {
        Err(CoreError::InvalidConfig { name, .. }) => name,
        Err(e) => panic!("refused, but not as a setting: {e}"),
        Ok(_) => panic!("accepted"),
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
