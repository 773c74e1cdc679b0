//! Shared helpers of the ROS 2 bag tests (also used by ftloc-cli's bag
//! tests through `#[path]`): the `rosbags` Python environment that writes
//! the test bags, deterministic wrench logs, and CSV writing.
//!
//! The environment is `<repo>/target/rosbags-venv`, made once (`python3 -m
//! venv` + `pip install -r scripts/requirements-rosbags.txt`) under a file
//! lock so parallel test binaries do not race; `FTLOC_ROSBAGS_PYTHON`
//! names another Python that has those packages. If it cannot be made the
//! test fails with the reason: bag tests are never skipped.
#![allow(dead_code)]

use std::fs::{self, File};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use ftloc_core::{Sample, Wrench};
use ftloc_seeded::SplitMix64;
use nalgebra::{UnitQuaternion, Vector3};

/// The repository root.
pub fn repo_root() -> PathBuf {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    manifest
        .ancestors()
        .find(|p| p.join("scripts").join("make_bags.py").is_file())
        .unwrap_or_else(|| panic!("no scripts/make_bags.py above {}", manifest.display()))
        .to_path_buf()
}

/// `scripts/make_bags.py`.
pub fn make_bags_script() -> PathBuf {
    repo_root().join("scripts").join("make_bags.py")
}

fn run_checked(cmd: &mut Command, what: &str) -> Result<(), String> {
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

fn make_venv() -> Result<PathBuf, String> {
    let root = repo_root();
    let requirements_path = root.join("scripts").join("requirements-rosbags.txt");
    let requirements =
        fs::read_to_string(&requirements_path).map_err(|e| format!("{}: {e}", requirements_path.display()))?;
    let target = root.join("target");
    fs::create_dir_all(&target).map_err(|e| format!("{}: {e}", target.display()))?;
    let lock_path = target.join("rosbags-venv.lock");
    let lock = File::create(&lock_path).map_err(|e| format!("{}: {e}", lock_path.display()))?;
    lock.lock()
        .map_err(|e| format!("cannot lock {}: {e}", lock_path.display()))?;
    let venv = target.join("rosbags-venv");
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
        "creating the rosbags venv",
    )?;
    run_checked(
        Command::new(&python)
            .args(["-m", "pip", "install", "--disable-pip-version-check", "--quiet", "-r"])
            .arg(&requirements_path),
        "installing rosbags into the venv (needs network access to PyPI)",
    )?;
    fs::write(&marker, &requirements).map_err(|e| format!("{}: {e}", marker.display()))?;
    Ok(python)
}

/// The Python that runs `scripts/make_bags.py`: `FTLOC_ROSBAGS_PYTHON`, or
/// the venv made on first use. Panics (failing the test) when neither works.
pub fn rosbags_python() -> PathBuf {
    static PYTHON: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let result = PYTHON.get_or_init(|| {
        let python = match std::env::var_os("FTLOC_ROSBAGS_PYTHON") {
            Some(p) => PathBuf::from(p),
            None => make_venv()?,
        };
        run_checked(
            Command::new(&python).args(["-c", "import rosbags.rosbag2, rosbags.typesys"]),
            &format!("checking that {} has rosbags", python.display()),
        )?;
        Ok(python)
    });
    match result {
        Ok(p) => p.clone(),
        Err(e) => panic!(
            "the rosbags Python environment for the bag tests is not available: {e}\n\
             Fix: give the machine network access to PyPI, or set FTLOC_ROSBAGS_PYTHON to a python \
             that has `pip install -r scripts/requirements-rosbags.txt`."
        ),
    }
}

/// Runs `make_bags.py CSV OUT ARGS...` (writes the bag folder `out`).
pub fn make_bag(csv: &Path, out: &Path, args: &[&str]) {
    let mut cmd = Command::new(rosbags_python());
    cmd.arg(make_bags_script()).arg(csv).arg(out).args(args);
    if let Err(e) = run_checked(&mut cmd, "writing a test bag with rosbags") {
        panic!("{e}");
    }
}

/// `make_bags.py --verify-mcap FILE`, parsed.
pub fn verify_mcap(file: &Path) -> serde_json::Value {
    let python = rosbags_python();
    let out = Command::new(&python)
        .arg(make_bags_script())
        .arg("--verify-mcap")
        .arg(file)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run {} scripts/make_bags.py --verify-mcap: {e}",
                python.display()
            )
        });
    assert!(
        out.status.success(),
        "rosbags cannot read {}: {}",
        file.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON from --verify-mcap")
}

/// The MCAP file inside a bag folder written by rosbags (`OUT/OUT.mcap`).
pub fn mcap_in(folder: &Path) -> PathBuf {
    let name = folder.file_name().expect("folder name").to_string_lossy().to_string();
    folder.join(format!("{name}.mcap"))
}

/// The `.db3` file inside a bag folder written by rosbags.
pub fn db3_in(folder: &Path) -> PathBuf {
    let name = folder.file_name().expect("folder name").to_string_lossy().to_string();
    folder.join(format!("{name}.db3"))
}

/// A wrench log at `rate_hz` for `n` samples: quiet, then a press at the
/// point `contact` whose force direction sweeps a cone, then quiet; small
/// deterministic noise; orientation rotating about a fixed axis at a
/// constant rate (so slerp between any two samples is exact).
pub fn press_log(n: usize, rate_hz: f64, seed: u64) -> Vec<Sample> {
    let contact = Vector3::new(0.012, -0.004, 0.15);
    let axis = Vector3::new(0.3, -0.5, 0.8).normalize();
    let axis = nalgebra::Unit::new_normalize(axis);
    let mut rng = SplitMix64::new(seed);
    (0..n)
        .map(|k| {
            let t = k as f64 / rate_hz;
            let phase = k as f64 / n as f64;
            let in_press = (0.3..0.7).contains(&phase);
            let force = if in_press {
                let s = (phase - 0.3) / 0.4;
                let magnitude = 10.0 * (std::f64::consts::PI * s).sin();
                let angle = 2.0 * std::f64::consts::PI * 2.0 * s;
                Vector3::new(0.3 * angle.cos(), 0.3 * angle.sin(), -1.0).normalize() * magnitude
            } else {
                Vector3::zeros()
            };
            let noise_f = Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 0.02;
            let noise_m = Vector3::new(rng.symmetric(), rng.symmetric(), rng.symmetric()) * 0.001;
            let w = Wrench::from_point_force(&nalgebra::Point3::from(contact), &force);
            let mut sample = Sample::new(
                // times with at most 9 decimals, exactly representable in header stamps
                (t * 1e6).round() / 1e6,
                Wrench::new(w.force + noise_f, w.torque + noise_m),
            );
            sample.world_from_sensor = Some(UnitQuaternion::from_axis_angle(&axis, 0.5 * t));
            sample
        })
        .collect()
}

/// Writes the CONTRACT CSV of `samples` (`t,fx,fy,fz,tx,ty,tz`, and
/// `qw,qx,qy,qz` when `with_orientation`); times with 6 decimals, values
/// in shortest round-trip form.
pub fn write_csv(path: &Path, samples: &[Sample], with_orientation: bool) {
    let mut f = std::io::BufWriter::new(File::create(path).expect("create CSV"));
    let header = if with_orientation {
        "t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz"
    } else {
        "t,fx,fy,fz,tx,ty,tz"
    };
    writeln!(f, "# test wrench log\n{header}").unwrap();
    for s in samples {
        let (fo, m) = (s.wrench.force, s.wrench.torque);
        write!(
            f,
            "{:.6},{},{},{},{},{},{}",
            s.time_secs, fo.x, fo.y, fo.z, m.x, m.y, m.z
        )
        .unwrap();
        if with_orientation {
            let q = s.world_from_sensor.unwrap_or_default();
            write!(f, ",{},{},{},{}", q.w, q.i, q.j, q.k).unwrap();
        }
        writeln!(f).unwrap();
    }
}

/// A temporary directory under the target dir (kept small, removed on drop).
pub fn temp_dir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}
