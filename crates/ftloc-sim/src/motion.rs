//! The robot wrist's motion: orientation `world_from_sensor` over time, with
//! the angular velocity and accelerations the inertial wrench needs.
//!
//! A [`Motion::Waypoints`] path holds each orientation for `hold_secs`, then
//! rotates to the next one in `move_secs` along the geodesic with a
//! minimum-jerk time law `s(u) = 10u³ − 15u⁴ + 6u⁵` (Flash & Hogan, J.
//! Neurosci. 5(7), 1985), so velocity and acceleration are zero at each
//! waypoint. During a move the sensor frame turns about a fixed axis `k` of
//! the sensor frame by `θ s(u)`: `ω = k θ ṡ`, `α = k θ s̈`; the sensor origin
//! translates by `d_world s(u)` (alternating sign), `a = Rᵀ d_world s̈`.
//!
//! A [`Motion::Shuttle`] keeps one orientation and only translates, back
//! and forth by `displacement_m` with the same time law: the tool's weight
//! never changes, and its inertial wrench `-m a` at the centre of mass
//! (peak `|m D| · 5.7735 / T²` at `u = 1/2 ∓ 1/√12`) is there only while
//! it moves, as on a robot that carries its tool from one touch to the next
//! without logging accelerations. Its moves are the truth's `motion`
//! events ([`Motion::move_intervals`]).
//!
//! A [`Motion::Trajectory`] goes through [`PoseWaypoint`]s (orientation and
//! position): it holds each for `hold_secs`, then moves to the next in
//! `move_secs`, turning along the geodesic and translating along the
//! straight line with the same minimum-jerk law, so that every move turns
//! about its own axis with an angular acceleration `α = k θ s̈` and
//! accelerates the origin by `a = Rᵀ (p₁ − p₀) s̈`. Its moves are the
//! truth's `motion` events too.
//!
//! Every motion also gives the sensor origin's position in the world
//! ([`PoseState::position_in_world`], for the pose columns): a
//! `Waypoints` or `Shuttle` path starts at the world origin.

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::dmath::{exp_map, log_map, quat_wxyz};
use crate::error::{Result, SimError};

/// One pose of a [`Motion::Trajectory`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseWaypoint {
    /// `world_from_sensor` as `[w, x, y, z]`.
    pub world_from_sensor_wxyz: [f64; 4],
    /// The sensor origin in the world (m).
    pub position_m: [f64; 3],
}

/// How the wrist moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Motion {
    /// A fixed orientation (quaternion `[w, x, y, z]` of `world_from_sensor`).
    Fixed {
        /// `world_from_sensor` as `[w, x, y, z]`.
        world_from_sensor_wxyz: [f64; 4],
    },
    /// Hold each orientation, then move to the next (cyclic).
    Waypoints {
        /// The orientations `world_from_sensor`, `[w, x, y, z]`.
        poses_wxyz: Vec<[f64; 4]>,
        /// Time spent still at each waypoint (s).
        hold_secs: f64,
        /// Time of each move (s, > 0).
        move_secs: f64,
        /// Translation of the sensor origin during each move (m, world
        /// frame), alternating in sign.
        move_translation_m: Vector3<f64>,
    },
    /// One fixed orientation; the sensor origin holds still for
    /// `hold_secs`, then translates by `displacement_m` in `move_secs`,
    /// holds, translates back by `-displacement_m`, and so on (module docs).
    Shuttle {
        /// `world_from_sensor` as `[w, x, y, z]`, for the whole log.
        world_from_sensor_wxyz: [f64; 4],
        /// Time spent still between moves (s); the log starts with one.
        hold_secs: f64,
        /// Time of each move (s, > 0).
        move_secs: f64,
        /// Translation of the sensor origin in each move (m, world frame),
        /// alternating in sign.
        displacement_m: Vector3<f64>,
    },
    /// Hold each pose, then move to the next (cyclic), turning and
    /// translating together with a minimum-jerk law (module docs).
    Trajectory {
        /// The poses (at least one).
        waypoints: Vec<PoseWaypoint>,
        /// Time spent still at each waypoint (s); the log starts with one.
        hold_secs: f64,
        /// Time of each move (s, > 0).
        move_secs: f64,
    },
}

/// The minimum-jerk time law at `u` in `[0, 1]` of a move of `move_secs`:
/// `(s, ṡ, s̈)`.
fn minimum_jerk(u: f64, move_secs: f64) -> (f64, f64, f64) {
    let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    let s_dot = 30.0 * u * u * (1.0 - u) * (1.0 - u) / move_secs;
    let s_ddot = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (move_secs * move_secs);
    (s, s_dot, s_ddot)
}

/// The wrist's state at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoseState {
    /// `world_from_sensor`.
    pub world_from_sensor: UnitQuaternion<f64>,
    /// Angular velocity of the sensor frame (rad/s, sensor axes).
    pub omega: Vector3<f64>,
    /// Angular acceleration (rad/s², sensor axes).
    pub alpha: Vector3<f64>,
    /// Linear acceleration of the sensor origin (m/s², sensor axes).
    pub accel: Vector3<f64>,
    /// The sensor origin in the world (m).
    pub position_in_world: Vector3<f64>,
    /// True while the wrist is still (within a hold or a fixed pose).
    pub still: bool,
}

impl Motion {
    /// The sensor pointing straight down (`+z` of the sensor along world `-z`):
    /// a rotation by π about world x.
    pub fn pointing_down() -> Self {
        Motion::Fixed {
            world_from_sensor_wxyz: [0.0, 1.0, 0.0, 0.0],
        }
    }

    /// Checks the settings.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] for an empty path, a zero quaternion or a
    /// non-positive move time.
    pub fn validate(&self) -> Result<()> {
        let quat_ok = |q: &[f64; 4]| q.iter().all(|x| x.is_finite()) && q.iter().map(|x| x * x).sum::<f64>() > 1e-12;
        let ok = match self {
            Motion::Fixed { world_from_sensor_wxyz } => quat_ok(world_from_sensor_wxyz),
            Motion::Waypoints {
                poses_wxyz,
                hold_secs,
                move_secs,
                move_translation_m,
            } => {
                !poses_wxyz.is_empty()
                    && poses_wxyz.iter().all(quat_ok)
                    && hold_secs.is_finite()
                    && *hold_secs >= 0.0
                    && move_secs.is_finite()
                    && *move_secs > 0.0
                    && move_translation_m.iter().all(|x| x.is_finite())
            }
            Motion::Shuttle {
                world_from_sensor_wxyz,
                hold_secs,
                move_secs,
                displacement_m,
            } => {
                quat_ok(world_from_sensor_wxyz)
                    && hold_secs.is_finite()
                    && *hold_secs >= 0.0
                    && move_secs.is_finite()
                    && *move_secs > 0.0
                    && displacement_m.iter().all(|x| x.is_finite())
            }
            Motion::Trajectory {
                waypoints,
                hold_secs,
                move_secs,
            } => {
                !waypoints.is_empty()
                    && waypoints
                        .iter()
                        .all(|w| quat_ok(&w.world_from_sensor_wxyz) && w.position_m.iter().all(|x| x.is_finite()))
                    && hold_secs.is_finite()
                    && *hold_secs >= 0.0
                    && move_secs.is_finite()
                    && *move_secs > 0.0
            }
        };
        if ok {
            Ok(())
        } else {
            Err(SimError::InvalidSetting {
                field: "motion",
                value: format!("{self:?}"),
                reason: "needs non-zero quaternions, hold >= 0 s and move > 0 s",
            })
        }
    }

    /// True when the orientation or the position changes over time.
    pub fn is_moving(&self) -> bool {
        match self {
            Motion::Fixed { .. } => false,
            Motion::Waypoints { poses_wxyz, .. } => poses_wxyz.len() > 1,
            Motion::Shuttle { displacement_m, .. } => displacement_m.norm() > 0.0,
            Motion::Trajectory { waypoints, .. } => waypoints.len() > 1,
        }
    }

    /// The intervals `[t0, t1]` (s) of the moves that start before
    /// `duration_secs` (the last one may end after it); none for a fixed
    /// pose.
    pub fn move_intervals(&self, duration_secs: f64) -> Vec<[f64; 2]> {
        let (hold, mv) = match self {
            Motion::Fixed { .. } => return Vec::new(),
            Motion::Waypoints { poses_wxyz, .. } if poses_wxyz.len() < 2 => return Vec::new(),
            Motion::Trajectory { waypoints, .. } if waypoints.len() < 2 => return Vec::new(),
            Motion::Waypoints {
                hold_secs, move_secs, ..
            }
            | Motion::Shuttle {
                hold_secs, move_secs, ..
            }
            | Motion::Trajectory {
                hold_secs, move_secs, ..
            } => (*hold_secs, *move_secs),
        };
        let period = hold + mv;
        let mut out = Vec::new();
        let mut k = 0.0;
        while k * period + hold < duration_secs {
            out.push([k * period + hold, (k + 1.0) * period]);
            k += 1.0;
        }
        out
    }

    /// The intervals `[t0, t1]` (s) during which the wrist is still, up to `duration_secs`.
    pub fn still_intervals(&self, duration_secs: f64) -> Vec<[f64; 2]> {
        match self {
            Motion::Fixed { .. } => vec![[0.0, duration_secs]],
            Motion::Waypoints {
                hold_secs, move_secs, ..
            }
            | Motion::Shuttle {
                hold_secs, move_secs, ..
            }
            | Motion::Trajectory {
                hold_secs, move_secs, ..
            } => {
                let period = hold_secs + move_secs;
                let mut out = Vec::new();
                let mut t0 = 0.0;
                while t0 < duration_secs && *hold_secs > 0.0 {
                    out.push([t0, (t0 + hold_secs).min(duration_secs)]);
                    t0 += period;
                }
                out
            }
        }
    }

    /// The wrist state at time `t_secs`.
    pub fn state(&self, t_secs: f64) -> PoseState {
        match self {
            Motion::Fixed { world_from_sensor_wxyz } => PoseState {
                world_from_sensor: quat_wxyz(*world_from_sensor_wxyz),
                omega: Vector3::zeros(),
                alpha: Vector3::zeros(),
                accel: Vector3::zeros(),
                position_in_world: Vector3::zeros(),
                still: true,
            },
            Motion::Waypoints {
                poses_wxyz,
                hold_secs,
                move_secs,
                move_translation_m,
            } => {
                let n = poses_wxyz.len();
                let period = hold_secs + move_secs;
                let k = (t_secs / period).floor().max(0.0);
                let tau = t_secs - k * period;
                let k = k as usize;
                let from = quat_wxyz(poses_wxyz[k % n]);
                // Even moves go out by the translation, odd ones come back.
                let (start, sign) = if k.is_multiple_of(2) {
                    (Vector3::zeros(), 1.0)
                } else {
                    (*move_translation_m, -1.0)
                };
                if tau < *hold_secs || n == 1 {
                    return PoseState {
                        world_from_sensor: from,
                        omega: Vector3::zeros(),
                        alpha: Vector3::zeros(),
                        accel: Vector3::zeros(),
                        position_in_world: if n == 1 { Vector3::zeros() } else { start },
                        still: true,
                    };
                }
                let to = quat_wxyz(poses_wxyz[(k + 1) % n]);
                // Rotation from `from` to `to` in the sensor (body) frame.
                let rot_vec = log_map(&(from.inverse() * to));
                let u = (tau - hold_secs) / move_secs;
                let (s, s_dot, s_ddot) = minimum_jerk(u, *move_secs);
                let q = from * exp_map(&(rot_vec * s));
                let accel_world = move_translation_m * (sign * s_ddot);
                PoseState {
                    world_from_sensor: q,
                    omega: rot_vec * s_dot,
                    alpha: rot_vec * s_ddot,
                    accel: q.inverse_transform_vector(&accel_world),
                    position_in_world: start + move_translation_m * (sign * s),
                    still: false,
                }
            }
            Motion::Shuttle {
                world_from_sensor_wxyz,
                hold_secs,
                move_secs,
                displacement_m,
            } => {
                let q = quat_wxyz(*world_from_sensor_wxyz);
                let period = hold_secs + move_secs;
                let k = (t_secs / period).floor().max(0.0);
                let tau = t_secs - k * period;
                let (start, sign) = if (k as usize).is_multiple_of(2) {
                    (Vector3::zeros(), 1.0)
                } else {
                    (*displacement_m, -1.0)
                };
                let still = PoseState {
                    world_from_sensor: q,
                    omega: Vector3::zeros(),
                    alpha: Vector3::zeros(),
                    accel: Vector3::zeros(),
                    position_in_world: start,
                    still: true,
                };
                if tau < *hold_secs {
                    return still;
                }
                let u = (tau - hold_secs) / move_secs;
                let (s, _, s_ddot) = minimum_jerk(u, *move_secs);
                PoseState {
                    accel: q.inverse_transform_vector(&(displacement_m * (sign * s_ddot))),
                    position_in_world: start + displacement_m * (sign * s),
                    still: false,
                    ..still
                }
            }
            Motion::Trajectory {
                waypoints,
                hold_secs,
                move_secs,
            } => {
                let n = waypoints.len();
                let period = hold_secs + move_secs;
                let k = (t_secs / period).floor().max(0.0);
                let tau = t_secs - k * period;
                let k = k as usize;
                let from = &waypoints[k % n];
                let q0 = quat_wxyz(from.world_from_sensor_wxyz);
                let p0 = Vector3::from(from.position_m);
                if tau < *hold_secs || n == 1 {
                    return PoseState {
                        world_from_sensor: q0,
                        omega: Vector3::zeros(),
                        alpha: Vector3::zeros(),
                        accel: Vector3::zeros(),
                        position_in_world: p0,
                        still: true,
                    };
                }
                let to = &waypoints[(k + 1) % n];
                let rot_vec = log_map(&(q0.inverse() * quat_wxyz(to.world_from_sensor_wxyz)));
                let d = Vector3::from(to.position_m) - p0;
                let u = (tau - hold_secs) / move_secs;
                let (s, s_dot, s_ddot) = minimum_jerk(u, *move_secs);
                let q = q0 * exp_map(&(rot_vec * s));
                PoseState {
                    world_from_sensor: q,
                    omega: rot_vec * s_dot,
                    alpha: rot_vec * s_ddot,
                    accel: q.inverse_transform_vector(&(d * s_ddot)),
                    position_in_world: p0 + d * s,
                    still: false,
                }
            }
        }
    }

    /// The largest inertial acceleration (m/s²) of a move: `5.7735 |D| / T²`
    /// for a [`Motion::Shuttle`] (translation only), `None` otherwise.
    pub fn shuttle_peak_acceleration(&self) -> Option<f64> {
        match self {
            Motion::Shuttle {
                move_secs,
                displacement_m,
                ..
            } => Some(10.0 / 3f64.sqrt() * displacement_m.norm() / (move_secs * move_secs)),
            _ => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn angular_velocity_is_the_derivative_of_the_orientation() {
        let motion = Motion::Waypoints {
            poses_wxyz: vec![[1.0, 0.0, 0.0, 0.0], [0.9, 0.3, -0.2, 0.1]],
            hold_secs: 0.2,
            move_secs: 1.0,
            move_translation_m: Vector3::new(0.1, 0.0, 0.0),
        };
        let t = 0.55;
        let h = 1e-6;
        let s = motion.state(t);
        let q_next = motion.state(t + h).world_from_sensor;
        let q_prev = motion.state(t - h).world_from_sensor;
        // Body-frame angular velocity: R^-1 dR/dt ≈ log(q_prev⁻¹ q_next) / 2h.
        let numeric = log_map(&(q_prev.inverse() * q_next)) / (2.0 * h);
        assert_relative_eq!(numeric, s.omega, epsilon = 1e-6);
        let w_next = motion.state(t + h).omega;
        let w_prev = motion.state(t - h).omega;
        assert_relative_eq!((w_next - w_prev) / (2.0 * h), s.alpha, epsilon = 1e-4);
    }

    #[test]
    fn a_trajectory_turns_and_translates_with_its_stated_derivatives() {
        let motion = Motion::Trajectory {
            waypoints: vec![
                PoseWaypoint {
                    world_from_sensor_wxyz: [0.0, 1.0, 0.0, 0.0],
                    position_m: [0.0, 0.0, 0.0],
                },
                PoseWaypoint {
                    world_from_sensor_wxyz: [0.5, 0.6, -0.3, 0.2],
                    position_m: [0.2, -0.1, 0.05],
                },
                PoseWaypoint {
                    world_from_sensor_wxyz: [0.1, -0.2, 0.9, 0.4],
                    position_m: [-0.1, 0.15, 0.1],
                },
            ],
            hold_secs: 0.3,
            move_secs: 1.2,
        };
        assert_eq!(motion.move_intervals(3.3), vec![[0.3, 1.5], [1.8, 3.0]]);
        let h = 1e-5;
        for t in [0.41, 0.77, 1.23, 1.93, 2.5, 2.97] {
            let s = motion.state(t);
            assert!(!s.still);
            let (prev, next) = (motion.state(t - h), motion.state(t + h));
            let numeric_omega = log_map(&(prev.world_from_sensor.inverse() * next.world_from_sensor)) / (2.0 * h);
            assert_relative_eq!(numeric_omega, s.omega, epsilon = 1e-7);
            assert_relative_eq!((next.omega - prev.omega) / (2.0 * h), s.alpha, epsilon = 1e-5);
            // The origin's acceleration: the second difference of the
            // position, in world axes, is R a.
            let second = (next.position_in_world - s.position_in_world * 2.0 + prev.position_in_world) / (h * h);
            let accel_world = s.world_from_sensor.transform_vector(&s.accel);
            assert_relative_eq!(second, accel_world, epsilon = 1e-4);
            // Each move turns about one axis: α is parallel to ω.
            assert!(s.omega.cross(&s.alpha).norm() <= 1e-12 * (1.0 + s.omega.norm() * s.alpha.norm()));
        }
        // At rest at the waypoints, with zero rates, and the second move
        // turns about another axis than the first.
        let at = |t: f64| motion.state(t);
        assert!(at(1.6).still && at(1.6).omega == Vector3::zeros());
        assert_eq!(at(1.6).position_in_world, Vector3::new(0.2, -0.1, 0.05));
        assert_relative_eq!(
            at(1.6).world_from_sensor,
            quat_wxyz([0.5, 0.6, -0.3, 0.2]),
            epsilon = 1e-12
        );
        let (w1, w2) = (at(0.9).omega.normalize(), at(2.4).omega.normalize());
        assert!(w1.dot(&w2).abs() < 0.99, "{w1} {w2}");
    }

    #[test]
    fn a_shuttle_accelerates_only_while_it_moves_and_peaks_as_stated() {
        let motion = Motion::Shuttle {
            world_from_sensor_wxyz: [0.0, 1.0, 0.0, 0.0],
            hold_secs: 0.5,
            move_secs: 0.8,
            displacement_m: Vector3::new(0.1, -0.05, 0.02),
        };
        let peak = motion.shuttle_peak_acceleration().unwrap();
        let mut largest: f64 = 0.0;
        for i in 0..=2600 {
            let t = i as f64 * 1e-3;
            let s = motion.state(t);
            assert_eq!(s.omega, Vector3::zeros());
            assert_relative_eq!(s.world_from_sensor, quat_wxyz([0.0, 1.0, 0.0, 0.0]));
            let moving = motion.move_intervals(2.6).iter().any(|m| t > m[0] && t < m[1]);
            if !moving {
                assert_eq!(s.accel, Vector3::zeros(), "t = {t}");
            }
            largest = largest.max(s.accel.norm());
        }
        assert!(
            largest <= peak * (1.0 + 1e-12) && largest > 0.999 * peak,
            "{largest} vs {peak}"
        );
        assert_eq!(motion.move_intervals(2.6), vec![[0.5, 1.3], [1.8, 2.6]]);
    }
}
