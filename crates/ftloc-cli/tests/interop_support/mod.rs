//! The Python environment of the interop tests (issue 11): third-party
//! clients (pynetft, NetFT, pandas, polars, pyarrow, numpy) driven by
//! `scripts/interop_clients.py`.
//!
//! The environment is `<repo>/target/interop-venv`, made once (`python3 -m
//! venv` + `pip install -r scripts/requirements-interop.txt`) under a file
//! lock so parallel test binaries do not race; `FTLOC_INTEROP_PYTHON` names
//! another Python that has those packages (CI sets it). If neither works the
//! test fails with the reason: these tests are never skipped.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;

pub use crate::venv_support::{Venv, repo_root};

use serde_json::Value;

/// The Python that runs `scripts/interop_clients.py`: `FTLOC_INTEROP_PYTHON`,
/// or the venv made on first use. Panics (failing the test) when neither works.
pub fn interop_python() -> PathBuf {
    static PYTHON: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    Venv {
        name: "interop-venv",
        requirements: "requirements-interop.txt",
        env_var: "FTLOC_INTEROP_PYTHON",
        check: "import pynetft, NetFT, pandas, polars, pyarrow, numpy",
        what: "the interop clients",
    }
    .python_or_panic(&PYTHON)
}

/// Runs `interop_clients.py ARGS...` and parses its JSON output.
pub fn client(args: &[&str]) -> Value {
    let python = interop_python();
    let script = repo_root().join("scripts").join("interop_clients.py");
    let out = Command::new(&python)
        .arg(&script)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {} {}: {e}", python.display(), script.display()));
    assert!(
        out.status.success(),
        "interop_clients.py {args:?} failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "interop_clients.py {args:?}: not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}
