//! A moving robot: the payload's gravity and inertia removed from IMU or
//! pose data before events and estimation (issue 13).
//!
//! The motion is analytic (two rotations and a translation), so its exact
//! kinematics are known; the payload model is first checked against
//! Newton-Euler computed independently by finite differences of the tool's
//! centre-of-mass trajectory and angular momentum, then used to write the
//! logs.

use crate::pipeline_common;

use ftloc_core::motion::Kinematics;
use ftloc_core::payload::STANDARD_GRAVITY_WORLD;
use ftloc_core::pipeline::{LocateConfig, Method, locate_all};
use ftloc_core::streaming::{Status, StreamingConfig, StreamingEstimator};
use ftloc_core::{ContactResult, ImuReading, Payload, Sample, Wrench};
use nalgebra::{Matrix3, Point3, UnitQuaternion, Vector3};
use pipeline_common::{CHI2_3_Q9999, Contact, Rng, Sensor};

fn tool() -> Payload {
    Payload {
        mass_kg: 1.4,
        com_m: Point3::new(0.01, -0.006, 0.08),
        force_bias_n: Vector3::new(0.4, -0.3, 0.6),
        torque_bias_n_m: Vector3::new(0.02, -0.01, 0.015),
        gravity_world: STANDARD_GRAVITY_WORLD,
        inertia_kgm2: Some(Matrix3::new(6e-3, 2e-4, -3e-4, 2e-4, 7e-3, 1e-4, -3e-4, 1e-4, 3e-3)),
    }
}

/// The wrist's motion: `R = Rx(θ₁) Ry(θ₂)` (the second about the body's y),
/// and a translation of the sensor origin.
#[derive(Clone, Copy)]
struct Motion {
    amplitude: f64,
}

impl Motion {
    fn angles(&self, t: f64) -> [(f64, f64, f64); 2] {
        // (θ, θ̇, θ̈) of each rotation.
        let a = self.amplitude;
        let (w1, w2) = (2.3, 1.7);
        [
            (
                0.6 * a * (w1 * t).sin(),
                0.6 * a * w1 * (w1 * t).cos(),
                -0.6 * a * w1 * w1 * (w1 * t).sin(),
            ),
            (
                0.5 * a * (w2 * t).cos(),
                -0.5 * a * w2 * (w2 * t).sin(),
                -0.5 * a * w2 * w2 * (w2 * t).cos(),
            ),
        ]
    }

    fn rotation(&self, t: f64) -> UnitQuaternion<f64> {
        let [(t1, _, _), (t2, _, _)] = self.angles(t);
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), t1)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), t2)
    }

    fn position(&self, t: f64) -> Vector3<f64> {
        let a = self.amplitude;
        Vector3::new(
            0.2 * a * (1.9 * t).sin(),
            0.15 * a * (2.7 * t).cos(),
            0.1 * a * (3.1 * t).sin(),
        )
    }

    fn acceleration(&self, t: f64) -> Vector3<f64> {
        let a = self.amplitude;
        Vector3::new(
            -0.2 * a * 1.9 * 1.9 * (1.9 * t).sin(),
            -0.15 * a * 2.7 * 2.7 * (2.7 * t).cos(),
            -0.1 * a * 3.1 * 3.1 * (3.1 * t).sin(),
        )
    }

    /// Exact body-frame kinematics.
    fn kinematics(&self, t: f64) -> Kinematics {
        let [(_, d1, dd1), (t2, d2, dd2)] = self.angles(t);
        let ry_t = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), t2).inverse();
        let x_in_body = ry_t * Vector3::x();
        let y = Vector3::y();
        let omega = x_in_body * d1 + y * d2;
        let alpha = x_in_body * dd1 + y * dd2 - (y * d2).cross(&x_in_body) * d1;
        let r = self.rotation(t);
        Kinematics {
            gravito_inertial_in_sensor: r.inverse_transform_vector(&(STANDARD_GRAVITY_WORLD - self.acceleration(t))),
            angular_velocity_in_sensor: omega,
            angular_acceleration_in_sensor: alpha,
        }
    }
}

#[test]
fn the_payload_model_is_newton_euler() {
    // Independently: the tool's centre of mass and angular momentum in the
    // world, differentiated numerically; the reading is what the sensor
    // must apply, with the sign of the crate's convention.
    let p = tool();
    let motion = Motion { amplitude: 1.0 };
    let i_c = p.inertia_kgm2.unwrap();
    let com_world = |t: f64| motion.position(t) + motion.rotation(t) * p.com_m.coords;
    let omega_world = |t: f64| motion.rotation(t) * motion.kinematics(t).angular_velocity_in_sensor;
    let momentum = |t: f64| {
        let r = motion.rotation(t).to_rotation_matrix();
        r * i_c * r.transpose() * omega_world(t)
    };
    let h = 1e-4;
    for t in [0.3, 1.1, 2.7] {
        let a_c = (com_world(t + h) - 2.0 * com_world(t) + com_world(t - h)) / (h * h);
        let dh = (momentum(t + h) - momentum(t - h)) / (2.0 * h);
        let r = motion.rotation(t);
        // Forces on the tool: the sensor's `-f` and gravity; torques about
        // the centre of mass: the sensor's `-(τ - c × f)` moved there.
        let f_world = p.mass_kg * (STANDARD_GRAVITY_WORLD - a_c);
        let torque_about_com_world = -dh;
        let f = r.inverse_transform_vector(&f_world);
        let tau_com = r.inverse_transform_vector(&torque_about_com_world);
        let expected = Wrench::new(
            p.force_bias_n + f,
            p.torque_bias_n_m + tau_com + p.com_m.coords.cross(&f),
        );
        let model = p.inertial_wrench(&motion.kinematics(t));
        assert!(
            (model.to_vector() - expected.to_vector()).norm() < 1e-4,
            "t = {t}: {model:?} vs {expected:?}"
        );
    }
}

/// A moving-wrist log: the payload's wrench, contacts, noise; IMU or pose
/// columns.
fn log(motion: Motion, contacts: &[Contact], imu: bool, seed: u64) -> Vec<Sample> {
    let sensor = Sensor::default();
    let p = tool();
    let mut rng = Rng::new(seed);
    let n = (6.0 * sensor.rate_hz) as usize;
    (0..n)
        .map(|i| {
            let t = i as f64 / sensor.rate_hz;
            let k = motion.kinematics(t);
            let contact = contacts.iter().fold(Wrench::default(), |acc, c| acc + c.wrench(t));
            let mut s = Sample::new(t, p.inertial_wrench(&k) + contact + sensor.draw(&mut rng));
            if imu {
                // An IMU with noise of its own (0.02 m/s², 0.002 rad/s).
                s.imu = Some(ImuReading {
                    specific_force_in_sensor: -k.gravito_inertial_in_sensor
                        + Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.02,
                    angular_velocity_in_sensor: k.angular_velocity_in_sensor
                        + Vector3::new(rng.gaussian(), rng.gaussian(), rng.gaussian()) * 0.002,
                });
            } else {
                s.world_from_sensor = Some(motion.rotation(t));
                s.sensor_position_in_world = Some(Point3::from(motion.position(t)));
            }
            s
        })
        .collect()
}

fn presses() -> Vec<Contact> {
    vec![
        Contact::press(Point3::new(0.01, 0.0, 0.15), 1.0, 0.5),
        Contact::press(Point3::new(-0.02, 0.015, 0.12), 2.5, 0.5),
        Contact::press(Point3::new(0.0, -0.02, 0.17), 4.0, 0.5),
    ]
}

fn check_contacts(results: &[ContactResult], contacts: &[Contact], label: &str) {
    assert_eq!(results.len(), contacts.len(), "{label}: {results:#?}");
    for (r, c) in results.iter().zip(contacts) {
        assert!(
            r.t_start < c.start_secs + c.duration_secs && r.t_end > c.start_secs,
            "{label}"
        );
        let nees = r.estimate.nees(&c.point_m).expect("observable");
        assert!(nees < CHI2_3_Q9999, "{label}: NEES {nees} for {r:?}");
    }
}

#[test]
fn contacts_on_a_moving_wrist_are_located_from_imu_or_pose_data() {
    let motion = Motion { amplitude: 0.8 };
    let contacts = presses();
    for (imu, label) in [(true, "imu"), (false, "pose")] {
        let samples = log(motion, &contacts, imu, 3);
        let config = LocateConfig {
            method: Method::Lsq,
            payload: Some(tool()),
            ..LocateConfig::default()
        };
        let results = locate_all(&samples, &config).unwrap();
        check_contacts(&results, &contacts, label);
        // The streaming estimator, with its centred differentiator, too,
        // given the compensated stream's noise: the sensor's and the IMU's
        // through the payload (m σ_a on the force, |c| m σ_a on the torque;
        // the gyro's share is far smaller).
        let p = tool();
        let sensor = Sensor::default();
        let imu_force = if imu { p.mass_kg * 0.02 } else { 0.0 };
        let noise = ftloc_core::NoiseModel::isotropic(
            (sensor.force_std_n.powi(2) + imu_force.powi(2)).sqrt(),
            (sensor.torque_std_n_m.powi(2) + (p.com_m.coords.norm() * imu_force).powi(2)).sqrt(),
        )
        .unwrap();
        let mut est = StreamingEstimator::new(StreamingConfig::new(noise).with_payload(tool())).unwrap();
        let mut online = Vec::new();
        for s in &samples {
            if let Status::Closed { .. } = est.update(s) {
                online.extend(est.finished().copied());
            }
        }
        while est.finish() > 0 {
            online.extend(est.finished().copied());
        }
        check_contacts(&online, &contacts, &format!("{label}, streaming"));
    }
}

#[test]
fn free_motion_gives_no_event_once_compensated_and_many_without() {
    let motion = Motion { amplitude: 0.8 };
    for imu in [true, false] {
        let samples = log(motion, &[], imu, 4);
        let compensated = LocateConfig {
            method: Method::Lsq,
            payload: Some(tool()),
            ..LocateConfig::default()
        };
        assert!(locate_all(&samples, &compensated).unwrap().is_empty(), "imu {imu}");
        // Without the compensation the moving tool's own wrench is events.
        let raw = LocateConfig {
            method: Method::Lsq,
            ..LocateConfig::default()
        };
        assert!(!locate_all(&samples, &raw).unwrap().is_empty(), "imu {imu}");
    }
}
