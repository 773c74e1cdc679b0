//! Seeded synthetic wrench streams for the streaming tests: point contacts
//! whose force direction sweeps a cone, Gaussian sensor noise, a bias.
#![allow(dead_code)]

use ftloc_core::{NoiseModel, Sample, Wrench};
use ftloc_seeded::SplitMix64;
use nalgebra::{Point3, Vector3};

pub const FORCE_STD_N: f64 = 0.02;
pub const TORQUE_STD_NM: f64 = 0.001;

pub fn noise() -> NoiseModel {
    NoiseModel::isotropic(FORCE_STD_N, TORQUE_STD_NM).unwrap()
}

/// One contact of a synthetic stream.
#[derive(Clone, Copy, Debug)]
pub struct ContactSpec {
    pub start_secs: f64,
    pub duration_secs: f64,
    /// Point at the start and at the end (moves linearly between them).
    pub point_start: Point3<f64>,
    pub point_end: Point3<f64>,
    /// Peak force (N).
    pub peak_force_n: f64,
    /// Half-angle (rad) of the cone the force direction sweeps.
    pub cone_rad: f64,
    /// Sweep turns over the contact.
    pub turns: f64,
}

impl ContactSpec {
    pub fn fixed(start_secs: f64, point: Point3<f64>, cone_deg: f64) -> Self {
        Self {
            start_secs,
            duration_secs: 0.4,
            point_start: point,
            point_end: point,
            peak_force_n: 10.0,
            cone_rad: cone_deg.to_radians(),
            turns: 1.0,
        }
    }

    pub fn point_at(&self, t: f64) -> Point3<f64> {
        let s = ((t - self.start_secs) / self.duration_secs).clamp(0.0, 1.0);
        self.point_start + (self.point_end - self.point_start) * s
    }

    /// Noise-free contact wrench at `t` (zero outside the contact).
    pub fn wrench_at(&self, t: f64) -> Wrench {
        let s = (t - self.start_secs) / self.duration_secs;
        if !(0.0..=1.0).contains(&s) {
            return Wrench::default();
        }
        // Smooth press: sin² envelope with a flat top.
        let ramp = 0.15;
        let envelope = if s < ramp {
            (std::f64::consts::FRAC_PI_2 * s / ramp).sin().powi(2)
        } else if s > 1.0 - ramp {
            (std::f64::consts::FRAC_PI_2 * (1.0 - s) / ramp).sin().powi(2)
        } else {
            1.0
        };
        let phase = std::f64::consts::TAU * self.turns * s;
        let (sc, cc) = self.cone_rad.sin_cos();
        // Pushing into the tool along -z, tilted by the cone angle.
        let dir = Vector3::new(sc * phase.cos(), sc * phase.sin(), -cc);
        let f = dir * (self.peak_force_n * envelope);
        Wrench::from_point_force(&self.point_at(t), &f)
    }
}

pub fn bias() -> Wrench {
    Wrench::new(Vector3::new(0.7, -1.2, 2.5), Vector3::new(0.03, -0.02, 0.01))
}

/// Samples at `rate_hz` for `duration_secs`, with the given contacts, the bias and noise.
pub fn stream(contacts: &[ContactSpec], duration_secs: f64, rate_hz: f64, seed: u64) -> Vec<Sample> {
    let mut rng = SplitMix64::new(seed);
    let n = (duration_secs * rate_hz) as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 / rate_hz;
            let mut w = bias();
            for c in contacts {
                w = w + c.wrench_at(t);
            }
            let noisy = Wrench::new(
                w.force + rng.gaussian3_open(FORCE_STD_N),
                w.torque + rng.gaussian3_open(TORQUE_STD_NM),
            );
            Sample::new(t, noisy)
        })
        .collect()
}
