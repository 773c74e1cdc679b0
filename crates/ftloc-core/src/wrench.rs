//! Wrenches (force and torque) and their change of frame.
//!
//! # Convention
//! A [`Wrench`] is the force `f` (N) and torque `m` (N·m) that the
//! environment exerts on the tool, expressed in some frame A, with the torque
//! taken about A's origin. A point contact at `p` (m, in A) gives
//! `m = p × f`.
//!
//! # Change of frame
//! Let `b_from_a = (R, t)` map points of A into B: `x_b = R x_a + t`. The same
//! physical wrench seen in B is
//!
//! ```text
//! f_b = R f_a
//! m_b = R m_a + t × (R f_a)
//! ```
//!
//! (the torque about B's origin of a force acting at `x_b` is
//! `x_b × f_b = (R x_a + t) × R f_a = R (x_a × f_a) + t × f_b`).

use nalgebra::{Isometry3, Point3, Vector3, Vector6};

use crate::error::{Result, ensure_finite};

/// A force/torque pair acting on the tool, in one frame, torque about that
/// frame's origin.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force in newtons.
    pub force: Vector3<f64>,
    /// Torque in newton-metres, about the frame's origin.
    pub torque: Vector3<f64>,
}

impl Wrench {
    /// A wrench from its force (N) and torque (N·m).
    pub const fn new(force: Vector3<f64>, torque: Vector3<f64>) -> Self {
        Self { force, torque }
    }

    /// The wrench of a pure point force `force` applied at `point`:
    /// torque `point × force`.
    pub fn from_point_force(point: &Point3<f64>, force: &Vector3<f64>) -> Self {
        Self {
            force: *force,
            torque: point.coords.cross(force),
        }
    }

    /// The wrench as the 6-vector `[f; m]`.
    pub fn to_vector(&self) -> Vector6<f64> {
        Vector6::new(
            self.force.x,
            self.force.y,
            self.force.z,
            self.torque.x,
            self.torque.y,
            self.torque.z,
        )
    }

    /// The wrench from the 6-vector `[f; m]`.
    pub fn from_vector(v: &Vector6<f64>) -> Self {
        Self {
            force: Vector3::new(v[0], v[1], v[2]),
            torque: Vector3::new(v[3], v[4], v[5]),
        }
    }

    /// Errors unless all six components are finite.
    pub fn check_finite(&self) -> Result<()> {
        ensure_finite(&self.force, "force")?;
        ensure_finite(&self.torque, "torque")
    }

    /// This wrench (given in frame A) expressed in frame B, where `b_from_a`
    /// maps A's points into B: `f_b = R f_a`, `m_b = R m_a + t × f_b`.
    pub fn transformed(&self, b_from_a: &Isometry3<f64>) -> Self {
        let force = b_from_a.rotation * self.force;
        let torque = b_from_a.rotation * self.torque + b_from_a.translation.vector.cross(&force);
        Self { force, torque }
    }

    /// The torque residual `m - p × f` of this wrench for a candidate contact
    /// point `p`; zero for an exact point contact at `p`.
    pub fn torque_residual(&self, point: &Point3<f64>) -> Vector3<f64> {
        self.torque - point.coords.cross(&self.force)
    }
}

impl std::ops::Sub for Wrench {
    type Output = Wrench;
    fn sub(self, rhs: Wrench) -> Wrench {
        Wrench::new(self.force - rhs.force, self.torque - rhs.torque)
    }
}

impl std::ops::Add for Wrench {
    type Output = Wrench;
    fn add(self, rhs: Wrench) -> Wrench {
        Wrench::new(self.force + rhs.force, self.torque + rhs.torque)
    }
}

impl std::ops::Mul<f64> for Wrench {
    type Output = Wrench;
    fn mul(self, k: f64) -> Wrench {
        Wrench::new(self.force * k, self.torque * k)
    }
}

/// The skew-symmetric matrix `[v]×` with `[v]× w = v × w`.
pub fn skew(v: &Vector3<f64>) -> nalgebra::Matrix3<f64> {
    nalgebra::Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::{Translation3, UnitQuaternion};

    #[test]
    fn change_of_frame_moves_the_contact_point_with_the_frame() {
        let point_in_a = Point3::new(0.01, -0.02, 0.15);
        let force_in_a = Vector3::new(1.0, 2.0, -3.0);
        let w_a = Wrench::from_point_force(&point_in_a, &force_in_a);
        let b_from_a = Isometry3::from_parts(
            Translation3::new(0.3, -0.1, 0.2),
            UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1),
        );
        let w_b = w_a.transformed(&b_from_a);
        let point_in_b = b_from_a * point_in_a;
        let expected = Wrench::from_point_force(&point_in_b, &(b_from_a.rotation * force_in_a));
        assert_relative_eq!(w_b.force, expected.force, epsilon = 1e-12);
        assert_relative_eq!(w_b.torque, expected.torque, epsilon = 1e-12);
    }

    #[test]
    fn skew_is_the_cross_product() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.4, 1.5);
        assert_relative_eq!(skew(&a) * b, a.cross(&b), epsilon = 1e-15);
    }
}
