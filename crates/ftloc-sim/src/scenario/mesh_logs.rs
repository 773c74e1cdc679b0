//! The presets for the tool's mesh (issue 14): a box tool and a concave
//! two-finger tool whose surfaces `tool.stl` gives exactly, pushed
//! straight (the point not observable from the wrench alone: the mesh
//! fixes it, or finds it ambiguous on the fingers) and with a turning force
//! (the wrench fixes it; the mesh constrains it). ATI Mini45 at 1 kHz without
//! cross-talk, like the robot logs, so that a test can hold every point to
//! its covariance.

use nalgebra::Vector3;

use super::Scenario;
use super::presets::{contact, face, probe_scenario};
use crate::error::Result;
use crate::event::{EventSpec, ForceProfile};
use crate::tool::{Site, Tool};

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

/// Two fingers of 20 × 30 × 60 mm, 50 mm apart (centres; a 30 mm gap),
/// centred 100 mm out.
fn two_fingers() -> Tool {
    Tool::TwoFingers {
        finger_half_extents_m: Vector3::new(0.01, 0.015, 0.03),
        spacing_m: 0.05,
        centre_z_m: 0.1,
    }
}

/// Five presses on the fingers: the outer and inner faces of each (a line
/// along x crosses both fingers) and one front face.
fn fingers_scenario(name: &str, description: &str, cone_deg: f64) -> Scenario {
    let tool = two_fingers();
    let mut s = probe_scenario(name, description, "mini45");
    s.sensor.cross_talk = 0.0;
    let site = |right: bool, axis: usize, positive: bool, u: f64, v: f64| Site::FingerFace {
        right,
        axis,
        positive,
        u,
        v,
    };
    let sites = [
        (site(true, 0, true, 0.3, 0.2), 10.0, "right finger, outer face"),
        (site(true, 0, false, -0.4, 0.5), 8.0, "right finger, inner face"),
        (site(false, 0, false, 0.2, -0.3), 9.0, "left finger, outer face"),
        (site(false, 0, true, 0.5, 0.4), 11.0, "left finger, inner face"),
        (site(true, 1, true, 0.4, -0.5), 12.0, "right finger, front face"),
    ];
    s.events = sites
        .iter()
        .map(|(site, force, label)| {
            EventSpec::single(
                ForceProfile::press(*force),
                contact(&tool, *site, label).with_cone(cone_deg),
            )
        })
        .collect();
    s.tool = tool;
    s
}

pub(super) fn mesh_fingers_straight() -> Result<Scenario> {
    Ok(fingers_scenario(
        "mesh-fingers-straight",
        "Five straight pushes on a two-finger tool (20x30x60 mm fingers, 30 mm apart; Mini45, 1 kHz, no cross-talk): a line along x enters both fingers, so tool.stl finds four of them ambiguous.",
        0.0,
    ))
}

pub(super) fn mesh_fingers_turning() -> Result<Scenario> {
    Ok(fingers_scenario(
        "mesh-fingers-turning",
        "Five pushes whose force turns in a 15 degree cone on the two-finger tool of mesh-fingers-straight: the wrench fixes each point, tool.stl constrains it to its finger's face.",
        15.0,
    ))
}
