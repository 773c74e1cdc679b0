//! The presets of a moving robot with motion data (issue 13): a gripper
//! with a full inertia tensor turning and translating through widely
//! different poses, an IMU at the sensor origin and the sensor's pose in
//! the log.
//!
//! | name | what the log holds |
//! |---|---|
//! | `free-motion` | 20.4 s, no contact: ten 1.6 s minimum-jerk moves (turns of 70°–135° about changing axes, translations of 0.1–0.3 m) with 0.4 s holds; IMU and pose columns: the input of `ftloc calibrate` |
//! | `free-translation` | 10 s, no contact: six 1.2 s translations (0.27–0.44 m) at one fixed orientation (no rotation at all): the inertia cannot be identified |
//! | `moving-contacts` | 17.3 s: seven 0.3–0.5 s presses at rest (in the 1.1 s holds) and six during the 1.6 s moves, while the tool turns and accelerates; IMU and pose columns |
//! | `moving-contacts-pose` | `moving-contacts` with the pose columns only (no IMU): velocities and accelerations come from the differentiator |
//!
//! All use a 1.3 kg box gripper whose inertia tensor about its centre of
//! mass is that of a solid 90 × 70 × 120 mm box turned 25° against the
//! sensor axes (moments 1.4–2.4 g·m², products of inertia up to 15 % of
//! the smallest moment), on the ATI Mini45 at 1 kHz with bias but **no
//! drift or cross-talk** (so
//! `payload.json`, biases included, holds for the whole log and the
//! payload model is exact), and the default IMU of [`crate::imu`]
//! (0.02 m/s², 0.002 rad/s, no gyro bias). The pose is noise-free (a
//! controller's pose from joint encoders). `payload.json` is the truth,
//! with the inertia.

use nalgebra::{Unit, Vector3};

use super::presets::{contact, face, gripper, probe_scenario};
use super::robot_logs::{CONE_DEG, PEAKS_N, WANDER_HZ, touch};
use super::{Scenario, pose_set, tilted_down_wxyz};
use crate::dmath::{axis_angle, radians};
use crate::error::Result;
use crate::event::EventSpec;
use crate::motion::{Motion, PoseWaypoint};
use crate::payload::MassProperties;
use crate::tool::Site;

/// The gripper's payload: 1.3 kg, centre of mass off the axis, a full
/// inertia tensor.
fn gripper_payload() -> MassProperties {
    let turn = axis_angle(&Unit::new_normalize(Vector3::new(1.0, -2.0, 0.7)), radians(25.0));
    MassProperties::solid_box(
        1.3,
        Vector3::new(0.006, -0.004, 0.078),
        Vector3::new(0.09, 0.07, 0.12),
        &turn,
    )
}

/// The common settings: gripper, payload, Mini45 at 1 kHz without drift or
/// cross-talk, IMU and pose columns.
fn motion_scenario(name: &str, description: &str) -> Scenario {
    let mut s = probe_scenario(name, description, "mini45");
    s.tool = gripper();
    s.payload = gripper_payload();
    s.sensor.cross_talk = 0.0;
    s.sensor.drift_force_n_per_s = 0.0;
    s.sensor.drift_torque_nm_per_s = 0.0;
    s.output.orientation_columns = true;
    s.output.position_columns = true;
    s.output.imu_columns = true;
    s
}

/// Waypoints from `(tilt, azimuth)` orientations (as [`pose_set`]) and
/// positions (m, world).
fn waypoints(tilts: &[(f64, f64)], positions: &[[f64; 3]]) -> Vec<PoseWaypoint> {
    pose_set(tilts)
        .into_iter()
        .zip(positions)
        .map(|(q, p)| PoseWaypoint {
            world_from_sensor_wxyz: q,
            position_m: *p,
        })
        .collect()
}

/// Ten orientations (tilts of 0°–150° from pointing down) whose
/// consecutive turns are 70°–135° about changing axes.
const FREE_TILTS: [(f64, f64); 10] = [
    (0.0, 0.0),
    (70.0, 240.0),
    (110.0, 290.0),
    (45.0, 260.0),
    (130.0, 330.0),
    (80.0, 70.0),
    (150.0, 210.0),
    (30.0, 230.0),
    (100.0, 240.0),
    (60.0, 160.0),
];

/// Ten positions (m) within ±0.15 m of the first.
const FREE_POSITIONS: [[f64; 3]; 10] = [
    [0.0, 0.0, 0.0],
    [0.12, 0.05, 0.08],
    [-0.05, 0.15, 0.02],
    [-0.15, -0.05, 0.10],
    [0.05, -0.12, -0.05],
    [0.15, 0.10, -0.08],
    [-0.10, 0.05, -0.12],
    [0.0, -0.15, 0.06],
    [0.10, 0.0, 0.12],
    [-0.12, -0.10, -0.02],
];

pub(super) fn free_motion() -> Result<Scenario> {
    let mut s = motion_scenario(
        "free-motion",
        "20 s of free motion, no contact: a 1.3 kg gripper (full inertia tensor) turns 70-135 deg about changing axes and translates 0.1-0.3 m in ten 1.6 s minimum-jerk moves; IMU and pose columns (Mini45, 1 kHz, no drift or cross-talk): the input of `ftloc calibrate`; payload.json is the answer, with the inertia.",
    );
    let (hold, mv) = (0.4, 1.6);
    let path = waypoints(&FREE_TILTS, &FREE_POSITIONS);
    s.duration_secs = Some(path.len() as f64 * (hold + mv) + hold);
    s.motion = Motion::Trajectory {
        waypoints: path,
        hold_secs: hold,
        move_secs: mv,
    };
    Ok(s)
}

pub(super) fn free_translation() -> Result<Scenario> {
    let mut s = motion_scenario(
        "free-translation",
        "10 s of free motion without any rotation: the gripper of free-motion translates 0.27-0.44 m in six 1.2 s moves at one tilted orientation; IMU and pose columns: the inertia cannot be identified from it.",
    );
    let (hold, mv) = (0.4, 1.2);
    let positions = [
        [0.0, 0.0, 0.0],
        [0.25, 0.1, 0.05],
        [0.0, 0.3, -0.1],
        [-0.2, 0.0, 0.15],
        [0.05, -0.25, 0.0],
        [0.2, 0.1, -0.15],
    ];
    let q = tilted_down_wxyz();
    let path: Vec<PoseWaypoint> = positions
        .iter()
        .map(|p| PoseWaypoint {
            world_from_sensor_wxyz: q,
            position_m: *p,
        })
        .collect();
    s.duration_secs = Some(path.len() as f64 * (hold + mv) + hold);
    s.motion = Motion::Trajectory {
        waypoints: path,
        hold_secs: hold,
        move_secs: mv,
    };
    Ok(s)
}

/// Hold and move times (s) of `moving-contacts`.
const CONTACT_HOLD_SECS: f64 = 1.1;
const CONTACT_MOVE_SECS: f64 = 1.6;
/// Its moves.
const CONTACT_MOVES: usize = 6;

/// The gripper faces touched, cycled.
fn gripper_sites() -> [(Site, &'static str); 6] {
    [
        (face(0, true, 0.2, 0.3), "face +x"),
        (face(2, true, -0.4, 0.5), "face +z"),
        (face(1, false, 0.6, -0.2), "face -y"),
        (face(0, false, -0.5, -0.4), "face -x"),
        (face(1, true, -0.3, 0.6), "face +y"),
        (face(2, true, 0.5, -0.3), "face +z"),
    ]
}

pub(super) fn moving_contacts() -> Result<Scenario> {
    let mut s = motion_scenario(
        "moving-contacts",
        "Thirteen 0.3-0.5 s presses with a turning force on the free-motion gripper: seven at rest in 1.1 s holds, six during 1.6 s moves that turn 70-135 deg and translate; IMU and pose columns; payload.json with the inertia.",
    );
    let (hold, mv) = (CONTACT_HOLD_SECS, CONTACT_MOVE_SECS);
    let period = hold + mv;
    let path = waypoints(&FREE_TILTS[..CONTACT_MOVES + 1], &FREE_POSITIONS[..CONTACT_MOVES + 1]);
    let total = CONTACT_MOVES as f64 * period + hold;
    // (onset, length) of each contact: in hold k, 0.4 s after it starts
    // (0.4 s after the last move stopped, at least 0.2 s before the next);
    // in move k, at u0 of the move, ending before u = 0.85.
    let rest_secs = [0.4, 0.35, 0.45, 0.3, 0.5, 0.4, 0.45];
    let moving = [
        (0.15, 0.45),
        (0.3, 0.4),
        (0.45, 0.35),
        (0.2, 0.5),
        (0.35, 0.3),
        (0.5, 0.45),
    ];
    let mut times = Vec::new();
    for (k, d) in rest_secs.iter().enumerate() {
        let t0 = k as f64 * period;
        times.push((t0 + 0.4, *d));
        if let Some((u0, d)) = moving.get(k) {
            times.push((t0 + hold + u0 * mv, *d));
        }
    }
    let tool = s.tool.clone();
    let sites = gripper_sites();
    let mut events = Vec::new();
    for (k, &(onset, d)) in times.iter().enumerate() {
        let (site, label) = sites[k % sites.len()];
        let c = contact(&tool, site, label)
            .with_cone(CONE_DEG)
            .with_wander_hz(WANDER_HZ);
        let e = EventSpec::single(touch(d, PEAKS_N[k % PEAKS_N.len()]), c);
        events.push(match times.get(k + 1) {
            Some(&(next, _)) => e.with_gap_after(next - onset - d),
            None => e,
        });
    }
    let (last_onset, last_d) = times[times.len() - 1];
    s.lead_in_secs = times[0].0;
    s.tail_secs = total - (last_onset + last_d);
    s.events = events;
    s.duration_secs = None;
    s.motion = Motion::Trajectory {
        waypoints: path,
        hold_secs: hold,
        move_secs: mv,
    };
    Ok(s)
}

pub(super) fn moving_contacts_pose() -> Result<Scenario> {
    let mut s = moving_contacts()?;
    s.name = "moving-contacts-pose".into();
    s.description = "moving-contacts with the pose columns (qw..qz, px..pz) only, no IMU: velocities and accelerations come from differentiating the pose.".into();
    s.output.imu_columns = false;
    Ok(s)
}
