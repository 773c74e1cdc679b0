//! Seeded synthetic wrench logs for the pipeline tests: a quiet baseline with
//! bias and Gaussian noise, presses with a rotating force at a known point,
//! impacts, gaps, spikes, drift, tool gravity. (The core does not depend on
//! the simulator crate.)
#![allow(dead_code)]

use std::ops::{Deref, DerefMut};

use ftloc_core::{NoiseModel, Payload, Sample, Wrench};
use ftloc_seeded::SplitMix64;
use nalgebra::{Point3, UnitQuaternion, Vector3};

/// The seeded generator of these logs: the workspace's [`SplitMix64`] (all
/// its draws, through `Deref`) from the state `seed ^ 0x6A09_E667_F3BC_C908`
/// (so the logs did not change when the generator moved to `ftloc-seeded`).
pub struct Rng(SplitMix64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Self(SplitMix64::new(seed ^ 0x6A09_E667_F3BC_C908))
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

/// Sensor: rate, per-axis noise, bias.
#[derive(Debug, Clone, Copy)]
pub struct Sensor {
    /// Sample rate (Hz).
    pub rate_hz: f64,
    /// Force noise σ (N).
    pub force_std_n: f64,
    /// Torque noise σ (N·m).
    pub torque_std_n_m: f64,
    /// Constant bias.
    pub bias: Wrench,
}

impl Default for Sensor {
    /// 1 kHz, Mini45-like noise (0.05 N, 0.002 N·m), a bias of a few N.
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            force_std_n: 0.05,
            torque_std_n_m: 0.002,
            bias: Wrench::new(Vector3::new(1.5, -2.0, 4.0), Vector3::new(0.08, -0.05, 0.02)),
        }
    }
}

impl Sensor {
    /// The true noise model.
    pub fn noise(&self) -> NoiseModel {
        NoiseModel::isotropic(self.force_std_n, self.torque_std_n_m).unwrap()
    }

    /// One noise draw.
    pub fn draw(&self, rng: &mut Rng) -> Wrench {
        Wrench::new(
            Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * self.force_std_n,
            Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * self.torque_std_n_m,
        )
    }

    /// Sample period (s).
    pub fn dt(&self) -> f64 {
        1.0 / self.rate_hz
    }
}

/// Force magnitude profile of a contact.
#[derive(Debug, Clone, Copy)]
pub enum Profile {
    /// Raised-cosine ramp up over `ramp_secs`, hold, ramp down.
    Press {
        /// Peak force (N).
        peak_n: f64,
        /// Ramp duration (s); 0 for a step.
        ramp_secs: f64,
    },
    /// Half sine of the event's duration.
    Impact {
        /// Peak force (N).
        peak_n: f64,
    },
    /// Half sine followed by a damped oscillation that crosses zero.
    RingingImpact {
        /// Peak force (N).
        peak_n: f64,
        /// Ringing frequency (Hz).
        ring_hz: f64,
    },
}

/// A point contact: where, when, the force profile and its direction sweep.
#[derive(Debug, Clone, Copy)]
pub struct Contact {
    /// Contact point in S (m).
    pub point_m: Point3<f64>,
    /// Start time (s): the force is exactly zero before.
    pub start_secs: f64,
    /// Duration (s): zero after `start + duration` (except ringing).
    pub duration_secs: f64,
    /// Magnitude profile.
    pub profile: Profile,
    /// Mean direction of the force (unit).
    pub axis: Vector3<f64>,
    /// Half-angle (rad) of the cone the direction sweeps.
    pub cone_rad: f64,
    /// Sweep revolutions over the duration.
    pub turns: f64,
    /// Torsion about the force direction (N·m per N), 0 for a point contact.
    pub torsion_m: f64,
}

impl Contact {
    /// A press into the tool along -z at `point_m` with a 25° cone sweep.
    pub fn press(point_m: Point3<f64>, start_secs: f64, duration_secs: f64) -> Self {
        Self {
            point_m,
            start_secs,
            duration_secs,
            profile: Profile::Press {
                peak_n: 10.0,
                ramp_secs: 0.05,
            },
            axis: -Vector3::z(),
            cone_rad: 25f64.to_radians(),
            turns: 1.0,
            torsion_m: 0.0,
        }
    }

    /// Force magnitude at time `t`.
    pub fn magnitude(&self, t: f64) -> f64 {
        let s = t - self.start_secs;
        let d = self.duration_secs;
        match self.profile {
            Profile::Press { peak_n, ramp_secs } => {
                if !(0.0..d).contains(&s) {
                    0.0
                } else if ramp_secs <= 0.0 {
                    peak_n
                } else {
                    let up = (s / ramp_secs).min(1.0);
                    let down = ((d - s) / ramp_secs).min(1.0);
                    let r = up.min(down);
                    peak_n * 0.5 * (1.0 - (std::f64::consts::PI * r).cos())
                }
            }
            Profile::Impact { peak_n } => {
                if (0.0..d).contains(&s) {
                    peak_n * (std::f64::consts::PI * s / d).sin()
                } else {
                    0.0
                }
            }
            Profile::RingingImpact { peak_n, ring_hz } => {
                if s < 0.0 {
                    0.0
                } else if s < d {
                    peak_n * (std::f64::consts::PI * s / d).sin()
                } else {
                    let tau = 0.02;
                    let e = s - d;
                    -0.5 * peak_n * (std::f64::consts::TAU * ring_hz * e).sin() * (-e / tau).exp()
                }
            }
        }
    }

    /// Force direction at time `t`.
    pub fn direction(&self, t: f64) -> Vector3<f64> {
        let phase = std::f64::consts::TAU * self.turns * ((t - self.start_secs) / self.duration_secs).clamp(0.0, 1.0);
        let a = self.axis.normalize();
        let helper = if a.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let u = a.cross(&helper).normalize();
        let v = a.cross(&u);
        (a * self.cone_rad.cos() + (u * phase.cos() + v * phase.sin()) * self.cone_rad.sin()).normalize()
    }

    /// The noise-free contact wrench at `t`.
    pub fn wrench(&self, t: f64) -> Wrench {
        let f = self.direction(t) * self.magnitude(t);
        let mut w = Wrench::from_point_force(&self.point_m, &f);
        w.torque += f * self.torsion_m;
        w
    }
}

/// Orientation `world_from_sensor` as a function of time.
pub type Orientation = fn(f64) -> UnitQuaternion<f64>;

/// A log of `duration_secs`: bias + contacts + noise (+ optional extras).
pub struct LogBuilder {
    /// Sensor.
    pub sensor: Sensor,
    /// Duration (s).
    pub duration_secs: f64,
    /// Contacts.
    pub contacts: Vec<Contact>,
    /// Bias drift (N/s on fx, N·m/s on tx).
    pub drift_per_sec: (f64, f64),
    /// Single-sample spikes: (time, wrench added).
    pub spikes: Vec<(f64, Wrench)>,
    /// Tool payload and orientation as a function of time.
    pub payload: Option<(Payload, Orientation)>,
    /// Orientation attached to every sample even without a payload.
    pub orientation: Option<Orientation>,
}

impl LogBuilder {
    /// An empty log.
    pub fn new(sensor: Sensor, duration_secs: f64) -> Self {
        Self {
            sensor,
            duration_secs,
            contacts: Vec::new(),
            drift_per_sec: (0.0, 0.0),
            spikes: Vec::new(),
            payload: None,
            orientation: None,
        }
    }

    /// Adds a contact.
    pub fn contact(mut self, c: Contact) -> Self {
        self.contacts.push(c);
        self
    }

    /// The noise-free contact wrench at `t` (sum of contacts).
    pub fn contact_wrench(&self, t: f64) -> Wrench {
        self.contacts.iter().fold(Wrench::default(), |acc, c| acc + c.wrench(t))
    }

    /// Generates the samples.
    pub fn build(&self, seed: u64) -> Vec<Sample> {
        let mut rng = Rng::new(seed);
        let n = (self.duration_secs * self.sensor.rate_hz).round() as usize;
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let t = i as f64 / self.sensor.rate_hz;
            let mut w = self.sensor.bias + self.contact_wrench(t) + self.sensor.draw(&mut rng);
            w.force.x += self.drift_per_sec.0 * t;
            w.torque.x += self.drift_per_sec.1 * t;
            for (ts, spike) in &self.spikes {
                if (t - ts).abs() < 0.5 / self.sensor.rate_hz {
                    w = w + *spike;
                }
            }
            let mut s = Sample::new(t, w);
            if let Some((p, orient)) = &self.payload {
                let q = orient(t);
                // The sensor bias is the payload's bias here.
                s.wrench = s.wrench - self.sensor.bias + p.wrench_in_sensor(&q);
                s.world_from_sensor = Some(q);
            } else if let Some(orient) = &self.orientation {
                s.world_from_sensor = Some(orient(t));
            }
            out.push(s);
        }
        out
    }

    /// Noise-free forces of the samples of contact `k` whose wrench is
    /// above `min_force_n` (the support of the Cramér–Rao bound).
    pub fn contact_forces(&self, k: usize, min_force_n: f64) -> Vec<Vector3<f64>> {
        let c = &self.contacts[k];
        let n = (self.duration_secs * self.sensor.rate_hz).round() as usize;
        (0..n)
            .map(|i| i as f64 / self.sensor.rate_hz)
            .map(|t| c.wrench(t).force)
            .filter(|f| f.norm() > min_force_n)
            .collect()
    }
}

/// χ²(3) quantiles.
pub const CHI2_3_Q999: f64 = 16.266;
/// χ²(3) 0.9999 quantile.
pub const CHI2_3_Q9999: f64 = 21.108;
