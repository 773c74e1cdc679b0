//! The commands a new user is shown run as shown (issue 10): every `ftloc`
//! line of the README's shell blocks, the examples of `ftloc locate --help`
//! and the follow-up commands `ftloc demo` prints, each in a folder holding
//! the files they name (made here from `ftloc simulate`). And every
//! reference in the docs and help texts resolves inside the repository.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn ftloc_bin() -> PathBuf {
    assert_cmd::cargo::cargo_bin("ftloc")
}

/// A PATH on which `ftloc` is the binary under test.
fn path_with_ftloc() -> String {
    let bin_dir = ftloc_bin().parent().unwrap().to_path_buf();
    let old = std::env::var_os("PATH").unwrap_or_default();
    let mut dirs = vec![bin_dir];
    dirs.extend(std::env::split_paths(&old));
    std::env::join_paths(dirs).unwrap().into_string().unwrap()
}

fn ftloc(dir: &Path, args: &[&str]) -> std::process::Output {
    let out = Command::new(ftloc_bin()).current_dir(dir).args(args).output().unwrap();
    assert!(
        out.status.success(),
        "ftloc {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// The files the shown commands name: simulated logs in the forms they take.
fn prepare(dir: &Path) {
    ftloc(dir, &["simulate", "press", "--seed", "1", "--out", "sim"]);
    ftloc(dir, &["simulate", "static-poses", "--seed", "1", "--out", "poses"]);
    ftloc(dir, &["simulate", "moving-payload", "--seed", "1", "--out", "moving"]);
    ftloc(dir, &["simulate", "moving-contacts", "--seed", "1", "--out", "robot"]);
    ftloc(dir, &["simulate", "free-motion", "--seed", "1", "--out", "free"]);
    let copy = |from: &str, to: &str| std::fs::copy(dir.join(from), dir.join(to)).unwrap();
    copy("sim/wrench.csv", "log.csv");
    copy("poses/wrench.csv", "poses.csv");
    copy("moving/wrench.csv", "tilted.csv");
    copy("robot/wrench.csv", "moving.csv");
    copy("free/wrench.csv", "free.csv");
    let text = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let rows: Vec<Vec<&str>> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    // Times in ms, gzip-compressed.
    let ms: String = rows
        .iter()
        .map(|r| format!("{},{}\n", r[0].parse::<f64>().unwrap() * 1e3, r[1..].join(",")))
        .collect();
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    std::io::Write::write_all(&mut gz, format!("t,fx,fy,fz,tx,ty,tz\n{ms}").as_bytes()).unwrap();
    std::fs::write(dir.join("log.csv.gz"), gz.finish().unwrap()).unwrap();
    // Headerless, and as `ros2 topic echo --csv` writes it.
    let bare: String = rows.iter().map(|r| format!("{}\n", r.join(","))).collect();
    std::fs::write(dir.join("bare.csv"), bare).unwrap();
    let echo: String = rows
        .iter()
        .map(|r| {
            let ns = (r[0].parse::<f64>().unwrap() * 1e9).round() as i64;
            format!(
                "{},{},ft_sensor,{}\n",
                1_700_000_000 + ns / 1_000_000_000,
                ns % 1_000_000_000,
                r[1..].join(",")
            )
        })
        .collect();
    std::fs::write(dir.join("echo.csv"), echo).unwrap();
}

/// Runs `line` with `sh` in `dir`, `ftloc` on the PATH; a line ending in `&`
/// is started and returned.
fn run_shown(dir: &Path, line: &str, what: &str) -> Option<Child> {
    let background = line.trim_end().ends_with('&');
    let command = line.trim_end().trim_end_matches('&');
    let mut cmd = Command::new("sh");
    cmd.arg("-c")
        .arg(format!("exec {command}"))
        .current_dir(dir)
        .env("PATH", path_with_ftloc())
        .stdin(Stdio::null());
    if background {
        let child = cmd.stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(1500));
        return Some(child);
    }
    let out = cmd.output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "{what}: `{line}` exited {:?}: {stderr}",
        out.status.code()
    );
    assert!(!stderr.contains("ftloc: error"), "{what}: `{line}`: {stderr}");
    None
}

/// The command lines of the ```sh blocks of a Markdown text, comments cut.
fn shell_lines(markdown: &str) -> Vec<String> {
    let mut lines = Vec::new();
    let mut inside = false;
    for l in markdown.lines() {
        if l.trim_start().starts_with("```") {
            inside = !inside && l.trim_start().trim_start_matches('`').starts_with("sh");
            continue;
        }
        if inside {
            let command = l.split(" #").next().unwrap().trim();
            if !command.is_empty() && !command.starts_with('#') {
                lines.push(command.to_owned());
            }
        }
    }
    lines
}

#[test]
fn readme_commands_run_as_shown() {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let lines = shell_lines(&readme);
    // The first two stay what a fresh clone runs, and the install step is there.
    assert_eq!(lines[0], "cargo run --release -- demo");
    assert_eq!(lines[1], "cargo test --workspace");
    assert!(
        lines
            .iter()
            .any(|l| l == "cargo install --path crates/ftloc-cli --locked")
    );
    let dir = tempfile::tempdir().unwrap();
    prepare(dir.path());
    let mut background = Vec::new();
    let mut ran = 0;
    for line in lines.iter().filter(|l| l.starts_with("ftloc ")) {
        background.extend(run_shown(dir.path(), line, "README"));
        ran += 1;
    }
    for mut child in background {
        let _ = child.kill();
        let _ = child.wait();
    }
    assert!(ran >= 10, "README ftloc commands run: {ran}");
}

#[test]
fn locate_help_examples_run_as_shown() {
    let out = Command::new(ftloc_bin()).args(["locate", "--help"]).output().unwrap();
    let help = String::from_utf8(out.stdout).unwrap();
    let examples: Vec<&str> = help
        .lines()
        .map(str::trim)
        .filter(|l| l.starts_with("ftloc "))
        .collect();
    assert!(examples.len() >= 4, "{help}");
    let dir = tempfile::tempdir().unwrap();
    prepare(dir.path());
    for line in examples {
        run_shown(dir.path(), line, "locate --help");
    }
}

#[test]
fn demo_follow_up_commands_run_as_shown() {
    // With ftloc on the PATH the demo says `ftloc ...`; without, it gives
    // the path of the binary it was run as. Either way they run.
    for on_path in [true, false] {
        let dir = tempfile::tempdir().unwrap();
        let mut cmd = Command::new(ftloc_bin());
        cmd.current_dir(dir.path()).args(["demo", "--smoke", "--out", "demo"]);
        cmd.env(
            "PATH",
            if on_path {
                path_with_ftloc()
            } else {
                "/usr/bin:/bin".to_owned()
            },
        );
        let out = cmd.output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let stdout = String::from_utf8(out.stdout).unwrap();
        let shown: Vec<&str> = stdout
            .lines()
            .filter(|l| l.starts_with("  ") && l.contains(" locate "))
            .map(str::trim)
            .collect();
        assert_eq!(shown.len(), 3, "{stdout}");
        for line in &shown {
            assert_eq!(line.starts_with("ftloc "), on_path, "{stdout}");
            if !on_path {
                // Run as shown, without ftloc on the PATH.
                let out = Command::new("sh")
                    .arg("-c")
                    .arg(line)
                    .current_dir(dir.path())
                    .env("PATH", "/usr/bin:/bin")
                    .output()
                    .unwrap();
                assert!(
                    out.status.success(),
                    "`{line}`: {}",
                    String::from_utf8_lossy(&out.stderr)
                );
            } else {
                run_shown(dir.path(), line, "demo");
            }
        }
        assert_eq!(stdout.contains("is not on your PATH"), !on_path, "{stdout}");
    }
}

/// Paths such as `docs/locate.md` or `crates/ftloc-cli/tests/cli/bad_input.rs`
/// in `text`.
fn repo_paths(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (k, _) in text.match_indices(['`', '(', ' ']) {
        let rest = &text[k + 1..];
        let end = rest
            .find(|c: char| !(c.is_ascii_alphanumeric() || "/._-".contains(c)))
            .unwrap_or(rest.len());
        let candidate = rest[..end].trim_end_matches('.');
        let roots = ["docs/", "crates/", "benches/", "fuzz/", "scripts/", "../"];
        if roots.iter().any(|r| candidate.starts_with(r))
            && candidate.rsplit('/').next().is_some_and(|f| f.contains('.'))
        {
            out.push(candidate.to_owned());
        }
    }
    out
}

#[test]
fn every_reference_resolves_inside_the_repository() {
    let root = repo();
    let mut texts: Vec<(String, String)> = Vec::new();
    for file in ["README.md", "ARCHITECTURE.md"] {
        texts.push((file.into(), std::fs::read_to_string(root.join(file)).unwrap()));
    }
    for entry in std::fs::read_dir(root.join("docs")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "md") {
            texts.push((path.display().to_string(), std::fs::read_to_string(&path).unwrap()));
        }
    }
    for command in [
        "locate",
        "calibrate",
        "simulate",
        "experiment",
        "demo",
        "live",
        "sim-sensor",
        "convert",
    ] {
        let out = Command::new(ftloc_bin()).args([command, "--help"]).output().unwrap();
        texts.push((
            format!("ftloc {command} --help"),
            String::from_utf8(out.stdout).unwrap(),
        ));
    }
    for (name, text) in &texts {
        assert!(
            !text.contains("CONTRACT"),
            "{name} refers to CONTRACT.md, which is not in the repository"
        );
        for path in repo_paths(text) {
            // Relative to the repository root, or (in docs/) to the docs folder.
            let base = if name.contains("/docs/") {
                root.join("docs")
            } else {
                root.clone()
            };
            assert!(
                root.join(&path).exists() || base.join(&path).exists(),
                "{name} names {path}, which is not in the repository"
            );
        }
    }
}
