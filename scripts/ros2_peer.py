"""The independent DDS peer of `ftloc ros2`: Cyclone DDS (PyPI `cyclonedds`).

Run inside a network namespace that holds only `lo` (the Rust test
crates/ftloc-cli/tests/ros2_live.rs makes one with `unshare -n`): it starts
`ftloc ros2 --localhost-only`, publishes a wrench log CSV (from `ftloc
simulate`) as geometry_msgs/msg/WrenchStamped at its own rate with stamps
`--base-ns + t`, takes what ftloc publishes on /ftloc/contact,
/ftloc/contact_pose and /ftloc/markers, stops ftloc with SIGINT and checks:

* one contact per line that `ftloc live --replay` (the same pipeline, no
  DDS) prints for the CSV, at the same times, with the same point (to the
  rounding of times to integer nanoseconds on the wire);
* each PointStamped and PoseWithCovarianceStamped: stamp = base + t_end,
  frame_id of the wrenches, the JSON line's point; the pose's 6x6
  covariance = the JSON covariance (m²) in its upper-left block, the
  rotational diagonal marked unknown (1e9), identity orientation;
* each MarkerArray: the markers of `locate --out contacts.mcap`
  (contact_point at the point, uncertainty_3sigma, line_of_action, force,
  label), id = the contact's number, in the wrench frame;
* each point against the simulator's truth within 1 mm: a gross check (a
  swapped axis, a wrong frame or unit moves a point by centimetres); the
  Mahalanobis d² under the reported covariance is reported, not checked
  (the estimator's calibration is tested without DDS, in live_sequences.rs);
* the running estimates on /ftloc/running/contact_pose: some, each
  stamped inside a contact, at most 10 per second of wall time;
* the summary line: everything received, no loss, the SIGINT seen.

With `--motion imu|pose|tf` and `--payload` (a moving robot: `ftloc simulate
moving-contacts`) the peer also publishes the sensor's motion at each
wrench's stamp, after the wrench: sensor_msgs/msg/Imu (the log's ax..az,
wx..wz), or geometry_msgs/msg/PoseStamped (qw..qz, px..pz), or the pose as
tf: /tf_static world -> base_link (a fixed offset) and /tf base_link ->
the wrench frame. ftloc runs with --payload and --imu-topic, --pose-topic or
--world-frame; the reference is `ftloc live --replay --payload` on a CSV of
the same columns, and each contact must also lie within 3 combined standard
deviations of the one `ftloc locate --payload` finds over the same span.

Prints one JSON report on stdout; exit 0 when every check passes, 1 with
the failed checks otherwise, 3 when a setup step fails. Only 127.0.0.1.
"""

import argparse
import csv
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import ros2_idl as m  # noqa: E402
from indep_motion import qconj, qmul, qrot_inv  # noqa: E402  (quaternions (w, x, y, z))

os.environ["CYCLONEDDS_URI"] = m.LOCALHOST_CONFIG

from cyclonedds.core import Qos, Policy  # noqa: E402
from cyclonedds.domain import DomainParticipant  # noqa: E402
from cyclonedds.pub import DataWriter  # noqa: E402
from cyclonedds.sub import DataReader  # noqa: E402
from cyclonedds.topic import Topic  # noqa: E402
from cyclonedds.util import duration  # noqa: E402

GROSS_ERROR_M = 1e-3  # a point this far from the truth is a transport or frame fault, not noise
UNKNOWN_VARIANCE = 1e9


def net_interfaces():
    """The network interfaces of this process's network namespace
    (/proc/self/net/dev; /sys/class/net may show the host's)."""
    with open("/proc/self/net/dev") as f:
        return sorted(line.split(":")[0].strip() for line in f.readlines()[2:])


WRENCH_COLUMNS = ("t", "fx", "fy", "fz", "tx", "ty", "tz")
MOTION_COLUMNS = {
    "none": (),
    "imu": ("ax", "ay", "az", "wx", "wy", "wz"),
    "pose": ("qw", "qx", "qy", "qz", "px", "py", "pz"),
}
MOTION_COLUMNS["tf"] = MOTION_COLUMNS["pose"]
IMU_TOPIC = "/ft_sensor/imu"
POSE_TOPIC = "/ft_sensor/pose"
WORLD_FRAME = "world"
BASE_FRAME = "base_link"
# world_from_base for /tf_static: 0.3 m up and 0.1 m aside, turned 30 deg about z.
BASE_IN_WORLD = ((0.1, 0.0, 0.3), (math.cos(math.pi / 12), 0.0, 0.0, math.sin(math.pi / 12)))


def read_csv(path, motion="none"):
    """Rows (t, fx, fy, fz, tx, ty, tz) of a wrench log CSV with a header,
    and the rows of its motion columns (empty tuples without motion)."""
    rows, motion_rows = [], []
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        idx = [header.index(c) for c in WRENCH_COLUMNS]
        midx = [header.index(c) for c in MOTION_COLUMNS[motion]]
        for row in reader:
            if row and not row[0].startswith("#"):
                rows.append([float(row[i]) for i in idx])
                motion_rows.append(tuple(float(row[i]) for i in midx))
    return rows, motion_rows


def write_csv(path, rows, motion_rows, motion):
    """The columns ftloc gets over DDS, as a CSV for the references."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(WRENCH_COLUMNS + MOTION_COLUMNS[motion])
        for r, mr in zip(rows, motion_rows):
            w.writerow([repr(x) for x in list(r) + list(mr)])


def base_from_sensor(q_ws, p_ws):
    """base_from_sensor = world_from_base^-1 * world_from_sensor, as (p, q)."""
    p_wb, q_wb = BASE_IN_WORLD
    d = [p_ws[i] - p_wb[i] for i in range(3)]
    return qrot_inv(q_wb, d), qmul(qconj(q_wb), q_ws)


def motion_messages(motion, stamp, frame_id, mr):
    """The (writer key, message) pairs of one row's motion."""
    if motion == "imu":
        ax, ay, az, wx, wy, wz = mr
        return [("imu", m.Imu(header=m.Header(stamp=stamp, frame_id=frame_id),
                              angular_velocity=m.Vector3(wx, wy, wz), linear_acceleration=m.Vector3(ax, ay, az)))]
    if motion == "pose":
        qw, qx, qy, qz, px, py, pz = mr
        return [("pose", m.PoseStamped(header=m.Header(stamp=stamp, frame_id=WORLD_FRAME),
                                       pose=m.Pose(position=m.Point(px, py, pz), orientation=m.Quaternion(qx, qy, qz, qw))))]
    if motion == "tf":
        qw, qx, qy, qz, px, py, pz = mr
        p, q = base_from_sensor((qw, qx, qy, qz), (px, py, pz))
        t = m.TransformStamped(header=m.Header(stamp=stamp, frame_id=BASE_FRAME), child_frame_id=frame_id,
                               transform=m.Transform(translation=m.Vector3(*p), rotation=m.Quaternion(q[1], q[2], q[3], q[0])))
        return [("tf", m.TFMessage(transforms=[t]))]
    return []


class Collector(threading.Thread):
    """Takes ftloc's messages as they arrive, with their arrival times."""

    def __init__(self, readers, idle_sleep_secs=0.0002):
        super().__init__(daemon=True)
        self.readers = readers
        self.idle_sleep_secs = idle_sleep_secs
        self.got = {name: [] for name in readers}
        self.stop = False
        self.lock = threading.Lock()

    def run(self):
        while not self.stop:
            idle = True
            for name, reader in self.readers.items():
                for sample in reader.take(N=64):
                    idle = False
                    with self.lock:
                        self.got[name].append((time.perf_counter(), sample))
            if idle:
                time.sleep(self.idle_sleep_secs)

    def count(self, name):
        with self.lock:
            return len(self.got[name])


def participant_and_entities(domain_id, wrench_topic, motion="none", frame_id=""):
    dp = DomainParticipant(domain_id)
    # Best effort, keep last: what a sensor driver offers.
    wrench_qos = Qos(Policy.Reliability.BestEffort, Policy.History.KeepLast(1000), Policy.Durability.Volatile)
    writer = DataWriter(dp, Topic(dp, m.dds_topic(wrench_topic), m.WrenchStamped), qos=wrench_qos)
    motion_writers = {}
    if motion == "imu":
        motion_writers["imu"] = DataWriter(dp, Topic(dp, m.dds_topic(IMU_TOPIC), m.Imu), qos=wrench_qos)
    elif motion == "pose":
        motion_writers["pose"] = DataWriter(dp, Topic(dp, m.dds_topic(POSE_TOPIC), m.PoseStamped), qos=wrench_qos)
    elif motion == "tf":
        # What tf2's broadcasters offer: /tf reliable volatile, /tf_static reliable transient local (latched).
        tf_qos = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
                     Policy.History.KeepLast(100), Policy.Durability.Volatile)
        static_qos = Qos(Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
                         Policy.History.KeepLast(1), Policy.Durability.TransientLocal)
        motion_writers["tf"] = DataWriter(dp, Topic(dp, m.dds_topic("/tf"), m.TFMessage), qos=tf_qos)
        motion_writers["tf_static"] = DataWriter(dp, Topic(dp, m.dds_topic("/tf_static"), m.TFMessage), qos=static_qos)
        # Sent before ftloc matches: it must arrive through the durability.
        p_wb, q_wb = BASE_IN_WORLD
        motion_writers["tf_static"].write(m.TFMessage(transforms=[m.TransformStamped(
            header=m.Header(stamp=m.stamp_of(0), frame_id=WORLD_FRAME), child_frame_id=BASE_FRAME,
            transform=m.Transform(translation=m.Vector3(*p_wb), rotation=m.Quaternion(q_wb[1], q_wb[2], q_wb[3], q_wb[0])))]))
    out_qos = Qos(
        Policy.Reliability.Reliable(max_blocking_time=duration(milliseconds=100)),
        Policy.History.KeepLast(100),
        Policy.Durability.TransientLocal,
    )
    readers = {
        "contact": DataReader(dp, Topic(dp, m.dds_topic("/ftloc/contact"), m.PointStamped), qos=out_qos),
        "pose": DataReader(dp, Topic(dp, m.dds_topic("/ftloc/contact_pose"), m.PoseWithCovarianceStamped), qos=out_qos),
        "markers": DataReader(dp, Topic(dp, m.dds_topic("/ftloc/markers"), m.MarkerArray), qos=out_qos),
        "running": DataReader(
            dp, Topic(dp, m.dds_topic("/ftloc/running/contact_pose"), m.PoseWithCovarianceStamped), qos=out_qos
        ),
    }
    return dp, writer, readers, motion_writers


def wait_matched(writer, readers, timeout_s, motion_writers=()):
    """Until ftloc's subscriptions and its publishers are matched."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        w = [x.get_publication_matched_status().current_count for x in [writer, *motion_writers]]
        r = [rd.get_subscription_matched_status().current_count for rd in readers.values()]
        if all(x >= 1 for x in w) and all(x >= 1 for x in r):
            return True
        time.sleep(0.05)
    return False


def publish(writer, rows, rate_hz, base_ns, frame_id, sent_at, motion="none", motion_rows=None, motion_writers=None):
    """Publishes the rows paced at rate_hz, each row's motion message after
    its wrench; sent_at[stamp_ns] = perf_counter."""
    t0_row = rows[0][0]
    start = time.perf_counter()
    period = 1.0 / rate_hz
    behind_max = 0.0
    for k, (t, fx, fy, fz, tx, ty, tz) in enumerate(rows):
        due = start + k * period
        now = time.perf_counter()
        if due > now:
            time.sleep(due - now)
        else:
            behind_max = max(behind_max, now - due)
        ns = base_ns + round((t - t0_row) * 1e9)
        msg = m.WrenchStamped(
            header=m.Header(stamp=m.stamp_of(ns), frame_id=frame_id),
            wrench=m.Wrench(force=m.Vector3(fx, fy, fz), torque=m.Vector3(tx, ty, tz)),
        )
        writer.write(msg)
        sent_at[ns] = time.perf_counter()
        if motion != "none":
            for key, message in motion_messages(motion, m.stamp_of(ns), frame_id, motion_rows[k]):
                motion_writers[key].write(message)
    return time.perf_counter() - start, behind_max


def start_ftloc(ftloc, extra, limit_secs):
    """ftloc ros2 on loopback; --duration bounds it should this script die."""
    cmd = [ftloc, "ros2", "--localhost-only", "--format", "jsonl", "--duration", str(limit_secs)] + extra
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def stop_ftloc(proc, timeout_s=15):
    proc.send_signal(signal.SIGINT)
    try:
        out, err = proc.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        proc.kill()
        out, err = proc.communicate()
        err += "\n(killed: no exit within %s s of SIGINT)" % timeout_s
    lines = [json.loads(line) for line in out.splitlines() if line.strip()]
    contacts = [x for x in lines if "summary" not in x]
    summary = next((x["summary"] for x in lines if "summary" in x), None)
    return contacts, summary, proc.returncode, err


def replay(ftloc, csv_path, payload=None):
    extra = ["--payload", payload] if payload else []
    out = subprocess.run(
        [ftloc, "live", "--replay", csv_path, "--speed", "0", "--format", "jsonl"] + extra,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return [x for x in map(json.loads, out.splitlines()) if "summary" not in x]


def inv3(a):
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a
    det = a00 * (a11 * a22 - a12 * a21) - a01 * (a10 * a22 - a12 * a20) + a02 * (a10 * a21 - a11 * a20)
    adj = [
        [a11 * a22 - a12 * a21, a02 * a21 - a01 * a22, a01 * a12 - a02 * a11],
        [a12 * a20 - a10 * a22, a00 * a22 - a02 * a20, a02 * a10 - a00 * a12],
        [a10 * a21 - a11 * a20, a01 * a20 - a00 * a21, a00 * a11 - a01 * a10],
    ]
    return [[x / det for x in row] for row in adj]


def mahalanobis2(p, q, cov):
    d = [p[i] - q[i] for i in range(3)]
    ci = inv3(cov)
    return sum(d[i] * ci[i][j] * d[j] for i in range(3) for j in range(3))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ftloc", required=True)
    ap.add_argument("--csv", required=True)
    ap.add_argument("--truth", help="the simulator's truth.json, for the check against the truth")
    ap.add_argument("--rate", type=float, default=1000.0, help="publishing rate (Hz)")
    ap.add_argument("--base-ns", type=int, default=1_767_225_600_000_000_000, help="stamp of the first row (ns)")
    ap.add_argument("--frame-id", default="ft_sensor_link")
    ap.add_argument("--topic", default="/force_torque_sensor_broadcaster/wrench")
    ap.add_argument("--ftloc-topic", action="store_true", help="pass --topic to ftloc (else it picks the default)")
    ap.add_argument("--domain", type=int, default=0, help="the peer's DDS domain")
    ap.add_argument("--ftloc-domain", type=int, help="ROS_DOMAIN_ID for ftloc (default: --domain)")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds to wait for matching and for the contacts")
    ap.add_argument("--motion", choices=sorted(MOTION_COLUMNS), default="none",
                    help="also publish the sensor's motion from the CSV's columns (needs --payload)")
    ap.add_argument("--payload", help="the payload JSON for ftloc --payload")
    args = ap.parse_args()
    if (args.motion == "none") != (args.payload is None):
        ap.error("--motion and --payload go together")
    names = net_interfaces()
    if names != ["lo"]:
        print(json.dumps({"setup": "interfaces %s: run inside a network namespace holding only lo" % names}))
        sys.exit(3)

    failures = []
    report = {"failures": failures}

    def check(ok, what):
        if not ok:
            failures.append(what)
        return ok

    rows, motion_rows = read_csv(args.csv, args.motion)
    reference_csv = args.csv
    located = None
    if args.motion != "none":
        # The references see exactly the columns ftloc gets over DDS.
        reference_csv = os.path.join(tempfile.mkdtemp(prefix="ftloc-peer-"), "sent.csv")
        write_csv(reference_csv, rows, motion_rows, args.motion)
        located = locate(args.ftloc, reference_csv, args.payload)
    expected = replay(args.ftloc, reference_csv, args.payload)
    report["expected_contacts"] = len(expected)

    env_extra = ["--topic", args.topic] if args.ftloc_topic else []
    env_extra += {
        "none": [],
        "imu": ["--imu-topic", IMU_TOPIC],
        "pose": ["--pose-topic", POSE_TOPIC],
        "tf": ["--world-frame", WORLD_FRAME],
    }[args.motion]
    if args.payload:
        env_extra += ["--payload", args.payload]
    os.environ["ROS_DOMAIN_ID"] = str(args.domain if args.ftloc_domain is None else args.ftloc_domain)
    limit = 3 * args.timeout + 2 * len(rows) / args.rate + 10
    proc = start_ftloc(args.ftloc, env_extra, limit)
    try:
        run_checks(args, (rows, motion_rows), (expected, located), proc, report, check, failures)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def locate(ftloc, csv_path, payload):
    """`ftloc locate --payload` on the CSV: the batch reference."""
    out = subprocess.run(
        [ftloc, "locate", csv_path, "--payload", payload, "--format", "json"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return json.loads(out)["contacts"]


def run_checks(args, rows, expected, proc, report, check, failures):
    rows, motion_rows = rows
    expected, located = expected
    dp, writer, readers, motion_writers = participant_and_entities(args.domain, args.topic, args.motion, args.frame_id)
    collector = Collector(readers)
    collector.start()
    t_match = time.perf_counter()
    if not wait_matched(writer, readers, args.timeout, list(motion_writers.values())):
        contacts, summary, rc, err = stop_ftloc(proc)
        report.update(
            setup="no match with ftloc within %s s" % args.timeout, summary=summary, ftloc_exit=rc, ftloc_stderr=err[-2000:]
        )
        print(json.dumps(report))
        sys.exit(3)
    report["match_secs"] = time.perf_counter() - t_match
    time.sleep(0.3)  # discovery of the reverse paths settles
    sent_at = {}
    report["publish_secs"], report["publish_behind_max_secs"] = publish(
        writer, rows, args.rate, args.base_ns, args.frame_id, sent_at, args.motion, motion_rows, motion_writers
    )
    deadline = time.monotonic() + args.timeout
    while time.monotonic() < deadline and min(collector.count(k) for k in ("contact", "markers")) < len(expected):
        time.sleep(0.05)
    time.sleep(0.2)
    collector.stop = True
    collector.join()
    contacts, summary, rc, err = stop_ftloc(proc)
    report.update(ftloc_exit=rc, summary=summary, ftloc_stderr=err[-2000:])

    got = collector.got
    report["received"] = {k: len(v) for k, v in got.items()}
    check(rc == 0, "ftloc exit status %s (stderr: %s)" % (rc, err.strip()[-500:]))
    check(summary is not None, "no summary line")
    if summary is not None:
        check(summary.get("stopped") == "interrupted", "summary.stopped = %r, want interrupted" % summary.get("stopped"))
        check(summary.get("received") == len(rows), "summary.received %s of %s" % (summary.get("received"), len(rows)))
        check(summary.get("lost") == 0, "summary.lost = %s" % summary.get("lost"))
        check(summary.get("frame_id") == args.frame_id, "summary.frame_id = %r" % summary.get("frame_id"))
        check(summary.get("topic") == args.topic, "summary.topic = %r" % summary.get("topic"))
        if args.motion != "none":
            mo = summary.get("motion") or {}
            report["motion_summary"] = mo
            received = {"imu": "imu_received", "pose": "pose_received", "tf": "tf_received"}[args.motion]
            sent = len(rows) + (1 if args.motion == "tf" else 0)  # and the one /tf_static
            # Best effort, as sensor drivers publish: on a loaded machine a
            # message may be dropped; allow 0.1 % (then the points are
            # compared with the replay less tightly, below).
            motion_got = mo.get(received) or 0
            report["motion_lost"] = sent - motion_got
            check(sent - max(2, sent // 1000) <= motion_got <= sent,
                  "summary.motion.%s = %s of %s" % (received, mo.get(received), sent))
            check(mo.get("without_imu") == 0 and mo.get("without_pose") == 0 and mo.get("uncompensated") == 0,
                  "samples without their motion: %s" % mo)
            check(mo.get("malformed") == 0, "summary.motion.malformed = %s" % mo.get("malformed"))
            if args.motion == "tf":
                chain = "%s → %s → %s" % (WORLD_FRAME, BASE_FRAME, args.frame_id)
                check(mo.get("tf_chain") == "chain " + chain, "summary.motion.tf_chain = %r" % mo.get("tf_chain"))
    check(len(contacts) == len(expected), "%d contacts on stdout, ftloc live --replay finds %d" % (len(contacts), len(expected)))

    truth = None
    if args.truth:
        with open(args.truth) as f:
            truth = [(e["t_start"], e["t_end"], e["point_in_sensor"]) for e in json.load(f)["events"]
                     if e.get("kind") != "motion" and e.get("point_in_sensor") is not None]

    def overlapping(items, c):
        """The item whose span overlaps the contact's most."""
        best, best_overlap = None, 0.0
        for a, b, value in items:
            overlap = min(b, c["t_end"]) - max(a, c["t_start"])
            if overlap > best_overlap:
                best, best_overlap = value, overlap
        return best

    by_stamp = {name: {m.ns_of(s.header.stamp if name != "markers" else s.markers[0].header.stamp): (at, s)
                       for at, s in got[name] if name != "markers" or s.markers}
                for name in got}
    latencies = []
    per_contact = []
    for k, (c, e) in enumerate(zip(contacts, expected), start=1):
        rec = {"index": k, "t_end": c["t_end"]}
        per_contact.append(rec)
        check(abs(c["t_start"] - e["t_start"]) < 1e-6 and abs(c["t_end"] - e["t_end"]) < 1e-6,
              "contact %d: times %s..%s, replay %s..%s" % (k, c["t_start"], c["t_end"], e["t_start"], e["t_end"]))
        stamp = args.base_ns + round(c["t_end"] * 1e9)
        if c["point"] is None:
            check(e["point"] is None, "contact %d: not observable here, observable in the replay" % k)
            continue
        std = c["std"]
        diff = [abs(c["point"][i] - e["point"][i]) / std[i] for i in range(3)]
        rec["point"] = c["point"]
        rec["vs_replay_in_std"] = max(diff)
        # A lost motion message is interpolated over: a small change.
        tolerance = 1e-3 if not report.get("motion_lost") else 0.1
        check(max(diff) < tolerance, "contact %d: point %s, replay %s" % (k, c["point"], e["point"]))
        true_point = overlapping(truth, c) if truth is not None else None
        if true_point is not None:
            rec["truth_d2"] = mahalanobis2(c["point"], true_point, c["covariance"])
            err = math.dist(c["point"], true_point)
            rec["truth_error_m"] = err
            check(err < GROSS_ERROR_M, "contact %d: %.4f m from the truth %s" % (k, err, true_point))
        if located is not None:
            batch = overlapping([(x["t_start"], x["t_end"], x) for x in located if x["point"]], c)
            if check(batch is not None, "contact %d at %s..%s: locate --payload finds none there" % (k, c["t_start"], c["t_end"])):
                z = max(abs(c["point"][i] - batch["point"][i]) / math.hypot(c["std"][i], batch["std"][i]) for i in range(3))
                rec["vs_locate_in_std"] = z
                check(z < 3.0, "contact %d: point %s, locate --payload %s (%.1f sd)" % (k, c["point"], batch["point"], z))
        # PointStamped
        hit = by_stamp["contact"].get(stamp)
        if check(hit is not None, "contact %d: no PointStamped stamped %d" % (k, stamp)):
            at, ps = hit
            latencies.append(at - sent_at[stamp])
            rec["latency_secs"] = at - sent_at[stamp]
            check(ps.header.frame_id == args.frame_id, "contact %d: PointStamped frame %r" % (k, ps.header.frame_id))
            p = [ps.point.x, ps.point.y, ps.point.z]
            check(p == c["point"], "contact %d: PointStamped %s, JSON %s" % (k, p, c["point"]))
        # PoseWithCovarianceStamped
        hit = by_stamp["pose"].get(stamp)
        if check(hit is not None, "contact %d: no PoseWithCovarianceStamped stamped %d" % (k, stamp)):
            _, pw = hit
            pos = pw.pose.pose.position
            q = pw.pose.pose.orientation
            cov = list(pw.pose.covariance)
            check([pos.x, pos.y, pos.z] == c["point"], "contact %d: pose position" % k)
            check((q.x, q.y, q.z, q.w) == (0.0, 0.0, 0.0, 1.0), "contact %d: pose orientation not identity" % k)
            block = [[cov[i * 6 + j] for j in range(3)] for i in range(3)]
            check(block == c["covariance"], "contact %d: pose covariance %s, JSON %s" % (k, block, c["covariance"]))
            check(all(cov[i * 6 + i] == UNKNOWN_VARIANCE for i in range(3, 6)), "contact %d: rotational variances" % k)
            off = [cov[i * 6 + j] for i in range(6) for j in range(6) if (i >= 3 or j >= 3) and i != j]
            check(all(x == 0.0 for x in off), "contact %d: rotational covariances not zero" % k)
        # MarkerArray
        hit = by_stamp["markers"].get(stamp)
        if check(hit is not None, "contact %d: no MarkerArray stamped %d" % (k, stamp)):
            _, ma = hit
            ns = {mk.ns: mk for mk in ma.markers}
            rec["markers"] = sorted(ns)
            for need in ("contact_point", "uncertainty_3sigma", "line_of_action", "force", "label"):
                check(need in ns, "contact %d: no %s marker (got %s)" % (k, need, sorted(ns)))
            check(all(mk.id == k and mk.header.frame_id == args.frame_id for mk in ma.markers),
                  "contact %d: marker ids/frames %s" % (k, [(mk.id, mk.header.frame_id) for mk in ma.markers]))
            if "contact_point" in ns:
                cp = ns["contact_point"].pose.position
                check([cp.x, cp.y, cp.z] == c["point"], "contact %d: contact_point marker position" % k)
            if "uncertainty_3sigma" in ns:
                s = ns["uncertainty_3sigma"].scale
                # The ellipsoid's diameters are 6 sqrt(eigenvalues): their squares sum to 36 tr(cov).
                tr = sum(c["covariance"][i][i] for i in range(3))
                check(abs((s.x ** 2 + s.y ** 2 + s.z ** 2) / 36.0 - tr) <= 1e-9 * tr + 1e-20,
                      "contact %d: ellipsoid %s against trace %s" % (k, (s.x, s.y, s.z), tr))
            if "label" in ns:
                check(ns["label"].text.startswith("contact %d " % k), "contact %d: label %r" % (k, ns["label"].text))
    # Running estimates: only inside a contact, at most --running-rate (10 Hz) of wall time.
    running = got["running"]
    report["running_estimates"] = len(running)
    check(len(running) > 0, "no running estimate on /ftloc/running/contact_pose")
    spans = [(args.base_ns + round(c["t_start"] * 1e9), args.base_ns + round(c["t_end"] * 1e9)) for c in contacts]
    # The detector holds a contact open for its debounce (min_quiet_secs,
    # 15 ms) after the last active sample, and the reported t_end may be
    # refined back from there: running estimates may come up to 50 ms later.
    debounce_ns = 50_000_000
    for at, pw in running:
        ns = m.ns_of(pw.header.stamp)
        check(any(a <= ns <= b + debounce_ns for a, b in spans), "running estimate stamped %d outside every contact" % ns)
        check(pw.header.frame_id == args.frame_id, "running estimate frame %r" % pw.header.frame_id)
    # At most 10 a second of wall time (the rate limit); the log is played in
    # real time, so a contact of d seconds gets at most 10 d + 1 of them (+1
    # for the jitter of the sample that triggers each).
    for (a, b), c in zip(spans, contacts):
        n = sum(1 for _, pw in running if a <= m.ns_of(pw.header.stamp) <= b + debounce_ns)
        log_rate = (len(rows) - 1) / (rows[-1][0] - rows[0][0])
        limit = 10 * (c["t_end"] - c["t_start"]) * log_rate / args.rate + 2
        check(n <= limit, "%d running estimates in a contact of %.3f s (at most %.0f)" % (n, c["t_end"] - c["t_start"], limit))
    report["contacts"] = per_contact
    if latencies:
        report["latency_secs"] = {"min": min(latencies), "max": max(latencies), "mean": sum(latencies) / len(latencies)}
    del dp
    print(json.dumps(report))
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
