//! The "traditional" known-geometry baselines: intersect the line of action of
//! one wrench with a known surface and keep the point where the force pushes
//! into the body.
//!
//! With one wrench only the line `a + s u` is known ([`LineOfAction`](crate::LineOfAction)); a
//! surface `S(x) = 0` adds the missing constraint (Salisbury 1984; Bicchi,
//! Salisbury and Brock 1993). Of the roots, the contact is the one where the
//! force pushes *into* the body: `f · n < 0` with `n` the outward normal. For
//! a convex body that is the entry point of the line travelling along `f`.
//!
//! * "No intersection" (the line misses, or the force would pull the surface)
//!   is `Ok(None)`, not an error.
//! * A force that grazes the surface (`|u · n| ≤` [`GRAZING_COS`], tangent
//!   lines included) does not push into it: `Ok(None)`.
//! * Errors are for unusable input: a non-finite wrench, a force below
//!   [`crate::line::MIN_FORCE_N`], or an invalid shape (non-finite, zero axis
//!   or normal, non-positive size).
//!
//! Shapes: [`Plane`], [`Sphere`], [`Cylinder`] (finite, with caps) and
//! [`Probe`] (a probe of known length: contact at its tip face). All are in
//! the frame of the wrenches (the sensor frame), metres.
//!
//! # References
//! * J. K. Salisbury, "Interpretation of contact geometries from force
//!   measurements", 1984.
//! * A. Bicchi, J. K. Salisbury, D. L. Brock, "Contact sensing from force
//!   measurements", IJRR 12(3), 1993.

mod cylinder;
mod plane;
mod probe;
mod sphere;

pub use cylinder::Cylinder;
pub use plane::Plane;
pub use probe::Probe;
pub use sphere::Sphere;

use nalgebra::{Point3, Vector3};

use crate::error::{CoreError, Result, ensure_finite};
use crate::line::MIN_FORCE_N;
use crate::wrench::Wrench;

/// A force whose direction makes `|u · n|` at most this with the surface
/// normal grazes the surface (about 1e-12 rad from tangent) and is not
/// counted as pushing into it.
pub const GRAZING_COS: f64 = 1e-12;

/// Where the line of action enters a known surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceContact {
    /// The contact point (m), in the wrench's frame.
    pub point: Point3<f64>,
    /// The surface's unit outward normal there; `force · normal < 0`.
    pub normal: Vector3<f64>,
}

/// A known surface of the tool that a line of action can be intersected with.
pub trait Surface {
    /// The contact of `wrench` with this surface: the point of its line of
    /// action where the force pushes into the body, `Ok(None)` when there is
    /// none (miss, pulling or grazing force).
    ///
    /// # Errors
    /// Non-finite wrench, force below [`MIN_FORCE_N`], invalid shape.
    fn intersect(&self, wrench: &Wrench) -> Result<Option<SurfaceContact>>;
}

/// The contact point from many wrenches on a known surface: the mean of the
/// per-sample contact points weighted by `|fᵢ|²` (the position of a line of
/// action is known to a precision ∝ 1/|f|, so this is the inverse-variance
/// weighting). Samples with a force below [`MIN_FORCE_N`] or no contact are
/// skipped; `Ok(None)` when no sample gives a contact.
///
/// # Errors
/// A non-finite wrench, an invalid shape.
pub fn estimate_on_surface(wrenches: &[Wrench], surface: &dyn Surface) -> Result<Option<Point3<f64>>> {
    let mut sum = Vector3::zeros();
    let mut weight_sum = 0.0;
    for wrench in wrenches {
        wrench.check_finite()?;
        let f2 = wrench.force.norm_squared();
        if f2.sqrt() < MIN_FORCE_N {
            continue;
        }
        if let Some(contact) = surface.intersect(wrench)? {
            sum += f2 * contact.point.coords;
            weight_sum += f2;
        }
    }
    if weight_sum > 0.0 {
        let mean = sum / weight_sum;
        if mean.iter().all(|x| x.is_finite()) {
            return Ok(Some(Point3::from(mean)));
        }
        return Err(CoreError::NonFinite {
            what: "mean contact point (forces too large to weight)",
        });
    }
    Ok(None)
}

/// The contact if `direction` pushes into the surface of outward `normal`.
pub(crate) fn pushing_into(
    point: Point3<f64>,
    normal: Vector3<f64>,
    direction: &Vector3<f64>,
) -> Option<SurfaceContact> {
    (direction.dot(&normal) < -GRAZING_COS && point.iter().all(|x| x.is_finite()))
        .then_some(SurfaceContact { point, normal })
}

/// `v` normalised, or an error naming `what` when it is not finite or zero.
pub(crate) fn unit_vector(v: &Vector3<f64>, what: &'static str) -> Result<Vector3<f64>> {
    ensure_finite(v, what)?;
    let n = v.norm();
    if !(n > 0.0 && n.is_finite()) {
        return Err(CoreError::InvalidConfig {
            name: what,
            value: format!("[{}, {}, {}]", v.x, v.y, v.z),
            reason: "a direction must be a non-zero finite vector",
        });
    }
    Ok(v / n)
}

/// Errors unless `value` is finite and > 0.
pub(crate) fn positive_length(value: f64, what: &'static str) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(CoreError::InvalidConfig {
            name: what,
            value: value.to_string(),
            reason: "a length must be finite and > 0 (metres)",
        })
    }
}
