"""Shared fixtures: the real `ftloc` binary, and simulated logs it writes.

The binary is `FTLOC_BIN` when set, else `<repo>/target/release/ftloc`
(`cargo build --release`), else `<repo>/target/debug/ftloc`.
"""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]


def ftloc_bin() -> Path:
    env = os.environ.get("FTLOC_BIN")
    if env:
        return Path(env)
    for profile in ("release", "debug"):
        path = REPO / "target" / profile / "ftloc"
        if path.is_file():
            return path
    pytest.exit("no ftloc binary: run `cargo build --release` or set FTLOC_BIN", returncode=2)


class Cli:
    """Runs the real `ftloc` command."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def run(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        proc = subprocess.run([str(self.path), *map(str, args)], capture_output=True, text=True)
        if check and proc.returncode != 0:
            raise AssertionError(f"ftloc {' '.join(map(str, args))} failed ({proc.returncode}): {proc.stderr}")
        return proc

    def json(self, *args: str) -> dict:
        return json.loads(self.run(*args).stdout)

    def error(self, *args: str) -> str:
        """The one-line error of a failing run, without `ftloc: error: `."""
        proc = self.run(*args, check=False)
        assert proc.returncode == 2, (proc.returncode, proc.stderr)
        lines = [l for l in proc.stderr.splitlines() if l.startswith("ftloc: error: ")]
        assert len(lines) == 1, proc.stderr
        return lines[0][len("ftloc: error: "):]


@pytest.fixture(scope="session")
def cli() -> Cli:
    return Cli(ftloc_bin())


def _simulate(cli: Cli, root: Path, scenario: str, seed: int, *extra: str) -> Path:
    out = root / f"{scenario}-{seed}"
    cli.run("simulate", scenario, "--seed", str(seed), "--out", str(out), *extra)
    return out


@pytest.fixture(scope="session")
def press(cli: Cli, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """`ftloc simulate press --seed 1`: three presses, 1 kHz, no orientation."""
    return _simulate(cli, tmp_path_factory.mktemp("sim"), "press", 1)


@pytest.fixture(scope="session")
def moving_payload(cli: Cli, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A gripper on a moving wrist: orientation columns and payload.json."""
    return _simulate(cli, tmp_path_factory.mktemp("sim"), "moving-payload", 3)


@pytest.fixture(scope="session")
def static_poses(cli: Cli, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Twelve static poses, no contact: the input of calibrate."""
    return _simulate(cli, tmp_path_factory.mktemp("sim"), "static-poses", 2)


@pytest.fixture(scope="session")
def free_motion(cli: Cli, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """20 s of free motion with IMU and pose columns: calibrate from motion."""
    return _simulate(cli, tmp_path_factory.mktemp("sim"), "free-motion", 1)


@pytest.fixture(scope="session")
def moving_contacts(cli: Cli, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Contacts at rest and while the wrist moves, IMU and pose columns."""
    return _simulate(cli, tmp_path_factory.mktemp("sim"), "moving-contacts", 1)
