//! Tool geometry in the sensor frame and the contact sites on it.
//!
//! Every tool hangs from the sensor along its `+z` axis. A [`Site`] names a
//! point on the tool's surface; [`Tool::contact_geometry`] gives the point
//! (m, sensor frame) and the tool's outward unit normal there. The
//! environment pushes the tool along `-normal` (plus friction).

use nalgebra::{Point3, Vector3};
use serde::{Deserialize, Serialize};

use crate::dmath::{cos, radians, sin};
use crate::error::{Result, SimError};

/// A rigid tool mounted on the sensor, its axis along the sensor's `+z`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Tool {
    /// A straight probe ending in a ball: the shaft runs from the sensor
    /// origin along `+z`; the ball's far end is at `z = length_m`, its centre
    /// at `z = length_m - tip_radius_m`.
    Probe {
        /// Distance from the sensor origin to the far end of the ball (m).
        length_m: f64,
        /// Radius of the ball tip (m).
        tip_radius_m: f64,
        /// Radius of the shaft (m).
        shaft_radius_m: f64,
    },
    /// A box-shaped gripper centred on the axis at `z = centre_z_m`.
    BoxGripper {
        /// Half extents along x, y, z (m).
        half_extents_m: Vector3<f64>,
        /// Height of the box centre above the sensor origin (m).
        centre_z_m: f64,
    },
    /// Two parallel fingers, boxes of the same size centred at
    /// `x = ±spacing_m / 2`, `y = 0`, `z = centre_z_m` (a concave tool: a
    /// line of action can enter both).
    TwoFingers {
        /// Half extents of one finger along x, y, z (m).
        finger_half_extents_m: Vector3<f64>,
        /// Distance between the fingers' centres along x (m), more than
        /// one finger's width.
        spacing_m: f64,
        /// Height of the fingers' centres above the sensor origin (m).
        centre_z_m: f64,
    },
    /// A cylinder on the axis from `z = base_z_m` to `z = base_z_m + length_m`.
    Cylinder {
        /// Radius (m).
        radius_m: f64,
        /// Length along z (m).
        length_m: f64,
        /// Height of the base above the sensor origin (m).
        base_z_m: f64,
    },
}

/// A point on a tool's surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "site", rename_all = "snake_case")]
pub enum Site {
    /// On a probe's ball: the direction from the ball centre at polar angle
    /// `polar_deg` from `+z` and azimuth `azimuth_deg` about z.
    Tip {
        /// Angle from the tool axis (degrees, 0 = the very end).
        polar_deg: f64,
        /// Azimuth about z (degrees, from +x).
        azimuth_deg: f64,
    },
    /// On a probe's shaft, at height `z_m`, azimuth `azimuth_deg`.
    Shaft {
        /// Height above the sensor origin (m).
        z_m: f64,
        /// Azimuth about z (degrees).
        azimuth_deg: f64,
    },
    /// On a face of the box: `axis` (0 = x, 1 = y, 2 = z) and side; `u`, `v`
    /// in `[-1, 1]` place the point on the face (fractions of the half extents
    /// of the two other axes, in increasing axis order).
    Face {
        /// The face's normal axis (0, 1, 2).
        axis: usize,
        /// The `+` side when true.
        positive: bool,
        /// Position along the first other axis, `[-1, 1]`.
        u: f64,
        /// Position along the second other axis, `[-1, 1]`.
        v: f64,
    },
    /// On an edge of the box parallel to `axis`, at signs `(s1, s2)` of the two
    /// other axes, at fraction `along` in `[-1, 1]`; the normal bisects the
    /// two faces.
    Edge {
        /// The edge's direction axis (0, 1, 2).
        axis: usize,
        /// Sign of the first other axis.
        first_positive: bool,
        /// Sign of the second other axis.
        second_positive: bool,
        /// Position along the edge, `[-1, 1]`.
        along: f64,
    },
    /// On a face of one finger of [`Tool::TwoFingers`]: the finger at `+x`
    /// when `right`, then as [`Site::Face`] on that finger's box.
    FingerFace {
        /// The finger at `+x` when true, at `-x` when false.
        right: bool,
        /// The face's normal axis (0, 1, 2).
        axis: usize,
        /// The `+` side when true.
        positive: bool,
        /// Position along the first other axis, `[-1, 1]`.
        u: f64,
        /// Position along the second other axis, `[-1, 1]`.
        v: f64,
    },
    /// On a cylinder's side at fraction `z_frac` in `[0, 1]` of its length.
    Side {
        /// Fraction of the length from the base.
        z_frac: f64,
        /// Azimuth (degrees).
        azimuth_deg: f64,
    },
    /// On a cylinder's far end cap at radius fraction `r_frac` in `[0, 1)`.
    Cap {
        /// Fraction of the radius.
        r_frac: f64,
        /// Azimuth (degrees).
        azimuth_deg: f64,
    },
}

/// A tool's surface as triangles: the vertices (m, sensor frame) and, for
/// each triangle, three indices into them.
pub type SurfaceMesh = (Vec<[f64; 3]>, Vec<[u32; 3]>);

/// A point on a tool surface with its outward unit normal, sensor frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactGeometry {
    /// The point (m).
    pub point_in_sensor: Point3<f64>,
    /// The tool's outward unit normal at the point.
    pub outward_normal: Vector3<f64>,
}

impl Tool {
    /// The tool's surface as a closed triangle mesh (vertices in metres,
    /// sensor frame; triangles wound counter-clockwise seen from outside),
    /// for the tools whose surface a mesh gives exactly: the box gripper (12
    /// triangles) and the two fingers (24, two closed boxes). `None` for the
    /// curved tools (probe, cylinder), whose
    /// tessellation would differ from the surface the contacts are on.
    pub fn surface_mesh(&self) -> Option<SurfaceMesh> {
        match self {
            Tool::BoxGripper {
                half_extents_m,
                centre_z_m,
            } => Some(box_mesh(half_extents_m, &Vector3::new(0.0, 0.0, *centre_z_m))),
            Tool::TwoFingers {
                finger_half_extents_m,
                spacing_m,
                centre_z_m,
            } => {
                let (mut vertices, mut triangles) =
                    box_mesh(finger_half_extents_m, &Vector3::new(-spacing_m / 2.0, 0.0, *centre_z_m));
                let (v2, t2) = box_mesh(finger_half_extents_m, &Vector3::new(spacing_m / 2.0, 0.0, *centre_z_m));
                let offset = vertices.len() as u32;
                vertices.extend(v2);
                triangles.extend(t2.into_iter().map(|t| t.map(|i| i + offset)));
                Some((vertices, triangles))
            }
            _ => None,
        }
    }
}

/// A box of half extents `h` centred at `centre`: 8 vertices, 12 triangles
/// wound outward.
fn box_mesh(h: &Vector3<f64>, centre: &Vector3<f64>) -> SurfaceMesh {
    // Vertex i has the sign of axis k from bit k of i.
    let vertices = (0..8u32)
        .map(|i| {
            let s = |k: u32| if i & (1 << k) != 0 { 1.0 } else { -1.0 };
            [centre.x + s(0) * h.x, centre.y + s(1) * h.y, centre.z + s(2) * h.z]
        })
        .collect();
    // The faces -x, +x, -y, +y, -z, +z as quads, outward by the right-hand rule.
    let quads: [[u32; 4]; 6] = [
        [0, 4, 6, 2],
        [1, 3, 7, 5],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 2, 3, 1],
        [4, 5, 7, 6],
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    (vertices, triangles)
}

impl Tool {
    /// The default probe of the experiments: 150 mm long, 3 mm ball, 4 mm shaft.
    pub fn default_probe() -> Self {
        Tool::Probe {
            length_m: 0.150,
            tip_radius_m: 0.003,
            shaft_radius_m: 0.004,
        }
    }

    /// The centre of a probe's ball tip, `None` for other tools.
    pub fn tip_centre(&self) -> Option<Vector3<f64>> {
        match self {
            Tool::Probe {
                length_m, tip_radius_m, ..
            } => Some(Vector3::new(0.0, 0.0, length_m - tip_radius_m)),
            _ => None,
        }
    }

    /// Checks the dimensions.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] for a non-positive or inconsistent size.
    pub fn validate(&self) -> Result<()> {
        let ok = match self {
            Tool::Probe {
                length_m,
                tip_radius_m,
                shaft_radius_m,
            } => {
                *tip_radius_m > 0.0
                    && *shaft_radius_m > 0.0
                    && *length_m > 2.0 * tip_radius_m
                    && length_m.is_finite()
                    && *shaft_radius_m <= *tip_radius_m * 2.0
            }
            Tool::BoxGripper {
                half_extents_m,
                centre_z_m,
            } => half_extents_m.iter().all(|h| h.is_finite() && *h > 0.0) && centre_z_m.is_finite(),
            Tool::TwoFingers {
                finger_half_extents_m,
                spacing_m,
                centre_z_m,
            } => {
                finger_half_extents_m.iter().all(|h| h.is_finite() && *h > 0.0)
                    && spacing_m.is_finite()
                    && *spacing_m > 2.0 * finger_half_extents_m.x
                    && centre_z_m.is_finite()
            }
            Tool::Cylinder {
                radius_m,
                length_m,
                base_z_m,
            } => {
                *radius_m > 0.0
                    && *length_m > 0.0
                    && radius_m.is_finite()
                    && length_m.is_finite()
                    && base_z_m.is_finite()
            }
        };
        if ok {
            Ok(())
        } else {
            Err(SimError::InvalidSetting {
                field: "tool",
                value: format!("{self:?}"),
                reason: "tool dimensions must be finite and positive (probe: length > tip diameter)",
            })
        }
    }

    /// The point and outward normal of `site` on this tool.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] when the site does not belong to this kind
    /// of tool or lies off its surface.
    pub fn contact_geometry(&self, site: &Site) -> Result<ContactGeometry> {
        let geometry = match (self, *site) {
            (
                Tool::Probe {
                    length_m, tip_radius_m, ..
                },
                Site::Tip { polar_deg, azimuth_deg },
            ) => probe_tip(*length_m, *tip_radius_m, polar_deg, azimuth_deg),
            (
                Tool::Probe {
                    length_m,
                    tip_radius_m,
                    shaft_radius_m,
                },
                Site::Shaft { z_m, azimuth_deg },
            ) => probe_shaft(*length_m, *tip_radius_m, *shaft_radius_m, z_m, azimuth_deg),
            (
                Tool::BoxGripper {
                    half_extents_m,
                    centre_z_m,
                },
                Site::Face { axis, positive, u, v },
            ) => box_face(half_extents_m, *centre_z_m, axis, positive, [u, v]),
            (
                Tool::BoxGripper {
                    half_extents_m,
                    centre_z_m,
                },
                Site::Edge {
                    axis,
                    first_positive,
                    second_positive,
                    along,
                },
            ) => box_edge(
                half_extents_m,
                *centre_z_m,
                axis,
                [first_positive, second_positive],
                along,
            ),
            (
                Tool::TwoFingers {
                    finger_half_extents_m,
                    spacing_m,
                    centre_z_m,
                },
                Site::FingerFace {
                    right,
                    axis,
                    positive,
                    u,
                    v,
                },
            ) => {
                // A face of one finger: the box's, shifted to its side.
                let finger = Tool::BoxGripper {
                    half_extents_m: *finger_half_extents_m,
                    centre_z_m: *centre_z_m,
                };
                let mut g = finger.contact_geometry(&Site::Face { axis, positive, u, v })?;
                g.point_in_sensor.x += if right { spacing_m / 2.0 } else { -spacing_m / 2.0 };
                Some(g)
            }
            (
                Tool::Cylinder {
                    radius_m,
                    length_m,
                    base_z_m,
                },
                Site::Side { z_frac, azimuth_deg },
            ) => cylinder_side(*radius_m, *length_m, *base_z_m, z_frac, azimuth_deg),
            (
                Tool::Cylinder {
                    radius_m,
                    length_m,
                    base_z_m,
                },
                Site::Cap { r_frac, azimuth_deg },
            ) => cylinder_cap(*radius_m, *length_m, *base_z_m, r_frac, azimuth_deg),
            _ => None,
        };
        geometry.ok_or_else(|| SimError::InvalidSetting {
            field: "site",
            value: format!("{site:?} on {self:?}"),
            reason: "the site does not exist on this tool (probe: tip/shaft, box: face/edge, two fingers: finger_face, cylinder: side/cap)",
        })
    }
}

/// Whether `x` is in [-1, 1] (a face or edge coordinate).
fn unit_range(x: f64) -> bool {
    (-1.0..=1.0).contains(&x)
}

/// A point of the probe's ball tip, `polar_deg` (0 to 120) from its axis;
/// `None` beyond.
fn probe_tip(length_m: f64, tip_radius_m: f64, polar_deg: f64, azimuth_deg: f64) -> Option<ContactGeometry> {
    if !(0.0..=120.0).contains(&polar_deg) {
        return None;
    }
    let (th, ph) = (radians(polar_deg), radians(azimuth_deg));
    let d = Vector3::new(sin(th) * cos(ph), sin(th) * sin(ph), cos(th));
    let centre = Vector3::new(0.0, 0.0, length_m - tip_radius_m);
    Some(ContactGeometry {
        point_in_sensor: Point3::from(centre + d * tip_radius_m),
        outward_normal: d,
    })
}

/// A point of the probe's shaft at height `z_m` (below the tip); `None`
/// off the shaft.
fn probe_shaft(
    length_m: f64,
    tip_radius_m: f64,
    shaft_radius_m: f64,
    z_m: f64,
    azimuth_deg: f64,
) -> Option<ContactGeometry> {
    if !(z_m > 0.0 && z_m < length_m - 2.0 * tip_radius_m) {
        return None;
    }
    let ph = radians(azimuth_deg);
    let d = Vector3::new(cos(ph), sin(ph), 0.0);
    Some(ContactGeometry {
        point_in_sensor: Point3::from(d * shaft_radius_m + Vector3::new(0.0, 0.0, z_m)),
        outward_normal: d,
    })
}

/// A point of the box's face normal to `axis` (on its `positive` side), at
/// `uv` (each in [-1, 1]) along the other two axes.
fn box_face(
    half_extents_m: &Vector3<f64>,
    centre_z_m: f64,
    axis: usize,
    positive: bool,
    [u, v]: [f64; 2],
) -> Option<ContactGeometry> {
    if axis > 2 || !unit_range(u) || !unit_range(v) {
        return None;
    }
    let (a1, a2) = other_axes(axis);
    let mut p = Vector3::zeros();
    let sign = if positive { 1.0 } else { -1.0 };
    p[axis] = sign * half_extents_m[axis];
    p[a1] = u * half_extents_m[a1];
    p[a2] = v * half_extents_m[a2];
    let mut n = Vector3::zeros();
    n[axis] = sign;
    Some(ContactGeometry {
        point_in_sensor: Point3::from(p + Vector3::new(0.0, 0.0, centre_z_m)),
        outward_normal: n,
    })
}

/// A point of the box's edge along `axis` (on the sides `positive` of the
/// other two axes), `along` (in [-1, 1]) of its half-length; the normal
/// halfway between the two faces.
fn box_edge(
    half_extents_m: &Vector3<f64>,
    centre_z_m: f64,
    axis: usize,
    [first_positive, second_positive]: [bool; 2],
    along: f64,
) -> Option<ContactGeometry> {
    if axis > 2 || !unit_range(along) {
        return None;
    }
    let (a1, a2) = other_axes(axis);
    let s1 = if first_positive { 1.0 } else { -1.0 };
    let s2 = if second_positive { 1.0 } else { -1.0 };
    let mut p = Vector3::zeros();
    p[axis] = along * half_extents_m[axis];
    p[a1] = s1 * half_extents_m[a1];
    p[a2] = s2 * half_extents_m[a2];
    let mut n = Vector3::zeros();
    n[a1] = s1;
    n[a2] = s2;
    Some(ContactGeometry {
        point_in_sensor: Point3::from(p + Vector3::new(0.0, 0.0, centre_z_m)),
        outward_normal: n.normalize(),
    })
}

/// A point of the cylinder's side, `z_frac` (0 to 1) up from its base.
fn cylinder_side(
    radius_m: f64,
    length_m: f64,
    base_z_m: f64,
    z_frac: f64,
    azimuth_deg: f64,
) -> Option<ContactGeometry> {
    if !(0.0..=1.0).contains(&z_frac) {
        return None;
    }
    let ph = radians(azimuth_deg);
    let d = Vector3::new(cos(ph), sin(ph), 0.0);
    Some(ContactGeometry {
        point_in_sensor: Point3::from(d * radius_m + Vector3::new(0.0, 0.0, base_z_m + z_frac * length_m)),
        outward_normal: d,
    })
}

/// A point of the cylinder's end cap, `r_frac` (0 to below 1) of its radius
/// from the axis.
fn cylinder_cap(radius_m: f64, length_m: f64, base_z_m: f64, r_frac: f64, azimuth_deg: f64) -> Option<ContactGeometry> {
    if !(0.0..1.0).contains(&r_frac) {
        return None;
    }
    let ph = radians(azimuth_deg);
    let p = Vector3::new(cos(ph), sin(ph), 0.0) * (r_frac * radius_m);
    Some(ContactGeometry {
        point_in_sensor: Point3::from(p + Vector3::new(0.0, 0.0, base_z_m + length_m)),
        outward_normal: Vector3::z(),
    })
}

fn other_axes(axis: usize) -> (usize, usize) {
    match axis {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_probe_end_is_at_its_length() {
        let probe = Tool::default_probe();
        let g = probe
            .contact_geometry(&Site::Tip {
                polar_deg: 0.0,
                azimuth_deg: 0.0,
            })
            .unwrap();
        assert_relative_eq!(g.point_in_sensor, Point3::new(0.0, 0.0, 0.150), epsilon = 1e-15);
        assert_relative_eq!(g.outward_normal, Vector3::z(), epsilon = 1e-15);
    }

    #[test]
    fn a_site_of_another_tool_is_rejected() {
        let probe = Tool::default_probe();
        assert!(
            probe
                .contact_geometry(&Site::Cap {
                    r_frac: 0.0,
                    azimuth_deg: 0.0
                })
                .is_err()
        );
    }
}
