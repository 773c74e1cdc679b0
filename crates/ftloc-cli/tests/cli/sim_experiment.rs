//! `ftloc experiment paper` and `ftloc demo` write a report with the three
//! tables and PNG plots (a `--smoke` run: the plumbing, not the numbers,
//! which the release-mode benchmark and the report itself cover).

use assert_cmd::Command;

const PNG_MAGIC: &[u8] = b"\x89PNG\r\n\x1a\n";

#[test]
fn experiment_writes_the_report_the_plots_and_the_data() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper");
    let assert = Command::cargo_bin("ftloc")
        .unwrap()
        .args(["experiment", "paper", "--smoke", "--seed", "3", "--out"])
        .arg(&out)
        .assert()
        .success();
    let stdout = String::from_utf8(assert.get_output().stdout.clone()).unwrap();
    for heading in ["Table 1", "Table 2", "Table 3", "report:"] {
        assert!(stdout.contains(heading), "terminal output lacks {heading}");
    }
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    for heading in [
        "## Table 1",
        "## Table 2",
        "## Table 3",
        "Cramér–Rao bound",
        "When the source's sub-millimetre claims hold",
        "Published (source, physical rig)",
    ] {
        assert!(report.contains(heading), "report lacks {heading}");
    }
    for png in ["error_vs_spread.png", "error_vs_samples.png", "error_vs_noise.png"] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert!(bytes.starts_with(PNG_MAGIC), "{png} is not a PNG");
        assert!(report.contains(png), "report does not show {png}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("results.json")).unwrap()).unwrap();
    assert_eq!(json["table1"].as_array().unwrap().len(), 3);
}

#[test]
fn an_unknown_experiment_exits_2() {
    Command::cargo_bin("ftloc")
        .unwrap()
        .args(["experiment", "tables"])
        .assert()
        .code(2);
}

#[test]
fn demo_runs_from_an_empty_folder_into_a_fresh_one() {
    let dir = tempfile::tempdir().unwrap();
    for n in 1..=2 {
        let assert = Command::cargo_bin("ftloc")
            .unwrap()
            .current_dir(dir.path())
            .args(["demo", "--smoke"])
            .assert()
            .success();
        let stdout = String::from_utf8(assert.get_output().stdout.clone()).unwrap();
        let folder = dir.path().join(format!("ftloc-demo-{n}"));
        assert!(stdout.contains(&format!("ftloc-demo-{n}/report.md")), "{stdout}");
        assert!(folder.join("report.md").is_file());
        assert!(folder.join("press").join("wrench.csv").is_file());
        // The pictures of `ftloc locate --plot` on the press log, and where they are.
        let page = folder.join("press").join("plot").join("index.html");
        assert!(page.is_file() && folder.join("press/plot/timeline.png").is_file());
        assert!(
            stdout.contains(&format!("ftloc-demo-{n}/press/plot/index.html")),
            "{stdout}"
        );
    }
}
