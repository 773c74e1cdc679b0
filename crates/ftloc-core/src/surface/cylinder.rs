//! A finite solid cylinder with flat caps.

use nalgebra::{Point3, Vector3};

use super::{Surface, SurfaceContact, positive_length, pushing_into, unit_vector};
use crate::error::{Result, ensure_finite};
use crate::line::LineOfAction;
use crate::wrench::Wrench;

/// The solid `{x : 0 ≤ (x - base_center)·axis ≤ length_m, |radial part| ≤ radius_m}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cylinder {
    /// Centre of the base cap (m).
    pub base_center: Point3<f64>,
    /// Axis from the base cap to the top cap (unit; normalised when used).
    pub axis: Vector3<f64>,
    /// Distance between the caps (m), > 0.
    pub length_m: f64,
    /// Radius (m), > 0.
    pub radius_m: f64,
}

impl Cylinder {
    /// A validated cylinder with a unit axis.
    ///
    /// # Errors
    /// Non-finite values, zero axis, non-positive sizes.
    pub fn new(base_center: Point3<f64>, axis: Vector3<f64>, length_m: f64, radius_m: f64) -> Result<Self> {
        ensure_finite(&base_center.coords, "cylinder base_center")?;
        Ok(Self {
            base_center,
            axis: unit_vector(&axis, "cylinder axis")?,
            length_m: positive_length(length_m, "cylinder length_m")?,
            radius_m: positive_length(radius_m, "cylinder radius_m")?,
        })
    }
}

impl Surface for Cylinder {
    /// Slab method on the convex solid: the line `a + s u` is inside the side
    /// for `s` in the roots of `|w_r + s u_r|² = r²` (radial parts of
    /// `w = a - base_center` and `u`) and between the caps for `s` in
    /// `[(0 - w·k)/(u·k), (L - w·k)/(u·k)]` (`k` the axis). The entry point is
    /// the larger of the two entries, if not past the smaller exit; its normal
    /// is the cap's (`∓k`) or the radial one, whichever constraint enters last
    /// (ties, i.e. the rim, go to the cap). A line parallel to the axis hits
    /// the cap when its distance to the axis is ≤ r (the closed rim included).
    fn intersect(&self, wrench: &Wrench) -> Result<Option<SurfaceContact>> {
        let line = LineOfAction::from_wrench(wrench)?;
        ensure_finite(&self.base_center.coords, "cylinder base_center")?;
        let k = unit_vector(&self.axis, "cylinder axis")?;
        let length = positive_length(self.length_m, "cylinder length_m")?;
        let r = positive_length(self.radius_m, "cylinder radius_m")?;
        let u = line.direction;
        let w = line.point - self.base_center;
        let (u_ax, w_ax) = (u.dot(&k), w.dot(&k));
        let (u_r, w_r) = (u - u_ax * k, w - w_ax * k);

        // Between the caps.
        let (slab_in, slab_out, cap_normal) = if u_ax == 0.0 {
            if !(0.0..=length).contains(&w_ax) {
                return Ok(None);
            }
            (f64::NEG_INFINITY, f64::INFINITY, k)
        } else {
            let s0 = -w_ax / u_ax;
            let s1 = (length - w_ax) / u_ax;
            if u_ax > 0.0 { (s0, s1, -k) } else { (s1, s0, k) }
        };

        // Inside the side.
        let a = u_r.norm_squared();
        let b = w_r.dot(&u_r);
        let c = w_r.norm_squared() - r * r;
        let (side_in, side_out) = if a <= 1e-30 {
            if c > 0.0 {
                return Ok(None);
            }
            (f64::NEG_INFINITY, f64::INFINITY)
        } else {
            let discriminant = b * b - a * c;
            if discriminant.is_nan() || discriminant < 0.0 {
                return Ok(None);
            }
            let root = discriminant.sqrt();
            ((-b - root) / a, (-b + root) / a)
        };

        let entry = slab_in.max(side_in);
        if !entry.is_finite() || entry > slab_out.min(side_out) {
            return Ok(None);
        }
        let point = line.at(entry);
        let normal = if slab_in >= side_in {
            cap_normal
        } else {
            let radial = (point - self.base_center) - (point - self.base_center).dot(&k) * k;
            let n = radial.norm();
            if n <= 0.0 {
                return Ok(None);
            }
            radial / n
        };
        Ok(pushing_into(point, normal, &u))
    }
}
