//! The Python environments the tests drive independent clients from: a
//! venv under `<repo>/target/NAME` made once (`python3 -m venv` + `pip
//! install -r scripts/REQUIREMENTS`) under a file lock so parallel test
//! binaries do not race, rebuilt when the requirements change; or the Python
//! an environment variable names (CI sets it).
#![allow(dead_code)]

use std::fs::{self, File};
use std::path::{Path, PathBuf};
use std::process::Command;

/// One Python environment.
pub struct Venv {
    /// Folder under `target/`, e.g. `ros2-venv`.
    pub name: &'static str,
    /// File under `scripts/`, e.g. `requirements-ros2.txt`.
    pub requirements: &'static str,
    /// The variable that names a ready Python instead, e.g. `FTLOC_ROS2_PYTHON`.
    pub env_var: &'static str,
    /// Python code that imports what the tests need.
    pub check: &'static str,
    /// What it holds, for messages ("cyclonedds").
    pub what: &'static str,
}

/// The repository root (the folder holding `scripts/`).
pub fn repo_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .ancestors()
        .find(|p| p.join("scripts").is_dir() && p.join("Cargo.lock").is_file())
        .unwrap_or_else(|| panic!("no scripts/ beside a Cargo.lock above {}", manifest.display()))
        .to_path_buf()
}

/// Runs `cmd`; its output in the error when it fails.
pub fn run_checked(cmd: &mut Command, what: &str) -> Result<(), String> {
    let out = cmd.output().map_err(|e| format!("{what}: cannot run {cmd:?}: {e}"))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "{what}: {cmd:?} failed ({}):\n{}\n{}",
            out.status,
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        ))
    }
}

impl Venv {
    /// The venv's Python, made on first use.
    fn make(&self) -> Result<PathBuf, String> {
        let root = repo_root();
        let requirements_path = root.join("scripts").join(self.requirements);
        let requirements =
            fs::read_to_string(&requirements_path).map_err(|e| format!("{}: {e}", requirements_path.display()))?;
        let target = root.join("target");
        fs::create_dir_all(&target).map_err(|e| format!("{}: {e}", target.display()))?;
        let lock_path = target.join(format!("{}.lock", self.name));
        let lock = File::create(&lock_path).map_err(|e| format!("{}: {e}", lock_path.display()))?;
        lock.lock()
            .map_err(|e| format!("cannot lock {}: {e}", lock_path.display()))?;
        let venv = target.join(self.name);
        let python = venv.join("bin").join("python");
        let marker = venv.join(".ftloc-requirements");
        if fs::read_to_string(&marker).is_ok_and(|m| m == requirements) && python.is_file() {
            return Ok(python);
        }
        if venv.exists() {
            fs::remove_dir_all(&venv).map_err(|e| format!("cannot remove the stale {}: {e}", venv.display()))?;
        }
        run_checked(
            Command::new("python3").arg("-m").arg("venv").arg(&venv),
            &format!("creating {}", self.name),
        )?;
        run_checked(
            Command::new(&python)
                .args(["-m", "pip", "install", "--disable-pip-version-check", "--quiet", "-r"])
                .arg(&requirements_path),
            &format!(
                "installing {} into {} (needs network access to PyPI)",
                self.what, self.name
            ),
        )?;
        fs::write(&marker, &requirements).map_err(|e| format!("{}: {e}", marker.display()))?;
        Ok(python)
    }

    /// `env_var`'s Python, or the venv's, checked to import what the tests
    /// need.
    pub fn python(&self) -> Result<PathBuf, String> {
        let python = match std::env::var_os(self.env_var) {
            Some(p) => PathBuf::from(p),
            None => self.make()?,
        };
        run_checked(
            Command::new(&python).args(["-c", self.check]),
            &format!("checking that {} has {}", python.display(), self.what),
        )?;
        Ok(python)
    }

    /// [`Self::python`], or a panic (failing the test) saying how to fix it.
    pub fn python_or_panic(&self, cached: &std::sync::OnceLock<Result<PathBuf, String>>) -> PathBuf {
        match cached.get_or_init(|| self.python()) {
            Ok(p) => p.clone(),
            Err(e) => panic!(
                "the Python environment with {} is not available: {e}\nFix: give the machine network access to \
                 PyPI, or set {} to a python that has `pip install -r scripts/{}`.",
                self.what, self.env_var, self.requirements
            ),
        }
    }
}
