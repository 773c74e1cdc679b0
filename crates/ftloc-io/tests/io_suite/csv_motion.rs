//! The CSV reader's motion columns (IMU, pose): a log with a known motion
//! is read back exactly, in every accepted spelling and unit; every fault
//! names its place.

use crate::motion_support;

use ftloc_core::Sample;
use ftloc_io::csv_log::{AccelUnit, CsvLogReader, CsvOptions, GyroUnit, STANDARD_GRAVITY_M_PER_S2};
use ftloc_io::error::LogError;
use motion_support::{KnownMotion, imu_values, pose_values};

fn read(text: &str, options: &CsvOptions) -> Result<(Vec<Sample>, Vec<String>), LogError> {
    let mut reader = CsvLogReader::from_reader("log.csv", text.as_bytes(), options)?;
    let samples = reader.by_ref().collect::<Result<Vec<_>, _>>()?;
    Ok((samples, reader.warnings().iter().map(ToString::to_string).collect()))
}

fn read_err(text: &str) -> LogError {
    read(text, &CsvOptions::default()).unwrap_err()
}

const N: usize = 400;
const RATE_HZ: f64 = 500.0;

/// A log of the known motion: `header` names the columns in the order
/// t, wrench, orientation w x y z, position, accel, gyro; `scale` divides
/// the accelerometer and gyro values (to write them in g or deg/s).
fn motion_log(header: &str, accel_per_unit: f64, gyro_per_unit: f64) -> String {
    let motion = KnownMotion::default();
    let mut text = format!("{header}\n");
    for k in 0..N {
        let t = k as f64 / RATE_HZ;
        let pose = pose_values(&motion.pose(t));
        let imu = imu_values(&motion.imu(t));
        let mut row: Vec<String> = vec![format!("{t}"), "0.5".into(), "-0.25".into(), "-4".into()];
        row.extend(["0.01", "0.02", "-0.005"].map(str::to_owned));
        row.extend(pose[3..].iter().map(|v| format!("{v}")));
        row.extend(pose[..3].iter().map(|v| format!("{v}")));
        row.extend(imu[..3].iter().map(|v| format!("{}", v / accel_per_unit)));
        row.extend(imu[3..].iter().map(|v| format!("{}", v / gyro_per_unit)));
        text.push_str(&row.join(","));
        text.push('\n');
    }
    text
}

/// Every sample's motion equals the truth's (`exact`: bit for bit, else
/// to a relative 1e-15 for the unit conversions).
fn assert_motion(samples: &[Sample], exact: bool) {
    let motion = KnownMotion::default();
    assert_eq!(samples.len(), N);
    for (k, s) in samples.iter().enumerate() {
        let t = k as f64 / RATE_HZ;
        let truth = motion.pose(t);
        let q = s.world_from_sensor.expect("orientation");
        // The quaternion is normalised on reading: equal to rounding.
        assert!(q.angle_to(&truth.rotation) < 1e-14, "sample {k}");
        assert_eq!(
            s.sensor_position_in_world,
            Some(truth.translation.vector.into()),
            "sample {k}"
        );
        let imu = s.imu.expect("an IMU reading");
        let expected = motion.imu(t);
        if exact {
            assert_eq!(imu, expected, "sample {k}");
        } else {
            let close =
                |a: nalgebra::Vector3<f64>, b: nalgebra::Vector3<f64>| (a - b).norm() <= 1e-15 * (1.0 + b.norm());
            assert!(
                close(imu.specific_force_in_sensor, expected.specific_force_in_sensor),
                "sample {k}"
            );
            assert!(
                close(imu.angular_velocity_in_sensor, expected.angular_velocity_in_sensor),
                "sample {k}"
            );
        }
        assert!(s.has_motion());
    }
}

#[test]
fn a_known_motion_is_read_back_exactly_in_every_spelling() {
    let headers = [
        "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,px,py,pz,ax,ay,az,wx,wy,wz",
        // rostopic echo -p of the merged topics
        "t,field.wrench.force.x,field.wrench.force.y,field.wrench.force.z,field.wrench.torque.x,\
         field.wrench.torque.y,field.wrench.torque.z,field.pose.orientation.w,field.pose.orientation.x,\
         field.pose.orientation.y,field.pose.orientation.z,field.pose.position.x,field.pose.position.y,\
         field.pose.position.z,field.linear_acceleration.x,field.linear_acceleration.y,\
         field.linear_acceleration.z,field.angular_velocity.x,field.angular_velocity.y,field.angular_velocity.z",
        // ros2 topic echo style
        "t,wrench.force.x,wrench.force.y,wrench.force.z,wrench.torque.x,wrench.torque.y,wrench.torque.z,\
         pose.orientation.w,pose.orientation.x,pose.orientation.y,pose.orientation.z,pose.position.x,\
         pose.position.y,pose.position.z,linear_acceleration.x,linear_acceleration.y,linear_acceleration.z,\
         angular_velocity.x,angular_velocity.y,angular_velocity.z",
        // common spellings
        "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,pos_x,pos_y,pos_z,acc_x,acc_y,acc_z,gyro_x,gyro_y,gyro_z",
        "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,position.x,position.y,position.z,accel_x,accel_y,accel_z,gyr_x,gyr_y,gyr_z",
    ];
    for header in headers {
        let text = motion_log(header, 1.0, 1.0);
        let (samples, warnings) = read(&text, &CsvOptions::default()).unwrap();
        assert!(warnings.is_empty(), "{header}: {warnings:?}");
        assert_motion(&samples, true);
        let reader = CsvLogReader::from_reader("log.csv", text.as_bytes(), &CsvOptions::default()).unwrap();
        assert_eq!(reader.motion().name(), Some("imu+pose"), "{header}");
    }
}

#[test]
fn accel_in_g_and_gyro_in_degrees_per_second() {
    let header = "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,px,py,pz,ax,ay,az,wx,wy,wz";
    let degree = std::f64::consts::PI / 180.0;
    let text = motion_log(header, STANDARD_GRAVITY_M_PER_S2, degree);
    let options = CsvOptions {
        accel_unit: AccelUnit::StandardGravity,
        gyro_unit: GyroUnit::DegreePerSecond,
        ..CsvOptions::default()
    };
    let (samples, _) = read(&text, &options).unwrap();
    assert_motion(&samples, false);
    // deg/s read as rad/s: 1.5 rad/s is 86 deg/s, within the limit; but a
    // fast gyro in deg/s is beyond any IMU in rad/s, and the message says
    // which flag to check.
    let fast =
        "t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz\n0,0,0,-4,0,0,0,0,0,9.8,0,0,0\n0.001,0,0,-4,0,0,0,0,0,9.8,0,250,0\n";
    let err = read_err(fast);
    assert!(matches!(err, LogError::AbsurdMotion { .. }), "{err}");
    let msg = err.to_string();
    assert!(
        msg.starts_with("log.csv:3, column 12 (wy): angular velocity 2.5e2 rad/s"),
        "{msg}"
    );
    assert!(msg.contains("--gyro-unit"), "{msg}");
    let options = CsvOptions {
        gyro_unit: GyroUnit::DegreePerSecond,
        ..CsvOptions::default()
    };
    let (samples, _) = read(fast, &options).unwrap();
    assert!((samples[1].imu.unwrap().angular_velocity_in_sensor.y - 250.0 * degree).abs() < 1e-15);
    // mg read as m/s2: 9807 at rest
    let mg = "t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz\n0,0,0,-4,0,0,0,0,0,9806.65,0,0,0\n";
    let msg = read_err(mg).to_string();
    assert!(msg.contains("column 10 (az): acceleration 9.80665e3 m/s2"), "{msg}");
    assert!(msg.contains("--accel-unit"), "{msg}");
}

#[test]
fn empty_motion_cells_mean_no_reading_and_the_row_is_kept() {
    let text = "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,px,py,pz,ax,ay,az,wx,wy,wz\n\
                0.000,1,0,-4,0,0,0,1,0,0,0,0.1,0.2,0.3,0,0,9.8,0,0,0.5\n\
                0.001,1,0,-4,0,0,0,,,,,,,,0,0,9.8,0,0,0.5\n\
                0.002,1,0,-4,0,0,0,1,0,0,0,0.1,0.2,0.3,,,,,,\n\
                0.003,1,0,-4,0,0,0,1,0,0,0,,,,,,,,,\n";
    let (s, warnings) = read(text, &CsvOptions::default()).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(s.len(), 4);
    assert!(s[0].imu.is_some() && s[0].sensor_position_in_world.is_some());
    assert!(s[1].world_from_sensor.is_none() && s[1].sensor_position_in_world.is_none());
    assert!(s[1].imu.is_some());
    assert!(s[2].imu.is_none() && s[2].sensor_position_in_world.is_some());
    // an orientation without a position is fine on a row
    assert!(s[3].world_from_sensor.is_some() && s[3].sensor_position_in_world.is_none() && s[3].imu.is_none());
}

#[test]
fn nan_or_partly_empty_motion_cells_are_missing_values_like_the_wrench() {
    let mut text = String::from("t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz\n");
    for k in 0..100 {
        let ax = match k {
            40 => "NaN",
            41 => "",
            _ => "0.1",
        };
        let wz = if k == 42 { "inf" } else { "0.5" };
        text.push_str(&format!("{:.3},1,0,-4,0,0,0,{ax},0,9.8,0,0,{wz}\n", k as f64 * 1e-3));
    }
    let (s, warnings) = read(&text, &CsvOptions::default()).unwrap();
    assert_eq!(s.len(), 97);
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0]
            .contains("skipped 3 of 100 rows with missing, NaN or infinite values (first at line 42, column 8 (ax))"),
        "{warnings:?}"
    );
    // an accelerometer given without the gyro on a row: missing, not "no reading"
    let half = "t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz\n0,1,0,-4,0,0,0,0,0,9.8,,,\n";
    let err = read(half, &CsvOptions::default()).unwrap_err();
    assert!(matches!(err, LogError::TooManyBadRows { .. }), "{err}");
    assert!(err.to_string().contains("first at line 2, column 11 (wx)"), "{err}");
    // text is an error naming line and column
    let text =
        "t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz\n0,1,0,-4,0,0,0,0,0,9.8,0,0,0\n0.001,1,0,-4,0,0,0,0,0,9.8,0,0.2rad,0\n";
    let msg = read_err(text).to_string();
    assert!(
        msg.starts_with("log.csv:3, column 12 (wy): \"0.2rad\" is not a number"),
        "{msg}"
    );
    // a position beyond any workspace
    let far = "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,px,py,pz\n0,1,0,-4,0,0,0,1,0,0,0,0,25000,0\n";
    let msg = read_err(far).to_string();
    assert!(msg.contains("column 13 (py): position 2.5e4 m"), "{msg}");
}

#[test]
fn incomplete_groups_and_a_position_alone_are_refused_with_the_fix() {
    let cases = [
        (
            "t,fx,fy,fz,tx,ty,tz,ax,ay,wx,wy,wz\n0,0,0,0,0,0,0,0,0,0,0,0\n",
            "log.csv:1: accelerometer columns incomplete: found ax,ay, missing az; give all three (ax,ay,az) or none",
        ),
        (
            "t,fx,fy,fz,tx,ty,tz,ax,ay,az,gyro_x,gyro_z\n0,0,0,0,0,0,0,0,0,0,0,0\n",
            "gyro columns incomplete: found gyro_x,gyro_z, missing gyro_y; give all three (wx,wy,wz) or none",
        ),
        (
            "t,fx,fy,fz,tx,ty,tz,field.pose.position.x,field.pose.position.y,qw,qx,qy,qz\n0,0,0,0,0,0,0,0,0,1,0,0,0\n",
            "position columns incomplete: found field.pose.position.x,field.pose.position.y, missing field.pose.position.z",
        ),
        (
            "t,fx,fy,fz,tx,ty,tz,px,py,pz\n0,0,0,0,0,0,0,0,0,0\n",
            "log.csv:1: position columns px,py,pz but no orientation columns (qw,qx,qy,qz): the sensor's pose needs \
             both; add qw,qx,qy,qz",
        ),
    ];
    for (text, expected) in cases {
        let msg = read_err(text).to_string();
        assert!(msg.contains(expected), "{msg}\nexpected: {expected}");
        assert!(!msg.contains('\n'));
    }
}

#[test]
fn old_logs_read_as_before() {
    // Extra columns that are not motion names stay ignored; orientation only
    // is no motion, and its empty cells are still missing values.
    let text = "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,temperature\n0,1,0,-4,0,0,0,1,0,0,0,25\n0.001,1,0,-4,0,0,0,,,,,25\n";
    let err = read(text, &CsvOptions::default()).unwrap_err();
    assert!(matches!(err, LogError::TooManyBadRows { .. }), "{err}");
    let text = "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,temperature\n0,1,0,-4,0,0,0,1,0,0,0,25\n";
    let reader = CsvLogReader::from_reader("log.csv", text.as_bytes(), &CsvOptions::default()).unwrap();
    assert_eq!(reader.motion().name(), None);
    let s: Vec<Sample> = reader.collect::<Result<_, _>>().unwrap();
    assert!(s[0].world_from_sensor.is_some() && !s[0].has_motion());
}

#[test]
fn an_accelerometer_in_the_wrong_unit_is_pointed_out() {
    let log = |az: f64| -> String {
        let mut text = String::from("t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz\n");
        for k in 0..100 {
            text.push_str(&format!(
                "{:.3},1,0,-4,0,0,0,0.01,-0.02,{az},0,0,0.1\n",
                k as f64 * 1e-3
            ));
        }
        text
    };
    // A log in g read as m/s2: 1 at rest.
    let (_, warnings) = read(&log(1.0), &CsvOptions::default()).unwrap();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0]
            .starts_with("log.csv:2: the accelerometer reads 1.000 m/s2 (median magnitude of the first 64 readings)")
            && warnings[0].ends_with("the log may be in g")
            && !warnings[0].contains("--"),
        "{warnings:?}"
    );
    let g = CsvOptions {
        accel_unit: AccelUnit::StandardGravity,
        ..CsvOptions::default()
    };
    assert!(read(&log(1.0), &g).unwrap().1.is_empty());
    // A log in m/s2 read as g.
    let (_, warnings) = read(&log(9.80665), &g).unwrap();
    assert!(
        warnings[0].contains("gives 9.807 g") && warnings[0].ends_with("the log may be in m/s2"),
        "{warnings:?}"
    );
    assert!(read(&log(9.80665), &CsvOptions::default()).unwrap().1.is_empty());
    // A short log is judged at its end.
    let short: String = log(1.0).lines().take(11).map(|l| format!("{l}\n")).collect();
    assert_eq!(read(&short, &CsvOptions::default()).unwrap().1.len(), 1);
}
