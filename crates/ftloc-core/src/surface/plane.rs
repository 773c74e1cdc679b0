//! A plane: the boundary of the half-space body behind its outward normal.

use nalgebra::{Point3, Vector3};

use super::{Surface, SurfaceContact, pushing_into, unit_vector};
use crate::error::{Result, ensure_finite};
use crate::line::LineOfAction;
use crate::wrench::Wrench;

/// The plane through `point` with outward normal `normal`; the body is the
/// half-space `(x - point) · normal ≤ 0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// A point of the plane (m).
    pub point: Point3<f64>,
    /// Outward normal (any non-zero length; normalised when used).
    pub normal: Vector3<f64>,
}

impl Plane {
    /// A validated plane with a unit normal.
    ///
    /// # Errors
    /// Non-finite point, zero or non-finite normal.
    pub fn new(point: Point3<f64>, normal: Vector3<f64>) -> Result<Self> {
        ensure_finite(&point.coords, "plane point")?;
        Ok(Self {
            point,
            normal: unit_vector(&normal, "plane normal")?,
        })
    }
}

impl Surface for Plane {
    /// `s = (q - a)·n / (u·n)` on the line `a + s u`; a contact only when
    /// `u·n < 0` (the force pushes into the half-space).
    fn intersect(&self, wrench: &Wrench) -> Result<Option<SurfaceContact>> {
        let line = LineOfAction::from_wrench(wrench)?;
        ensure_finite(&self.point.coords, "plane point")?;
        let normal = unit_vector(&self.normal, "plane normal")?;
        let approach = line.direction.dot(&normal);
        if approach >= -super::GRAZING_COS {
            return Ok(None);
        }
        let s = (self.point - line.point).dot(&normal) / approach;
        Ok(pushing_into(line.at(s), normal, &line.direction))
    }
}
