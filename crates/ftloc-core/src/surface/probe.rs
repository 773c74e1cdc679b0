//! A probe of known length: the source's "traditional" comparison.

use nalgebra::{Point3, Vector3};

use super::{Surface, SurfaceContact, positive_length, unit_vector};
use crate::error::Result;
use crate::wrench::Wrench;

/// A straight probe from the sensor origin along `axis`, its tip at
/// `axis · length_m`. The contact is assumed to be on the tip: the point
/// where the line of action meets the plane through the tip orthogonal to the
/// axis, with outward normal `axis`, kept only when the force pushes the probe
/// back (`f · axis < 0`). A lateral force (nearly orthogonal to the axis)
/// grazes that plane and gives no contact; this is the known weakness of the
/// method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Probe {
    /// Direction from the sensor origin to the tip (any non-zero length; normalised when used).
    pub axis: Vector3<f64>,
    /// Distance from the sensor origin to the tip (m), > 0.
    pub length_m: f64,
}

impl Probe {
    /// A validated probe with a unit axis.
    ///
    /// # Errors
    /// Zero or non-finite axis, non-positive or non-finite length.
    pub fn new(axis: Vector3<f64>, length_m: f64) -> Result<Self> {
        Ok(Self {
            axis: unit_vector(&axis, "probe axis")?,
            length_m: positive_length(length_m, "probe length_m")?,
        })
    }

    /// The tip (m): `axis · length_m` with the axis normalised.
    ///
    /// # Errors
    /// As [`Probe::new`].
    pub fn tip(&self) -> Result<Point3<f64>> {
        Ok(Point3::from(
            unit_vector(&self.axis, "probe axis")? * positive_length(self.length_m, "probe length_m")?,
        ))
    }
}

impl Surface for Probe {
    fn intersect(&self, wrench: &Wrench) -> Result<Option<SurfaceContact>> {
        let axis = unit_vector(&self.axis, "probe axis")?;
        super::Plane {
            point: self.tip()?,
            normal: axis,
        }
        .intersect(wrench)
    }
}
