#!/usr/bin/env python3
"""Speed of the Python module against the CLI (results: benches/RESULTS.md,
"Python module").

    python benches/python_locate.py [--duration-secs 3600] [--repeats 3] [--ftloc target/release/ftloc]

1. Simulates a 1 kHz log of `--duration-secs` with the real binary
   (`ftloc simulate press --seed 1 --duration-secs N`), once, under
   target/py-bench/.
2. Times `ftloc locate FILE --format json` (wall clock, best of
   `--repeats`), `ftloc.locate(FILE)`, `ftloc.read_log(FILE)` and
   `ftloc.locate_arrays(t, wrench)` on the arrays read_log returned, and
   checks that the contacts are the CLI's.
3. Times `StreamingEstimator.update`: one sample per call from Python
   (a tuple, and a numpy row), and the batch form on the whole log, per
   sample; an empty Python method call for scale.

Run it with the interpreter that has `ftloc` installed
(`pip install ./crates/ftloc-py`). Prints a Markdown table.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

import ftloc
from bench_machine import cpu_model

REPO = Path(__file__).resolve().parents[1]


def best_of(repeats: int, fn):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - start)
    return min(times), times, result


def machine() -> str:
    model = cpu_model()
    load = os.getloadavg() if hasattr(os, "getloadavg") else ("?",)
    return (
        f"nproc = {os.cpu_count()}, {model or platform.processor()}, Python {platform.python_version()}, "
        f"numpy {np.__version__}, ftloc {ftloc.__version__}, load average {load[0]:.1f}"
    )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--duration-secs", type=int, default=3600)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--ftloc", default=str(REPO / "target" / "release" / "ftloc"))
    parser.add_argument("--single-samples", type=int, default=200_000)
    args = parser.parse_args()

    out = REPO / "target" / "py-bench" / f"press-{args.duration_secs}s"
    log = out / "wrench.csv"
    if not log.is_file():
        subprocess.run(
            [args.ftloc, "simulate", "press", "--seed", "1", "--duration-secs", str(args.duration_secs),
             "--out", str(out)],
            check=True, stdout=subprocess.DEVNULL,
        )
    size_mb = log.stat().st_size / 1e6
    print(f"machine: {machine()}")
    print(f"log: {log} ({size_mb:.1f} MB)")

    def cli():
        proc = subprocess.run([args.ftloc, "locate", str(log), "--format", "json"], check=True,
                              capture_output=True, text=True)
        return json.loads(proc.stdout)

    # Interleaved rounds (CLI, locate, read_log, locate_arrays, then again),
    # so that a change of load on a shared machine hits every call alike.
    arrays = ftloc.read_log(log)
    t, wrench = arrays["t"], arrays["wrench"]
    calls = {
        "cli": cli,
        "locate": lambda: ftloc.locate(log),
        "read_log": lambda: ftloc.read_log(log),
        "locate_arrays": lambda: ftloc.locate_arrays(t, wrench),
    }
    runs = {name: [] for name in calls}
    results = {}
    for _ in range(args.repeats):
        for name, fn in calls.items():
            start = time.perf_counter()
            results[name] = fn()
            runs[name].append(time.perf_counter() - start)
    expected = results["cli"]
    assert results["locate"] == expected, "ftloc.locate differs from the CLI"
    assert results["locate_arrays"]["contacts"] == expected["contacts"], "ftloc.locate_arrays differs from the CLI"
    t_cli, all_cli = min(runs["cli"]), runs["cli"]
    t_locate, all_locate = min(runs["locate"]), runs["locate"]
    t_read, all_read = min(runs["read_log"]), runs["read_log"]
    t_arrays, all_arrays = min(runs["locate_arrays"]), runs["locate_arrays"]
    n = t.size
    contacts = len(expected["contacts"])

    rows = [
        ("`ftloc locate FILE --format json` (CLI, subprocess)", t_cli, all_cli),
        ("`ftloc.locate(FILE)`", t_locate, all_locate),
        ("`ftloc.read_log(FILE)`", t_read, all_read),
        ("`ftloc.locate_arrays(t, wrench)` on read_log's arrays", t_arrays, all_arrays),
    ]
    print(f"\n{n} samples, {contacts} contacts; best of {args.repeats} interleaved rounds (all runs)\n")
    print("| call | time (s) | / CLI |")
    print("|---|---:|---:|")
    for name, best, runs in rows:
        print(f"| {name} | {best:.3f} ({', '.join(f'{x:.3f}' for x in runs)}) | {best / t_cli:.2f} |")

    noise = expected["noise"]
    settings = dict(noise_force=noise["force_std_n"], noise_torque=noise["torque_std_nm"])
    k = min(args.single_samples, n)

    def single(rows_of):
        est = ftloc.StreamingEstimator(1000.0, **settings)
        update = est.update
        ts = t[:k].tolist()
        start = time.perf_counter()
        for ti, wi in zip(ts, rows_of):
            update(ti, wi)
        return (time.perf_counter() - start) / k

    tuples = [tuple(r) for r in wrench[:k].tolist()]
    per_tuple = min(single(tuples) for _ in range(args.repeats))
    numpy_rows = list(wrench[:k])
    per_row = min(single(numpy_rows) for _ in range(args.repeats))

    def batch():
        est = ftloc.StreamingEstimator(1000.0, **settings)
        est.update(t, wrench)
        est.finish()

    t_batch, _, _ = best_of(args.repeats, batch)

    class Empty:
        def update(self, t, w):
            return None

    e = Empty()
    start = time.perf_counter()
    for ti, wi in zip(t[:k].tolist(), tuples):
        e.update(ti, wi)
    per_empty = (time.perf_counter() - start) / k

    print(f"\nStreamingEstimator.update, {k} single calls / {n} samples in one batch; best of {args.repeats}\n")
    print("| form | per sample |")
    print("|---|---:|")
    print(f"| single call, wrench a tuple of 6 floats | {per_tuple * 1e6:.2f} µs |")
    print(f"| single call, wrench a numpy row (float64, 6) | {per_row * 1e6:.2f} µs |")
    print(f"| batch: `update(t, wrench)` on the whole log | {t_batch / n * 1e9:.0f} ns |")
    print(f"| (an empty Python method call, same loop) | {per_empty * 1e6:.2f} µs |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
