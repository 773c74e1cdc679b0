//! Shared helpers of the `ftloc live` tests: a seeded contact stream with
//! truth, an in-process loopback emulator, running the binary.
#![allow(dead_code)]

use std::path::Path;
use std::process::Output;
use std::sync::Arc;

use ftloc_core::Wrench;
use ftloc_io::netft::{AfterEnd, Calibration, DeviceConfig, Emulator, EmulatorConfig, Faults};
use ftloc_seeded::SplitMix64;
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

pub const RATE_HZ: f64 = 1000.0;
pub const FORCE_STD_N: f64 = 0.02;
pub const TORQUE_STD_NM: f64 = 0.001;
/// √χ²₃(0.999): the 99.9 % error ellipsoid radius in Mahalanobis units.
pub const NEES_RADIUS_999: f64 = 4.034;

/// A contact of the synthetic stream.
#[derive(Clone, Copy, Debug)]
pub struct Truth {
    pub start_secs: f64,
    pub end_secs: f64,
    pub point: Vector3<f64>,
}

pub fn truths() -> Vec<Truth> {
    [
        (0.8, Vector3::new(0.01, -0.02, 0.15)),
        (1.6, Vector3::new(-0.03, 0.0, 0.12)),
        (2.4, Vector3::new(0.0, 0.025, 0.2)),
    ]
    .iter()
    .map(|(s, p)| Truth {
        start_secs: *s,
        end_secs: s + 0.4,
        point: *p,
    })
    .collect()
}

/// Samples at 1 kHz for `duration_secs` with the contacts of [`truths`]:
/// 10 N presses whose direction sweeps a 20° cone, a bias, Gaussian noise.
pub fn wrenches(duration_secs: f64, seed: u64) -> Vec<Wrench> {
    wrenches_at(duration_secs, RATE_HZ, seed)
}

/// As [`wrenches`], sampled at `rate_hz`.
pub fn wrenches_at(duration_secs: f64, rate_hz: f64, seed: u64) -> Vec<Wrench> {
    let mut rng = SplitMix64::new(seed);
    let truths = truths();
    let bias = Wrench::new(Vector3::new(0.7, -1.2, 2.5), Vector3::new(0.03, -0.02, 0.01));
    (0..(duration_secs * rate_hz) as usize)
        .map(|i| {
            let t = i as f64 / rate_hz;
            let mut w = bias;
            for c in &truths {
                let u = (t - c.start_secs) / (c.end_secs - c.start_secs);
                if (0.0..=1.0).contains(&u) {
                    let r = 0.15;
                    let env = if u < r {
                        (std::f64::consts::FRAC_PI_2 * u / r).sin().powi(2)
                    } else if u > 1.0 - r {
                        (std::f64::consts::FRAC_PI_2 * (1.0 - u) / r).sin().powi(2)
                    } else {
                        1.0
                    };
                    let ph = std::f64::consts::TAU * u;
                    let (sc, cc) = 20f64.to_radians().sin_cos();
                    let f = Vector3::new(sc * ph.cos(), sc * ph.sin(), -cc) * (10.0 * env);
                    w = w + Wrench::from_point_force(&nalgebra::Point3::from(c.point), &f);
                }
            }
            Wrench::new(
                w.force + rng.gaussian3_open(FORCE_STD_N),
                w.torque + rng.gaussian3_open(TORQUE_STD_NM),
            )
        })
        .collect()
}

pub fn write_csv(path: &Path, ws: &[Wrench]) {
    let mut s = String::from("t,fx,fy,fz,tx,ty,tz\n");
    for (i, w) in ws.iter().enumerate() {
        s.push_str(&format!(
            "{:.4},{:.7},{:.7},{:.7},{:.8},{:.8},{:.8}\n",
            i as f64 / RATE_HZ,
            w.force.x,
            w.force.y,
            w.force.z,
            w.torque.x,
            w.torque.y,
            w.torque.z
        ));
    }
    std::fs::write(path, s).unwrap();
}

pub fn device(force_unit: &str, torque_unit: &str) -> DeviceConfig {
    use ftloc_io::netft::calibration::{newton_metres_per_torque_unit, newtons_per_force_unit};
    DeviceConfig {
        calibration: Calibration::with_units(
            1_000_000.0,
            1_000_000.0,
            newtons_per_force_unit(force_unit).unwrap(),
            newton_metres_per_torque_unit(torque_unit).unwrap(),
        )
        .unwrap(),
        force_unit: force_unit.into(),
        torque_unit: torque_unit.into(),
        rdt_rate_hz: Some(RATE_HZ),
        rdt_buffer_size: Some(1),
        serial: None,
    }
}

/// An emulator on 127.0.0.1 (free ports) streaming `ws` at 1 kHz, holding
/// the last sample afterwards.
pub fn emulator(ws: Vec<Wrench>, faults: Faults, device: DeviceConfig, duration_secs: Option<f64>) -> Emulator {
    let ws: Arc<[Wrench]> = ws.into();
    let mut config = EmulatorConfig::new(0, ws, device);
    config.http_addr = Some("127.0.0.1:0".parse().unwrap());
    config.rate_hz = RATE_HZ;
    config.faults = faults;
    config.seed = 5;
    config.after_end = AfterEnd::Hold;
    config.duration = duration_secs.map(std::time::Duration::from_secs_f64);
    Emulator::start(config).unwrap()
}

pub fn ftloc(args: &[&str]) -> Output {
    assert_cmd::Command::cargo_bin("ftloc")
        .unwrap()
        .args(args)
        .timeout(std::time::Duration::from_secs(120))
        .output()
        .unwrap()
}

/// The JSON lines of stdout: contacts, then the summary.
pub fn parse(out: &Output) -> (Vec<Value>, Value) {
    let text = String::from_utf8_lossy(&out.stdout);
    let mut contacts = Vec::new();
    let mut summary = Value::Null;
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let v: Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("not JSON: {line}: {e}"));
        if let Some(s) = v.get("summary") {
            summary = s.clone();
        } else {
            contacts.push(v);
        }
    }
    (contacts, summary)
}

/// Each truth found once, at its time, within the stated 99.9 % ellipsoid.
/// `time_offset` is added to the truth times (stream start vs log start).
pub fn check_contacts(contacts: &[Value], truths: &[Truth]) {
    assert_eq!(contacts.len(), truths.len(), "{contacts:#?}");
    for (c, t) in contacts.iter().zip(truths) {
        let t_start = c["t_start"].as_f64().unwrap();
        let t_end = c["t_end"].as_f64().unwrap();
        // Onsets fall inside the sin² ramp (15 % of 0.4 s), give or take a sample.
        assert!(
            t_start > t.start_secs - 0.01 && t_start < t.start_secs + 0.06,
            "{t_start} vs {t:?}"
        );
        assert!(
            t_end > t.end_secs - 0.06 && t_end < t.end_secs + 0.01,
            "{t_end} vs {t:?}"
        );
        assert_eq!(c["observable"], true);
        let p: Vec<f64> = c["point"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        let cov = &c["covariance"];
        let m = Matrix3::from_fn(|i, j| cov[i][j].as_f64().unwrap());
        let e = Vector3::new(p[0], p[1], p[2]) - t.point;
        let nees = e.dot(&(m.try_inverse().unwrap() * e));
        assert!(nees.sqrt() < NEES_RADIUS_999, "NEES {nees}: {c} vs {t:?}");
    }
}
