//! The presets for the tool's mesh (issue 14): a box tool whose surface
//! `tool.stl` gives exactly, pushed straight (the point not observable
//! from the wrench alone: the mesh fixes it) and with a turning force (the
//! wrench fixes it; the mesh constrains it). ATI Mini45 at 1 kHz without
//! cross-talk, like the robot logs, so that a test can hold every point to
//! its covariance.

use nalgebra::Vector3;

use super::Scenario;
use super::presets::{contact, face, probe_scenario};
use crate::error::Result;
use crate::event::{EventSpec, ForceProfile};
use crate::tool::Tool;

/// The box of both presets: 80 × 60 × 100 mm, centred 80 mm out on the axis.
fn mesh_box() -> Tool {
    Tool::BoxGripper {
        half_extents_m: Vector3::new(0.04, 0.03, 0.05),
        centre_z_m: 0.08,
    }
}

/// Five presses on five faces, the force's cone `cone_deg`.
fn box_scenario(name: &str, description: &str, cone_deg: f64) -> Scenario {
    let tool = mesh_box();
    let mut s = probe_scenario(name, description, "mini45");
    s.sensor.cross_talk = 0.0;
    let sites = [
        (0, true, 0.2, 0.3, 10.0, "face +x"),
        (1, false, -0.5, 0.4, 8.0, "face -y"),
        (2, true, -0.4, 0.5, 12.0, "face +z"),
        (0, false, 0.6, -0.7, 9.0, "face -x"),
        (1, true, 0.1, 0.8, 11.0, "face +y"),
    ];
    s.events = sites
        .iter()
        .map(|(axis, positive, u, v, force, label)| {
            EventSpec::single(
                ForceProfile::press(*force),
                contact(&tool, face(*axis, *positive, *u, *v), label).with_cone(cone_deg),
            )
        })
        .collect();
    s.tool = tool;
    s
}

pub(super) fn mesh_straight() -> Result<Scenario> {
    Ok(box_scenario(
        "mesh-straight",
        "Five straight pushes (the force never turns) on five faces of an 80x60x100 mm box tool (Mini45, 1 kHz, no cross-talk): not observable from the wrench, located with tool.stl (--tool-mesh).",
        0.0,
    ))
}

pub(super) fn mesh_turning() -> Result<Scenario> {
    Ok(box_scenario(
        "mesh-turning",
        "Five pushes whose force turns in a 15 degree cone on five faces of the box tool of mesh-straight: the wrench fixes the points, tool.stl constrains them to the surface.",
        15.0,
    ))
}
