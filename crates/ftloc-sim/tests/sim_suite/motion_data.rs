//! The moving-robot scenarios with motion data (issue 13: `free-motion`,
//! `free-translation`, `moving-contacts`, `moving-contacts-pose`) make what
//! their truth says: the tool's wrench is `ftloc_core`'s payload model with
//! the full inertia tensor, the IMU reads the specific force and the rate
//! with the stated noise, the contacts fall at rest and during moves.

use approx::assert_relative_eq;
use ftloc_core::motion::Kinematics;
use ftloc_core::payload::Payload as CorePayload;
use ftloc_sim::dmath::{log_map, quat_wxyz};
use ftloc_sim::{ImuModel, Motion, Scenario, SimOutput, simulate};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};

const MOTION_LOGS: [&str; 4] = [
    "free-motion",
    "free-translation",
    "moving-contacts",
    "moving-contacts-pose",
];

fn run(name: &str, seed: u64) -> SimOutput {
    simulate(&Scenario::by_name(name).unwrap(), seed).unwrap()
}

fn inertia(out: &SimOutput) -> Matrix3<f64> {
    let r = out.truth.payload.inertia_kgm2.expect("the truth has the inertia");
    Matrix3::from_row_slice(&[r[0], r[1], r[2]].concat())
}

/// The truth's payload as `ftloc_core` takes it (biases apart: the clean
/// wrenches have none).
fn core_payload(out: &SimOutput) -> CorePayload {
    let p = &out.truth.payload;
    CorePayload {
        mass_kg: p.mass_kg,
        com_m: nalgebra::Point3::from(p.com_m),
        force_bias_n: Vector3::zeros(),
        torque_bias_n_m: Vector3::zeros(),
        gravity_world: Vector3::from(p.gravity_world),
        inertia_kgm2: Some(inertia(out)),
    }
}

#[test]
fn every_motion_log_is_listed_with_a_gripper_of_full_inertia_and_no_drift_or_cross_talk() {
    for name in MOTION_LOGS {
        assert!(Scenario::names().contains(&name), "{name} is not listed");
        let out = run(name, 1);
        let t = &out.truth;
        assert!((1.0..=1.5).contains(&t.payload.mass_kg), "{name}");
        let i = inertia(&out);
        assert_eq!(i, i.transpose(), "{name}: symmetric");
        let eig = SymmetricEigen::new(i).eigenvalues;
        // A rigid body: positive moments obeying the triangle inequality.
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        assert!(
            a > 0.0 && b > 0.0 && c > 0.0 && a + b >= c && b + c >= a && a + c >= b,
            "{name}: {eig}"
        );
        // Non-trivial: products of inertia over 10 % of the smallest moment.
        let off = i[(0, 1)].abs().max(i[(0, 2)].abs()).max(i[(1, 2)].abs());
        assert!(off > 0.1 * eig.min(), "{name}: {i}");
        assert_eq!(t.sensor_instance.force_gain, Matrix3::identity(), "{name}");
        assert_eq!(t.sensor_instance.drift_force_n_per_s, Vector3::zeros(), "{name}");
        assert_eq!(t.sensor_instance.drift_torque_nm_per_s, Vector3::zeros(), "{name}");
        let has_imu = name != "moving-contacts-pose";
        assert_eq!(
            t.imu,
            has_imu.then(ImuModel::default),
            "{name}: the truth records the IMU"
        );
        for s in &out.samples {
            assert_eq!(s.imu.is_some(), has_imu, "{name}");
            assert!(
                s.world_from_sensor.is_some() && s.sensor_position_in_world.is_some(),
                "{name}"
            );
        }
        let mut expected = vec![
            "t", "fx", "fy", "fz", "tx", "ty", "tz", "qw", "qx", "qy", "qz", "px", "py", "pz",
        ];
        if has_imu {
            expected.extend(["ax", "ay", "az", "wx", "wy", "wz"]);
        }
        assert_eq!(t.columns, expected, "{name}");
    }
}

/// The simulated gravity + inertia of the tool is `ftloc_core`'s
/// Newton–Euler model (`Payload::inertial_wrench`, the model `ftloc locate
/// --payload` removes) for the wrist's kinematics `γ = Rᵀ g − a`, `ω`, `α`.
#[test]
fn the_tools_wrench_is_ftloc_cores_payload_model_with_the_full_tensor() {
    for name in ["free-motion", "moving-contacts"] {
        let out = run(name, 2);
        let model = core_payload(&out);
        let motion = &out.truth.settings.motion;
        let mut rotating = 0;
        for c in out.clean.iter().step_by(7) {
            let st = motion.state(c.time_secs);
            let k = Kinematics {
                gravito_inertial_in_sensor: st.world_from_sensor.inverse_transform_vector(&model.gravity_world)
                    - st.accel,
                angular_velocity_in_sensor: st.omega,
                angular_acceleration_in_sensor: st.alpha,
            };
            let expected = model.inertial_wrench(&k);
            let simulated = c.gravity + c.inertial;
            assert_relative_eq!(simulated.force, expected.force, epsilon = 1e-12);
            assert_relative_eq!(simulated.torque, expected.torque, epsilon = 1e-12);
            // The rotational terms are really there: I α + ω × I ω.
            let i = inertia(&out);
            if (i * st.alpha + st.omega.cross(&(i * st.omega))).norm() > 5e-3 {
                rotating += 1;
            }
        }
        assert!(
            rotating > 100,
            "{name}: {rotating} samples with rotational terms over 5 mN*m"
        );
    }
}

#[test]
fn the_imu_reads_the_specific_force_and_the_rate_with_the_stated_noise() {
    // Two-sided 1e-4 per axis, as noise_statistics.rs (Wilson–Hilferty).
    const Z: f64 = 3.891;
    let chi2 = |k: f64, z: f64| {
        let a = 2.0 / (9.0 * k);
        k * (1.0 - a + z * a.sqrt()).powi(3)
    };
    let out = run("free-motion", 3);
    let model = &out.truth.settings.imu;
    let g = Vector3::from(out.truth.payload.gravity_world);
    for (s, c) in out.samples.iter().zip(&out.clean) {
        let st = out.truth.settings.motion.state(c.time_secs);
        let ideal = c.ideal_imu.unwrap();
        let expected = st.accel - st.world_from_sensor.inverse_transform_vector(&g);
        assert_relative_eq!(ideal.specific_force_in_sensor, expected, epsilon = 1e-12);
        assert_eq!(ideal.angular_velocity_in_sensor, st.omega);
        if st.still {
            // At rest: +9.81 upward in the world.
            let up = st.world_from_sensor.transform_vector(&ideal.specific_force_in_sensor);
            assert_relative_eq!(up, Vector3::new(0.0, 0.0, 9.80665), epsilon = 1e-12);
        }
        assert!(s.imu.is_some());
    }
    let n = out.samples.len() as f64;
    for axis in 0..6 {
        let sigma = if axis < 3 {
            model.accel_noise_std_mps2
        } else {
            model.gyro_noise_std_radps
        };
        let r: Vec<f64> = out
            .samples
            .iter()
            .zip(&out.clean)
            .map(|(s, c)| {
                let (m, i) = (s.imu.unwrap(), c.ideal_imu.unwrap());
                if axis < 3 {
                    m.specific_force_in_sensor[axis] - i.specific_force_in_sensor[axis]
                } else {
                    m.angular_velocity_in_sensor[axis - 3] - i.angular_velocity_in_sensor[axis - 3]
                }
            })
            .collect();
        let mean = r.iter().sum::<f64>() / n;
        let ss: f64 = r.iter().map(|x| (x - mean) * (x - mean)).sum();
        let k = n - 1.0;
        let (lo, hi) = (chi2(k, -Z) / k, chi2(k, Z) / k);
        let ratio = ss / k / (sigma * sigma);
        assert!(
            (lo..=hi).contains(&ratio),
            "axis {axis}: variance ratio {ratio} outside [{lo}, {hi}]"
        );
        assert!(mean.abs() < Z * sigma / n.sqrt(), "axis {axis}: mean {mean}");
    }
}

#[test]
fn a_gyro_bias_is_added_and_recorded() {
    let mut s = Scenario::by_name("free-motion").unwrap().with_duration(2.0);
    let bias = Vector3::new(0.01, -0.005, 0.002);
    s.imu = ImuModel::default().with_gyro_bias(bias);
    let out = simulate(&s, 1).unwrap();
    assert_eq!(out.truth.imu.unwrap().gyro_bias_radps, <[f64; 3]>::from(bias));
    for c in &out.clean {
        let st = s.motion.state(c.time_secs);
        assert_eq!(c.ideal_imu.unwrap().angular_velocity_in_sensor, st.omega + bias);
    }
    // Off by default.
    assert_eq!(ImuModel::default().gyro_bias_radps, [0.0; 3]);
}

/// The turns between consecutive waypoints (degrees) and the translations (m).
fn moves(motion: &Motion) -> Vec<(f64, f64)> {
    let Motion::Trajectory { waypoints, .. } = motion else {
        panic!("a trajectory")
    };
    waypoints
        .iter()
        .zip(waypoints.iter().cycle().skip(1))
        .map(|(a, b)| {
            let q = quat_wxyz(a.world_from_sensor_wxyz).inverse() * quat_wxyz(b.world_from_sensor_wxyz);
            let turn = log_map(&q).norm().to_degrees();
            let d = (Vector3::from(b.position_m) - Vector3::from(a.position_m)).norm();
            (turn, d)
        })
        .collect()
}

#[test]
fn free_motion_turns_widely_about_changing_axes_and_has_no_contact() {
    let out = run("free-motion", 1);
    let t = &out.truth;
    assert!((19.0..=21.0).contains(&t.duration_secs));
    assert_eq!(t.contact_events().count(), 0);
    let motions: Vec<_> = t.events.iter().filter(|e| e.kind == "motion").collect();
    assert_eq!(motions.len(), 10);
    for (turn, d) in moves(&t.settings.motion) {
        assert!((70.0..=135.0).contains(&turn), "a turn of {turn} deg");
        assert!((0.1..=0.3).contains(&d), "a translation of {d} m");
    }
    // The angular accelerations span every direction: the smallest
    // eigenvalue of Σ α αᵀ is over 10 % of the largest (the inertia is
    // excited about every axis).
    let mut s = Matrix3::zeros();
    for c in &out.clean {
        let a = t.settings.motion.state(c.time_secs).alpha;
        s += a * a.transpose();
    }
    let eig = SymmetricEigen::new(s).eigenvalues;
    assert!(eig.min() > 0.1 * eig.max(), "{eig}");
    for m in &motions {
        assert!(m.peak_force_n > 0.0 && (m.max_force_n - m.peak_force_n).abs() < 0.01 * m.peak_force_n);
    }
}

#[test]
fn free_translation_never_rotates() {
    let out = run("free-translation", 1);
    let t = &out.truth;
    assert_eq!(t.contact_events().count(), 0);
    let mut moving = 0;
    for c in &out.clean {
        let st = t.settings.motion.state(c.time_secs);
        assert_eq!(st.omega, Vector3::zeros());
        assert_eq!(st.alpha, Vector3::zeros());
        assert_eq!(c.ideal_imu.unwrap().angular_velocity_in_sensor, Vector3::zeros());
        assert_eq!(c.world_from_sensor, out.clean[0].world_from_sensor);
        if st.accel.norm() > 0.3 {
            moving += 1;
        }
    }
    assert!(moving > 1000, "{moving} samples accelerating over 0.3 m/s2");
}

#[test]
fn moving_contacts_touch_at_rest_and_while_the_tool_turns_and_accelerates() {
    for name in ["moving-contacts", "moving-contacts-pose"] {
        let out = run(name, 1);
        let t = &out.truth;
        let contacts: Vec<_> = t.contact_events().collect();
        assert_eq!(contacts.len(), 13, "{name}");
        let moves: Vec<[f64; 2]> = t
            .events
            .iter()
            .filter(|e| e.kind == "motion")
            .map(|e| [e.t_start, e.t_end])
            .collect();
        assert_eq!(moves.len(), 6, "{name}");
        let (mut at_rest, mut moving) = (0, 0);
        for c in &contacts {
            let d = c.t_end - c.t_start;
            assert!((0.3 - 1e-9..=0.5 + 1e-9).contains(&d), "{name}: a contact of {d} s");
            assert!(c.observable && c.single_contact && c.contacts[0].cone_half_angle_deg > 0.0);
            if t.still_intervals
                .iter()
                .any(|s| c.t_start >= s[0] + 0.15 && c.t_end <= s[1] - 0.15)
            {
                at_rest += 1;
            } else if moves.iter().any(|m| c.t_start > m[0] && c.t_end < m[1]) {
                // During the move: the tool turns and accelerates under the contact.
                let mut peak_alpha: f64 = 0.0;
                let mut peak_omega: f64 = 0.0;
                for k in (0..=100).map(f64::from) {
                    let st = t.settings.motion.state(c.t_start + (c.t_end - c.t_start) * k / 100.0);
                    peak_alpha = peak_alpha.max(st.alpha.norm());
                    peak_omega = peak_omega.max(st.omega.norm());
                }
                assert!(
                    peak_alpha > 1.0 && peak_omega > 0.5,
                    "{name}: {peak_alpha} rad/s2, {peak_omega} rad/s"
                );
                moving += 1;
            }
        }
        assert_eq!((at_rest, moving), (7, 6), "{name}");
        // The log starts and ends at rest.
        assert!(t.still_intervals[0][0] == 0.0 && contacts[0].t_start >= 0.3);
        assert!(t.still_intervals.last().unwrap()[1] >= t.duration_secs - 1e-9);
    }
}
