//! `ftloc calibrate` on a log of free motion: the payload's mass, centre of
//! mass, inertia and the six biases by linear least squares
//! ([`ftloc_core::payload::dynamic`]), from the wrench and the motion the
//! log carries (an IMU, `ax..az` + `wx..wz`, or the sensor's pose,
//! `px..pz` + `qw..qz`).
//!
//! One pass: the first [`NOISE_SAMPLES`] samples are held back to estimate
//! the sensor noise from first differences (a smooth motion changes the
//! wrench by far less than the noise from one sample to the next), then
//! every sample goes through the kinematics tracker (centred
//! differentiator: velocities and accelerations half a window late, no
//! phase lag) into the normal equations. With an IMU the accelerometer's
//! noise, estimated the same way, corrects the normal equations for the
//! noise in the regressor (errors in variables). Memory is flat in the
//! log's length. What the motion does not excite comes back `null` with the
//! reason, never as a number.

use anyhow::Context as _;
use ftloc_core::motion::{KinematicsTracker, MotionConfig};
use ftloc_core::noise_estimate::estimate_noise_from_differences;
use ftloc_core::payload::dynamic::DynamicCalibration;
use ftloc_core::{Sample, Wrench};
use ftloc_io::payload_json::MotionCalibrationJson;
use nalgebra::Vector3;

use super::locate::input::Input;

/// Samples held back for the noise estimate (2 s at 1 kHz).
pub const NOISE_SAMPLES: usize = 2048;

/// Identifies the payload from the free motion in `source`; `on_warning`
/// gets the reader's warnings once the log is read.
///
/// # Errors
/// A log that cannot be read, a sample without the motion data, a motion
/// that cannot determine the payload.
pub fn calibrate(
    mut source: Input<'_>,
    gravity_world: Vector3<f64>,
    window_secs: f64,
    on_warning: &mut dyn FnMut(&[String]),
) -> anyhow::Result<super::calibrate::Calibration> {
    let name = source.name();
    let motion = source.motion();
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
    // The accelerometer's own noise, from its first differences as for the
    // wrench, for the errors-in-variables correction of the mass and centre
    // of mass (DynamicCalibration::set_gravito_inertial_noise).
    let imu: Vec<Wrench> = head
        .iter()
        .filter_map(|s| s.imu)
        .map(|r| Wrench::new(r.specific_force_in_sensor, r.angular_velocity_in_sensor))
        .collect();
    if imu.len() == head.len()
        && let Ok(imu_noise) = estimate_noise_from_differences(&imu)
    {
        fit.set_gravito_inertial_noise(imu_noise.force_std_n());
    }
    let mut tracker = KinematicsTracker::new(MotionConfig {
        window_secs,
        causal: false,
        gravity_world,
    })
    .context("invalid motion settings")?;
    let mut feed = |sample: &Sample, fit: &mut DynamicCalibration| -> anyhow::Result<()> {
        tracker.push(sample).with_context(|| {
            format!(
                "{name}: the sample at t = {} s has no motion data ({}); every sample of a free-motion calibration \
                 needs the IMU or pose columns the first one has",
                sample.time_secs,
                motion.name().unwrap_or("none")
            )
        })?;
        while let Some((s, k)) = tracker.pop() {
            fit.push(&s.wrench, &k);
        }
        Ok(())
    };
    for sample in &head {
        feed(sample, &mut fit)?;
    }
    drop(head);
    for sample in source.by_ref() {
        feed(&sample?, &mut fit)?;
    }
    while let Some((s, k)) = tracker.flush_next() {
        fit.push(&s.wrench, &k);
    }
    on_warning(&source.warnings());
    let used = tracker.source().map_or("none", |s| s.as_str());
    let result = fit.finish().map_err(|e| {
        anyhow::anyhow!(
            "{name}: cannot identify the payload from {} samples of motion ({used}): {e}",
            fit.samples()
        )
    })?;
    let json = MotionCalibrationJson::new(&result, used);
    let table = report(&name, &json);
    Ok(super::calibrate::Calibration::FreeMotion { json, table })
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
        three(p.torque_bias_nm, 1.0, 5),
        three(f.std_torque_bias_nm, 1.0, 5)
    );
    s += &format!(
        "  fit             condition number {:.1}, rms residual {:.4} N / {:.5} N*m\n",
        f.condition_number, f.residual_rms_force_n, f.residual_rms_torque_nm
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
