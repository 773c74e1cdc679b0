//! Contact events: force profiles over time, the wandering force direction
//! inside the friction cone, and deformation.
//!
//! # Force of one contact
//! During an event starting at `t0`, with `τ = t − t0`, contact `k` carries
//!
//! ```text
//! f_k(τ) = share_k · F(τ) · normalize(n_k + tan(α) · ρ(τ) (cos ψ(τ) e1 + sin ψ(τ) e2))
//! ```
//!
//! with `F(τ)` the profile's magnitude ([`ForceProfile`]), `n_k` the push
//! direction (into the tool), `e1, e2` a tangent basis and `α` the cone
//! half-angle: the direction wanders inside a cone of half-angle `α` about
//! `n_k`, as friction lets the tangential force change (Coulomb friction with
//! `μ = tan α`). The tangential offset is a sum of two sinusoids per axis with
//! random phases and frequencies near `wander_hz` and twice it, clipped to the
//! unit disc, so it is smooth, stays inside the cone and covers it.
//!
//! A press-and-hold ([`ForceProfile::Hold`]) wanders only while it rises:
//! from the end of its ramp on, the force vector is constant (a still
//! plateau), then it falls along the same line.
//!
//! # Deformation
//! A soft workpiece yields while pressed; the contact point moves with the
//! load: `p_k(τ) = p_k + (F(τ) / F_peak) · migration_k`, so the point at zero
//! force is `p_k` and at the nominal peak force `p_k + migration_k`.

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::dmath::{cos, radians, sin, tan, tangent_basis};
use crate::error::{Result, SimError};
use crate::rng::Rng;
use crate::tool::{Site, Tool};

/// The magnitude of the total contact force over one event.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum ForceProfile {
    /// Quasi-static press: raised-cosine ramp up, hold with a small ripple,
    /// raised-cosine release.
    Press {
        /// Ramp-up time (s).
        ramp_secs: f64,
        /// Hold time (s).
        hold_secs: f64,
        /// Release time (s).
        release_secs: f64,
        /// Nominal force during the hold (N).
        peak_force_n: f64,
        /// Relative amplitude of the hold ripple (e.g. 0.05), at 1.3 Hz.
        hold_ripple: f64,
    },
    /// Impact: a half-sine pulse of tens of milliseconds.
    Impact {
        /// Pulse length (s).
        duration_secs: f64,
        /// Peak force (N).
        peak_force_n: f64,
    },
    /// Press and hold: a raised-cosine ramp during which the direction
    /// wanders, then a still plateau (the force vector constant: no ripple,
    /// no wander) for `hold_secs`, then a raised-cosine release along the
    /// same line.
    Hold {
        /// Ramp-up time (s), the only part in which the direction turns.
        ramp_secs: f64,
        /// Time the force stays constant (s).
        hold_secs: f64,
        /// Release time (s).
        release_secs: f64,
        /// Force during the hold (N).
        peak_force_n: f64,
    },
}

impl ForceProfile {
    /// A press of `peak_force_n` with 0.3 s ramps, a 0.6 s hold and 5 % ripple.
    pub fn press(peak_force_n: f64) -> Self {
        ForceProfile::Press {
            ramp_secs: 0.3,
            hold_secs: 0.6,
            release_secs: 0.3,
            peak_force_n,
            hold_ripple: 0.05,
        }
    }

    /// A short press (a tap) of `duration_secs` in all: raised-cosine
    /// ramp and release of `edge_secs` each, the rest held with 5 % ripple.
    pub fn tap(duration_secs: f64, edge_secs: f64, peak_force_n: f64) -> Self {
        ForceProfile::Press {
            ramp_secs: edge_secs,
            hold_secs: (duration_secs - 2.0 * edge_secs).max(0.0),
            release_secs: edge_secs,
            peak_force_n,
            hold_ripple: 0.05,
        }
    }

    /// The event's length (s).
    pub fn duration_secs(&self) -> f64 {
        match self {
            ForceProfile::Press {
                ramp_secs,
                hold_secs,
                release_secs,
                ..
            }
            | ForceProfile::Hold {
                ramp_secs,
                hold_secs,
                release_secs,
                ..
            } => ramp_secs + hold_secs + release_secs,
            ForceProfile::Impact { duration_secs, .. } => *duration_secs,
        }
    }

    /// The nominal peak force (N).
    pub fn peak_force_n(&self) -> f64 {
        match self {
            ForceProfile::Press { peak_force_n, .. }
            | ForceProfile::Impact { peak_force_n, .. }
            | ForceProfile::Hold { peak_force_n, .. } => *peak_force_n,
        }
    }

    /// A short name: `press`, `impact` or `hold`.
    pub fn kind(&self) -> &'static str {
        match self {
            ForceProfile::Press { .. } => "press",
            ForceProfile::Impact { .. } => "impact",
            ForceProfile::Hold { .. } => "hold",
        }
    }

    /// The still plateau `[start, end]` (s from the event's onset) of a
    /// press-and-hold; `None` for the other profiles.
    pub fn hold_interval_secs(&self) -> Option<[f64; 2]> {
        match *self {
            ForceProfile::Hold {
                ramp_secs, hold_secs, ..
            } => Some([ramp_secs, ramp_secs + hold_secs]),
            _ => None,
        }
    }

    /// The time (s from the onset) at which the force direction is taken
    /// at `tau`: `tau` itself, except that a press-and-hold's direction
    /// stops turning at the end of its ramp.
    pub fn direction_time_secs(&self, tau: f64) -> f64 {
        match *self {
            ForceProfile::Hold { ramp_secs, .. } => tau.min(ramp_secs),
            _ => tau,
        }
    }

    /// The force magnitude (N) at `tau` seconds into the event; `ripple_phase`
    /// offsets the hold ripple. Zero outside `[0, duration]`.
    pub fn magnitude(&self, tau: f64, ripple_phase: f64) -> f64 {
        use std::f64::consts::PI;
        if !(tau >= 0.0 && tau <= self.duration_secs()) {
            return 0.0;
        }
        match *self {
            ForceProfile::Press {
                ramp_secs,
                hold_secs,
                release_secs,
                peak_force_n,
                hold_ripple,
            } => {
                let ripple = 1.0 + hold_ripple * sin(2.0 * PI * 1.3 * tau + ripple_phase);
                if tau < ramp_secs {
                    peak_force_n * ripple * 0.5 * (1.0 - cos(PI * tau / ramp_secs))
                } else if tau < ramp_secs + hold_secs {
                    peak_force_n * ripple
                } else {
                    let u = (tau - ramp_secs - hold_secs) / release_secs;
                    peak_force_n * ripple * 0.5 * (1.0 + cos(PI * u.min(1.0)))
                }
            }
            ForceProfile::Impact {
                duration_secs,
                peak_force_n,
            } => peak_force_n * sin(PI * tau / duration_secs),
            ForceProfile::Hold {
                ramp_secs,
                hold_secs,
                release_secs,
                peak_force_n,
            } => {
                if tau < ramp_secs {
                    peak_force_n * 0.5 * (1.0 - cos(PI * tau / ramp_secs))
                } else if tau < ramp_secs + hold_secs {
                    peak_force_n
                } else {
                    let u = (tau - ramp_secs - hold_secs) / release_secs;
                    peak_force_n * 0.5 * (1.0 + cos(PI * u.min(1.0)))
                }
            }
        }
    }

    fn validate(&self) -> Result<()> {
        let ok = match *self {
            ForceProfile::Press {
                ramp_secs,
                hold_secs,
                release_secs,
                peak_force_n,
                hold_ripple,
            } => {
                ramp_secs > 0.0
                    && hold_secs >= 0.0
                    && release_secs > 0.0
                    && peak_force_n > 0.0
                    && (0.0..0.5).contains(&hold_ripple)
                    && (ramp_secs + hold_secs + release_secs + peak_force_n).is_finite()
            }
            ForceProfile::Impact {
                duration_secs,
                peak_force_n,
            } => duration_secs > 0.0 && peak_force_n > 0.0 && (duration_secs + peak_force_n).is_finite(),
            ForceProfile::Hold {
                ramp_secs,
                hold_secs,
                release_secs,
                peak_force_n,
            } => {
                ramp_secs > 0.0
                    && hold_secs >= 0.0
                    && release_secs > 0.0
                    && peak_force_n > 0.0
                    && (ramp_secs + hold_secs + release_secs + peak_force_n).is_finite()
            }
        };
        if ok {
            Ok(())
        } else {
            Err(SimError::InvalidSetting {
                field: "profile",
                value: format!("{self:?}"),
                reason: "times and forces must be finite and positive, ripple in [0, 0.5)",
            })
        }
    }
}

/// One contact point of an event.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ContactSpec {
    /// A name for the report (the site on the tool).
    pub label: String,
    /// The contact point at zero force (m, sensor frame).
    pub point_in_sensor: Point3<f64>,
    /// Unit direction in which the environment pushes the tool (sensor
    /// frame): the friction cone's axis, normally the inward surface normal.
    pub push_direction: Vector3<f64>,
    /// This contact's share of the event's force magnitude (1 for a single contact).
    pub share: f64,
    /// Half-angle of the cone inside which the force direction wanders (degrees).
    pub cone_half_angle_deg: f64,
    /// Typical frequency of the wander (Hz).
    pub wander_hz: f64,
    /// Deformation: the shift of the point at the nominal peak force (m), or none.
    pub migration_m: Option<Vector3<f64>>,
}

impl ContactSpec {
    /// A contact at a site of `tool`, pushed along the inward normal, with a
    /// 15° cone wandering at 1.5 Hz.
    ///
    /// # Errors
    /// When the site is not on the tool.
    pub fn at_site(tool: &Tool, site: &Site, label: &str) -> Result<Self> {
        let g = tool.contact_geometry(site)?;
        Ok(Self {
            label: label.to_string(),
            point_in_sensor: g.point_in_sensor,
            push_direction: -g.outward_normal,
            share: 1.0,
            cone_half_angle_deg: 15.0,
            wander_hz: 1.5,
            migration_m: None,
        })
    }

    /// The same contact with another cone half-angle (degrees).
    pub fn with_cone(mut self, half_angle_deg: f64) -> Self {
        self.cone_half_angle_deg = half_angle_deg;
        self
    }

    /// The same contact with another wander frequency (Hz).
    pub fn with_wander_hz(mut self, hz: f64) -> Self {
        self.wander_hz = hz;
        self
    }

    /// The same contact with a force share.
    pub fn with_share(mut self, share: f64) -> Self {
        self.share = share;
        self
    }

    /// The same contact, migrating by `migration_m` at peak force.
    pub fn with_migration(mut self, migration_m: Vector3<f64>) -> Self {
        self.migration_m = Some(migration_m);
        self
    }

    fn validate(&self) -> Result<()> {
        let n = self.push_direction.norm();
        let ok = self.point_in_sensor.iter().all(|x| x.is_finite())
            && n.is_finite()
            && (n - 1.0).abs() < 1e-9
            && self.share > 0.0
            && self.share <= 1.0
            && (0.0..80.0).contains(&self.cone_half_angle_deg)
            && self.wander_hz.is_finite()
            && self.wander_hz >= 0.0
            && self.migration_m.is_none_or(|m| m.iter().all(|x| x.is_finite()));
        if ok {
            Ok(())
        } else {
            Err(SimError::InvalidSetting {
                field: "contact",
                value: format!("{self:?}"),
                reason: "needs a finite point, a unit push direction, share in (0, 1], cone in [0, 80) degrees",
            })
        }
    }
}

/// One contact event: a force profile shared by one or two contacts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EventSpec {
    /// The force magnitude over time.
    pub profile: ForceProfile,
    /// The contacts (one, or two for a second simultaneous contact).
    pub contacts: Vec<ContactSpec>,
    /// Quiet time after this event (s), instead of the scenario's
    /// `gap_secs`; `None` for the scenario's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gap_after_secs: Option<f64>,
}

impl EventSpec {
    /// A single-contact event.
    pub fn single(profile: ForceProfile, contact: ContactSpec) -> Self {
        Self {
            profile,
            contacts: vec![contact],
            gap_after_secs: None,
        }
    }

    /// The same event followed by `gap_secs` of quiet (instead of the
    /// scenario's gap).
    pub fn with_gap_after(mut self, gap_secs: f64) -> Self {
        self.gap_after_secs = Some(gap_secs);
        self
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] for a bad profile or contact, or a
    /// number of contacts other than 1 or 2.
    pub fn validate(&self) -> Result<()> {
        self.profile.validate()?;
        if let Some(gap) = self.gap_after_secs
            && !(gap.is_finite() && gap > 0.0)
        {
            return Err(SimError::InvalidSetting {
                field: "gap_after_secs",
                value: gap.to_string(),
                reason: "must be > 0",
            });
        }
        if !(1..=MAX_CONTACTS).contains(&self.contacts.len()) {
            return Err(SimError::InvalidSetting {
                field: "contacts",
                value: self.contacts.len().to_string(),
                reason: "an event has one or two contacts",
            });
        }
        self.contacts.iter().try_for_each(ContactSpec::validate)
    }
}

/// Most contacts in one event.
pub const MAX_CONTACTS: usize = 2;

/// The random, per-event parameters of one contact's wander.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Wander {
    e1: Vector3<f64>,
    e2: Vector3<f64>,
    tan_alpha: f64,
    freq_hz: [f64; 4],
    phase: [f64; 4],
}

impl Wander {
    pub(crate) fn draw(contact: &ContactSpec, rng: &mut Rng) -> Self {
        use std::f64::consts::TAU;
        let (e1, e2) = tangent_basis(&contact.push_direction);
        let f = contact.wander_hz;
        let freq_hz = [
            f * rng.uniform_range(0.8, 1.2),
            f * rng.uniform_range(1.8, 2.6),
            f * rng.uniform_range(0.8, 1.2),
            f * rng.uniform_range(1.8, 2.6),
        ];
        let phase = [
            rng.uniform_range(0.0, TAU),
            rng.uniform_range(0.0, TAU),
            rng.uniform_range(0.0, TAU),
            rng.uniform_range(0.0, TAU),
        ];
        Self {
            e1,
            e2,
            tan_alpha: tan(radians(contact.cone_half_angle_deg)),
            freq_hz,
            phase,
        }
    }

    /// The unit force direction at `tau` for push direction `n`.
    pub(crate) fn direction(&self, n: &Vector3<f64>, tau: f64) -> Vector3<f64> {
        if self.tan_alpha == 0.0 {
            return *n;
        }
        use std::f64::consts::TAU;
        let s = |i: usize| sin(TAU * self.freq_hz[i] * tau + self.phase[i]);
        let mut x = 0.6 * s(0) + 0.4 * s(1);
        let mut y = 0.6 * s(2) + 0.4 * s(3);
        let r2 = x * x + y * y;
        if r2 > 1.0 {
            let r = r2.sqrt();
            x /= r;
            y /= r;
        }
        (n + (self.e1 * x + self.e2 * y) * self.tan_alpha).normalize()
    }
}
