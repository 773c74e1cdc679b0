//! Seeded test support: the seeded generator, Gaussian noise and
//! contact scenes. (The core does not depend on the simulator crate.)
#![allow(dead_code)]

use std::ops::{Deref, DerefMut};

use ftloc_core::{CoreError, NoiseModel, Wrench};
use ftloc_seeded::SplitMix64;
use nalgebra::{Cholesky, Matrix6, Point3, Vector3, Vector6};

/// The seeded generator of these tests: the workspace's
/// [`SplitMix64`] (all its draws, through `Deref`) from the state
/// `seed ^ 0xD1B5_4A32_D192_ED03` (so the tests' data did not change when the
/// generator moved to `ftloc-seeded`), plus the scene draws of these tests.
pub struct Rng(SplitMix64);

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

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(SplitMix64::new(seed ^ 0xD1B5_4A32_D192_ED03))
    }

    /// A point uniformly in the cube [-half, half]³.
    pub fn point_in_cube(&mut self, half_m: f64) -> Point3<f64> {
        Point3::new(
            self.range(-half_m, half_m),
            self.range(-half_m, half_m),
            self.range(-half_m, half_m),
        )
    }
}

/// The name of the setting that `result` refuses: panics unless it is a
/// [`CoreError::InvalidConfig`] (an accepted setting, or another error, is a
/// failed test).
pub fn refused<T>(result: Result<T, CoreError>) -> &'static str {
    match result {
        Err(CoreError::InvalidConfig { name, .. }) => name,
        Err(e) => panic!("refused, but not as a setting: {e}"),
        Ok(_) => panic!("accepted"),
    }
}

/// Noise-free forces of one collision: magnitudes in [lo, hi] N, directions
/// within a cone of half-angle `spread_rad` around `axis` (uniform in angle).
pub fn cone_forces(
    rng: &mut Rng,
    n: usize,
    axis: &Vector3<f64>,
    spread_rad: f64,
    lo: f64,
    hi: f64,
) -> Vec<Vector3<f64>> {
    let axis = axis.normalize();
    let helper = if axis.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let e1 = axis.cross(&helper).normalize();
    let e2 = axis.cross(&e1);
    (0..n)
        .map(|_| {
            let theta = spread_rad * rng.uniform().sqrt();
            let phi = rng.range(0.0, std::f64::consts::TAU);
            let dir = axis * theta.cos() + (e1 * phi.cos() + e2 * phi.sin()) * theta.sin();
            dir * rng.range(lo, hi)
        })
        .collect()
}

/// Exact wrenches of point forces at `point`.
pub fn exact_wrenches(point: &Point3<f64>, forces: &[Vector3<f64>]) -> Vec<Wrench> {
    forces.iter().map(|f| Wrench::from_point_force(point, f)).collect()
}

/// Draws zero-mean Gaussian noise of the model's full 6×6 covariance.
pub struct NoiseSampler {
    factor: Matrix6<f64>,
}

impl NoiseSampler {
    /// A sampler for `noise`.
    pub fn new(noise: &NoiseModel) -> Self {
        let factor = Cholesky::new(*noise.covariance())
            .expect("a noise model is positive definite")
            .l();
        Self { factor }
    }

    /// `w` plus one noise draw.
    pub fn add(&self, rng: &mut Rng, w: &Wrench) -> Wrench {
        let z = Vector6::from_fn(|_, _| rng.gaussian());
        Wrench::from_vector(&(w.to_vector() + self.factor * z))
    }

    /// Every wrench plus independent noise.
    pub fn add_all(&self, rng: &mut Rng, ws: &[Wrench]) -> Vec<Wrench> {
        ws.iter().map(|w| self.add(rng, w)).collect()
    }
}

/// Mean and its standard error, per axis, of a set of 3-vectors.
pub fn mean_and_standard_error(xs: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let n = xs.len() as f64;
    let mean: Vector3<f64> = xs.iter().sum::<Vector3<f64>>() / n;
    let var = xs
        .iter()
        .map(|x| (x - mean).component_mul(&(x - mean)))
        .sum::<Vector3<f64>>()
        / (n - 1.0);
    (mean, (var / n).map(f64::sqrt))
}
