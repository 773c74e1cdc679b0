//! Property test: no input, however malformed, makes the CSV reader panic,
//! and every error it gives is one line naming the input.

use ftloc_io::csv_log::{CsvLogReader, CsvOptions};
use proptest::prelude::*;

fn read_all(bytes: &[u8], options: &CsvOptions) {
    match CsvLogReader::from_reader("fuzz.csv", bytes, options) {
        Err(e) => check_message(&e.to_string()),
        Ok(reader) => {
            for item in reader {
                match item {
                    Ok(sample) => {
                        assert!(sample.time_secs.is_finite());
                        assert!(
                            sample
                                .wrench
                                .force
                                .iter()
                                .chain(sample.wrench.torque.iter())
                                .all(|v| v.is_finite())
                        );
                        if let Some(imu) = sample.imu {
                            assert!(imu.specific_force_in_sensor.iter().all(|v| v.is_finite()));
                            assert!(imu.angular_velocity_in_sensor.iter().all(|v| v.is_finite()));
                        }
                        if let Some(p) = sample.sensor_position_in_world {
                            assert!(p.iter().all(|v| v.is_finite()));
                            assert!(
                                sample.world_from_sensor.is_some(),
                                "a position comes with its orientation"
                            );
                        }
                    }
                    Err(e) => check_message(&e.to_string()),
                }
            }
        }
    }
}

fn check_message(msg: &str) {
    assert!(msg.starts_with("fuzz.csv"), "{msg}");
    assert!(!msg.contains('\n'), "{msg}");
}

/// Bytes that look like a wrench log often enough to get past the header.
fn log_like() -> impl Strategy<Value = Vec<u8>> {
    let header = prop::sample::select(vec![
        "t,fx,fy,fz,tx,ty,tz\n",
        "time,force_x,force_y,force_z,mx,my,mz,qw,qx,qy,qz\n",
        "%time,field.wrench.force.x,field.wrench.force.y,field.wrench.force.z,field.wrench.torque.x,field.wrench.torque.y,field.wrench.torque.z\n",
        "fx,fy,fz,tx,ty,tz\n",
        "t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz\n",
        "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,px,py,pz,ax,ay,az,wx,wy,wz\n",
        "t,fx,fy,fz,tx,ty,tz,px,py,pz,qw,qx,qy,qz\n",
        "t,fx,fy,fz,tx,ty,tz,ax,ay,wx,wy,wz\n",
    ]);
    let token = prop::sample::select(vec![
        "0", "1", "-2.5", "1e9", "1e300", "NaN", "inf", "", " ", ",", "\n", "\r\n", "#", "\"", "abc", "0.001",
        "1,0,0,0",
    ]);
    (
        header,
        prop::collection::vec(token, 0..200),
        prop::collection::vec(any::<u8>(), 0..8),
    )
        .prop_map(|(h, tokens, noise)| {
            let mut out = h.as_bytes().to_vec();
            for t in tokens {
                out.extend_from_slice(t.as_bytes());
                if t.len() < 4 {
                    out.push(b',');
                }
            }
            out.extend(noise);
            out
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..2048)) {
        read_all(&bytes, &CsvOptions::default());
        read_all(&bytes, &CsvOptions { rate_hz: Some(100.0), ..CsvOptions::default() });
    }

    #[test]
    fn log_like_bytes_never_panic(bytes in log_like()) {
        read_all(&bytes, &CsvOptions::default());
        read_all(&bytes, &CsvOptions { rate_hz: Some(1000.0), ..CsvOptions::default() });
        read_all(&bytes, &CsvOptions {
            accel_unit: ftloc_io::csv_log::AccelUnit::StandardGravity,
            gyro_unit: ftloc_io::csv_log::GyroUnit::DegreePerSecond,
            ..CsvOptions::default()
        });
    }
}
