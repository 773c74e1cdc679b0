//! `ftloc simulate` writes a CONTRACT wrench log and its truth; bad input exits 2.

use assert_cmd::Command;

fn ftloc() -> Command {
    Command::cargo_bin("ftloc").unwrap()
}

#[test]
fn simulate_writes_the_log_and_the_truth() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("press");
    ftloc()
        .args(["simulate", "press", "--seed", "7", "--out"])
        .arg(&out)
        .assert()
        .success();
    let csv = std::fs::read_to_string(out.join("wrench.csv")).unwrap();
    let mut lines = csv.lines().filter(|l| !l.starts_with('#'));
    assert_eq!(lines.next(), Some("t,fx,fy,fz,tx,ty,tz"));
    let rows: Vec<&str> = lines.collect();
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("truth.json")).unwrap()).unwrap();
    assert_eq!(truth["samples_written"].as_u64().unwrap() as usize, rows.len());
    assert_eq!(truth["events"].as_array().unwrap().len(), 3);
    assert_eq!(truth["events"][0]["point_in_sensor"].as_array().unwrap().len(), 3);
    for row in rows.iter().step_by(500) {
        let fields: Vec<f64> = row.split(',').map(|x| x.parse().unwrap()).collect();
        assert_eq!(fields.len(), 7);
    }
}

#[test]
fn the_same_seed_writes_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, seed: &str| {
        let out = dir.path().join(name);
        ftloc()
            .args(["simulate", "impact", "--seed", seed, "--out"])
            .arg(&out)
            .assert()
            .success();
        std::fs::read(out.join("wrench.csv")).unwrap()
    };
    assert!(run("a", "3") == run("b", "3"));
    assert!(run("c", "4") != run("a", "3"));
}

#[test]
fn orientation_and_renamed_columns_are_written_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    for (scenario, header) in [
        ("moving-payload", "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz"),
        ("renamed-columns", "time,force_x,force_y,force_z,mx,my,mz"),
    ] {
        let out = dir.path().join(scenario);
        ftloc()
            .args(["simulate", scenario, "--out"])
            .arg(&out)
            .assert()
            .success();
        let csv = std::fs::read_to_string(out.join("wrench.csv")).unwrap();
        assert_eq!(csv.lines().find(|l| !l.starts_with('#')), Some(header));
        // With orientation columns the payload is written in the CONTRACT form.
        let payload = out.join("payload.json");
        assert_eq!(payload.exists(), scenario == "moving-payload");
        if payload.exists() {
            let p: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(payload).unwrap()).unwrap();
            assert_eq!(p["mass_kg"].as_f64(), Some(0.8));
            for key in ["com_m", "force_bias_n", "torque_bias_nm", "gravity_world"] {
                assert_eq!(p[key].as_array().map(Vec::len), Some(3), "{key}");
            }
        }
    }
}

#[test]
fn sensor_rate_and_duration_options_are_applied() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("ft300");
    ftloc()
        .args([
            "simulate",
            "press",
            "--sensor",
            "ft300",
            "--rate",
            "200",
            "--duration-secs",
            "12",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let truth: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("truth.json")).unwrap()).unwrap();
    assert_eq!(truth["rate_hz"].as_f64(), Some(200.0));
    assert_eq!(truth["duration_secs"].as_f64(), Some(12.0));
    assert_eq!(truth["settings"]["sensor"]["name"].as_str(), Some("ft300"));
    assert!(
        truth["events"].as_array().unwrap().len() > 3,
        "events repeat to fill 12 s"
    );
}

#[test]
fn a_bad_scenario_or_setting_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    for args in [
        vec!["simulate", "no-such-scenario"],
        vec!["simulate", "press", "--rate", "0"],
        vec!["simulate", "press", "--rate", "nan"],
        vec!["simulate", "press", "--sensor", "nano99"],
        vec!["simulate", "press", "--duration-secs", "-1"],
    ] {
        ftloc()
            .args(&args)
            .arg("--out")
            .arg(dir.path().join("x"))
            .assert()
            .code(2);
    }
}

#[test]
fn help_lists_every_scenario_on_one_line_with_its_description() {
    let out = ftloc().args(["simulate", "--help"]).output().unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    let catalogue = ftloc_sim::Scenario::catalogue();
    assert_eq!(catalogue.len(), ftloc_sim::Scenario::names().len());
    let mut column = None;
    for (name, description) in catalogue {
        let line = help
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{name} ")))
            .unwrap_or_else(|| panic!("{name} is not listed:\n{help}"));
        assert!(line.ends_with(&description), "{line}");
        // Descriptions start in one column.
        let at = line.find(&description).unwrap();
        assert_eq!(*column.get_or_insert(at), at, "{line}");
    }
}

#[test]
fn the_summary_line_names_what_is_not_a_contact() {
    let dir = tempfile::tempdir().unwrap();
    let run = |scenario: &str| {
        let out = ftloc()
            .args(["simulate", scenario, "--out"])
            .arg(dir.path().join(scenario))
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stdout).unwrap()
    };
    assert!(run("cable").contains("3 contact events, 1 cable catch, 4.2 s"));
    assert!(run("moving-wrist").contains("9 contact events, 9 moves of the wrist, 14.8 s"));
    assert!(run("press").contains("3 contact events, 6.2 s"));
}

#[test]
fn motion_columns_and_the_payload_with_its_inertia_are_written_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    for (scenario, header) in [
        (
            "moving-contacts",
            "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,px,py,pz,ax,ay,az,wx,wy,wz",
        ),
        ("moving-contacts-pose", "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz,px,py,pz"),
    ] {
        let out = dir.path().join(scenario);
        ftloc()
            .args(["simulate", scenario, "--out"])
            .arg(&out)
            .assert()
            .success();
        let csv = std::fs::read_to_string(out.join("wrench.csv")).unwrap();
        assert_eq!(csv.lines().next(), Some(header));
        let read = |name: &str| -> serde_json::Value {
            serde_json::from_str(&std::fs::read_to_string(out.join(name)).unwrap()).unwrap()
        };
        let payload = read("payload.json");
        let truth = read("truth.json");
        assert_eq!(payload, truth["payload"]);
        assert_eq!(payload["mass_kg"].as_f64(), Some(1.3));
        let rows = payload["inertia_kgm2"].as_array().unwrap();
        assert_eq!(rows.len(), 3);
        assert!(rows.iter().all(|r| r.as_array().map(Vec::len) == Some(3)));
        assert_eq!(rows[0][1], rows[1][0], "symmetric");
        assert!(rows[0][1].as_f64().unwrap() != 0.0, "a product of inertia");
        let has_imu = scenario == "moving-contacts";
        assert_eq!(truth["imu"]["accel_noise_std_mps2"].as_f64(), has_imu.then_some(0.02));
        assert_eq!(truth["imu"]["gyro_noise_std_radps"].as_f64(), has_imu.then_some(0.002));
        let meta = read("wrench.meta.json");
        let unit = |name: &str| {
            meta["columns"]
                .as_array()
                .unwrap()
                .iter()
                .find(|c| c["name"] == name)
                .map(|c| c["unit"].as_str().unwrap().to_owned())
        };
        assert_eq!(unit("px").as_deref(), Some("m"));
        assert_eq!(unit("qw").as_deref(), Some("1"));
        assert_eq!(unit("az").as_deref(), has_imu.then_some("m/s^2"));
        assert_eq!(unit("wz").as_deref(), has_imu.then_some("rad/s"));
    }
}
