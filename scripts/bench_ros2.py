"""Benchmark of `ftloc ros2`: sustained rate without loss, and the latency
from the last wrench sample of a contact to its published point.

Cyclone DDS (PyPI `cyclonedds`, scripts/requirements-ros2.txt) publishes a
simulated log (`ftloc simulate press --rate R --duration-secs S`) as
geometry_msgs/msg/WrenchStamped at R Hz, best effort, to `ftloc ros2
--localhost-only`, and takes /ftloc/contact back. Per rate it prints one
JSON line: the rate the publisher held, what ftloc's summary counted
(received, lost, out_of_order), the contacts against `ftloc live --replay`
of the same log, and the latency of each contact's PointStamped after the
sample stamped t_end was written (which includes the end of the event
being confirmed: the detector's quiet hold) with ftloc's own share
(arrival of the closing sample to the messages handed to DDS).

With `--motion imu` the log is `ftloc simulate moving-contacts` (a moving
wrist) and each wrench is followed by its sensor_msgs/msg/Imu, ftloc running
with `--payload payload.json --imu-topic ...`: twice the messages, and the
join of the two streams (docs/ros2.md).

Runs only inside a network namespace holding nothing but `lo`:

    unshare -n sh -c 'ip link set lo up && exec target/ros2-venv/bin/python \\
        scripts/bench_ros2.py --ftloc target/release/ftloc --rates 1000,7000 --seconds 20'
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ros2_peer as peer  # noqa: E402  (sets CYCLONEDDS_URI to loopback only)


def only_loopback():
    names = peer.net_interfaces()
    return names == ["lo"], names


def process_cpu_secs(pid):
    """User + system CPU time of a process so far (/proc/PID/stat)."""
    with open("/proc/%d/stat" % pid) as f:
        fields = f.read().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def run_rate(ftloc, rate, seconds, timeout, motion="none"):
    tmp = tempfile.mkdtemp(prefix="ftloc-bench-ros2-")
    scenario = "press" if motion == "none" else "moving-contacts"
    subprocess.run(
        [ftloc, "simulate", scenario, "--seed", "1", "--rate", str(rate), "--duration-secs", str(seconds), "--out", tmp],
        check=True,
        capture_output=True,
    )
    csv_path = os.path.join(tmp, "wrench.csv")
    rows, motion_rows = peer.read_csv(csv_path, motion)
    payload = None
    extra = []
    if motion != "none":
        payload = os.path.join(tmp, "payload.json")
        sent_csv = os.path.join(tmp, "sent.csv")
        peer.write_csv(sent_csv, rows, motion_rows, motion)
        csv_path = sent_csv
        extra = ["--payload", payload, "--imu-topic", peer.IMU_TOPIC]
    expected = peer.replay(ftloc, csv_path, payload)
    proc = peer.start_ftloc(ftloc, extra, 3 * timeout + 2 * seconds + 10)
    try:
        dp, writer, readers, motion_writers = peer.participant_and_entities(
            0, "/force_torque_sensor_broadcaster/wrench", motion, "ft_sensor_link"
        )
        readers = {"contact": readers["contact"]}
        collector = peer.Collector(readers, idle_sleep_secs=0.001)  # 1 ms resolution, leaves the GIL to the publisher
        collector.start()
        if not peer.wait_matched(writer, readers, timeout, list(motion_writers.values())):
            raise SystemExit("no match with ftloc within %s s" % timeout)
        time.sleep(0.3)
        sent_at = {}
        base_ns = 1_767_225_600_000_000_000
        publish_secs, behind_max = peer.publish(
            writer, rows, rate, base_ns, "ft_sensor_link", sent_at, motion, motion_rows, motion_writers
        )
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and collector.count("contact") < sum(1 for e in expected if e["point"]):
            time.sleep(0.05)
        time.sleep(0.3)
        cpu_secs = process_cpu_secs(proc.pid)
        collector.stop = True
        collector.join()
        contacts, summary, rc, err = peer.stop_ftloc(proc)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    latencies = []
    for at, ps in collector.got["contact"]:
        ns = peer.m.ns_of(ps.header.stamp)
        if ns in sent_at:
            latencies.append(at - sent_at[ns])
    same = len(contacts) == len(expected) and all(
        (c["point"] is None) == (e["point"] is None)
        and (c["point"] is None or max(abs(a - b) for a, b in zip(c["point"], e["point"])) < 1e-9)
        for c, e in zip(contacts, expected)
    )
    diffs = [
        max(abs(a - b) / sd for a, b, sd in zip(c["point"], e["point"], e["std"]))
        for c, e in zip(contacts, expected)
        if c["point"] is not None and e["point"] is not None
    ]
    mismatched = [
        (e["t_start"], c["t_start"], e["point"] is None, c["point"] is None)
        for c, e in zip(contacts, expected)
        if abs(c["t_start"] - e["t_start"]) > 1e-6 or (c["point"] is None) != (e["point"] is None)
    ]
    lat = sorted(latencies)
    return {
        "rate_hz": rate,
        "motion": motion,
        "motion_summary": summary and summary.get("motion"),
        "samples_sent": len(rows),
        "publisher_rate_hz": len(rows) / publish_secs,
        "publisher_behind_max_secs": behind_max,
        "ftloc_exit": rc,
        "received": summary and summary["received"],
        "lost": summary and summary["lost"],
        "out_of_order": summary and summary["out_of_order"],
        "samples_per_sec": summary and summary["samples_per_sec"],
        "contacts": len(contacts),
        "contacts_replay": len(expected),
        "same_as_replay": same,
        "max_point_diff_vs_replay_in_sd": max(diffs) if diffs else None,
        "mismatched_vs_replay": mismatched[:10],
        "observable_replay": sum(1 for e in expected if e["point"]),
        "points_received": len(latencies),
        "latency_secs": {
            "min": lat[0],
            "median": statistics.median(lat),
            "max": lat[-1],
        }
        if lat
        else None,
        "ftloc_close_to_publish_secs": summary and summary["close_to_publish_secs"],
        "ftloc_cpu_secs": cpu_secs,
        "ftloc_cpu_share_while_publishing": cpu_secs / publish_secs,
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ftloc", required=True, help="the ftloc binary (a release build with --features ros2-live)")
    ap.add_argument("--rates", default="1000,7000", help="comma-separated publishing rates (Hz)")
    ap.add_argument("--seconds", type=float, default=20.0, help="length of each log (s)")
    ap.add_argument("--timeout", type=float, default=20.0)
    ap.add_argument("--motion", choices=["none", "imu"], default="none", help="also publish an Imu per wrench")
    args = ap.parse_args()
    ok, names = only_loopback()
    if not ok:
        raise SystemExit(
            "bench_ros2.py: interfaces %s: run it inside a network namespace holding only lo "
            "(unshare -n sh -c 'ip link set lo up && exec python scripts/bench_ros2.py ...')" % names
        )
    for rate in (float(r) for r in args.rates.split(",")):
        print(json.dumps(run_rate(args.ftloc, rate, args.seconds, args.timeout, args.motion)), flush=True)


if __name__ == "__main__":
    main()
