//! ftloc's MCAP output, read back by the independent `rosbags` library (and
//! by ftloc's own reader).

use crate::bag_support;

use bag_support::{press_log, verify_mcap};
use ftloc_core::{NoiseModel, lsq};
use ftloc_io::bag::{self, BagOptions, ContactMarkers, write_contacts_mcap};
use ftloc_io::contact_json::ContactJson;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

/// A vector of doubles given as bit patterns (exact, unlike JSON decimals).
fn from_bits(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|b| f64::from_bits(b.as_u64().unwrap()))
        .collect()
}

fn vec3_bits(v: &serde_json::Value) -> Vector3<f64> {
    Vector3::from_vec(from_bits(v))
}

/// A vector of JSON numbers (for values compared with a tolerance).
fn vec3(v: &serde_json::Value) -> Vector3<f64> {
    Vector3::new(v[0].as_f64().unwrap(), v[1].as_f64().unwrap(), v[2].as_f64().unwrap())
}

#[test]
fn contacts_mcap_reads_back_in_rosbags() {
    let samples = press_log(1000, 1000.0, 11);
    // One contact from the press samples (force above 1 N), one line-only contact.
    let (first, last) = (
        samples.iter().position(|s| s.wrench.force.norm() > 1.0).unwrap(),
        samples.iter().rposition(|s| s.wrench.force.norm() > 1.0).unwrap(),
    );
    let wrenches: Vec<_> = samples[first..=last].iter().map(|s| s.wrench).collect();
    let noise = NoiseModel::isotropic(0.02 / 3f64.sqrt(), 0.001 / 3f64.sqrt()).unwrap();
    let estimate = lsq::estimate(&wrenches, &lsq::LsqConfig::new(noise)).unwrap();
    let mut contact = ContactJson::from_estimate(&estimate, samples[first].time_secs, samples[last].time_secs, 10.0);
    contact.samples = wrenches.len();
    assert!(contact.observable);
    let mut line_only = contact.clone();
    line_only.t_start = 0.9;
    line_only.t_end = 0.95;
    line_only.observable = false;
    line_only.point = None;
    line_only.std = None;
    line_only.covariance = None;
    let contacts = vec![contact.clone(), line_only];

    let dir = bag_support::temp_dir();
    let out = dir.path().join("contacts.mcap");
    write_contacts_mcap(&out, &samples, &contacts, "ft_sensor").unwrap();

    let json = verify_mcap(&out);
    let topics = &json["topics"];
    assert_eq!(topics[ContactMarkers::WRENCH_TOPIC]["count"], 1000);
    assert_eq!(
        topics[ContactMarkers::WRENCH_TOPIC]["type"],
        "geometry_msgs/msg/WrenchStamped"
    );
    assert_eq!(topics[ContactMarkers::CONTACT_TOPIC]["count"], 1);
    assert_eq!(
        topics[ContactMarkers::CONTACT_TOPIC]["type"],
        "geometry_msgs/msg/PointStamped"
    );
    assert_eq!(topics[ContactMarkers::MARKER_TOPIC]["count"], 2);
    assert_eq!(
        topics[ContactMarkers::MARKER_TOPIC]["type"],
        "visualization_msgs/msg/MarkerArray"
    );
    for t in [
        ContactMarkers::WRENCH_TOPIC,
        ContactMarkers::CONTACT_TOPIC,
        ContactMarkers::MARKER_TOPIC,
    ] {
        assert_eq!(topics[t]["encoding"], "cdr");
    }

    // Wrenches bit for bit, stamps to the nanosecond.
    let wrench_msgs = json["wrenches"].as_array().unwrap();
    for (m, s) in wrench_msgs.iter().zip(&samples) {
        let got = from_bits(&m["wrench_bits"]);
        let want = [
            s.wrench.force.x,
            s.wrench.force.y,
            s.wrench.force.z,
            s.wrench.torque.x,
            s.wrench.torque.y,
            s.wrench.torque.z,
        ];
        assert_eq!(got, want);
        assert_eq!(m["t_ns"].as_i64().unwrap(), (s.time_secs * 1e9).round() as i64);
        assert_eq!(m["frame_id"], "ft_sensor");
    }

    // The contact point, stamped at the event end.
    let c = &json["contacts"][0];
    assert_eq!(vec3_bits(&c["point_bits"]), Vector3::from(contact.point.unwrap()));
    assert_eq!(c["t_ns"].as_i64().unwrap(), (contact.t_end * 1e9).round() as i64);
    assert_eq!(c["frame_id"], "ft_sensor");

    // Markers: point, ellipsoid, fitted line, sample lines, arrow, label.
    let markers = json["markers"][0].as_array().unwrap();
    let types: Vec<i64> = markers.iter().map(|m| m["type"].as_i64().unwrap()).collect();
    assert_eq!(types, vec![2, 2, 4, 5, 0, 9]);
    let point = Vector3::from(contact.point.unwrap());
    assert_eq!(vec3_bits(&markers[0]["position_bits"]), point);
    // The ellipsoid's axes, scaled to its semi-axes, lie on x' Σ⁻¹ x = 9.
    let ellipsoid = &markers[1];
    assert_eq!(ellipsoid["ns"], "uncertainty_3sigma");
    let q = &ellipsoid["orientation_xyzw"];
    let rotation = UnitQuaternion::from_quaternion(Quaternion::new(
        q[3].as_f64().unwrap(),
        q[0].as_f64().unwrap(),
        q[1].as_f64().unwrap(),
        q[2].as_f64().unwrap(),
    ));
    let cov = contact.covariance.unwrap();
    let covariance = Matrix3::from_fn(|i, j| cov[i][j]);
    let information = covariance.try_inverse().unwrap();
    let scale = vec3(&ellipsoid["scale"]);
    for k in 0..3 {
        let x = rotation * Vector3::ith(k, scale[k] / 2.0);
        let m = (x.transpose() * information * x)[(0, 0)];
        assert!((m - 9.0).abs() < 1e-6 * 9.0, "axis {k}: {m}");
    }
    // The fitted line passes through the line of action (its points are on it).
    let line_dir = Vector3::from(contact.line.direction);
    let line_point = Vector3::from(contact.line.point);
    for p in markers[2]["points"].as_array().unwrap() {
        assert!((vec3(p) - line_point).cross(&line_dir).norm() < 1e-12);
    }
    // Sample lines: at most 24 segments, each on its sample's line of action m = p × f.
    let sample_points = markers[3]["points"].as_array().unwrap();
    assert!(sample_points.len() >= 2 && sample_points.len() <= 48 && sample_points.len().is_multiple_of(2));
    // Each passes by the true contact of press_log within the noise: the line's offset error is
    // about (σ_m + |p| σ_f) / |f| per axis, |f| ≥ a quarter of the 10 N peak; 5 sigma in 3-D.
    let truth = Vector3::new(0.012, -0.004, 0.15);
    let (sigma_f, sigma_m) = (0.02 / 3f64.sqrt(), 0.001 / 3f64.sqrt());
    let tolerance = 5.0 * 3f64.sqrt() * (sigma_m + truth.norm() * sigma_f) / (0.25 * 10.0);
    for pair in sample_points.chunks(2) {
        let (a, b) = (vec3(&pair[0]), vec3(&pair[1]));
        let distance = (truth - a).cross(&(b - a)).norm() / (b - a).norm();
        assert!(
            distance < tolerance,
            "sample line {distance} m from the contact (tolerance {tolerance})"
        );
    }
    // The arrow ends at the contact point.
    let arrow = markers[4]["points_bits"].as_array().unwrap();
    assert_eq!(vec3_bits(&arrow[1]), point);
    // The line-only contact (over quiet samples) has no point and no sample line strong enough:
    // line, arrow, label.
    let types: Vec<i64> = json["markers"][1]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["type"].as_i64().unwrap())
        .collect();
    assert_eq!(types, vec![4, 0, 9]);

    // ftloc reads its own output too.
    let back: Vec<_> = bag::open(&out, &BagOptions::default())
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(back.len(), samples.len());
    for (b, s) in back.iter().zip(&samples) {
        assert_eq!(b.wrench, s.wrench);
        assert_eq!(b.time_secs, s.time_secs);
    }
}

#[test]
fn non_finite_contacts_are_refused() {
    let samples = press_log(10, 1000.0, 1);
    let mut contact = ContactJson {
        t_start: 0.0,
        t_end: 0.005,
        samples: 5,
        observable: true,
        point: Some([f64::NAN, 0.0, 0.0]),
        std: None,
        covariance: None,
        line: ftloc_io::contact_json::LineJson {
            point: [0.0; 3],
            direction: [0.0, 0.0, 1.0],
        },
        residual_rms: 0.0,
        peak_force: 1.0,
        spread_deg: 0.0,
        reduced_chi_square: 1.0,
        mean_pitch_m: 0.0,
        flags: Vec::new(),
        spikes: 0,
        baseline: None,
        source: None,
        mesh: None,
    };
    let dir = bag_support::temp_dir();
    let out = dir.path().join("bad.mcap");
    let err = write_contacts_mcap(&out, &samples, std::slice::from_ref(&contact), "s").unwrap_err();
    assert!(err.to_string().contains("contact 1: point is not finite"), "{err}");
    contact.point = Some([0.0; 3]);
    contact.t_end = f64::INFINITY;
    let err = write_contacts_mcap(&out, &samples, &[contact], "s").unwrap_err();
    assert!(err.to_string().contains("out of range"), "{err}");
}

#[test]
fn contacts_added_during_the_pass_give_the_same_bytes() {
    // Two overlapping contacts and one later, given whole to
    // write_contacts_mcap_with, or to the streaming writer each just before
    // the first sample at its start (the later ones first where they tie).
    let samples = press_log(1000, 1000.0, 5);
    let wrenches: Vec<_> = samples[300..700].iter().map(|s| s.wrench).collect();
    let noise = NoiseModel::isotropic(0.02 / 3f64.sqrt(), 0.001 / 3f64.sqrt()).unwrap();
    let estimate = lsq::estimate(&wrenches, &lsq::LsqConfig::new(noise)).unwrap();
    let contact = |t_start: f64, t_end: f64| {
        let mut c = ContactJson::from_estimate(&estimate, t_start, t_end, 10.0);
        c.samples = 400;
        c
    };
    let contacts = vec![contact(0.3, 0.7), contact(0.3, 0.5), contact(0.8, 0.9)];
    let dir = bag_support::temp_dir();
    let whole = dir.path().join("whole.mcap");
    let options = bag::McapOptions {
        frame_id: "ft_sensor",
        start_time_ns: Some(1_767_225_600_000_000_000),
    };
    bag::write_contacts_mcap_with(&whole, &samples, &contacts, &options).unwrap();
    let streamed = dir.path().join("streamed.mcap");
    let mut writer = bag::ContactsMcapWriter::create(&streamed, &options).unwrap();
    let mut to_add: Vec<&ContactJson> = contacts.iter().collect();
    for s in &samples {
        // The ones starting by this sample, in order.
        let (now, later): (Vec<&ContactJson>, Vec<&ContactJson>) =
            to_add.into_iter().partition(|c| c.t_start <= s.time_secs);
        for c in now {
            writer.add_contact(c.clone());
        }
        to_add = later;
        writer.write_sample(s).unwrap();
    }
    writer.finish().unwrap();
    let (a, b) = (std::fs::read(&whole).unwrap(), std::fs::read(&streamed).unwrap());
    assert!(a.len() > 10_000, "{}", a.len());
    assert!(a == b, "{} and {} bytes differ", a.len(), b.len());
    // Added out of order (the later contact first), the same again.
    let reordered = dir.path().join("reordered.mcap");
    let mut writer = bag::ContactsMcapWriter::create(&reordered, &options).unwrap();
    for c in contacts.iter().rev() {
        writer.add_contact(c.clone());
    }
    let stable: Vec<ContactJson> = vec![contacts[2].clone(), contacts[1].clone(), contacts[0].clone()];
    for s in &samples {
        writer.write_sample(s).unwrap();
    }
    writer.finish().unwrap();
    // Ties keep the order they were added in (a stable sort by t_start).
    let mut sorted = stable;
    sorted.sort_by(|x, y| x.t_start.total_cmp(&y.t_start));
    let expected = dir.path().join("expected.mcap");
    bag::write_contacts_mcap_with(&expected, &samples, &sorted, &options).unwrap();
    assert!(std::fs::read(&reordered).unwrap() == std::fs::read(&expected).unwrap());
    assert!(
        std::fs::read(&reordered).unwrap() != a,
        "the order of tied contacts matters"
    );
}
