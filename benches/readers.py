#!/usr/bin/env python3
"""ftloc locate against the fastest CSV readers, on the same one-hour log.

Generates a 1 kHz press log with `ftloc simulate press` (default one hour:
3.6 M rows, about 237 MB, 1,799 contacts), then times, back to back, with the
file in the page cache:

* `ftloc locate FILE --format json` (default robust method) and
  `--method lsq`: the whole job (read, detect, locate), process wall time;
* polars `read_csv`, pyarrow `csv.read_csv` and pandas `read_csv`: the read
  call alone (timed inside the Python process, after the import), in a venv
  this script makes under target/ from benches/requirements-readers.txt;
  a reader that cannot be installed is skipped with a message.

Prints a Markdown table (median and min of --runs runs) with the machine, the
load and the command; benches/RESULTS.md keeps the figures (issue 17).

    python3 benches/readers.py                    # one hour, 3 runs
    python3 benches/readers.py --duration-secs 600 --runs 5
    python3 benches/readers.py --baseline OLD/ftloc   # also time another build
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path

from bench_machine import cpu_model

ROOT = Path(__file__).resolve().parent.parent
TARGET = ROOT / "target"
VENV = TARGET / "bench-readers-venv"
REQUIREMENTS = ROOT / "benches" / "requirements-readers.txt"

READERS = {
    "polars `read_csv` (read only, multi-threaded)": "import polars as pl\nread = lambda p: pl.read_csv(p)",
    "pyarrow `csv.read_csv` (read only, multi-threaded)": (
        "import pyarrow.csv as pc\nread = lambda p: pc.read_csv(p)"
    ),
    "pandas `read_csv` (read only)": "import pandas as pd\nread = lambda p: pd.read_csv(p)",
}

TIMER = """
import sys, time
{setup}
path = sys.argv[1]
start = time.perf_counter()
frame = read(path)
elapsed = time.perf_counter() - start
assert len(frame) == int(sys.argv[2]), (len(frame), sys.argv[2])
print(elapsed)
"""


def venv_python() -> Path | None:
    """The venv's interpreter, made on first use; None when pip cannot install."""
    python = VENV / "bin" / "python"
    stamp = VENV / ".installed"
    if python.exists() and stamp.exists() and stamp.read_text() == REQUIREMENTS.read_text():
        return python
    try:
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True, capture_output=True)
        subprocess.run(
            [str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check", "-r", str(REQUIREMENTS)],
            check=True,
            capture_output=True,
            text=True,
        )
    except (subprocess.CalledProcessError, OSError) as e:
        detail = getattr(e, "stderr", "") or str(e)
        print(f"readers.py: skipping the Python readers: cannot make the venv ({detail.strip()[-300:]})", file=sys.stderr)
        return None
    stamp.write_text(REQUIREMENTS.read_text())
    return python


def ftloc_binary(given: str | None) -> Path:
    if given:
        return Path(given)
    subprocess.run(["cargo", "build", "--release", "--locked", "-p", "ftloc-cli"], check=True, cwd=ROOT)
    return TARGET / "release" / "ftloc"


def timed(command: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def machine() -> str:
    model = cpu_model() or "unknown CPU"
    return f"{os.cpu_count()} cores ({model}), {platform.system()} {platform.release()}"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-secs", type=int, default=3600)
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--ftloc", help="the ftloc binary (default: cargo build --release)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--baseline", help="another ftloc binary to time beside (e.g. a build of an older commit)")
    args = parser.parse_args()

    ftloc = ftloc_binary(args.ftloc)
    work = TARGET / "bench-readers"
    work.mkdir(parents=True, exist_ok=True)
    log_dir = work / f"press-{args.duration_secs}s-seed{args.seed}"
    log = log_dir / "wrench.csv"
    if not log.exists():
        subprocess.run(
            [str(ftloc), "simulate", "press", "--seed", str(args.seed), "--duration-secs", str(args.duration_secs),
             "--out", str(log_dir)],
            check=True,
            stdout=subprocess.DEVNULL,
        )
    rows = sum(1 for _ in log.open("rb")) - 1
    size_mb = log.stat().st_size / 1e6
    log.read_bytes()  # into the page cache

    jobs: list[tuple[str, list[float]]] = []
    load_before = os.getloadavg()
    binaries = [("", ftloc)]
    if args.baseline:
        binaries.append((f" — baseline `{args.baseline}`", Path(args.baseline)))
    for suffix, binary in binaries:
        for label, extra in [
            ("`ftloc locate` (default robust: read, detect, locate everything)", []),
            ("`ftloc locate --method lsq`", ["--method", "lsq"]),
        ]:
            command = [str(binary), "locate", str(log), "--format", "json", *extra]
            jobs.append((label + suffix, [timed(command) for _ in range(args.runs)]))

    python = venv_python()
    if python is not None:
        for label, setup in READERS.items():
            times = []
            for _ in range(args.runs):
                out = subprocess.run(
                    [str(python), "-c", TIMER.format(setup=setup), str(log), str(rows)],
                    check=True,
                    capture_output=True,
                    text=True,
                )
                times.append(float(out.stdout.strip()))
            jobs.append((label, times))
    load_after = os.getloadavg()

    print(f"Machine: {machine()}; load average {load_before[0]:.2f} before, {load_after[0]:.2f} after.")
    print(f"Log: `ftloc simulate press --seed {args.seed} --duration-secs {args.duration_secs}` "
          f"({rows} rows, {size_mb:.1f} MB), in the page cache.")
    baseline = f" --baseline {args.baseline}" if args.baseline else ""
    print(f"Command: `python3 benches/readers.py --duration-secs {args.duration_secs} --runs {args.runs}{baseline}`.")
    print()
    print(f"| job | median of {args.runs} (s) | min (s) |")
    print("|---|---:|---:|")
    for label, times in jobs:
        print(f"| {label} | {statistics.median(times):.2f} | {min(times):.2f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
