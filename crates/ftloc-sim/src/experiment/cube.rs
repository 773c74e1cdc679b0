//! The workpiece: a cube touched by the probe, and the robot poses that
//! touch it.
//!
//! The cube (side [`CUBE_SIDE_M`]) sits with its centre at
//! [`CUBE_CENTRE_WORLD_M`], on a post so that all six faces can be reached.
//! To touch a point of a face with outward normal `N` the probe axis (the
//! sensor's `+z` in the world) is `−N` tilted by `tilt` towards azimuth
//! `φ`, and the wrist is rolled by `ψ` about it. In the sensor frame the
//! face pushes the tool along `Rᵀ N`, and the ball touches the face at
//! `c − r Rᵀ N` (`c` the ball centre, `r` its radius).

use nalgebra::{Point3, Unit, UnitQuaternion, Vector3};

use crate::dmath::{atan2, axis_angle, cos, sin, tangent_basis};
use crate::rng::Rng;

/// Side of the cube (m).
pub const CUBE_SIDE_M: f64 = 0.1;
/// Centre of the cube in the world (m).
pub const CUBE_CENTRE_WORLD_M: [f64; 3] = [0.5, 0.0, 0.2];
/// Face names, by outward normal: +x, -x, +y, -y, +z (top), -z (bottom).
pub const FACE_NAMES: [&str; 6] = ["+x", "-x", "+y", "-y", "top", "bottom"];

/// The outward normal of face `k` (see [`FACE_NAMES`]).
pub fn face_normal(face: usize) -> Vector3<f64> {
    let mut n = Vector3::zeros();
    n[(face / 2).min(2)] = if face.is_multiple_of(2) { 1.0 } else { -1.0 };
    n
}

/// A touch of the cube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Touch {
    /// Face index ([`FACE_NAMES`]).
    pub face: usize,
    /// The touched point in the world (m).
    pub point_world: Point3<f64>,
    /// Tilt of the probe from the face normal (rad).
    pub tilt_rad: f64,
    /// `world_from_sensor` of the wrist.
    pub world_from_sensor: UnitQuaternion<f64>,
}

impl Touch {
    /// A touch of `face` at face coordinates `(u, v)` in `[-1, 1]`, with the
    /// probe tilted by `tilt_rad` towards azimuth `azimuth_rad`, rolled by
    /// `roll_rad`.
    pub fn new(face: usize, u: f64, v: f64, tilt_rad: f64, azimuth_rad: f64, roll_rad: f64) -> Self {
        let n = face_normal(face);
        let (e1, e2) = tangent_basis(&n);
        let half = 0.5 * CUBE_SIDE_M;
        let point_world = Point3::from(CUBE_CENTRE_WORLD_M) + n * half + (e1 * u + e2 * v) * half;
        // Probe axis: -n tilted by `tilt` towards the azimuth direction.
        let tilt_dir = e1 * cos(azimuth_rad) + e2 * sin(azimuth_rad);
        let axis_world = (-n * cos(tilt_rad) + tilt_dir * sin(tilt_rad)).normalize();
        let align = rotation_between(&Vector3::z(), &axis_world);
        let roll = axis_angle(&Vector3::z_axis(), roll_rad);
        Self {
            face,
            point_world,
            tilt_rad,
            world_from_sensor: align * roll,
        }
    }

    /// A random touch of `face`: point uniform on the central 80 % of the
    /// face, tilt uniform in `[tilt_min, tilt_max]`, random azimuth and roll.
    pub fn random_on(face: usize, tilt_range_rad: (f64, f64), rng: &mut Rng) -> Self {
        use std::f64::consts::TAU;
        let u = rng.uniform_range(-0.8, 0.8);
        let v = rng.uniform_range(-0.8, 0.8);
        let tilt = rng.uniform_range(tilt_range_rad.0, tilt_range_rad.1);
        let az = rng.uniform_range(0.0, TAU);
        let roll = rng.uniform_range(0.0, TAU);
        Self::new(face, u, v, tilt, az, roll)
    }

    /// The direction (unit, sensor frame) in which the face pushes the tool.
    pub fn push_direction_in_sensor(&self) -> Vector3<f64> {
        self.world_from_sensor.inverse_transform_vector(&face_normal(self.face))
    }
}

/// The shortest rotation taking unit `a` to unit `b`.
pub fn rotation_between(a: &Vector3<f64>, b: &Vector3<f64>) -> UnitQuaternion<f64> {
    let cross = a.cross(b);
    let s = cross.norm();
    let c = a.dot(b);
    if s < 1e-15 {
        if c > 0.0 {
            return UnitQuaternion::identity();
        }
        let (e1, _) = tangent_basis(a);
        return axis_angle(&Unit::new_unchecked(e1), std::f64::consts::PI);
    }
    axis_angle(&Unit::new_unchecked(cross / s), atan2(s, c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_probe_points_into_the_face_at_the_given_tilt() {
        for face in 0..6 {
            let t = Touch::new(face, 0.3, -0.2, 0.4, 1.0, 2.0);
            let axis = t.world_from_sensor * Vector3::z();
            let angle = (-face_normal(face)).dot(&axis).acos();
            assert_relative_eq!(angle, 0.4, epsilon = 1e-12);
            // The push direction is the face normal seen from the sensor.
            assert_relative_eq!(
                t.world_from_sensor * t.push_direction_in_sensor(),
                face_normal(face),
                epsilon = 1e-12
            );
        }
    }
}
