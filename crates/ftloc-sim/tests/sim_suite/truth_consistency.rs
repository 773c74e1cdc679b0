//! Every scenario's truth agrees with its noise-free wrenches.

use approx::assert_relative_eq;
use ftloc_sim::{Scenario, simulate};
use nalgebra::Vector3;

fn v(a: [f64; 3]) -> Vector3<f64> {
    Vector3::from(a)
}

#[test]
fn the_contact_torque_is_p_cross_f_at_the_truth_point() {
    for name in Scenario::names() {
        let out = simulate(&Scenario::by_name(name).unwrap(), 5).unwrap();
        let mut checked = 0;
        for c in &out.clean {
            let Some(k) = c.event else {
                assert_eq!(
                    c.contact.force.norm(),
                    0.0,
                    "{name}: force outside an event at t={}",
                    c.time_secs
                );
                continue;
            };
            let event = &out.truth.events[k];
            assert!(c.time_secs >= event.t_start && c.time_secs <= event.t_end);
            // The total contact wrench is the sum of its point forces.
            let mut sum_f = Vector3::zeros();
            let mut sum_m = Vector3::zeros();
            for (pf, ct) in c.contacts.iter().flatten().zip(&event.contacts) {
                sum_f += pf.force;
                sum_m += pf.point_in_sensor.coords.cross(&pf.force);
                // Each point is where the truth says: fixed, or on its migration law.
                let p_expected = if ct.migrates {
                    let fraction = pf.force.norm() / (ct.share * event.peak_force_n);
                    v(ct.point_at_zero_force) + (v(ct.point_in_sensor) - v(ct.point_at_zero_force)) * fraction
                } else {
                    v(ct.point_in_sensor)
                };
                assert_relative_eq!(pf.point_in_sensor.coords, p_expected, epsilon = 1e-12);
            }
            assert_relative_eq!(c.contact.force, sum_f, epsilon = 1e-12);
            assert_relative_eq!(c.contact.torque, sum_m, epsilon = 1e-12);
            if event.single_contact && !event.contacts[0].migrates {
                let p = v(event.point_in_sensor);
                let residual = (c.contact.torque - p.cross(&c.contact.force)).norm();
                assert!(
                    residual <= 1e-12,
                    "{name}: |m - p x f| = {residual:e} at t={}",
                    c.time_secs
                );
                checked += 1;
            }
        }
        let single = out
            .truth
            .contact_events()
            .filter(|e| e.single_contact && !e.contacts[0].migrates)
            .count();
        assert!(single == 0 || checked > 0, "{name}: no sample checked");
    }
}

/// The shortest quiet (s) between two events of a scenario: 40 ms for
/// `taps` (the 40-80 ms), 0.2 s for every other.
fn min_gap_secs(name: &str) -> f64 {
    if name == "taps" { 0.04 } else { 0.2 }
}

#[test]
fn events_are_separated_by_quiet_gaps_after_a_quiet_lead_in() {
    for name in Scenario::names() {
        let truth = simulate(&Scenario::by_name(name).unwrap(), 2).unwrap().truth;
        let mut last_end = 0.0;
        // Contacts and loads; the moves of the wrist are checked apart.
        for (i, e) in truth.events.iter().filter(|e| e.kind != "motion").enumerate() {
            if e.open_at_start {
                assert!(i == 0, "{name}: only the first event can be open at the start");
                assert!(
                    e.t_start < 0.0 && e.t_end > 0.0,
                    "{name}: event {i} is not cut by the log's start"
                );
            } else {
                let gap = e.t_start - last_end;
                let min_gap = if i == 0 { 0.3 } else { min_gap_secs(name) };
                assert!(
                    gap >= min_gap - 1e-12,
                    "{name}: event {i} starts {gap} s after the last"
                );
            }
            assert!(e.t_end > e.t_start);
            assert!(
                e.max_force_n > 0.5 * e.peak_force_n,
                "{name}: event {i} never reached its force"
            );
            last_end = e.t_end;
        }
        assert!(truth.duration_secs >= last_end);
        // `moving-contacts*` touch during the moves on purpose.
        let contacts_while_moving = name.starts_with("moving-contacts");
        for m in truth.events.iter().filter(|e| e.kind == "motion") {
            assert!(m.max_force_n > 0.5 * m.peak_force_n, "{name}: a move without inertia");
            for c in truth.contact_events().filter(|_| !contacts_while_moving) {
                assert!(
                    m.t_start >= c.t_end + 0.05 || m.t_end + 0.05 <= c.t_start,
                    "{name}: the move {}..{} s comes within 50 ms of the contact {}..{} s",
                    m.t_start,
                    m.t_end,
                    c.t_start,
                    c.t_end
                );
            }
        }
        for (i, e) in truth.events.iter().enumerate() {
            assert_eq!(e.index, i, "{name}: indices in time order");
            if i > 0 {
                assert!(e.t_start >= truth.events[i - 1].t_start, "{name}: events in time order");
            }
        }
    }
}

#[test]
fn the_sensor_reading_is_gravity_plus_contact_through_the_calibration() {
    // moving-payload: ideal reading = G (contact + gravity + inertia) + bias + drift t,
    // and gravity is m Rᵀ g at the truth payload.
    let out = simulate(&Scenario::by_name("moving-payload").unwrap(), 9).unwrap();
    let t = &out.truth;
    let inst = &t.sensor_instance;
    assert!(t.orientation_columns);
    for c in out.clean.iter().step_by(97) {
        let g = c
            .world_from_sensor
            .inverse_transform_vector(&v(t.payload.gravity_world))
            * t.payload.mass_kg;
        assert_relative_eq!(c.gravity.force, g, epsilon = 1e-12);
        assert_relative_eq!(c.gravity.torque, v(t.payload.com_m).cross(&g), epsilon = 1e-12);
        let total = c.contact + c.load + c.gravity + c.inertial;
        let f = inst.force_gain * total.force + v(t.payload.force_bias_n) + inst.drift_force_n_per_s * c.time_secs;
        let m =
            inst.torque_gain * total.torque + v(t.payload.torque_bias_n_m) + inst.drift_torque_nm_per_s * c.time_secs;
        assert_relative_eq!(c.ideal_reading.force, f, epsilon = 1e-12);
        assert_relative_eq!(c.ideal_reading.torque, m, epsilon = 1e-12);
    }
    assert!(t.max_inertial_force_n > 0.0);
}

#[test]
fn the_parallel_scenario_is_marked_unobservable_and_has_constant_directions() {
    let out = simulate(&Scenario::by_name("parallel").unwrap(), 3).unwrap();
    assert!(
        out.truth
            .events
            .iter()
            .all(|e| !e.observable && e.max_cone_angle_deg < 1e-6)
    );
    for c in out
        .clean
        .iter()
        .filter(|c| c.event.is_some() && c.contact.force.norm() > 0.0)
    {
        let e = &out.truth.events[c.event.unwrap()];
        let u = c.contact.force.normalize();
        assert_relative_eq!(u, v(e.contacts[0].push_direction), epsilon = 1e-12);
    }
}

#[test]
fn faults_are_recorded() {
    let out = simulate(&Scenario::by_name("spikes").unwrap(), 4).unwrap();
    let f = &out.truth.faults;
    assert!(!f.spikes.is_empty());
    assert!(f.dropped_samples > 0);
    assert_eq!(out.samples.len() + f.dropped_samples, out.truth.samples_generated);
    assert_eq!(out.truth.samples_written, out.samples.len());
    let spiked = out.clean.iter().filter(|c| c.spike).count();
    assert_eq!(spiked, f.spikes.iter().filter(|s| !s.dropped).count());
    let second = simulate(&Scenario::by_name("second-contact").unwrap(), 4).unwrap();
    assert!(
        second
            .truth
            .events
            .iter()
            .any(|e| !e.single_contact && e.contacts.len() == 2)
    );
}

#[test]
fn static_poses_has_no_contact_and_many_orientations() {
    let out = simulate(&Scenario::by_name("static-poses").unwrap(), 1).unwrap();
    assert!(out.truth.events.is_empty());
    assert!(out.truth.still_intervals.len() >= 12);
    assert!(out.samples.iter().all(|s| s.world_from_sensor.is_some()));
    assert!(out.clean.iter().all(|c| c.contact.force.norm() == 0.0));
}
