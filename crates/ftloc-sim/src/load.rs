//! Persistent external loads: a cable (or hose) that catches on the tool
//! and keeps pulling.
//!
//! # Model
//! A [`LoadSpec`] is a point force of fixed direction `u` at a point `q` of
//! the tool. From `t_start` its magnitude rises to `force_n` along a
//! raised cosine of `ramp_secs` (the catch) and then stays, to the end of
//! the log:
//!
//! ```text
//! f(t) = force_n · ½ (1 − cos(π min(1, (t − t_start) / ramp_secs))) · u   (t ≥ t_start, else 0)
//! m(t) = q × f(t)
//! ```
//!
//! The force direction never turns, so the catch alone fixes only a line
//! (its truth event is `observable: false`); after it the reading sits at a
//! new level, which is what a contact that comes later is measured against.
//! The truth lists each load as an event of kind `cable` whose interval is
//! the catch (the ramp), with `load_until_secs` the end of the log.

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use ftloc_core::Wrench;

use crate::dmath::cos;
use crate::error::{Result, SimError};

/// A persistent point load on the tool (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoadSpec {
    /// A name for the report (where it pulls).
    pub label: String,
    /// Where the load acts (m, sensor frame).
    pub point_in_sensor: Point3<f64>,
    /// Unit direction of the force on the tool (sensor frame).
    pub direction: Vector3<f64>,
    /// The force once caught (N).
    pub force_n: f64,
    /// When the catch starts (s, log time).
    pub t_start_secs: f64,
    /// Length of the catch (s): the rise from 0 to `force_n`.
    pub ramp_secs: f64,
}

impl LoadSpec {
    /// The load's wrench at `t_secs` (zero before the catch).
    pub fn wrench(&self, t_secs: f64) -> Wrench {
        let u = (t_secs - self.t_start_secs) / self.ramp_secs;
        if u.is_nan() || u <= 0.0 {
            return Wrench::default();
        }
        let magnitude = self.force_n * 0.5 * (1.0 - cos(std::f64::consts::PI * u.min(1.0)));
        Wrench::from_point_force(&self.point_in_sensor, &(self.direction * magnitude))
    }

    /// The end of the catch (s).
    pub fn t_caught_secs(&self) -> f64 {
        self.t_start_secs + self.ramp_secs
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] for a non-finite point, a direction that
    /// is not a unit vector, a non-positive force or ramp, or a negative start.
    pub fn validate(&self) -> Result<()> {
        let n = self.direction.norm();
        let ok = self.point_in_sensor.iter().all(|x| x.is_finite())
            && n.is_finite()
            && (n - 1.0).abs() < 1e-9
            && self.force_n.is_finite()
            && self.force_n > 0.0
            && self.t_start_secs.is_finite()
            && self.t_start_secs >= 0.0
            && self.ramp_secs.is_finite()
            && self.ramp_secs > 0.0;
        if ok {
            Ok(())
        } else {
            Err(SimError::InvalidSetting {
                field: "load",
                value: format!("{self:?}"),
                reason: "needs a finite point, a unit direction, a force > 0, a start >= 0 and a ramp > 0",
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_load_rises_over_its_ramp_then_stays_on_its_line() {
        let load = LoadSpec {
            label: "cable".into(),
            point_in_sensor: Point3::new(0.01, 0.0, 0.08),
            direction: Vector3::new(0.6, 0.0, -0.8),
            force_n: 2.0,
            t_start_secs: 1.0,
            ramp_secs: 0.2,
        };
        load.validate().unwrap();
        assert_eq!(load.wrench(0.99), Wrench::default());
        assert_relative_eq!(load.wrench(1.1).force.norm(), 1.0, epsilon = 1e-12);
        for t in [1.2, 1.7, 100.0] {
            let w = load.wrench(t);
            assert_relative_eq!(w.force, load.direction * 2.0, epsilon = 1e-12);
            assert_relative_eq!(w.torque, load.point_in_sensor.coords.cross(&w.force), epsilon = 1e-15);
        }
    }
}
