//! The line of action of a wrench, and the closest points of two lines.
//!
//! A wrench `(f, m)` with `f ≠ 0` is equivalent to the force `f` acting
//! along the line (Plücker coordinates; Salisbury 1984)
//!
//! ```text
//! a = (f × m) / |f|²      (the line's point nearest the origin)
//! u = f / |f|             (its unit direction)
//! h = (f · m) / |f|²      (pitch, m; 0 for a pure point contact)
//! ```
//!
//! plus a couple `h f` about it. Every point `a + s u` satisfies
//! `m - h f = (a + s u) × f`, so a point contact can lie anywhere on the line.

use nalgebra::{Point3, Vector3};

use crate::error::{CoreError, Result};
use crate::wrench::Wrench;

/// The smallest force magnitude (N) for which a line of action is defined.
pub const MIN_FORCE_N: f64 = 1e-9;

/// The line of action of a wrench.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineOfAction {
    /// The line's point nearest the frame's origin, in metres.
    pub point: Point3<f64>,
    /// Unit direction, the direction of the force.
    pub direction: Vector3<f64>,
    /// Pitch `f·m/|f|²` in metres: the torque about the line per unit force.
    /// Zero for a pure point contact; large for a soft-finger torsion or two
    /// contacts.
    pub pitch_m: f64,
}

impl LineOfAction {
    /// The line of action of `wrench`.
    ///
    /// # Errors
    /// [`CoreError::NonFinite`] for a non-finite wrench,
    /// [`CoreError::ZeroForce`] when `|f| < MIN_FORCE_N`.
    pub fn from_wrench(wrench: &Wrench) -> Result<Self> {
        wrench.check_finite()?;
        let f2 = wrench.force.norm_squared();
        let f = f2.sqrt();
        if f.is_nan() || f < MIN_FORCE_N {
            return Err(CoreError::ZeroForce {
                force_n: f,
                min_n: MIN_FORCE_N,
            });
        }
        Ok(Self {
            point: Point3::from(wrench.force.cross(&wrench.torque) / f2),
            direction: wrench.force / f,
            pitch_m: wrench.force.dot(&wrench.torque) / f2,
        })
    }

    /// The point of the line at signed distance `s` (m) from [`Self::point`].
    pub fn at(&self, s: f64) -> Point3<f64> {
        self.point + self.direction * s
    }

    /// Distance (m) from `p` to the line.
    pub fn distance_to(&self, p: &Point3<f64>) -> f64 {
        (p - self.point).cross(&self.direction).norm()
    }

    /// The point of the line nearest to `p`.
    pub fn project(&self, p: &Point3<f64>) -> Point3<f64> {
        self.at((p - self.point).dot(&self.direction))
    }
}

/// The closest points of two lines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoints {
    /// The point on the first line nearest the second.
    pub on_first: Point3<f64>,
    /// The point on the second line nearest the first.
    pub on_second: Point3<f64>,
    /// Their distance (m).
    pub distance_m: f64,
    /// The angle between the two directions, radians in `[0, π/2]`.
    pub angle_rad: f64,
}

impl ClosestPoints {
    /// The midpoint of the two closest points.
    pub fn midpoint(&self) -> Point3<f64> {
        Point3::from(0.5 * (self.on_first.coords + self.on_second.coords))
    }
}

/// Exact closest points of two 3-D lines.
///
/// With `w = a₁ - a₂`, `b = u₁·u₂` and unit directions, the parameters of the
/// common perpendicular's feet are
/// `s₁ = (b (u₂·w) - u₁·w) / (1 - b²)`, `s₂ = (u₂·w - b (u₁·w)) / (1 - b²)`.
///
/// Returns `None` when the lines are parallel to within `min_angle_rad`
/// (there is then no unique pair).
pub fn closest_points(first: &LineOfAction, second: &LineOfAction, min_angle_rad: f64) -> Option<ClosestPoints> {
    let u1 = first.direction;
    let u2 = second.direction;
    let sin_angle = u1.cross(&u2).norm();
    let angle_rad = sin_angle.atan2(u1.dot(&u2).abs());
    if angle_rad.is_nan() || angle_rad <= min_angle_rad.max(1e-12) {
        return None;
    }
    let w = first.point - second.point;
    let b = u1.dot(&u2);
    let d = sin_angle * sin_angle;
    let s1 = (b * u2.dot(&w) - u1.dot(&w)) / d;
    let s2 = (u2.dot(&w) - b * u1.dot(&w)) / d;
    let on_first = first.at(s1);
    let on_second = second.at(s2);
    Some(ClosestPoints {
        on_first,
        on_second,
        distance_m: (on_first - on_second).norm(),
        angle_rad,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn line_of_action_passes_through_the_contact() {
        let p = Point3::new(0.02, -0.01, 0.12);
        let f = Vector3::new(-3.0, 1.0, -8.0);
        let line = LineOfAction::from_wrench(&Wrench::from_point_force(&p, &f)).unwrap();
        assert!(line.distance_to(&p) < 1e-12);
        assert!(line.pitch_m.abs() < 1e-12);
        assert!(line.point.coords.dot(&line.direction).abs() < 1e-12);
        assert_relative_eq!(line.direction, f.normalize(), epsilon = 1e-15);
    }

    #[test]
    fn distance_projection_and_pitch_of_a_known_line() {
        // A wrench with a couple h f about its line: the line still passes
        // through p, and the pitch is h.
        let p = Point3::new(0.02, -0.01, 0.12);
        let f = Vector3::new(0.0, 3.0, 4.0); // |f| = 5, u = (0, 0.6, 0.8)
        let h = 0.01;
        let wrench = Wrench::new(f, p.coords.cross(&f) + h * f);
        let line = LineOfAction::from_wrench(&wrench).unwrap();
        assert_relative_eq!(line.pitch_m, h, epsilon = 1e-15);
        assert!(line.distance_to(&p) < 1e-12);
        // q is 0.3 m along the line from p and 0.05 m off it (along x, ⟂ u).
        let u = f / 5.0;
        let q = p + 0.3 * u + Vector3::new(0.05, 0.0, 0.0);
        assert_relative_eq!(line.distance_to(&q), 0.05, epsilon = 1e-14);
        assert_relative_eq!(line.project(&q), p + 0.3 * u, epsilon = 1e-14);
        assert_relative_eq!(line.at(0.3), line.point + 0.3 * u, epsilon = 1e-15);
        // Reversing the force reverses the direction, not the line or its pitch.
        let reversed = LineOfAction::from_wrench(&Wrench::new(-f, -(p.coords.cross(&f) + h * f))).unwrap();
        assert_relative_eq!(reversed.direction, -u, epsilon = 1e-15);
        assert_relative_eq!(reversed.point, line.point, epsilon = 1e-15);
        assert_relative_eq!(reversed.pitch_m, h, epsilon = 1e-15);
    }

    #[test]
    fn the_feet_of_the_common_perpendicular_of_oblique_skew_lines() {
        // Line 1 along x through (-0.2, 0, 0); line 2 at 60° to it through
        // (0.3, 0, 0.2) + 0.7 u₂. The common perpendicular joins (0.3, 0, 0)
        // and (0.3, 0, 0.2): both feet away from the lines' given points.
        let u2 = Vector3::new(60f64.to_radians().cos(), 60f64.to_radians().sin(), 0.0);
        let l1 = LineOfAction {
            point: Point3::new(-0.2, 0.0, 0.0),
            direction: Vector3::x(),
            pitch_m: 0.0,
        };
        let l2 = LineOfAction {
            point: Point3::new(0.3, 0.0, 0.2) + 0.7 * u2,
            direction: u2,
            pitch_m: 0.0,
        };
        let c = closest_points(&l1, &l2, 0.0).unwrap();
        assert_relative_eq!(c.on_first, Point3::new(0.3, 0.0, 0.0), epsilon = 1e-14);
        assert_relative_eq!(c.on_second, Point3::new(0.3, 0.0, 0.2), epsilon = 1e-14);
        assert_relative_eq!(c.distance_m, 0.2, epsilon = 1e-14);
        assert_relative_eq!(c.angle_rad, 60f64.to_radians(), epsilon = 1e-14);
        // A line given by any point of it (not the foot nearest the origin)
        // projects the same way.
        let vertical = LineOfAction {
            point: Point3::new(0.1, 0.2, 0.3),
            direction: Vector3::z(),
            pitch_m: 0.0,
        };
        assert_relative_eq!(
            vertical.project(&Point3::new(0.5, 0.2, 0.9)),
            Point3::new(0.1, 0.2, 0.9),
            epsilon = 1e-15
        );
    }

    #[test]
    fn the_angle_and_the_parallel_threshold() {
        let x = LineOfAction {
            point: Point3::origin(),
            direction: Vector3::x(),
            pitch_m: 0.0,
        };
        let tilted = |deg: f64| LineOfAction {
            point: Point3::new(0.0, 0.0, 0.1),
            direction: Vector3::new(deg.to_radians().cos(), deg.to_radians().sin(), 0.0),
            pitch_m: 0.0,
        };
        let c = closest_points(&x, &tilted(30.0), 0.0).unwrap();
        assert_relative_eq!(c.angle_rad, 30f64.to_radians(), epsilon = 1e-14);
        // 150° is 30° between the lines (directions up to sign).
        let c = closest_points(&x, &tilted(150.0), 0.0).unwrap();
        assert_relative_eq!(c.angle_rad, 30f64.to_radians(), epsilon = 1e-14);
        assert_relative_eq!(c.distance_m, 0.1, epsilon = 1e-14);
        // Below the threshold: no pair; above: a pair.
        assert!(closest_points(&x, &tilted(1.0), 2f64.to_radians()).is_none());
        assert!(closest_points(&x, &tilted(3.0), 2f64.to_radians()).is_some());
    }

    #[test]
    fn zero_and_nan_forces_are_errors() {
        let zero = Wrench::default();
        assert!(matches!(
            LineOfAction::from_wrench(&zero),
            Err(CoreError::ZeroForce { .. })
        ));
        // The documented bound: |f| < MIN_FORCE_N is refused, |f| = MIN_FORCE_N is not.
        let at_bound = Wrench::new(Vector3::new(MIN_FORCE_N, 0.0, 0.0), Vector3::zeros());
        assert!(LineOfAction::from_wrench(&at_bound).is_ok());
        let below = Wrench::new(Vector3::new(0.5 * MIN_FORCE_N, 0.0, 0.0), Vector3::zeros());
        assert!(matches!(
            LineOfAction::from_wrench(&below),
            Err(CoreError::ZeroForce { .. })
        ));
        let nan = Wrench::new(Vector3::new(f64::NAN, 1.0, 0.0), Vector3::zeros());
        assert!(matches!(
            LineOfAction::from_wrench(&nan),
            Err(CoreError::NonFinite { .. })
        ));
    }

    #[test]
    fn two_lines_through_one_point_meet_there() {
        let p = Point3::new(0.1, 0.2, -0.3);
        let l1 = LineOfAction::from_wrench(&Wrench::from_point_force(&p, &Vector3::new(1.0, 0.0, 0.2))).unwrap();
        let l2 = LineOfAction::from_wrench(&Wrench::from_point_force(&p, &Vector3::new(0.1, 1.0, -0.5))).unwrap();
        let c = closest_points(&l1, &l2, 0.0).unwrap();
        assert!(c.distance_m < 1e-12);
        assert_relative_eq!(c.midpoint(), p, epsilon = 1e-12);
    }

    #[test]
    fn skew_lines_give_the_common_perpendicular() {
        // x-axis and the line {z = 1, parallel to y}.
        let l1 = LineOfAction {
            point: Point3::origin(),
            direction: Vector3::x(),
            pitch_m: 0.0,
        };
        let l2 = LineOfAction {
            point: Point3::new(0.5, 0.0, 1.0),
            direction: Vector3::y(),
            pitch_m: 0.0,
        };
        let c = closest_points(&l1, &l2, 0.0).unwrap();
        assert_relative_eq!(c.on_first, Point3::new(0.5, 0.0, 0.0), epsilon = 1e-15);
        assert_relative_eq!(c.on_second, Point3::new(0.5, 0.0, 1.0), epsilon = 1e-15);
        assert_relative_eq!(c.distance_m, 1.0, epsilon = 1e-15);
        let parallel = LineOfAction {
            direction: -Vector3::x(),
            ..l2
        };
        assert!(closest_points(&l1, &parallel, 0.0).is_none());
    }
}
