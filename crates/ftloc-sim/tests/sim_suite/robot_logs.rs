//! The robot-log scenarios (spikes, a moving wrist, taps, a start in
//! contact, a cable, drift, press-and-hold) make what their truth says.

use approx::assert_relative_eq;
use ftloc_sim::{Scenario, SimOutput, simulate};
use nalgebra::{Matrix3, Vector3};

const ROBOT_LOGS: [&str; 9] = [
    "dense-spikes",
    "spikes-only",
    "spike-before",
    "moving-wrist",
    "taps",
    "start-in-contact",
    "cable",
    "drift",
    "hold",
];

fn run(name: &str, seed: u64) -> SimOutput {
    simulate(&Scenario::by_name(name).unwrap(), seed).unwrap()
}

#[test]
fn every_robot_log_is_listed_and_has_no_cross_talk() {
    for name in ROBOT_LOGS {
        assert!(Scenario::names().contains(&name), "{name} is not listed");
        let out = run(name, 1);
        let inst = &out.truth.sensor_instance;
        assert_eq!(inst.force_gain, Matrix3::identity(), "{name}");
        assert_eq!(inst.torque_gain, Matrix3::identity(), "{name}");
        assert!(!out.truth.description.is_empty());
    }
}

/// Spikes: one axis each, of the stated size; Poisson counts near the rate.
#[test]
fn dense_spikes_are_single_samples_on_one_axis() {
    for (name, rate_hz) in [("dense-spikes", 10.0), ("spikes-only", 3.0)] {
        let out = run(name, 3);
        let spikes = &out.truth.faults.spikes;
        for s in spikes {
            let axes: Vec<usize> = (0..6).filter(|&a| s.wrench[a] != 0.0).collect();
            assert_eq!(axes.len(), 1, "{name}: {s:?}");
            let v = s.wrench[axes[0]].abs();
            let (lo, hi) = if axes[0] < 3 { (10.0, 40.0) } else { (0.5, 2.0) };
            assert!((lo..=hi).contains(&v), "{name}: spike of {v}");
        }
        // Poisson: within 4 standard deviations of the mean count.
        let mean = rate_hz * out.truth.duration_secs;
        let n = spikes.len() as f64;
        assert!(
            (n - mean).abs() < 4.0 * mean.sqrt(),
            "{name}: {n} spikes, {mean} expected"
        );
        // The reading carries each spike on its sample only.
        for s in spikes {
            let c = &out.clean[s.index];
            assert!(c.spike);
            let measured = out.samples[s.index].wrench.to_vector();
            let ideal = c.ideal_reading.to_vector();
            let a = (0..6).find(|&a| s.wrench[a] != 0.0).unwrap();
            assert!((measured[a] - ideal[a] - s.wrench[a]).abs() < 1.0, "{name}: {s:?}");
        }
    }
    assert!(run("spikes-only", 1).truth.events.is_empty());
}

#[test]
fn each_press_of_spike_before_has_a_20_newton_spike_50_ms_before() {
    let out = run("spike-before", 2);
    let t = &out.truth;
    assert_eq!(t.events.len(), 3);
    assert_eq!(t.faults.spikes.len(), 3);
    for (e, s) in t.events.iter().zip(&t.faults.spikes) {
        assert_relative_eq!(e.t_start - s.t, 0.05, epsilon = 1e-9);
        let size: f64 = s.wrench.iter().map(|x| x.abs()).sum();
        assert_relative_eq!(size, 20.0);
    }
}

#[test]
fn the_moving_wrist_translates_between_presses_with_up_to_2_newtons_of_inertia() {
    let out = run("moving-wrist", 1);
    let t = &out.truth;
    let moves: Vec<_> = t.events.iter().filter(|e| e.kind == "motion").collect();
    assert_eq!(t.contact_events().count(), 9);
    assert_eq!(moves.len(), 9, "a move after each press");
    for m in &moves {
        assert!(!m.observable && m.contacts.is_empty());
        assert_relative_eq!(m.peak_force_n, 2.0, epsilon = 1e-12);
        assert!(m.max_force_n <= 2.0 + 1e-9 && m.max_force_n > 1.99, "{}", m.max_force_n);
        assert_eq!(m.point_in_sensor, t.payload.com_m);
    }
    let first = out.clean[0].world_from_sensor;
    for c in &out.clean {
        assert_eq!(c.world_from_sensor, first, "the orientation never changes");
        let moving = moves.iter().any(|m| c.time_secs >= m.t_start && c.time_secs <= m.t_end);
        if !moving {
            assert_eq!(
                c.inertial.force,
                Vector3::zeros(),
                "inertia at rest, t = {}",
                c.time_secs
            );
        }
        // A translation: the inertial force acts at the centre of mass.
        let com = Vector3::from(t.payload.com_m);
        assert_relative_eq!(c.inertial.torque, com.cross(&c.inertial.force), epsilon = 1e-15);
    }
    // The log ends at rest, after a last move.
    assert!(moves.last().unwrap().t_end < t.duration_secs - 0.3);
}

#[test]
fn taps_are_short_and_close() {
    let t = run("taps", 1).truth;
    assert_eq!(t.events.len(), 15);
    for (i, e) in t.events.iter().enumerate() {
        let d = e.t_end - e.t_start;
        assert!((0.06 - 1e-12..=0.1).contains(&d), "tap {i} lasts {d} s");
        if let Some(next) = t.events.get(i + 1) {
            let gap = next.t_start - e.t_end;
            assert!((0.04 - 1e-12..=0.08).contains(&gap), "gap {gap} s after tap {i}");
        }
    }
}

#[test]
fn the_start_in_contact_log_begins_inside_its_first_press() {
    let out = run("start-in-contact", 1);
    let first = &out.truth.events[0];
    assert!(first.open_at_start);
    assert_relative_eq!(first.t_start, -0.3, epsilon = 1e-12);
    assert_relative_eq!(first.t_end, 0.2, epsilon = 1e-12);
    assert!(out.truth.events[1..].iter().all(|e| !e.open_at_start));
    assert_eq!(out.clean[0].event, Some(0));
    assert!(out.clean[0].contact.force.norm() > 1.0, "the log starts under load");
    assert_eq!(out.samples[0].time_secs, 0.0);
}

#[test]
fn the_cable_pulls_from_its_catch_to_the_end_of_the_log() {
    let out = run("cable", 2);
    let t = &out.truth;
    let cables: Vec<_> = t.events.iter().filter(|e| e.kind == "cable").collect();
    assert_eq!(cables.len(), 1);
    let cable = cables[0];
    assert_eq!(cable.load_until_secs, Some(t.duration_secs));
    assert!(!cable.observable);
    assert_eq!(t.contact_events().count(), 3);
    assert!(t.contact_events().all(|e| e.t_start > cable.t_end));
    let p = Vector3::from(cable.point_in_sensor);
    let u = Vector3::from(cable.contacts[0].push_direction);
    for c in &out.clean {
        assert!(c.event.is_none() || c.load.force.norm() > 0.0);
        if c.time_secs <= cable.t_start {
            assert_eq!(c.load.force, Vector3::zeros());
        } else {
            assert_relative_eq!(c.load.torque, p.cross(&c.load.force), epsilon = 1e-15);
            assert_relative_eq!(c.load.force.normalize(), u, epsilon = 1e-12);
        }
        if c.time_secs >= cable.t_end {
            assert_relative_eq!(c.load.force.norm(), cable.peak_force_n, epsilon = 1e-12);
        }
    }
}

#[test]
fn the_drift_is_up_to_one_sigma_per_second() {
    let out = run("drift", 1);
    let inst = &out.truth.sensor_instance;
    let settings = &out.truth.settings.sensor;
    assert!(inst.drift_force_n_per_s.amax() <= settings.drift_force_n_per_s);
    assert!(inst.drift_torque_nm_per_s.amax() <= settings.drift_torque_nm_per_s);
    assert_relative_eq!(settings.drift_force_n_per_s, 0.06);
    assert_eq!(out.truth.events.len(), 20);
}

#[test]
fn a_press_and_hold_is_still_on_its_plateau_after_turning_on_its_ramp() {
    let out = run("hold", 1);
    for (k, e) in out.truth.events.iter().enumerate() {
        assert_eq!(e.kind, "hold");
        let [h0, h1] = e.hold_interval.unwrap();
        assert_relative_eq!(h0 - e.t_start, 0.3, epsilon = 1e-12);
        assert_relative_eq!(h1 - h0, 1.0, epsilon = 1e-12);
        let of = |a: f64, b: f64| {
            out.clean
                .iter()
                .filter(move |c| c.event == Some(k) && c.time_secs >= a && c.time_secs <= b)
                .map(|c| c.contact.force)
        };
        let plateau: Vec<_> = of(h0, h1).collect();
        assert!(plateau.len() > 900);
        // Constant to rounding (at the plateau's ends the ramp's and the
        // release's raised cosines are 1 to within 1e-15).
        for f in &plateau {
            assert_relative_eq!(*f, plateau[0], epsilon = 1e-12);
        }
        // The direction turns on the ramp (from the half-force point on).
        let ramp: Vec<_> = of(e.t_start, h0).filter(|f| f.norm() > 0.5 * e.peak_force_n).collect();
        let turn = ramp
            .iter()
            .map(|f| {
                f.normalize()
                    .dot(&plateau[0].normalize())
                    .clamp(-1.0, 1.0)
                    .acos()
                    .to_degrees()
            })
            .fold(0.0, f64::max);
        assert!(
            turn > 3.0,
            "hold {k}: the force turns only {turn:.2} degrees on its ramp"
        );
    }
}
