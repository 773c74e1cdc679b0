//! Payload identification from a seeded log of static poses, refusal of
//! degenerate pose sets, gravity compensation, and the pipeline on a moving
//! wrist with a payload.

use crate::pipeline_common;

use ftloc_core::payload::{STANDARD_GRAVITY_WORLD, StaticPoseConfig, StaticPoseFinder, calibrate, find_static_poses};
use ftloc_core::pipeline::{LocateConfig, Method, locate_all};
use ftloc_core::{CoreError, Payload, Sample, StaticPose, Wrench};
use nalgebra::{Point3, UnitQuaternion, Vector3};
use pipeline_common::*;

fn payload() -> Payload {
    Payload {
        mass_kg: 0.85,
        com_m: nalgebra::Point3::new(0.004, -0.003, 0.065),
        force_bias_n: Vector3::new(0.1, -0.2, 0.3),
        torque_bias_n_m: Vector3::new(0.01, 0.0, -0.02),
        gravity_world: STANDARD_GRAVITY_WORLD,
        inertia_kgm2: None,
    }
}

/// Ten orientations spread over ±60° of roll and pitch and any yaw.
fn orientations() -> Vec<UnitQuaternion<f64>> {
    (0..10)
        .map(|k| {
            let a = k as f64;
            UnitQuaternion::from_euler_angles(
                (1.05 * (1.3 * a).sin()).clamp(-1.05, 1.05),
                (1.05 * (0.7 * a + 1.0).cos()).clamp(-1.05, 1.05),
                0.6 * a,
            )
        })
        .collect()
}

/// Hold each orientation `hold_secs`, slerp `move_secs` to the next; tool
/// gravity + bias + sensor noise.
fn static_log(p: &Payload, poses: &[UnitQuaternion<f64>], sensor: &Sensor, seed: u64) -> Vec<Sample> {
    let (hold, moving) = (1.0, 0.4);
    let mut rng = Rng::new(seed);
    let mut out = Vec::new();
    let mut t = 0.0;
    for (k, q) in poses.iter().enumerate() {
        let next = poses.get(k + 1).copied();
        let steps = ((hold + if next.is_some() { moving } else { 0.0 }) * sensor.rate_hz) as usize;
        for i in 0..steps {
            let s = i as f64 / sensor.rate_hz;
            let orientation = match next {
                Some(n) if s > hold => q.slerp(&n, (s - hold) / moving),
                _ => *q,
            };
            let mut sample = Sample::new(t, p.wrench_in_sensor(&orientation) + sensor.draw(&mut rng));
            sample.world_from_sensor = Some(orientation);
            out.push(sample);
            t += sensor.dt();
        }
    }
    out
}

fn sensor() -> Sensor {
    Sensor {
        rate_hz: 500.0,
        ..Sensor::default()
    }
}

#[test]
fn calibration_recovers_the_payload_from_noisy_static_poses() {
    let truth = payload();
    let sensor = sensor();
    let config = StaticPoseConfig::for_noise(&sensor.noise());
    for seed in 0..3 {
        let samples = static_log(&truth, &orientations(), &sensor, seed);
        let poses = find_static_poses(&samples, &config).unwrap();
        assert_eq!(poses.len(), 10, "seed {seed}");
        // Each pose averages its hold minus the settling time (minus at most
        // the first sample of the motion, within the rotation tolerance).
        for p in &poses {
            assert!(p.samples >= ((1.0 - config.settle_secs) * sensor.rate_hz) as usize - 2);
        }
        let fit = calibrate(&poses, STANDARD_GRAVITY_WORLD).unwrap();
        let got = fit.payload;
        assert!(
            (got.mass_kg / truth.mass_kg - 1.0).abs() < 0.005,
            "mass {}",
            got.mass_kg
        );
        assert!((got.com_m - truth.com_m).norm() < 0.0005, "com {:?}", got.com_m);
        // Biases within 4 of the reported standard deviations, which are of
        // the order of the noise of a pose mean (σ/√samples).
        for i in 0..3 {
            let ef = (got.force_bias_n[i] - truth.force_bias_n[i]).abs();
            let et = (got.torque_bias_n_m[i] - truth.torque_bias_n_m[i]).abs();
            assert!(
                ef < 4.0 * fit.std_force_bias_n[i],
                "force bias {i}: {ef} vs {}",
                fit.std_force_bias_n[i]
            );
            assert!(
                et < 4.0 * fit.std_torque_bias_n_m[i],
                "torque bias {i}: {et} vs {}",
                fit.std_torque_bias_n_m[i]
            );
            assert!(fit.std_force_bias_n[i] < sensor.force_std_n);
            assert!(fit.std_torque_bias_n_m[i] < sensor.torque_std_n_m);
        }
        assert!((got.mass_kg - truth.mass_kg).abs() < 4.0 * fit.std_mass_kg);
        // Residuals: the noise of a pose mean.
        assert!(fit.residual_rms_force_n < 3.0 * sensor.force_std_n / (400f64).sqrt());
        assert!(fit.condition_number.is_finite() && fit.condition_number < 100.0);
        assert_eq!(fit.poses, 10);
    }
}

#[test]
fn the_streaming_finder_gives_the_batch_poses() {
    let samples = static_log(&payload(), &orientations(), &sensor(), 7);
    let config = StaticPoseConfig::for_noise(&sensor().noise());
    let batch = find_static_poses(&samples, &config).unwrap();
    let mut finder = StaticPoseFinder::new(config).unwrap();
    let mut streamed: Vec<StaticPose> = samples.iter().filter_map(|s| finder.push(s)).collect();
    streamed.extend(finder.finish());
    assert_eq!(batch, streamed);
}

#[test]
fn degenerate_pose_sets_are_refused_with_a_reason() {
    let truth = payload();
    let sensor = sensor();
    let config = StaticPoseConfig::for_noise(&sensor.noise());
    let refuse = |orientations: Vec<UnitQuaternion<f64>>| {
        let samples = static_log(&truth, &orientations, &sensor, 3);
        let poses = find_static_poses(&samples, &config).unwrap();
        match calibrate(&poses, STANDARD_GRAVITY_WORLD) {
            Err(CoreError::Degenerate { reason }) => reason,
            other => panic!("expected a refusal, got {other:?}"),
        }
    };
    // Two orientations.
    let r = refuse(vec![
        UnitQuaternion::identity(),
        UnitQuaternion::from_euler_angles(0.8, 0.0, 0.0),
    ]);
    assert!(r.contains("at least 3"), "{r}");
    // Rotations about the vertical only: gravity is fixed in the sensor frame.
    let r = refuse(
        (0..6)
            .map(|k| UnitQuaternion::from_euler_angles(0.0, 0.0, k as f64))
            .collect(),
    );
    assert!(r.contains("same orientation"), "{r}");
    // Two tilts, alternated: the gravity differences are collinear.
    let r = refuse(
        (0..6)
            .map(|k| UnitQuaternion::from_euler_angles(if k % 2 == 0 { 0.0 } else { 0.9 }, 0.0, 0.0))
            .collect(),
    );
    assert!(r.contains("one line"), "{r}");
    // Tilts within a fraction of a degree of each other (the pose finder
    // would merge them: the poses are built directly).
    let close: Vec<StaticPose> = (0..6)
        .map(|k| {
            let q = UnitQuaternion::from_euler_angles(0.002 * k as f64, 0.001 * (k % 2) as f64, 0.0);
            StaticPose {
                wrench: truth.wrench_in_sensor(&q),
                world_from_sensor: q,
                samples: 500,
                start_secs: k as f64,
                end_secs: k as f64 + 1.0,
            }
        })
        .collect();
    match calibrate(&close, STANDARD_GRAVITY_WORLD) {
        Err(CoreError::Degenerate { reason }) => assert!(reason.contains("same orientation"), "{reason}"),
        other => panic!("expected a refusal, got {other:?}"),
    }
    // Tilting about a single horizontal axis is enough (gravity sweeps a plane).
    let samples = static_log(
        &truth,
        &(0..6)
            .map(|k| UnitQuaternion::from_euler_angles(-1.0 + 0.4 * k as f64, 0.0, 0.0))
            .collect::<Vec<_>>(),
        &sensor,
        4,
    );
    let fit = calibrate(&find_static_poses(&samples, &config).unwrap(), STANDARD_GRAVITY_WORLD).unwrap();
    assert!((fit.payload.com_m - truth.com_m).norm() < 0.0005);
}

#[test]
fn compensation_is_the_reading_minus_the_gravity_wrench() {
    let p = payload();
    // At identity (z up), the tool pulls down: f = b + m g, τ = b_τ + c × f_g.
    let w = p.wrench_in_sensor(&UnitQuaternion::identity());
    let weight = Vector3::new(0.0, 0.0, -9.80665 * 0.85);
    assert!((w.force - (p.force_bias_n + weight)).norm() < 1e-12);
    assert!((w.torque - (p.torque_bias_n_m + p.com_m.coords.cross(&weight))).norm() < 1e-12);
    // Upside down: the weight reverses in the sensor frame.
    let flipped = p.wrench_in_sensor(&UnitQuaternion::from_euler_angles(std::f64::consts::PI, 0.0, 0.0));
    assert!((flipped.force - (p.force_bias_n - weight)).norm() < 1e-12);
    // Any orientation: compensate removes exactly wrench_in_sensor.
    let contact = Wrench::from_point_force(&nalgebra::Point3::new(0.01, 0.0, 0.12), &Vector3::new(2.0, -1.0, -6.0));
    for q in orientations() {
        let mut s = Sample::new(0.0, contact + p.wrench_in_sensor(&q));
        s.world_from_sensor = Some(q);
        let c = p.compensate(&s).unwrap();
        assert!((c.to_vector() - contact.to_vector()).norm() < 1e-12);
    }
}

fn wrist(t: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(0.4 * (0.7 * t).sin(), 0.3 * (0.5 * t).cos() - 0.3, 0.2 * t)
}

#[test]
fn a_press_on_a_moving_wrist_is_found_once_gravity_is_removed() {
    let truth_point = Point3::new(0.005, -0.01, 0.14);
    let mut log = LogBuilder::new(Sensor::default(), 3.0).contact(Contact::press(truth_point, 1.2, 0.6));
    log.payload = Some((payload(), wrist));
    let samples = log.build(5);
    // Without the payload the swinging tool weight looks like contact.
    let bare = locate_all(&samples, &LocateConfig::default()).unwrap();
    assert!(
        bare.len() != 1 || (bare[0].t_end - bare[0].t_start) > 1.0,
        "the motion should disturb the detector without compensation"
    );
    for method in [Method::Lsq, Method::Robust] {
        let config = LocateConfig {
            method,
            payload: Some(payload()),
            ..LocateConfig::default()
        };
        let found = locate_all(&samples, &config).unwrap();
        assert_eq!(found.len(), 1, "{method}: {found:?}");
        let e = &found[0].estimate;
        let nees = e.nees(&truth_point).expect("observable");
        assert!(nees < CHI2_3_Q9999, "{method}: NEES {nees}");
        assert!((found[0].t_start - 1.2).abs() < 0.02);
    }
}

#[test]
fn a_calibrated_payload_compensates_a_moving_wrist() {
    let sensor = sensor();
    let samples = static_log(&payload(), &orientations(), &sensor, 9);
    let poses = find_static_poses(&samples, &StaticPoseConfig::for_noise(&sensor.noise())).unwrap();
    let fitted = calibrate(&poses, STANDARD_GRAVITY_WORLD).unwrap().payload;
    let truth_point = Point3::new(-0.01, 0.02, 0.16);
    let mut log = LogBuilder::new(Sensor::default(), 3.0).contact(Contact::press(truth_point, 1.0, 0.8));
    log.payload = Some((payload(), wrist));
    let config = LocateConfig {
        payload: Some(fitted),
        ..LocateConfig::default()
    };
    let found = locate_all(&log.build(10), &config).unwrap();
    assert_eq!(found.len(), 1, "{found:?}");
    assert!(found[0].estimate.nees(&truth_point).unwrap() < CHI2_3_Q9999);
}
