//! CONTRACT.md: bad usage exits 2 with a one-line message that says how to
//! fix it. Regression: a negative `ftloc live` number (`--duration -1`) was
//! taken for a flag ("unexpected argument '-1' found").

use assert_cmd::Command;

#[test]
fn negative_live_numbers_are_rejected_by_name() {
    // Port 9 on 127.0.0.1: the arguments are checked before any connection.
    let cases = [
        ("--duration", "-1", "--duration -1 must be a finite number > 0"),
        ("--rate", "-1000", "--rate -1000 must be a finite number > 0"),
    ];
    for (flag, value, expected) in cases {
        let out = Command::cargo_bin("ftloc")
            .unwrap()
            .args([
                "live",
                "--netft",
                "127.0.0.1:9",
                "--counts-per-force",
                "1000000",
                "--counts-per-torque",
                "1000000",
                "--format",
                "jsonl",
                flag,
                value,
            ])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{flag} {value}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(expected), "{flag} {value}: {stderr}");
    }
    let out = Command::cargo_bin("ftloc")
        .unwrap()
        .args([
            "live",
            "--netft",
            "127.0.0.1:9",
            "--counts-per-force",
            "-5",
            "--counts-per-torque",
            "1000000",
            "--duration",
            "1",
            "--format",
            "jsonl",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
    assert!(
        stderr.contains("counts per force must be a finite number > 0"),
        "{stderr}"
    );
}
