//! A solid ball.

use nalgebra::Point3;

use super::{Surface, SurfaceContact, positive_length, pushing_into};
use crate::error::{Result, ensure_finite};
use crate::line::LineOfAction;
use crate::wrench::Wrench;

/// The sphere of centre `center` and radius `radius_m`, bounding a solid ball.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sphere {
    /// Centre (m).
    pub center: Point3<f64>,
    /// Radius (m), > 0.
    pub radius_m: f64,
}

impl Sphere {
    /// A validated sphere.
    ///
    /// # Errors
    /// Non-finite centre, non-positive or non-finite radius.
    pub fn new(center: Point3<f64>, radius_m: f64) -> Result<Self> {
        ensure_finite(&center.coords, "sphere center")?;
        Ok(Self {
            center,
            radius_m: positive_length(radius_m, "sphere radius_m")?,
        })
    }
}

impl Surface for Sphere {
    /// On `a + s u`, `|a + s u - c|² = r²` gives `s = -b ± √(b² - |w|² + r²)`
    /// with `w = a - c`, `b = u·w`; the entry root `-b - √…` is where the force
    /// pushes in. Negative discriminant: a miss; zero: a tangent (grazing) line.
    fn intersect(&self, wrench: &Wrench) -> Result<Option<SurfaceContact>> {
        let line = LineOfAction::from_wrench(wrench)?;
        ensure_finite(&self.center.coords, "sphere center")?;
        let r = positive_length(self.radius_m, "sphere radius_m")?;
        let w = line.point - self.center;
        let b = line.direction.dot(&w);
        let discriminant = b * b - (w.norm_squared() - r * r);
        if discriminant.is_nan() || discriminant < 0.0 {
            return Ok(None);
        }
        let point = line.at(-b - discriminant.sqrt());
        let normal = (point - self.center) / r;
        Ok(pushing_into(point, normal, &line.direction))
    }
}
