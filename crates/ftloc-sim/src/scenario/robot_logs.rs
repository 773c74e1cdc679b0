//! The presets of robot logs: what real robots do to the event layer
//! (issue 9). Each one stands for one row of the table.
//!
//! | name | what the log holds |
//! |---|---|
//! | `dense-spikes` | 3 presses 0.4 s apart, single-sample spikes of 10–40 N (0.5–2 N·m) on one axis on 1 % of the samples |
//! | `spikes-only` | 10 s, no contact, the same spikes on 0.3 % of the samples |
//! | `spike-before` | 3 presses, each with one 20 N single-sample spike 50 ms before its onset |
//! | `moving-wrist` | 9 presses at rest on a 1.2 kg gripper; between them the wrist translates (≈ 2 N of inertial force), no acceleration columns |
//! | `taps` | 15 taps of 60–100 ms, 40–80 ms of quiet between them |
//! | `start-in-contact` | the log starts 0.3 s into a 0.5 s press; 4 more presses |
//! | `cable` | a cable catches the shaft and keeps pulling 2.5 N; 3 presses on top of it |
//! | `drift` | 20 presses with a bias drift of up to 0.06 N/s and 1.2 N·mm/s per axis |
//! | `hold` | 3 press-and-holds: 0.3 s ramp with a turn, 1 s of constant force, release |
//!
//! All use the ATI Mini45 at 1 kHz **without cross-talk**, so the
//! estimator's model (a bias, a linear drift and white noise) is exact and
//! a test can hold every point to its reported covariance with no floor.
//! Their contacts are shorter than `press`'s (0.4–0.5 s), so their force
//! wanders faster (3 Hz, 20° cones; taps 15–25 Hz) for the point to be
//! observable.

use nalgebra::Vector3;

use super::presets::{contact, face, gripper, probe_scenario, tip};
use super::{Faults, Scenario, SpikeShape, SpikeSpec, tilted_down_wxyz};
use crate::error::Result;
use crate::event::{ContactSpec, EventSpec, ForceProfile};
use crate::load::LoadSpec;
use crate::motion::Motion;
use crate::payload::MassProperties;
use crate::tool::{Site, Tool};

/// Cone half-angle (degrees) of the contacts of these logs.
pub(super) const CONE_DEG: f64 = 20.0;
/// Wander frequency (Hz) of their 0.4–0.5 s contacts.
pub(super) const WANDER_HZ: f64 = 3.0;
/// Single-sample spikes of a bad cable or ADC: 10–40 N on a force axis,
/// 0.5–2 N·m on a torque axis.
const ONE_AXIS_SPIKES: SpikeShape = SpikeShape::OneAxis {
    force_n: [10.0, 40.0],
    torque_n_m: [0.5, 2.0],
};

/// The probe of `press` on a Mini45 without cross-talk, 0.5 s of quiet
/// before, 0.45 s between and 0.5 s after the events.
fn robot_scenario(name: &str, description: &str) -> Scenario {
    let mut s = probe_scenario(name, description, "mini45");
    s.sensor.cross_talk = 0.0;
    s.lead_in_secs = 0.5;
    s.gap_secs = 0.45;
    s.tail_secs = 0.5;
    s
}

/// A press of `duration_secs` in all: 30 % ramp, 40 % hold, 30 % release.
pub(super) fn touch(duration_secs: f64, peak_force_n: f64) -> ForceProfile {
    ForceProfile::Press {
        ramp_secs: 0.3 * duration_secs,
        hold_secs: 0.4 * duration_secs,
        release_secs: 0.3 * duration_secs,
        peak_force_n,
        hold_ripple: 0.05,
    }
}

/// Eight sites of the probe, on the ball and along the shaft.
fn probe_sites() -> [(Site, &'static str); 8] {
    let shaft = |z_m: f64, azimuth_deg: f64| Site::Shaft { z_m, azimuth_deg };
    [
        (tip(0.0, 0.0), "tip end"),
        (tip(35.0, 60.0), "tip side"),
        (shaft(0.09, 200.0), "shaft"),
        (tip(50.0, 250.0), "tip flank"),
        (shaft(0.06, 30.0), "shaft"),
        (tip(25.0, 150.0), "tip side"),
        (shaft(0.12, 300.0), "shaft"),
        (tip(60.0, 330.0), "tip flank"),
    ]
}

/// Peak forces (N) cycled over the contacts.
pub(super) const PEAKS_N: [f64; 5] = [8.0, 10.0, 6.0, 12.0, 9.0];

/// The `k`-th contact of the probe (sites and forces cycled).
fn probe_contact(tool: &Tool, k: usize) -> (ContactSpec, f64) {
    let (site, label) = probe_sites()[k % 8];
    let c = contact(tool, site, label).with_cone(CONE_DEG).with_wander_hz(WANDER_HZ);
    (c, PEAKS_N[k % PEAKS_N.len()])
}

/// `n` presses of `duration_secs` on the probe.
fn probe_touches(tool: &Tool, n: usize, duration_secs: f64) -> Vec<EventSpec> {
    (0..n)
        .map(|k| {
            let (c, peak) = probe_contact(tool, k);
            EventSpec::single(touch(duration_secs, peak), c)
        })
        .collect()
}

/// The fractional part of `x`: `frac(k φ)` spreads `k = 0, 1, ...` evenly
/// over `[0, 1)` (a deterministic low-discrepancy sequence).
fn frac(x: f64) -> f64 {
    x - x.floor()
}

const GOLDEN: f64 = 0.618_033_988_749_895;

pub(super) fn dense_spikes() -> Result<Scenario> {
    let mut s = robot_scenario(
        "dense-spikes",
        "Three 0.5 s presses 0.4 s apart; single-sample spikes of 10-40 N (0.5-2 N*m) on one axis on 1 % of the samples (Mini45, 1 kHz, no cross-talk).",
    );
    s.gap_secs = 0.4;
    s.events = probe_touches(&s.tool, 3, 0.5);
    s.faults = Faults {
        spike_rate_hz: 10.0,
        spike_shape: ONE_AXIS_SPIKES,
        ..Faults::default()
    };
    Ok(s)
}

pub(super) fn spikes_only() -> Result<Scenario> {
    let mut s = robot_scenario(
        "spikes-only",
        "10 s without any contact; single-sample spikes of 10-40 N (0.5-2 N*m) on one axis on 0.3 % of the samples.",
    );
    s.duration_secs = Some(10.0);
    s.faults = Faults {
        spike_rate_hz: 3.0,
        spike_shape: ONE_AXIS_SPIKES,
        ..Faults::default()
    };
    Ok(s)
}

pub(super) fn spike_before() -> Result<Scenario> {
    let mut s = robot_scenario(
        "spike-before",
        "Three 0.5 s presses, each with one 20 N single-sample spike (x, y, z force axis) 50 ms before its onset.",
    );
    s.lead_in_secs = 0.6;
    s.gap_secs = 0.6;
    s.events = probe_touches(&s.tool, 3, 0.5);
    let mut onset = s.lead_in_secs;
    for (k, e) in s.events.iter().enumerate() {
        let mut wrench = [0.0; 6];
        wrench[k % 3] = if k % 2 == 0 { 20.0 } else { -20.0 };
        s.faults.extra_spikes.push(SpikeSpec {
            t_secs: onset - 0.05,
            wrench,
        });
        onset += e.profile.duration_secs() + s.gap_secs;
    }
    Ok(s)
}

pub(super) fn moving_wrist() -> Result<Scenario> {
    let tool = gripper();
    let mut s = robot_scenario(
        "moving-wrist",
        "Nine 0.5 s presses on a 1.2 kg box gripper at rest; between them the wrist translates 0.14 m in 0.7 s (inertial force up to 2 N), no acceleration columns.",
    );
    s.payload = MassProperties::new(1.2, Vector3::new(0.002, -0.001, 0.07));
    // Peak inertial force m |D| 5.7735 / T² = 2 N.
    let (move_secs, peak_n) = (0.7, 2.0);
    let distance_m = peak_n / s.payload.mass_kg * move_secs * move_secs * 3f64.sqrt() / 10.0;
    s.motion = Motion::Shuttle {
        world_from_sensor_wxyz: tilted_down_wxyz(),
        hold_secs: 0.9,
        move_secs,
        displacement_m: Vector3::new(0.8, 0.5, -0.33).normalize() * distance_m,
    };
    // Each press in a 0.9 s rest: 0.3 s after the last move stops, 0.1 s
    // before the next starts; the log ends 0.4 s after a last move.
    s.lead_in_secs = 0.3;
    s.gap_secs = 1.1;
    s.tail_secs = 1.2;
    let sites = [
        (face(0, true, 0.2, 0.3), "face +x"),
        (face(2, true, -0.4, 0.5), "face +z"),
        (face(1, false, 0.6, -0.2), "face -y"),
        (face(0, false, -0.5, -0.4), "face -x"),
        (face(1, true, -0.3, 0.6), "face +y"),
    ];
    s.events = (0..9)
        .map(|k| {
            let (site, label) = sites[k % sites.len()];
            let c = contact(&tool, site, label)
                .with_cone(CONE_DEG)
                .with_wander_hz(WANDER_HZ);
            EventSpec::single(touch(0.5, PEAKS_N[k % PEAKS_N.len()]), c)
        })
        .collect();
    s.tool = tool;
    Ok(s)
}

pub(super) fn taps() -> Result<Scenario> {
    let mut s = robot_scenario(
        "taps",
        "Fifteen taps of 60-100 ms (20-30 ms edges), 40-80 ms of quiet between them, on the probe (Mini45, 1 kHz, no cross-talk).",
    );
    let tool = s.tool.clone();
    s.events = (0..15)
        .map(|k| {
            let kf = k as f64;
            let duration_secs = 0.06 + 0.04 * frac(kf * GOLDEN);
            let edge_secs = (0.02 + 0.01 * frac(0.5 + kf * GOLDEN * GOLDEN)).min(duration_secs / 3.0);
            let gap_secs = 0.04 + 0.04 * frac(0.25 + kf * 0.754_877_666);
            let (site, label) = probe_sites()[k % 8];
            // About 1.5 turns of the wander within the tap.
            let c = contact(&tool, site, label)
                .with_cone(CONE_DEG)
                .with_wander_hz(1.5 / duration_secs);
            EventSpec::single(ForceProfile::tap(duration_secs, edge_secs, PEAKS_N[k % 5] + 2.0), c)
                .with_gap_after(gap_secs)
        })
        .collect();
    Ok(s)
}

pub(super) fn start_in_contact() -> Result<Scenario> {
    let mut s = robot_scenario(
        "start-in-contact",
        "The log starts 0.3 s into a 0.5 s press (its last 0.2 s are in the log); four more 0.5 s presses follow.",
    );
    s.lead_in_secs = -0.3;
    s.events = probe_touches(&s.tool, 5, 0.5);
    Ok(s)
}

pub(super) fn cable() -> Result<Scenario> {
    let mut s = robot_scenario(
        "cable",
        "A cable catches the probe's shaft at 0.6 s and keeps pulling 2.5 N to the end; three 0.5 s presses come on top of it.",
    );
    let shaft = s
        .tool
        .contact_geometry(&Site::Shaft {
            z_m: 0.07,
            azimuth_deg: 90.0,
        })
        .unwrap_or_else(|e| unreachable!("the preset site is valid: {e}"));
    s.loads = vec![LoadSpec {
        label: "cable on the shaft".into(),
        point_in_sensor: shaft.point_in_sensor,
        direction: Vector3::new(0.2, 0.8, -0.55).normalize(),
        force_n: 2.5,
        t_start_secs: 0.6,
        ramp_secs: 0.2,
    }];
    s.lead_in_secs = 1.3;
    s.events = probe_touches(&s.tool, 3, 0.5);
    Ok(s)
}

pub(super) fn drift() -> Result<Scenario> {
    let mut s = robot_scenario(
        "drift",
        "Twenty 0.4 s presses, 0.3-0.6 s apart, with a bias drift of up to 0.06 N/s and 1.2 N*mm/s per axis (about 1 sigma per second).",
    );
    s.sensor.drift_force_n_per_s = 0.06;
    s.sensor.drift_torque_nm_per_s = 0.0012;
    s.events = probe_touches(&s.tool, 20, 0.4)
        .into_iter()
        .enumerate()
        .map(|(k, e)| e.with_gap_after(0.3 + 0.3 * frac(k as f64 * GOLDEN)))
        .collect();
    Ok(s)
}

pub(super) fn hold() -> Result<Scenario> {
    let mut s = robot_scenario(
        "hold",
        "Three press-and-holds: a 0.3 s ramp while the force turns, 1 s of constant force (a still plateau), a 0.1 s release; 0.4-0.6 s apart.",
    );
    let tool = s.tool.clone();
    let gaps = [0.4, 0.6, 0.5];
    s.events = [1, 2, 3]
        .iter()
        .zip(gaps)
        .map(|(&k, gap)| {
            let (c, peak) = probe_contact(&tool, k);
            let profile = ForceProfile::Hold {
                ramp_secs: 0.3,
                hold_secs: 1.0,
                release_secs: 0.1,
                peak_force_n: peak,
            };
            EventSpec::single(profile, c).with_gap_after(gap)
        })
        .collect();
    Ok(s)
}
