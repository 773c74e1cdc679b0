//! CONTRACT.md: `ftloc locate` on bad input exits 2 with one line on stderr
//! that names the file and says how to fix it. Regression: an `.mcap` file
//! shorter than the MCAP footer gave "Invalid argument (os error 22)" (the
//! summary reader's seek before the file start).

use assert_cmd::Command;

#[test]
fn short_or_garbage_mcap_files_are_reported_as_corrupt_mcap() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &[u8]); 3] = [
        ("empty.mcap", b""),
        ("garbage.mcap", b"garbage"),
        ("magic_only.mcap", b"\x89MCAP0\r\n"),
    ];
    for (name, bytes) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = Command::cargo_bin("ftloc")
            .unwrap()
            .args(["locate", path.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{name}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.trim_end().lines().count(), 1, "{name}: {stderr}");
        assert!(stderr.contains(name), "{name}: {stderr}");
        assert!(stderr.contains("corrupt or truncated MCAP"), "{name}: {stderr}");
        assert!(!stderr.contains("os error"), "{name}: {stderr}");
        assert!(!stderr.contains("panicked"), "{name}: {stderr}");
    }
}
