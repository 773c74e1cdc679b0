//! `ftloc calibrate` on a log of free motion: the payload's mass, centre of
//! mass, inertia and the six biases by linear least squares
//! ([`ftloc_core::payload::dynamic`]), from the wrench and the motion the
//! log carries (an IMU, `ax..az` + `wx..wz`, or the sensor's pose,
//! `px..pz` + `qw..qz`).
//!
//! One pass: the first [`NOISE_SAMPLES`] samples are held back to estimate
//! the sensor noise from first differences (a smooth motion changes the
//! wrench by far less than the noise from one sample to the next). With an
//! IMU every sample then goes into block means ([`BlockMeans`]: the wrench
//! and the regressor averaged over non-overlapping blocks of
//! `--motion-window-secs`, the mean angular acceleration exactly the
//! gyro's change over the block, so no differentiator's smoothing biases
//! the inertia), with the accelerometer's and the gyro's noise, from their
//! second differences, correcting the normal equations for the noise in the
//! regressor (errors in variables). With a pose only, every sample goes
//! through the kinematics tracker (centred differentiator: velocities and
//! accelerations half a window late, no phase lag). Memory is flat in the
//! log's length. What the motion does not excite comes back `null` with the
//! reason, never as a number.

use anyhow::Context as _;
use ftloc_core::motion::{MotionSource, pose_vector};
use ftloc_core::noise_estimate::{estimate_noise_from_differences, noise_sd_from_differences};
use ftloc_core::payload::block_means::{BlockMeans, MotionReading, PoseReadings, ReadingNoise};
use ftloc_core::payload::dynamic::DynamicCalibration;
use ftloc_core::{ImuReading, Sample};
use ftloc_io::payload_json::MotionCalibrationJson;
use nalgebra::Vector3;

use crate::input::Input;

/// Samples held back for the noise estimate (2 s at 1 kHz).
pub const NOISE_SAMPLES: usize = 2048;

/// Length (s) of the differentiator that gives a pose's velocities.
const POSE_VELOCITY_WINDOW_SECS: f64 = 0.01;

/// Default block length (s). The block means are exact for
/// any length; their angular acceleration's noise falls as `1/T`, and the
/// motion's information above about `1/T` is averaged out: on
/// `scripts/indep_motion.py`'s free motion (0.5-1.6 s moves) the inertia's
/// sd is 2.3e-5 kg·m² with 0.05 s blocks and 1.7e-5 with 0.1 s.
const DEFAULT_BLOCK_SECS: f64 = 0.1;

/// A gap between readings longer than this fraction of the block drops the
/// block ([`BlockMeans`]).
const MAX_GAP_OF_BLOCK: f64 = 0.25;

/// Identifies the payload from the free motion in `source`; `on_warning`
/// gets the reader's warnings once the log is read.
///
/// # Errors
/// A log that cannot be read, a sample without the motion data, a motion
/// that cannot determine the payload.
pub fn calibrate(
    mut source: Input<'_>,
    gravity_world: Vector3<f64>,
    window_secs: Option<f64>,
    on_warning: &mut dyn FnMut(&[crate::warning::Warning]),
) -> anyhow::Result<super::Calibration> {
    let name = source.name();
    let mut head: Vec<Sample> = Vec::with_capacity(NOISE_SAMPLES);
    for sample in source.by_ref() {
        head.push(sample?);
        if head.len() == NOISE_SAMPLES {
            break;
        }
    }
    let wrenches: Vec<_> = head.iter().map(|s| s.wrench).collect();
    let noise = estimate_noise_from_differences(&wrenches).map_err(|e| {
        anyhow::anyhow!(
            "{name}: cannot estimate the sensor noise from the first {} samples ({e}); a free-motion calibration \
             needs a log of at least a few hundred samples",
            head.len()
        )
    })?;
    let mut fit = DynamicCalibration::new(&noise, gravity_world).context("the noise estimate")?;
    let imu_head: Vec<ImuReading> = head.iter().filter_map(|s| s.imu).collect();
    let used = if imu_head.len() == head.len() {
        let block_secs = window_secs.unwrap_or(DEFAULT_BLOCK_SECS);
        fit_from_imu(&mut source, &name, head, &imu_head, block_secs, &mut fit)?;
        MotionSource::Imu.as_str()
    } else {
        let block_secs = window_secs.unwrap_or(DEFAULT_BLOCK_SECS);
        fit_from_pose(&mut source, &name, head, gravity_world, block_secs, &mut fit)?;
        MotionSource::Pose.as_str()
    };
    on_warning(&source.warnings());
    let result = fit.finish().map_err(|e| {
        anyhow::anyhow!(
            "{name}: cannot identify the payload from {} samples of motion ({used}): {e}",
            fit.samples()
        )
    })?;
    let json = MotionCalibrationJson::new(&result, used);
    let table = report(&name, &json);
    Ok(super::Calibration::FreeMotion { json, table })
}

/// The IMU path: block means of `block_secs` ([`BlockMeans`]: no
/// differentiator, the angular acceleration's mean exact), the
/// accelerometer's and the gyro's noise from the head's second differences
/// for the errors-in-variables corrections.
fn fit_from_imu(
    source: &mut Input,
    name: &str,
    head: Vec<Sample>,
    imu_head: &[ImuReading],
    block_secs: f64,
    fit: &mut DynamicCalibration,
) -> anyhow::Result<()> {
    let accel: Vec<Vector3<f64>> = imu_head.iter().map(|r| r.specific_force_in_sensor).collect();
    let gyro: Vec<Vector3<f64>> = imu_head.iter().map(|r| r.angular_velocity_in_sensor).collect();
    let noise = ReadingNoise {
        gravito_inertial_sd: noise_sd_from_differences(&accel, 2).unwrap_or_else(Vector3::zeros),
        angular_velocity_sd: noise_sd_from_differences(&gyro, 2).unwrap_or_else(Vector3::zeros),
        velocity_sd: Vector3::zeros(),
    };
    let mut blocks = BlockMeans::new(block_secs, MAX_GAP_OF_BLOCK * block_secs, noise);
    let mut feed = |sample: &Sample, fit: &mut DynamicCalibration| -> anyhow::Result<()> {
        let imu = sample.imu.with_context(|| {
            format!(
                "{name}: the sample at t = {} s has no IMU reading; every sample of a free-motion calibration needs \
                 the ax..az, wx..wz columns the first one has",
                sample.time_secs
            )
        })?;
        if let Some(block) = blocks.push(sample.time_secs, &sample.wrench, &MotionReading::from_imu(&imu)) {
            block.push_into(fit);
        }
        Ok(())
    };
    for sample in &head {
        feed(sample, fit)?;
    }
    drop(head);
    for sample in source.by_ref() {
        feed(&sample?, fit)?;
    }
    Ok(())
}

/// The pose path: block means of `block_secs` from the pose's first
/// derivatives only ([`PoseReadings`] over [`POSE_VELOCITY_WINDOW_SECS`];
/// the acceleration's mean by integration by parts, module docs of
/// [`ftloc_core::payload::block_means`]), with the pose's noise from the
/// head's third differences for the errors-in-variables corrections.
fn fit_from_pose(
    source: &mut Input,
    name: &str,
    head: Vec<Sample>,
    gravity_world: Vector3<f64>,
    block_secs: f64,
    fit: &mut DynamicCalibration,
) -> anyhow::Result<()> {
    let missing = |s: &Sample| {
        anyhow::anyhow!(
            "{name}: the sample at t = {} s has no pose; every sample of a free-motion calibration needs the \
             px,py,pz and qw,qx,qy,qz columns (or the IMU columns) the first one has",
            s.time_secs
        )
    };
    let mut positions = Vec::with_capacity(head.len());
    let mut quaternions = Vec::with_capacity(head.len());
    let mut last: Option<nalgebra::Vector4<f64>> = None;
    for s in &head {
        let (Some(p), Some(q)) = (s.sensor_position_in_world, s.world_from_sensor) else {
            return Err(missing(s));
        };
        let x = pose_vector(&mut last, &p, &q);
        positions.push(p.coords);
        quaternions.push(Vector3::new(x[3], x[4], x[5]));
    }
    let mut dts: Vec<f64> = head.windows(2).map(|w| w[1].time_secs - w[0].time_secs).collect();
    dts.sort_by(f64::total_cmp);
    let dt = dts.get(dts.len() / 2).copied().filter(|d| *d > 0.0).unwrap_or(1e-3);
    let half = ((POSE_VELOCITY_WINDOW_SECS / dt / 2.0).round() as usize).max(1);
    // A centred first-derivative filter over 2M + 1 readings has the noise
    // gain 1 / (Δt √(Σ k²)), Σ k² = M (M + 1)(2M + 1) / 3.
    let m = half as f64;
    let gain = 1.0 / (dt * (m * (m + 1.0) * (2.0 * m + 1.0) / 3.0).sqrt());
    let position_sd = noise_sd_from_differences(&positions, 3).unwrap_or_else(Vector3::zeros);
    // Quaternion components' noise σ_q: the rotation's is about 2 σ_q.
    let quaternion_sd = noise_sd_from_differences(&quaternions, 3).unwrap_or_else(Vector3::zeros);
    let rotation_sd = 2.0 * quaternion_sd.max();
    let noise = ReadingNoise {
        gravito_inertial_sd: Vector3::repeat(gravity_world.norm() * rotation_sd),
        angular_velocity_sd: Vector3::repeat(rotation_sd * gain),
        velocity_sd: Vector3::repeat(position_sd.max() * gain),
    };
    let mut readings = PoseReadings::new(half, gravity_world);
    let mut blocks = BlockMeans::new(block_secs, MAX_GAP_OF_BLOCK * block_secs, noise);
    let mut take = |out: Option<(Sample, MotionReading)>, fit: &mut DynamicCalibration| {
        if let Some((s, r)) = out
            && let Some(block) = blocks.push(s.time_secs, &s.wrench, &r)
        {
            block.push_into(fit);
        }
    };
    for sample in &head {
        take(readings.push(sample), fit);
    }
    drop(head);
    for sample in source.by_ref() {
        let sample = sample?;
        if sample.sensor_position_in_world.is_none() || sample.world_from_sensor.is_none() {
            return Err(missing(&sample));
        }
        take(readings.push(&sample), fit);
    }
    loop {
        let out = readings.flush();
        if out.is_none() {
            break;
        }
        take(out, fit);
    }
    Ok(())
}

/// The report of `--format table`.
fn report(name: &str, json: &MotionCalibrationJson) -> String {
    let p = &json.payload;
    let f = &json.fit;
    let three = |v: Option<[f64; 3]>, scale: f64, digits: usize| {
        v.map_or("-".to_owned(), |v| {
            format!(
                "{:.digits$} {:.digits$} {:.digits$}",
                v[0] * scale,
                v[1] * scale,
                v[2] * scale
            )
        })
    };
    let mut s = format!(
        "{name}: payload identified from {} samples of free motion ({})\n",
        f.samples, f.motion
    );
    s += &format!(
        "  mass            {} kg ± {}\n",
        p.mass_kg.map_or("-".to_owned(), |m| format!("{m:.4}")),
        f.std_mass_kg.map_or("-".to_owned(), |m| format!("{m:.4}"))
    );
    s += &format!(
        "  centre of mass  {} mm (sensor) ± {}\n",
        three(p.com_m, 1e3, 2),
        three(f.std_com_m, 1e3, 2)
    );
    match (&p.inertia_kgm2, &f.std_inertia_kgm2) {
        (Some(i), sd) => {
            s += "  inertia (COM)   kg*m^2, rows";
            for (r, row) in i.iter().enumerate() {
                s += &format!(" [{:.5} {:.5} {:.5}]", row[0], row[1], row[2]);
                if let Some(sd) = sd {
                    s += &format!(" ±[{:.5} {:.5} {:.5}]", sd[r][0], sd[r][1], sd[r][2]);
                }
            }
            s.push('\n');
        }
        (None, _) => s += "  inertia (COM)   -\n",
    }
    s += &format!(
        "  force bias      {} N ± {}\n",
        three(p.force_bias_n, 1.0, 4),
        three(f.std_force_bias_n, 1.0, 4)
    );
    s += &format!(
        "  torque bias     {} N*m ± {}\n",
        three(p.torque_bias_n_m, 1.0, 5),
        three(f.std_torque_bias_n_m, 1.0, 5)
    );
    s += &format!(
        "  fit             condition number {:.1}, rms residual {:.4} N / {:.5} N*m\n",
        f.condition_number, f.residual_rms_force_n, f.residual_rms_torque_n_m
    );
    let e = &f.excitation;
    s += &format!(
        "  excitation      peak angular velocity {:.2} rad/s, rms angular acceleration {:.2} rad/s^2, \
         rms change of the gravito-inertial acceleration {:.2} m/s^2, gravity direction spread {:.1} deg\n",
        e.peak_angular_velocity_radps,
        e.rms_angular_acceleration_radps2,
        e.rms_gravito_inertial_change_mps2,
        e.gravity_direction_span_deg
    );
    for n in &f.not_identified {
        s += &format!("  not identified  {}: {}\n", n.field, n.reason);
    }
    s
}
