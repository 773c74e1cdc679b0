#!/usr/bin/env python3
"""Independent logs of a MOVING robot wrist with its truth, and a harness that checks `ftloc` on them.

The evidence for issue 13 (gravity and inertia removed from motion data, the payload identified from free
motion) that does not rest on ftloc's simulator: the wrist's motion, its rigid-body physics (Newton-Euler in
the world frame, written here from scratch), the IMU and pose streams and the noise are this file's alone,
Python's standard library only (no numpy). The contact model, the sensor noise and the matching and bound
helpers are those of scripts/indep_logs.py (the still-wrist generator, imported), so the two harnesses judge
alike.

    indep_motion.py gen SCENARIO --seed N --out DIR
    indep_motion.py check SCENARIO (--seed N | --seeds 1,2) --ftloc PATH [--method M] [--keep DIR] [--only NAMES]
                          [--calibrate-args ARGS] [--locate-args ARGS]
    indep_motion.py table --ftloc PATH [--method M] [--seeds 1,2,3] [--scenarios A,B]
    indep_motion.py selftest [SCENARIO...] [--seed N]
    indep_motion.py list

`gen` writes DIR/wrench.csv, DIR/truth.json and DIR/payload.json (the true payload, in the payload JSON of
CONTRACT.md, with its inertia). `check` generates into a temporary folder (DIR with --keep, which also keeps
ftloc's JSON; --calibrate-args passes more arguments to `ftloc calibrate`, for studies), runs ftloc, prints a table and the scenario's criteria, and exits 0 when every criterion holds
(or every one named by --only), 1 naming the failing ones, 2 on a usage error. `table` runs `check` for every
scenario and seed and prints Markdown summary tables. `selftest` checks the generator itself: its kinematics
and Newton-Euler against finite differences of the pose and of the tool's momenta, and oracle estimators
(that know the bias and the payload) against the truth's bounds, so that the criteria are attainable.

Same scenario and seed give the same bytes: every random draw comes from a `random.Random` seeded with the
string "indep-motion/FAMILY/SEED/STREAM" (streams layout, sensor, noise, imu, pose, mc). FAMILY is the
scenario's name, except that `moving-contacts-pose` shares the family `moving-contacts` (and
`free-motion-pose` the family `free-motion`): the same motion, payload, contacts and wrench noise, byte for
byte the same wrench columns, only the motion columns differ. A paired comparison of IMU and pose.

Physics
=======
Frames: the world W (z up, gravity g_w = (0, 0, -9.80665) m/s^2) and the sensor S, fixed to the tool, whose
pose is world_from_sensor: origin p(t) (m, world) and rotation R(t) (q(t) as a unit quaternion, qw first).

Orientation: a product of exponentials (closed form),

    R(t) = R0 Rot(k1, th1(t)) Rot(k2, th2(t)) Rot(k3, th3(t)),

R0 the tool hanging down (gravity along +z of S, tilted up to 30 degrees), k1, k2, k3 a random orthonormal
triad (each axis in the frame of the factors before it), and each angle th_j(t) a chain of minimum-jerk
segments th_j += D (10 tau^3 - 15 tau^4 + 6 tau^5), tau = (t - t_s)/T. The factors' segments overlap in
time, so the axis of rotation wanders within a move and the angular acceleration is not parallel to the
angular velocity. The body rates follow from the product by a recursion from the right (S_j = A_j S_{j+1},
A_j = Rot(k_j, th_j)):

    w_j = S_{j+1}^T k_j th_j' + w_{j+1}
    al_j = S_{j+1}^T k_j th_j'' - w_{j+1} x (S_{j+1}^T k_j th_j') + al_{j+1}

(w = w_1, al = al_1, in S). Position: p(t) = p0 + the same kind of minimum-jerk chains per world axis, whose
second derivative a(t) is closed form.

Tool: mass m in [1, 1.5] kg, centre of mass c at 50-90 mm from the sensor origin within 20 degrees of +z;
inertia about the centre of mass I_c, that of a solid box of sides in [0.06, 0.16] m, turned by a random
rotation (a full tensor in sensor axes, positive definite, triangle inequalities hold).

Newton-Euler, in the world frame: r_c = R c, w_w = R w, al_w = R al,

    a_c = a + al_w x r_c + w_w x (w_w x r_c)            (the centre of mass's acceleration)
    tau_c = I_w al_w + w_w x (I_w w_w),  I_w = R I_c R^T  (the rate of the angular momentum about it)

The sensor holds the tool: it exerts F_s, M_s (at its origin) with m a_c = F_s + m g_w + sum F_k and
tau_c = M_s + (0 - r_c) x F_s + sum (r_k - r_c) x F_k. The reading is the wrench the environment exerts on
the tool (CONTRACT.md), the opposite of the sensor's: at rest the tool's weight reads m g, pointing down in
the world. With no contact

    f_w = m (g_w - a_c),   tau_w = r_c x f_w - tau_c         (world axes, torque about the sensor origin)

and in S: f = R^T f_w + f_b + sum_k F_k + n_f, tau = R^T tau_w + tau_b + sum_k p_k x F_k + n_m, F_k the contact
forces and p_k their points in S (the contact model of indep_logs.py: a point fixed on the tool, the force
turning 20-35 degrees; during a move too: something moving with the tool touches it), f_b, tau_b the
sensor's biases (constant), n white Gaussian noise (ATI Mini45 at 1 kHz: force sd 0.06 N, torque sd
0.0012 N*m per axis, each scaled by a factor in [0.9, 1.1]). `selftest` checks a_c and tau_c against second
differences of the centre of mass's world position and first differences of I_w w_w, with w_w itself from
differences of the quaternion, and the IMU against differences of the pose.

Motion columns (CONTRACT.md):

* IMU at the sensor origin, sensor frame: accelerometer ax,ay,az = R^T (a - g_w) + n_a (specific force,
  +9.81 upward at rest), n_a white with sd 0.03 m/s^2 per axis; gyro wx,wy,wz = w + n_w, sd 0.005 rad/s per
  axis (each scaled by a factor in [0.9, 1.1]; a MEMS IMU like the BMI088 at 1 kHz: 175 ug/sqrt(Hz) and
  0.014 deg/s/sqrt(Hz) over a 400 Hz band). No IMU bias, no misalignment.
* Pose px,py,pz (m) with qw,qx,qy,qz (world_from_sensor): p + n_p, n_p white with sd 2 um per axis, and
  q (x) exp(d/2), d white with sd 1e-5 rad per axis (a controller's pose from joint encoders).

Scenarios
=========
* free-motion: 20 s, no contact: 1 s at rest, then chains of minimum-jerk segments on all three angles
  (0.6-1.4 s each, 10-45 degree steps to targets within +-50 degrees, peak angular acceleration at most
  10 rad/s^2, up to 0.2 s between segments) and on the three position axes (0.6-1.4 s, targets within
  +-0.2 m, peak acceleration at most 4 m/s^2), overlapping, to 0.5 s before the end (at rest). Columns: pose
  and IMU. Truth: the payload.
* free-motion-pose: the same log with the pose columns only.
* free-translation: free-motion with no rotation (R = R0 throughout): the inertia is not excited.
* moving-contacts: 8 moves of 0.8-1.5 s (each a 0.1-0.4 m translation on one minimum-jerk segment and three
  staggered minimum-jerk rotations of 10-35 degrees, one per angle, each over 70-100 % of the move); 9
  contacts at rest (0.25-0.4 s) before, between and after the moves with 30-300 ms of rest on each side of
  a move; during every other move (4) a contact of 0.25-0.4 s that starts 0.15 T or more after the move's
  start and ends 0.15 T or more before its end. Columns: pose and IMU.
* moving-contacts-pose: the same log with the pose columns only (no IMU).

truth.json
==========
    {
      "generator": "scripts/indep_motion.py", "format_version": 1,
      "scenario", "seed", "description", "sample_rate_hz", "t0_s", "samples", "duration_s",
      "columns": [names in the CSV, in order],
      "noise": {"force_sd_n": [3], "torque_sd_nm": [3], "model"},
      "imu": {"accel_sd_mps2": [3], "gyro_sd_radps": [3], "model"} | null,
      "pose_noise": {"position_sd_m": [3], "orientation_sd_rad": [3], "model"} | null,
      "bias": {"force_n": [3], "torque_nm": [3]},
      "payload": the payload JSON (mass_kg, com_m, inertia_kgm2, force_bias_n, torque_bias_nm, gravity_world),
      "tool": {"mass_kg", "com_m", "inertia_kgm2", "principal_moments_kgm2", "box_sides_m"},
      "motion": {"q0": [4], "axes": [[3] x 3], "p0_m": [3], "angle_segments": [[[t_s, T, delta_rad], ...] x 3],
                 "position_segments": [[[t_s, T, delta_m], ...] x 3]},
      "excitation": {"peak_angular_velocity_radps", "rms_angular_acceleration_radps2",
                     "peak_angular_acceleration_radps2", "peak_linear_acceleration_mps2",
                     "gravity_direction_span_deg" (the largest angle between two gravity directions in S)},
      "calibration_bound": {"mass_kg", "com_m": [3], "inertia_kgm2": [[3],[3],[3]] | null, "force_bias_n": [3],
                            "torque_bias_nm": [3]} (free-motion scenarios: the Cramer-Rao sd of each
                            parameter for an estimator that knows the motion exactly, from every sample;
                            inertia null when the motion does not excite it),
      "bound_noise": what the contacts' Cramer-Rao covariance counts,
      "spikes": {"count": 0, "samples": []},
      "contacts": [                                       (time order)
        {"index", "kind": "contact" | "motion", "t_start", "t_end", "point": [3] | null,
         "samples_in_log", "spikes": 0, "open_at_start": false,
         kind contact: "peak_force_n", "turn_deg", "wander_deg", "rise_s", "fall_s", "mean_direction",
             "crlb_covariance": [[3],[3],[3]] (m^2), "crlb_std_m": [3], "during_motion" (the index of the move
             it happens in; absent at rest);
         kind motion: "duration_s", "displacement_m": [3], "rotation_deg": [3] (per angle),
             "peak_angular_velocity_radps", "peak_angular_acceleration_radps2", "peak_linear_acceleration_mps2",
             "peak_dynamic_force_n" (max |m a_c|), "peak_gravity_change_n" (max |m (g(t) - g(t_start))| in S),
             "peak_rotational_torque_nm" (max |I_c al + w x I_c w|)}
      ]
    }

The Cramer-Rao covariance of a contact is the known-payload bound over its samples in the log: C = I^-1,
I = sum_i [f_i]x^T W [f_i]x over its true forces, W = (A S A^T)^-1, A = [-[p]x, I], S the 6x6 covariance of
the compensated wrench's noise per sample: the sensor's, plus (IMU scenarios) the accelerometer's through the
payload, e_f = n_f + m n_a, e_m = n_m + m c x n_a (so S_ff = S_f + m^2 S_a, S_fm = m^2 S_a [c]x^T,
S_mm = S_m + m^2 [c]x S_a [c]x^T). Not counted: the gyro's noise (through w x (w x c) and w x I w: 2e-3 N at
most, 3 % of the force sd) and that of the derivatives ftloc takes (angular acceleration from the gyro, all
of it from the pose: 2e-6 m of position noise through a 50 ms Savitzky-Golay second derivative gives
3e-3 m/s^2, 4e-3 N), which a derivative's zero gain at low frequencies makes smaller still in the fit.
It is the bound of an estimator that knows the biases and the payload, not the motion: the pose scenarios'
bound is the sensor's alone.

Criteria of `check`, and where their numbers come from
======================================================
moving-contacts, moving-contacts-pose: `ftloc locate wrench.csv --payload payload.json --format json
[--method M]`; matching by time overlap of the closed intervals, as indep_logs.py.
* found once: every truth contact overlaps exactly one reported contact.
* no merges: no report overlaps two truth contacts, or a contact and a move it does not happen in.
* no events in free motion: no report overlaps only moves (with the payload's gravito-inertial wrench
  removed, a move without contact is quiet: issue 13, item 4).
* no spurious events: no report overlaps no truth item.
* located within 1.5x: each contact matched one-to-one (at rest or during a move) is observable and its error
  e is covered by its reported covariance inflated by 1.5^2 (issue 13, item 4: "within 1.5x its bound"):
  NEES / 1.5^2 = e^T (1.5^2 C)^-1 e under the chi-square(3) quantile at 1 - 1e-3/N and every |e_i| / (1.5 sd_i)
  under the Gaussian two-sided quantile at 1 - 1e-3/(3N), N the contacts in the log (family-wise 1e-3, the
  bounds of indep_logs.py: 21.66 and 4.21 for 13 contacts). No flag excuses a miss, and a contact reported not
  observable is a miss (the truth is observable: turns of 20-35 degrees). Printed as well (not criteria):
  the raw NEES, and the efficiency median_k |e_k| / m_k against the contacts' Cramer-Rao bound (m_k the
  median of |z|, z ~ N(0, C_k)), with the reported sd against the bound's.
free-motion, free-motion-pose: `ftloc calibrate wrench.csv --format json`.
* calibrate: exits 0 with a payload JSON.
* mass within 0.5 %, centre of mass within 0.5 mm (|c - c_true|; issue 13, item 4).
* inertia within 4 sd: each of the six distinct elements of I_c within 4 of its reported sd.
* biases within 4 sd: each axis of f_b and tau_b within 4 of its reported sd (with the inertia, 12 tests:
  an honest Gaussian estimate breaks one with p = 8e-4).
* no events (locate): `ftloc locate wrench.csv --payload payload.json --format json` (the true payload)
  reports no contact.
free-translation: the same, but "inertia null": the motion has no rotation, so inertia_kgm2 must be null
(JSON null: not identified, never a made-up number), with mass, centre of mass and biases held as above.
"""

from __future__ import annotations

import argparse
import bisect
import json
import math
import os
import random
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import indep_logs as il  # noqa: E402  (the still-wrist generator: contacts, sensor, matching, bounds)
from indep_logs import (  # noqa: E402
    cross,
    dot,
    inv3,
    madd,
    mmul,
    mtrans,
    mvec,
    norm,
    quad_form,
    skew,
    unit,
    vscale,
    vsub,
)

FORMAT_VERSION = 1
RATE_HZ = il.RATE_HZ
GRAVITY_WORLD = (0.0, 0.0, -il.GRAVITY_MPS2)
ACCEL_SD_MPS2 = 0.03
GYRO_SD_RADPS = 0.005
POSITION_SD_M = 2e-6
ORIENTATION_SD_RAD = 1e-5
INFLATION = 1.5  # issue 13, item 4: "every contact within 1.5x its bound"
CALIBRATION_SD_LIMIT = 4.0
MASS_TOLERANCE = 0.005
COM_TOLERANCE_M = 0.0005
LEAD_S = 1.0
TAIL_S = 0.8
FREE_DURATION_S = 20.0
FREE_REST_END_S = 0.5
MOVES = 8
MAX_ANGULAR_ACCEL = 10.0  # rad/s^2, free motion
MAX_LINEAR_ACCEL = 4.0  # m/s^2, free motion
SJ = 10.0 / math.sqrt(3.0)  # peak |x''| T^2 / |D| of a minimum-jerk segment (5.7735)

# ----------------------------------------------------------------------------
# Quaternions (w, x, y, z) and small vector helpers
# ----------------------------------------------------------------------------


def vadd(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    )


def qconj(q):
    return (q[0], -q[1], -q[2], -q[3])


def qaxis(axis, angle):
    s = math.sin(0.5 * angle)
    return (math.cos(0.5 * angle), s * axis[0], s * axis[1], s * axis[2])


def qexp(v):
    """exp of the rotation vector v (rad) as a unit quaternion."""
    angle = norm(v)
    if angle < 1e-300:
        return (1.0, 0.0, 0.0, 0.0)
    return qaxis(vscale(1.0 / angle, v), angle)


def qmatrix(q):
    """The rotation matrix (rows) of the unit quaternion q."""
    w, x, y, z = q
    return (
        (1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
        (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
        (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)),
    )


def rmul(r, v):
    return (
        r[0][0] * v[0] + r[0][1] * v[1] + r[0][2] * v[2],
        r[1][0] * v[0] + r[1][1] * v[1] + r[1][2] * v[2],
        r[2][0] * v[0] + r[2][1] * v[1] + r[2][2] * v[2],
    )


def rtmul(r, v):
    """R^T v."""
    return (
        r[0][0] * v[0] + r[1][0] * v[1] + r[2][0] * v[2],
        r[0][1] * v[0] + r[1][1] * v[1] + r[2][1] * v[2],
        r[0][2] * v[0] + r[1][2] * v[1] + r[2][2] * v[2],
    )


def qrot_inv(q, v):
    """q* v q: v in the rotated frame's coordinates (R^T v)."""
    return rtmul(qmatrix(q), v)


def random_quaternion(rng):
    """Uniform on SO(3) (Shoemake)."""
    u1, u2, u3 = rng.random(), rng.random(), rng.random()
    a, b = math.sqrt(1 - u1), math.sqrt(u1)
    return (
        b * math.cos(2 * math.pi * u3),
        a * math.sin(2 * math.pi * u2),
        a * math.cos(2 * math.pi * u2),
        b * math.sin(2 * math.pi * u3),
    )


def angle_between(a, b):
    return math.degrees(math.atan2(norm(cross(a, b)), dot(a, b)))


# ----------------------------------------------------------------------------
# Motion: minimum-jerk chains and the wrist's trajectory
# ----------------------------------------------------------------------------


def min_jerk_parts(tau):
    """(s, s', s'') of s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 in tau."""
    t2 = tau * tau
    return (
        tau * t2 * (10.0 - 15.0 * tau + 6.0 * t2),
        30.0 * t2 - 60.0 * t2 * tau + 30.0 * t2 * t2,
        60.0 * tau - 180.0 * t2 + 120.0 * t2 * tau,
    )


class Chain:
    """A scalar path: a start value plus minimum-jerk segments (t_s, T, delta) that do not overlap."""

    def __init__(self, start=0.0):
        self.start = start
        self.segments = []  # (t_s, T, delta), time order
        self._starts = []
        self._before = []  # the value at each segment's start

    def add(self, t_s, duration, delta):
        if self.segments:
            last = self.segments[-1]
            assert t_s >= last[0] + last[1] - 1e-12, 'segments of a chain must not overlap'
        before = self.end_value()
        self.segments.append((t_s, duration, delta))
        self._starts.append(t_s)
        self._before.append(before)

    def end_value(self):
        return self.start + sum(d for _, _, d in self.segments)

    def end_time(self):
        return self.segments[-1][0] + self.segments[-1][1] if self.segments else -math.inf

    def eval(self, t):
        """(x, x', x'') at t."""
        i = bisect.bisect_right(self._starts, t) - 1
        if i < 0:
            return self.start, 0.0, 0.0
        t_s, duration, delta = self.segments[i]
        tau = (t - t_s) / duration
        if tau >= 1.0:
            return self._before[i] + delta, 0.0, 0.0
        s, ds, dds = min_jerk_parts(tau)
        return self._before[i] + delta * s, delta * ds / duration, delta * dds / (duration * duration)


class Trajectory:
    """The sensor's pose world_from_sensor: R(t) = R0 Rot(k1, th1) Rot(k2, th2) Rot(k3, th3), p(t) = p0 + chains."""

    def __init__(self, q0, axes, p0):
        self.q0 = q0
        self.axes = axes
        self.angles = [Chain() for _ in range(3)]
        self.p0 = p0
        self.position = [Chain(p0[i]) for i in range(3)]

    def state(self, t):
        """(q, p, a, w, al): the orientation, the origin's world position and acceleration, and the body
        angular velocity and acceleration (in S)."""
        ths = [c.eval(t) for c in self.angles]
        factors = [qaxis(k, th[0]) for k, th in zip(self.axes, ths)]
        # body rates by the recursion from the right (module docstring)
        w = (0.0, 0.0, 0.0)
        al = (0.0, 0.0, 0.0)
        suffix = (1.0, 0.0, 0.0, 0.0)
        for j in (2, 1, 0):
            _, d1, d2 = ths[j]
            if d1 != 0.0 or d2 != 0.0:
                v = qrot_inv(suffix, self.axes[j])
                vd = vscale(d1, v)
                al = vadd(vsub(vscale(d2, v), cross(w, vd)), al)
                w = vadd(vd, w)
            suffix = qmul(factors[j], suffix)
        q = qmul(self.q0, suffix)
        ps = [c.eval(t) for c in self.position]
        return q, tuple(x[0] for x in ps), tuple(x[2] for x in ps), w, al

    def pose(self, t):
        """(q, p) alone (for finite differences)."""
        q = self.q0
        for k, c in zip(self.axes, self.angles):
            q = qmul(q, qaxis(k, c.eval(t)[0]))
        return q, tuple(c.eval(t)[0] for c in self.position)


# ----------------------------------------------------------------------------
# The tool
# ----------------------------------------------------------------------------


class Tool:
    """Mass, centre of mass (S), inertia about the centre of mass (S axes): a solid box, turned."""

    def __init__(self, rng):
        self.mass_kg = rng.uniform(1.0, 1.5)
        self.com = vscale(rng.uniform(0.05, 0.09), il.random_in_cap(rng, (0.0, 0.0, 1.0), 20.0))
        sides = [rng.uniform(0.06, 0.16) for _ in range(3)]
        a, b, c = sides
        m = self.mass_kg
        self.principal = [m * (b * b + c * c) / 12.0, m * (a * a + c * c) / 12.0, m * (a * a + b * b) / 12.0]
        self.sides = sides
        r = qmatrix(random_quaternion(rng))
        self.inertia = mmul(mmul([list(row) for row in r], il.diag(self.principal)), mtrans([list(row) for row in r]))
        # exactly symmetric
        self.inertia = [[0.5 * (self.inertia[i][j] + self.inertia[j][i]) for j in range(3)] for i in range(3)]

    def inertia_times(self, v):
        return mvec(self.inertia, v)


def sensor_frame_wrench(tool, gamma, w, al):
    """The payload's wrench in S for the kinematics (gamma = g - a in S, w, al), no bias: the textbook
    sensor-frame form, used by the oracles (the generator itself works in the world frame)."""
    c, m = tool.com, tool.mass_kg
    load = vscale(m, vsub(vsub(gamma, cross(al, c)), cross(w, cross(w, c))))
    torque = vsub(vsub(cross(c, load), tool.inertia_times(al)), cross(w, tool.inertia_times(w)))
    return load, torque


# ----------------------------------------------------------------------------
# Scenarios
# ----------------------------------------------------------------------------


class MoveItem:
    """A move of the wrist (a truth item of kind motion)."""

    kind = 'motion'

    def __init__(self, t_start, duration, displacement, rotations):
        self.t_start = t_start
        self.t_end = t_start + duration
        self.duration_s = duration
        self.displacement = displacement
        self.rotations = rotations  # radians per angle

    def truth(self):
        return {
            'kind': self.kind,
            't_start': self.t_start,
            't_end': self.t_end,
            'point': None,
            'duration_s': self.duration_s,
            'displacement_m': list(self.displacement),
            'rotation_deg': [math.degrees(r) for r in self.rotations],
        }


class Layout:
    def __init__(self):
        self.sources = []  # Contacts and MoveItems
        self.duration_s = 0.0
        self.imu = True
        self.pose = True
        self.calibration = False  # a free-motion log: truth carries the calibration bound


def initial_orientation(rng):
    """The tool hanging down: gravity along +z of S, tilted up to 30 degrees; a random turn about it."""
    down = qaxis((1.0, 0.0, 0.0), math.pi)  # S's z along the world's -z
    yaw = qaxis((0.0, 0.0, 1.0), rng.uniform(-math.pi, math.pi))
    tilt_axis = unit((math.cos(rng.uniform(0, 2 * math.pi)), math.sin(rng.uniform(0, 2 * math.pi)), 0.0))
    tilt = qaxis(tilt_axis, math.radians(30.0) * math.sqrt(rng.random()))
    return qmul(tilt, qmul(down, yaw))


def new_trajectory(rng):
    q0 = initial_orientation(rng)
    r = qmatrix(random_quaternion(rng))
    axes = [tuple(r[i][j] for i in range(3)) for j in range(3)]  # the columns: an orthonormal triad
    p0 = (rng.uniform(-0.1, 0.1), rng.uniform(0.3, 0.5), rng.uniform(0.2, 0.4))
    return Trajectory(q0, axes, p0)


def next_target(rng, current, limit, step_range):
    """A target within +-limit whose step from current lies in step_range (redrawn until it does)."""
    for _ in range(1000):
        target = rng.uniform(-limit, limit)
        if step_range[0] <= abs(target - current) <= step_range[1]:
            return target
    return current + math.copysign(step_range[0], -current if current else 1.0)


def fill_chain(rng, chain, t_begin, t_end, *, limit, step_range, duration_range, peak_second_derivative):
    """Back-to-back minimum-jerk segments on chain from t_begin to t_end (gaps of up to 0.2 s)."""
    t = t_begin + rng.uniform(0.0, 0.2)
    value = chain.end_value()
    while True:
        target = next_target(rng, value, limit, step_range)
        delta = target - value
        duration = max(rng.uniform(*duration_range), math.sqrt(SJ * abs(delta) / peak_second_derivative))
        if t + duration > t_end:
            break
        chain.add(t, duration, delta)
        value = target
        t += duration + rng.uniform(0.0, 0.2)


def scenario_free_motion(rng, layout, traj, tool, rotate=True):
    layout.calibration = True
    t_end = FREE_DURATION_S - FREE_REST_END_S
    if rotate:
        for chain in traj.angles:
            fill_chain(
                rng,
                chain,
                LEAD_S,
                t_end,
                limit=math.radians(50.0),
                step_range=(math.radians(10.0), math.radians(45.0)),
                duration_range=(0.6, 1.4),
                peak_second_derivative=MAX_ANGULAR_ACCEL,
            )
    for chain in traj.position:
        fill_chain(
            rng,
            chain,
            LEAD_S,
            t_end,
            limit=0.2,
            step_range=(0.05, 0.4),
            duration_range=(0.6, 1.4),
            peak_second_derivative=MAX_LINEAR_ACCEL,
        )
    chains = traj.angles + traj.position
    starts = [c.segments[0][0] for c in chains if c.segments]
    ends = [c.end_time() for c in chains if c.segments]
    disp = [c.end_value() - c.start for c in traj.position]
    rot = [c.end_value() for c in traj.angles]
    layout.sources.append(MoveItem(min(starts), max(ends) - min(starts), disp, rot))
    layout.duration_s = FREE_DURATION_S


def scenario_free_translation(rng, layout, traj, tool):
    scenario_free_motion(rng, layout, traj, tool, rotate=False)


def add_move(rng, traj, t_start, duration):
    """One move: a translation of 0.1-0.4 m (one segment over the move, turned back towards the start when
    it would leave 0.5 m of it) and three staggered rotations of 10-35 degrees (one per angle, each over
    70-100 % of the move, to targets within +-50 degrees)."""
    here = tuple(c.end_value() for c in traj.position)
    direction = il.random_in_cap(rng, (0.0, 0.0, 1.0), 180.0)
    length = rng.uniform(0.1, 0.4)
    d = vscale(length, direction)
    if norm(vsub(vadd(here, d), traj.p0)) > 0.5:
        d = vscale(-1.0, d)
    for i, chain in enumerate(traj.position):
        chain.add(t_start, duration, d[i])
    rotations = []
    for chain in traj.angles:
        part = rng.uniform(0.7, 1.0) * duration
        offset = rng.uniform(0.0, duration - part)
        value = chain.end_value()
        delta = next_target(rng, value, math.radians(50.0), (math.radians(10.0), math.radians(35.0))) - value
        chain.add(t_start + offset, part, delta)
        rotations.append(delta)
    return MoveItem(t_start, duration, d, rotations)


def scenario_moving_contacts(rng, layout, traj, tool):
    t = LEAD_S
    for k in range(MOVES + 1):
        c = il.Contact(rng, t, rng.uniform(0.25, 0.4))
        layout.sources.append(c)
        t = c.t_end
        if k < MOVES:
            t += rng.uniform(0.03, 0.3)
            move = add_move(rng, traj, t, rng.uniform(0.8, 1.5))
            layout.sources.append(move)
            if k % 2 == 0:
                duration = rng.uniform(0.25, 0.4)
                margin = 0.15 * move.duration_s
                start = move.t_start + rng.uniform(margin, move.duration_s - margin - duration)
                during = il.Contact(rng, start, duration)
                during.during_motion = move
                layout.sources.append(during)
            t = move.t_end + rng.uniform(0.03, 0.3)
    layout.duration_s = t + TAIL_S


def pose_only(build):
    def wrapped(rng, layout, traj, tool):
        build(rng, layout, traj, tool)
        layout.imu = False

    return wrapped


SCENARIOS = {
    'free-motion': (
        'free-motion',
        scenario_free_motion,
        '20 s of free motion (no contact): overlapping minimum-jerk rotations about three axes and translations; '
        'pose and IMU',
    ),
    'free-motion-pose': (
        'free-motion',
        pose_only(scenario_free_motion),
        'free-motion with the pose columns only (no IMU)',
    ),
    'free-translation': (
        'free-translation',
        scenario_free_translation,
        '20 s of free motion without rotation (translations only): the inertia is not excited; pose and IMU',
    ),
    'moving-contacts': (
        'moving-contacts',
        scenario_moving_contacts,
        f'{MOVES} moves with rotation and translation, a contact during every other one ({MOVES // 2}), '
        f'{MOVES + 1} contacts at rest between them; pose and IMU',
    ),
    'moving-contacts-pose': (
        'moving-contacts',
        pose_only(scenario_moving_contacts),
        'moving-contacts with the pose columns only (no IMU)',
    ),
}
LOCATE_SCENARIOS = ('moving-contacts', 'moving-contacts-pose')
CALIBRATE_SCENARIOS = ('free-motion', 'free-motion-pose', 'free-translation')


def stream(family, seed, name):
    return random.Random(f'indep-motion/{family}/{seed}/{name}')


# ----------------------------------------------------------------------------
# Generation
# ----------------------------------------------------------------------------


class Log:
    """A generated log: times, the columns, the true kinematics per sample, the truth and its parts."""

    def __init__(self):
        self.times = []
        self.wrench = []  # per sample (fx..tz), noisy
        self.contact_free = []  # per sample: the noise-free reading without contacts (bias + payload)
        self.kin = []  # per sample: (q, p, a, w, al, gamma)
        self.imu = []  # per sample: (acc[3], gyro[3]) measured
        self.pose = []  # per sample: (q[4], p[3]) measured
        self.truth = None
        self.tool = None
        self.sensor = None
        self.traj = None
        self.layout = None
        self.imu_sd = None
        self.targets = []  # (truth index, Contact)


def noise_covariance(log):
    """The 6x6 covariance of the compensated wrench's noise per sample as blocks (S_ff, S_fm, S_mm)."""
    sf = il.diag([s * s for s in log.sensor.force_sd])
    sm = il.diag([s * s for s in log.sensor.torque_sd])
    sfm = [[0.0] * 3 for _ in range(3)]
    if log.layout.imu:
        m, cx = log.tool.mass_kg, skew(log.tool.com)
        sa = il.diag([m * m * s * s for s in log.imu_sd[0]])
        sf = madd(sf, sa)
        sfm = mmul(sa, mtrans(cx))
        sm = madd(sm, mmul(mmul(cx, sa), mtrans(cx)))
    return sf, sfm, sm


def residual_weight(p, blocks):
    """W = (A S A^T)^-1, A = [-[p]x, I]: the weight of r = m - p x f."""
    sf, sfm, sm = blocks
    px = skew(p)
    smf = mtrans(sfm)
    var = madd(madd(sm, mmul(mmul(px, sf), mtrans(px))), [[-x for x in row] for row in madd(mmul(px, sfm), mmul(smf, mtrans(px)))])
    return inv3(var)


def crlb(contact, times, blocks):
    """Known-payload Cramer-Rao covariance of the contact's point over the sample times."""
    w = residual_weight(contact.point, blocks)
    info = [[0.0] * 3 for _ in range(3)]
    for t in times:
        fx = skew(contact.force(t))
        info = madd(info, mmul(mmul(mtrans(fx), w), fx))
    return inv3(info)


def generate(scenario, seed):
    family, build, description = SCENARIOS[scenario]
    layout_rng = stream(family, seed, 'layout')
    tool = Tool(layout_rng)
    traj = new_trajectory(layout_rng)
    layout = Layout()
    build(layout_rng, layout, traj, tool)
    sensor = il.Sensor(stream(family, seed, 'sensor'), False)
    imu_rng = stream(family, seed, 'imu')
    imu_sd = ([ACCEL_SD_MPS2 * imu_rng.uniform(0.9, 1.1) for _ in range(3)], [GYRO_SD_RADPS * imu_rng.uniform(0.9, 1.1) for _ in range(3)])
    n_rows = int(round(layout.duration_s * RATE_HZ)) + 1
    log = Log()
    log.tool, log.sensor, log.traj, log.layout, log.imu_sd = tool, sensor, traj, layout, imu_sd
    log.times = [i / RATE_HZ for i in range(n_rows)]
    contacts = [s for s in layout.sources if s.kind == 'contact']
    m, c = tool.mass_kg, tool.com
    noise_rng = stream(family, seed, 'noise')
    pose_rng = stream(family, seed, 'pose')
    sds = sensor.force_sd + sensor.torque_sd
    fb, tb = sensor.force_bias, sensor.torque_bias
    for t in log.times:
        q, p, a, w, al = traj.state(t)
        r = qmatrix(q)
        # Newton-Euler in the world frame (module docstring)
        r_c = rmul(r, c)
        w_w, al_w = rmul(r, w), rmul(r, al)
        a_c = vadd(vadd(a, cross(al_w, r_c)), cross(w_w, cross(w_w, r_c)))
        f_w = vscale(m, vsub(GRAVITY_WORLD, a_c))
        tau_c = vadd(rmul(r, tool.inertia_times(al)), cross(w_w, rmul(r, tool.inertia_times(w))))
        tau_w = vsub(cross(r_c, f_w), tau_c)
        f, tau = rtmul(r, f_w), rtmul(r, tau_w)
        free = [f[0] + fb[0], f[1] + fb[1], f[2] + fb[2], tau[0] + tb[0], tau[1] + tb[1], tau[2] + tb[2]]
        row = list(free)
        for src in contacts:
            if src.t_start <= t <= src.t_end:
                cf, cm = src.wrench(t)
                for i in range(3):
                    row[i] += cf[i]
                    row[3 + i] += cm[i]
        for i in range(6):
            row[i] += noise_rng.gauss(0.0, sds[i])
        gamma = rtmul(r, vsub(GRAVITY_WORLD, a))
        acc = tuple(-gamma[i] + imu_rng.gauss(0.0, imu_sd[0][i]) for i in range(3))
        gyro = tuple(w[i] + imu_rng.gauss(0.0, imu_sd[1][i]) for i in range(3))
        dq = qexp(tuple(pose_rng.gauss(0.0, ORIENTATION_SD_RAD) for _ in range(3)))
        p_meas = tuple(p[i] + pose_rng.gauss(0.0, POSITION_SD_M) for i in range(3))
        log.wrench.append(row)
        log.contact_free.append(free)
        log.kin.append((q, p, a, w, al, gamma))
        log.imu.append((acc, gyro))
        log.pose.append((qmul(q, dq), p_meas))
    log.truth = make_truth(log, scenario, seed, description, contacts)
    return log


def rows_of(log, t_start, t_end):
    n = len(log.times)
    first = max(0, math.ceil(t_start * RATE_HZ - 1e-6))
    last = min(n - 1, math.floor(t_end * RATE_HZ + 1e-6))
    return range(first, last + 1)


def payload_json(log):
    tool, sensor = log.tool, log.sensor
    return {
        'mass_kg': tool.mass_kg,
        'com_m': list(tool.com),
        'inertia_kgm2': [list(row) for row in tool.inertia],
        'force_bias_n': list(sensor.force_bias),
        'torque_bias_nm': list(sensor.torque_bias),
        'gravity_world': list(GRAVITY_WORLD),
    }


def columns_of(layout):
    cols = ['t', 'fx', 'fy', 'fz', 'tx', 'ty', 'tz']
    if layout.pose:
        cols += ['qw', 'qx', 'qy', 'qz', 'px', 'py', 'pz']
    if layout.imu:
        cols += ['ax', 'ay', 'az', 'wx', 'wy', 'wz']
    return cols


def move_peaks(log, rows, t_start):
    """Peak kinematic quantities of the true motion over the rows."""
    tool, m = log.tool, log.tool.mass_kg
    q0 = log.kin[rows[0]][0] if rows else (1.0, 0.0, 0.0, 0.0)
    g_ref = qrot_inv(q0, GRAVITY_WORLD)
    peaks = dict(w=0.0, al=0.0, a=0.0, dyn=0.0, grav=0.0, rot=0.0)
    for i in rows:
        q, p, a, w, al, gamma = log.kin[i]
        r = qmatrix(q)
        r_c = rmul(r, tool.com)
        w_w, al_w = rmul(r, w), rmul(r, al)
        a_c = vadd(vadd(a, cross(al_w, r_c)), cross(w_w, cross(w_w, r_c)))
        rot = vadd(tool.inertia_times(al), cross(w, tool.inertia_times(w)))
        peaks['w'] = max(peaks['w'], norm(w))
        peaks['al'] = max(peaks['al'], norm(al))
        peaks['a'] = max(peaks['a'], norm(a))
        peaks['dyn'] = max(peaks['dyn'], m * norm(a_c))
        peaks['grav'] = max(peaks['grav'], m * norm(vsub(qrot_inv(q, GRAVITY_WORLD), g_ref)))
        peaks['rot'] = max(peaks['rot'], norm(rot))
    return peaks


def make_truth(log, scenario, seed, description, contacts):
    layout, sensor, tool, traj = log.layout, log.sensor, log.tool, log.traj
    blocks = noise_covariance(log)
    ordered = sorted(layout.sources, key=lambda s: s.t_start)
    items = []
    for src in ordered:
        d = src.truth()
        rows = list(rows_of(log, src.t_start, src.t_end))
        d['open_at_start'] = False
        d['samples_in_log'] = len(rows)
        d['spikes'] = 0
        if src.kind == 'contact':
            cov = crlb(src, [log.times[i] for i in rows], blocks)
            d['crlb_covariance'] = cov
            d['crlb_std_m'] = [math.sqrt(cov[i][i]) for i in range(3)]
            if hasattr(src, 'during_motion'):
                d['during_motion'] = ordered.index(src.during_motion)
            log.targets.append((len(items), src))
        else:
            pk = move_peaks(log, rows, src.t_start)
            d.update(
                peak_angular_velocity_radps=pk['w'],
                peak_angular_acceleration_radps2=pk['al'],
                peak_linear_acceleration_mps2=pk['a'],
                peak_dynamic_force_n=pk['dyn'],
                peak_gravity_change_n=pk['grav'],
                peak_rotational_torque_nm=pk['rot'],
            )
        items.append(d)
    for k, d in enumerate(items):
        d['index'] = k
    # excitation over the whole log
    ws = [norm(k[3]) for k in log.kin]
    als = [norm(k[4]) for k in log.kin]
    gdirs = [unit(k[5]) for k in log.kin[:: max(1, len(log.kin) // 400)]]
    span = max(angle_between(a, b) for a in gdirs for b in gdirs)
    truth = {
        'generator': 'scripts/indep_motion.py',
        'format_version': FORMAT_VERSION,
        'scenario': scenario,
        'seed': seed,
        'description': description,
        'sample_rate_hz': RATE_HZ,
        't0_s': 0.0,
        'samples': len(log.times),
        'duration_s': log.times[-1],
        'columns': columns_of(layout),
        'noise': {
            'force_sd_n': sensor.force_sd,
            'torque_sd_nm': sensor.torque_sd,
            'model': 'white Gaussian, independent axes and samples',
        },
        'imu': (
            {
                'accel_sd_mps2': log.imu_sd[0],
                'gyro_sd_radps': log.imu_sd[1],
                'model': 'white Gaussian, independent axes and samples; no bias, no misalignment',
            }
            if layout.imu
            else None
        ),
        'pose_noise': (
            {
                'position_sd_m': [POSITION_SD_M] * 3,
                'orientation_sd_rad': [ORIENTATION_SD_RAD] * 3,
                'model': 'white Gaussian: p + n_p, q (x) exp(d/2) with d in the sensor frame',
            }
            if layout.pose
            else None
        ),
        'bias': {'force_n': sensor.force_bias, 'torque_nm': sensor.torque_bias},
        'payload': payload_json(log),
        'tool': {
            'mass_kg': tool.mass_kg,
            'com_m': list(tool.com),
            'inertia_kgm2': [list(r) for r in tool.inertia],
            'principal_moments_kgm2': tool.principal,
            'box_sides_m': tool.sides,
        },
        'motion': {
            'q0': list(traj.q0),
            'axes': [list(k) for k in traj.axes],
            'p0_m': list(traj.p0),
            'angle_segments': [[list(s) for s in ch.segments] for ch in traj.angles],
            'position_segments': [[list(s) for s in ch.segments] for ch in traj.position],
        },
        'excitation': {
            'peak_angular_velocity_radps': max(ws),
            'rms_angular_acceleration_radps2': math.sqrt(statistics.fmean(a * a for a in als)),
            'peak_angular_acceleration_radps2': max(als),
            'peak_linear_acceleration_mps2': max(norm(k[2]) for k in log.kin),
            'gravity_direction_span_deg': span,
        },
        'bound_noise': (
            'sensor noise and the accelerometer noise through the payload (module docstring)'
            if layout.imu
            else 'sensor noise (the pose-derived kinematics are not counted)'
        ),
        'spikes': {'count': 0, 'samples': []},
        'contacts': items,
    }
    if layout.calibration:
        truth['calibration_bound'] = calibration_bound(log)
    return truth


def write_log(out_dir, scenario, seed, log=None):
    log = log or generate(scenario, seed)
    layout = log.layout
    os.makedirs(out_dir, exist_ok=True)
    with open(os.path.join(out_dir, 'wrench.csv'), 'w', encoding='utf-8', newline='\n') as f:
        f.write(','.join(columns_of(layout)) + '\n')
        for i, t in enumerate(log.times):
            cells = [f'{t:.6f}'] + [f'{x:.9g}' for x in log.wrench[i]]
            if layout.pose:
                q, p = log.pose[i]
                cells += [f'{x:.12g}' for x in q] + [f'{x:.12g}' for x in p]
            if layout.imu:
                acc, gyro = log.imu[i]
                cells += [f'{x:.9g}' for x in acc] + [f'{x:.9g}' for x in gyro]
            f.write(','.join(cells) + '\n')
    with open(os.path.join(out_dir, 'truth.json'), 'w', encoding='utf-8') as f:
        json.dump(log.truth, f, indent=1)
        f.write('\n')
    with open(os.path.join(out_dir, 'payload.json'), 'w', encoding='utf-8') as f:
        json.dump(log.truth['payload'], f, indent=1)
        f.write('\n')
    return log


# ----------------------------------------------------------------------------
# Payload identification: the linear model in 16 parameters (for the bound and the oracle)
# ----------------------------------------------------------------------------
# theta = (m, m c (3), I_o (Ixx, Ixy, Ixz, Iyy, Iyz, Izz), f_b (3), tau_b (3)), I_o about the sensor origin:
#   f   = m gamma - al x (m c) - w x (w x (m c)) + f_b
#   tau = (m c) x gamma - I_o al - w x (I_o w) + tau_b

P = 16
INERTIA_INDEX = ((0, 1, 2), (1, 3, 4), (2, 4, 5))  # I_o[i][j] = theta[4 + INERTIA_INDEX[i][j]]


def regressor_rows(gamma, w, al, with_inertia=True):
    """The 6 rows (lists of (column, value)) of the regressor at one sample."""
    # force rows: m gamma ; -( [al]x + [w]x[w]x ) (m c) ; f_b
    wx = skew(w)
    k = madd(skew(al), mmul(wx, wx))
    rows = []
    for i in range(3):
        rows.append([(0, gamma[i])] + [(1 + j, -k[i][j]) for j in range(3)] + [(10 + i, 1.0)])
    # torque rows: (m c) x gamma = -[gamma]x (m c) ; -(L(al) + [w]x L(w)) I ; tau_b
    gx = skew(gamma)

    def lmat(v):
        # I_o v as a 3x6 in (Ixx, Ixy, Ixz, Iyy, Iyz, Izz)
        x, y, z = v
        return [[x, y, z, 0.0, 0.0, 0.0], [0.0, x, 0.0, y, z, 0.0], [0.0, 0.0, x, 0.0, y, z]]

    la, lw = lmat(al), lmat(w)
    wlw = [[sum(wx[i][k2] * lw[k2][j] for k2 in range(3)) for j in range(6)] for i in range(3)]
    for i in range(3):
        row = [(1 + j, -gx[i][j]) for j in range(3)]
        if with_inertia:
            row += [(4 + j, -(la[i][j] + wlw[i][j])) for j in range(6)]
        row.append((13 + i, 1.0))
        rows.append(row)
    return rows


def theta_of(tool, sensor):
    m, c = tool.mass_kg, tool.com
    cc = dot(c, c)
    io = [[tool.inertia[i][j] + m * ((cc if i == j else 0.0) - c[i] * c[j]) for j in range(3)] for i in range(3)]
    return (
        [m]
        + [m * x for x in c]
        + [io[0][0], io[0][1], io[0][2], io[1][1], io[1][2], io[2][2]]
        + list(sensor.force_bias)
        + list(sensor.torque_bias)
    )


def normal_equations(rows_iter, sds):
    """N = sum A^T S^-1 A, b = sum A^T S^-1 y over (rows, y) pairs, S = diag(sds^2)."""
    n = [[0.0] * P for _ in range(P)]
    b = [0.0] * P
    inv = [1.0 / (s * s) for s in sds]
    for rows, y in rows_iter:
        for r, row in enumerate(rows):
            wgt = inv[r]
            for ci, vi in row:
                wv = wgt * vi
                b[ci] += wv * y[r]
                ni = n[ci]
                for cj, vj in row:
                    ni[cj] += wv * vj
    return n, b


def solve(a, b):
    """Gaussian elimination with partial pivoting; a is not modified."""
    size = len(b)
    m = [list(a[i]) + [b[i]] for i in range(size)]
    for col in range(size):
        piv = max(range(col, size), key=lambda r: abs(m[r][col]))
        m[col], m[piv] = m[piv], m[col]
        if m[col][col] == 0.0:
            raise ZeroDivisionError('singular')
        for r in range(col + 1, size):
            f = m[r][col] / m[col][col]
            if f:
                for c in range(col, size + 1):
                    m[r][c] -= f * m[col][c]
    x = [0.0] * size
    for r in range(size - 1, -1, -1):
        x[r] = (m[r][size] - sum(m[r][c] * x[c] for c in range(r + 1, size))) / m[r][r]
    return x


def inverse(a):
    size = len(a)
    cols = [solve(a, [1.0 if i == j else 0.0 for i in range(size)]) for j in range(size)]
    return [[cols[j][i] for j in range(size)] for i in range(size)]


def submatrix(a, idx):
    return [[a[i][j] for j in idx] for i in idx]


def excited(n, idx_group):
    """Whether the parameters idx_group carry information: the unit-diagonal normal matrix's diagonal for
    them, relative to the largest (0 for a parameter the motion never touches)."""
    d = [n[i][i] for i in range(P)]
    return max(d[i] for i in idx_group) > 1e-12 * max(d)


def payload_from_theta(theta, cov, idx):
    """Mass, centre of mass, inertia about the centre of mass, biases from theta, with first-order sds
    (a numerical Jacobian; cov over the parameters idx)."""

    def params(th):
        m = th[0]
        c = [th[1 + i] / m for i in range(3)]
        out = [m] + c
        if 4 in idx:
            cc = dot(c, c)
            io = [[th[4 + INERTIA_INDEX[i][j]] for j in range(3)] for i in range(3)]
            ic = [[io[i][j] - m * ((cc if i == j else 0.0) - c[i] * c[j]) for j in range(3)] for i in range(3)]
            out += [ic[0][0], ic[0][1], ic[0][2], ic[1][1], ic[1][2], ic[2][2]]
        out += th[10:16]
        return out

    base = params(theta)
    jac = []
    for i in idx:
        h = 1e-7 * max(1e-3, abs(theta[i]))
        th = list(theta)
        th[i] += h
        jac.append([(x - y) / h for x, y in zip(params(th), base)])
    # cov_out = J^T cov J with J rows over idx
    k = len(idx)
    var = []
    for o in range(len(base)):
        var.append(sum(jac[a][o] * cov[a][b] * jac[b][o] for a in range(k) for b in range(k)))
    return base, [math.sqrt(max(v, 0.0)) for v in var]


def calibration_bound(log):
    """The Cramer-Rao sd of each payload parameter for an estimator that knows the motion exactly (every
    sample; the sensor's noise): mass, centre of mass, inertia about it (null when not excited), biases."""
    sds = log.sensor.force_sd + log.sensor.torque_sd

    def rows_iter():
        for i, k in enumerate(log.kin):
            yield regressor_rows(k[5], k[3], k[4]), log.wrench[i]

    n, _ = normal_equations(rows_iter(), sds)
    inertia = excited(n, range(4, 10))
    idx = list(range(P)) if inertia else [i for i in range(P) if not 4 <= i < 10]
    cov = inverse(submatrix(n, idx))
    _, sd = payload_from_theta(theta_of(log.tool, log.sensor), cov, idx)
    out = {'mass_kg': sd[0], 'com_m': sd[1:4]}
    rest = sd[4:]
    if inertia:
        e = rest[:6]
        out['inertia_kgm2'] = [[e[INERTIA_INDEX[i][j]] for j in range(3)] for i in range(3)]
        rest = rest[6:]
    else:
        out['inertia_kgm2'] = None
    out['force_bias_n'] = rest[:3]
    out['torque_bias_nm'] = rest[3:6]
    return out


# ----------------------------------------------------------------------------
# Oracles and the generator's own checks
# ----------------------------------------------------------------------------


def oracle_kinematics(log, i):
    """What the oracles use at sample i: with an IMU the measured accelerometer (gamma = -acc) and gyro and
    the true angular acceleration; without, the true kinematics."""
    q, p, a, w, al, gamma = log.kin[i]
    if log.layout.imu:
        acc, gyro = log.imu[i]
        return vscale(-1.0, acc), gyro, al
    return gamma, w, al


def oracle_point(log, contact, blocks, iterations=4):
    """Generalised least squares on the compensated wrench (biases and payload known, `oracle_kinematics`),
    errors in variables corrected for the force's noise (S_ff) and its correlation with the torque's (S_fm)."""
    sf, sfm, _ = blocks
    s_ff = [[0.0] * 3 for _ in range(3)]
    s_fm = [[0.0] * 3 for _ in range(3)]
    fb, tb = log.sensor.force_bias, log.sensor.torque_bias
    n = 0
    for i in rows_of(log, contact.t_start, contact.t_end):
        gamma, w, al = oracle_kinematics(log, i)
        lf, lm = sensor_frame_wrench(log.tool, gamma, w, al)
        y = log.wrench[i]
        f = [y[a] - fb[a] - lf[a] for a in range(3)]
        m = [y[3 + a] - tb[a] - lm[a] for a in range(3)]
        n += 1
        for a in range(3):
            for b in range(3):
                s_ff[a][b] += f[a] * f[b]
                s_fm[a][b] += f[a] * m[b]
    basis = [skew(e) for e in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))]
    p = (0.0, 0.0, 0.0)
    for _ in range(iterations):
        w = residual_weight(p, blocks)
        a_mat = [[0.0] * 3 for _ in range(3)]
        rhs = [0.0, 0.0, 0.0]
        for a in range(3):
            etw = mmul(mtrans(basis[a]), w)
            for b in range(3):
                m_ab = mmul(etw, basis[b])
                for i in range(3):
                    rhs[i] -= (s_fm[a][b] - n * sfm[a][b]) * etw[i][b]
                    for j in range(3):
                        a_mat[i][j] += (s_ff[a][b] - n * sf[a][b]) * m_ab[i][j]
        p = mvec(inv3(a_mat), rhs)
    return p


def cholesky(a):
    """Lower Cholesky factor of a symmetric positive definite matrix (lists)."""
    size = len(a)
    low = [[0.0] * size for _ in range(size)]
    for i in range(size):
        for j in range(i + 1):
            x = a[i][j] - sum(low[i][k] * low[j][k] for k in range(j))
            low[i][j] = math.sqrt(x) if i == j else x / low[j][j]
    return low


def oracle_calibration(log, step=4):
    """Generalised least squares of the 16 parameters on every `step`-th sample with `oracle_kinematics`,
    corrected for errors in variables, the inertia left out when the motion has no rotation. With an IMU the
    measured gamma is in the regressor: its noise d enters the residual as -[m I; [m c]x] d (the true payload
    sets the 6x6 weight W = (S_y + B S_a B^T)^-1, B = [m I; [m c]x]), and E[A^T W A] exceeds the noise-free
    normal matrix by C_ab = n tr(G_a^T W G_b S_a) over the columns it touches (G_0 = [I; 0] for m,
    G_{1+j} = [0; [e_j]x] for m c), which is subtracted. Returns (estimates, sds, inertia_identified) in the
    order of payload_from_theta; the sds are (N - C)^-1's."""
    sy = log.sensor.force_sd + log.sensor.torque_sd
    s = [[(sy[i] ** 2 if i == j else 0.0) for j in range(6)] for i in range(6)]
    gs = None
    if log.layout.imu:
        m = log.tool.mass_kg
        u = vscale(m, log.tool.com)
        b = [[m if i == j else 0.0 for j in range(3)] for i in range(3)] + skew(u)
        sa = [x * x for x in log.imu_sd[0]]
        for i in range(6):
            for j in range(6):
                s[i][j] += sum(b[i][k] * sa[k] * b[j][k] for k in range(3))
        ident = [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]
        zero = [[0.0] * 3 for _ in range(3)]
        basis = [skew(e) for e in ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))]
        gs = [ident + zero] + [zero + basis[j] for j in range(3)]
    w = inverse(s)
    low = cholesky(w)
    n = [[0.0] * P for _ in range(P)]
    rhs = [0.0] * P
    count = 0
    true_rotation = any(c.segments for c in log.traj.angles)
    for i in range(0, len(log.kin), step):
        gamma, wv, al = oracle_kinematics(log, i)
        rows = regressor_rows(gamma, wv, al, with_inertia=true_rotation)
        y = log.wrench[i]
        count += 1
        for k in range(6):
            z = {}
            yk = 0.0
            for r in range(k, 6):
                lrk = low[r][k]
                yk += lrk * y[r]
                for ci, vi in rows[r]:
                    z[ci] = z.get(ci, 0.0) + lrk * vi
            items = list(z.items())
            for ci, vi in items:
                rhs[ci] += vi * yk
                ni = n[ci]
                for cj, vj in items:
                    ni[cj] += vi * vj
    if gs is not None:
        sa = [x * x for x in log.imu_sd[0]]
        for a in range(4):
            for b2 in range(4):
                # tr(G_a^T W G_b S_a)
                n[a][b2] -= count * sum(
                    gs[a][r][k] * w[r][q] * gs[b2][q][k] * sa[k] for r in range(6) for q in range(6) for k in range(3)
                )
    idx = list(range(P)) if true_rotation else [i for i in range(P) if not 4 <= i < 10]
    nn = submatrix(n, idx)
    theta_sub = solve(nn, [rhs[i] for i in idx])
    theta = [0.0] * P
    for k, i in enumerate(idx):
        theta[i] = theta_sub[k]
    est, sd = payload_from_theta(theta, inverse(nn), idx)
    return est, sd, true_rotation


def kinematics_check(log, count=200):
    """The largest relative errors of the generator's closed-form kinematics and Newton-Euler against finite
    differences of the pose (q, p) and of the tool's momenta, at `count` sample times in motion."""
    traj, tool = log.traj, log.tool
    rng = random.Random(f'indep-motion/kinematics/{log.truth["scenario"]}/{log.truth["seed"]}')
    # away from the segments' ends (a minimum-jerk segment's jerk steps there: differences across it are
    # not the derivative)
    edges = sorted(x for ch in traj.angles + traj.position for t_s, d, _ in ch.segments for x in (t_s, t_s + d))

    def near_edge(t):
        j = bisect.bisect_left(edges, t)
        return any(abs(edges[x] - t) < 5e-3 for x in (j - 1, j) if 0 <= x < len(edges))

    moving = [
        i for i, k in enumerate(log.kin) if (norm(k[3]) > 1e-3 or norm(k[2]) > 1e-3) and not near_edge(log.times[i])
    ]
    if not moving:
        return {}
    picks = [rng.choice(moving) for _ in range(count)]
    h1 = 1e-5  # rates from the quaternion
    h2 = 2e-4  # accelerations, momentum rates

    def world_rate(t):
        (q1, _), (q0, _) = traj.pose(t + h1), traj.pose(t - h1)
        qd = tuple((x - y) / (2 * h1) for x, y in zip(q1, q0))
        q, _ = traj.pose(t)
        v = qmul(qd, qconj(q))  # w_w = 2 vec(q' q*)
        return (2 * v[1], 2 * v[2], 2 * v[3]), q

    def com(t):
        q, p = traj.pose(t)
        return vadd(p, rmul(qmatrix(q), tool.com))

    def momentum(t):
        w_w, q = world_rate(t)
        r = qmatrix(q)
        return rmul(r, tool.inertia_times(rtmul(r, w_w)))  # I_w w_w = R I_c R^T w_w

    err = dict(gyro=0.0, accel=0.0, a_c=0.0, tau_c=0.0)
    scale = dict(gyro=1e-9, accel=1e-9, a_c=1e-9, tau_c=1e-12)
    for i in picks:
        t = log.times[i]
        q, p, a, w, al, gamma = log.kin[i]
        r = qmatrix(q)
        w_w_fd, _ = world_rate(t)
        w_fd = rtmul(r, w_w_fd)
        p1, p0, pm = traj.pose(t + h2)[1], p, traj.pose(t - h2)[1]
        a_fd = tuple((x - 2 * y + z) / (h2 * h2) for x, y, z in zip(p1, p0, pm))
        spec_fd = rtmul(r, vsub(a_fd, GRAVITY_WORLD))
        c1, c0, cm = com(t + h2), com(t), com(t - h2)
        ac_fd = tuple((x - 2 * y + z) / (h2 * h2) for x, y, z in zip(c1, c0, cm))
        l1, lm = momentum(t + h2), momentum(t - h2)
        tau_fd = tuple((x - y) / (2 * h2) for x, y in zip(l1, lm))
        r_c = rmul(r, tool.com)
        w_w, al_w = rmul(r, w), rmul(r, al)
        a_c = vadd(vadd(a, cross(al_w, r_c)), cross(w_w, cross(w_w, r_c)))
        tau_c = vadd(rmul(r, tool.inertia_times(al)), cross(w_w, rmul(r, tool.inertia_times(w))))
        for key, x, y in (
            ('gyro', w, w_fd),
            ('accel', vscale(-1.0, gamma), spec_fd),
            ('a_c', a_c, ac_fd),
            ('tau_c', tau_c, tau_fd),
        ):
            err[key] = max(err[key], norm(vsub(x, y)))
            scale[key] = max(scale[key], norm(x))
    return {key: err[key] / scale[key] for key in err}


def chi2_band(n):
    lo, hi = il.chi2_quantile(3 * n, -3.0902) / n, il.chi2_quantile(3 * n, 3.0902) / n
    return lo, hi


def cmd_selftest(args):
    scenarios = args.scenarios or list(SCENARIOS)
    unknown = [x for x in scenarios if x not in SCENARIOS]
    if unknown:
        print(f'indep_motion.py selftest: unknown scenario {unknown[0]!r}; use one of {", ".join(SCENARIOS)}', file=sys.stderr)
        return 2
    failures = []
    pooled = []
    for scenario in scenarios:
        log = generate(scenario, args.seed)
        kin = kinematics_check(log)
        worst = max(kin.values()) if kin else 0.0
        if worst > 1e-5:
            failures.append(f'{scenario}: kinematics off finite differences by {worst:.2e} (relative)')
        print(
            f'{scenario:<21} kinematics vs finite differences (relative): '
            + ', '.join(f'{k} {v:.1e}' for k, v in kin.items())
        )
        if scenario in LOCATE_SCENARIOS:
            blocks = noise_covariance(log)
            items = log.truth['contacts']
            nees, z = [], []
            for k, contact in log.targets:
                e = vsub(oracle_point(log, contact, blocks), contact.point)
                cov = items[k]['crlb_covariance']
                nees.append(quad_form(inv3(cov), e))
                z.append(max(abs(e[i]) / math.sqrt(cov[i][i]) for i in range(3)))
            nees_max, z_max = il.per_contact_bounds(len(nees))
            if SCENARIOS[scenario][0] == scenario:
                pooled += nees  # a -pose variant reuses its family's samples: not pooled twice
            ok = max(nees) < nees_max and max(z) < z_max
            if not ok:
                failures.append(f'{scenario}: oracle NEES {max(nees):.2f} / max|z| {max(z):.2f} over {nees_max:.2f} / {z_max:.2f}')
            print(
                f'{"":<21} {len(nees)} contacts: oracle NEES mean {statistics.fmean(nees):.2f}, max {max(nees):.2f} '
                f'(bound {nees_max:.2f}), max|z| {max(z):.2f} (bound {z_max:.2f}) without inflation'
            )
        if scenario in CALIBRATE_SCENARIOS:
            est, sd, inertia = oracle_calibration(log)
            truth = log.truth['payload']
            tvals = [truth['mass_kg']] + truth['com_m']
            if inertia:
                i = truth['inertia_kgm2']
                tvals += [i[0][0], i[0][1], i[0][2], i[1][1], i[1][2], i[2][2]]
            tvals += truth['force_bias_n'] + truth['torque_bias_nm']
            zs = [abs(e - t) / s for e, t, s in zip(est, tvals, sd)]
            mass_rel = abs(est[0] - tvals[0]) / tvals[0]
            com_err = norm(vsub(tuple(est[1:4]), tuple(tvals[1:4])))
            ok = mass_rel < MASS_TOLERANCE and com_err < COM_TOLERANCE_M and max(zs) < CALIBRATION_SD_LIMIT
            ok &= inertia == (scenario != 'free-translation')
            if not ok:
                failures.append(f'{scenario}: oracle calibration mass {100 * mass_rel:.3f} %, com {1000 * com_err:.4f} mm, max |z| {max(zs):.2f}')
            bound = log.truth['calibration_bound']
            print(
                f'{"":<21} oracle calibration: mass off {100 * mass_rel:.4f} % (sd {100 * sd[0] / tvals[0]:.4f} %), '
                f'com off {1000 * com_err:.4f} mm (sd {"/".join(f"{1000 * s:.4f}" for s in sd[1:4])} mm), '
                f'max |error|/sd {max(zs):.2f} over {len(zs)} parameters, inertia {"identified" if inertia else "null (no rotation)"}; '
                f'known-motion bound sd: mass {100 * bound["mass_kg"] / tvals[0]:.4f} %, '
                f'com {"/".join(f"{1000 * s:.4f}" for s in bound["com_m"])} mm'
            )
    if pooled:
        lo, hi = chi2_band(len(pooled))
        mean = statistics.fmean(pooled)
        if not lo <= mean <= hi:
            failures.append(f'pooled oracle NEES mean {mean:.3f} outside [{lo:.3f}, {hi:.3f}]')
        print(f'pooled over {len(pooled)} contacts: oracle NEES mean {mean:.3f}, chi-square(3n)/n 99.8 % band [{lo:.3f}, {hi:.3f}]')
    print('PASS' if not failures else 'FAIL: ' + '; '.join(failures))
    return 0 if not failures else 1


# ----------------------------------------------------------------------------
# Checking ftloc
# ----------------------------------------------------------------------------


class RunError(Exception):
    """ftloc could not be run, failed, or printed no JSON."""


def run_json(cmd):
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=900)
    except OSError as e:
        raise RunError(f'cannot run {cmd[0]}: {e}') from e
    except subprocess.TimeoutExpired as e:
        raise RunError(f'{" ".join(cmd)} took more than 900 s') from e
    if proc.returncode != 0:
        raise RunError(f'{" ".join(cmd)} exited with {proc.returncode}: {proc.stderr.strip()}')
    try:
        return json.loads(proc.stdout), proc.stderr
    except json.JSONDecodeError as e:
        raise RunError(f'{" ".join(cmd)} printed no JSON object ({e}): {proc.stdout[:200]!r}') from e


def locate_cmd(ftloc, out_dir, method):
    cmd = [ftloc, 'locate', os.path.join(out_dir, 'wrench.csv'), '--payload', os.path.join(out_dir, 'payload.json'), '--format', 'json']
    if method:
        cmd += ['--method', method]
    return cmd


def inflated(output, factor):
    """A copy of ftloc's output with every covariance times factor^2 and every sd times factor."""
    out = dict(output)
    reports = []
    for r in output.get('contacts', []):
        r = dict(r)
        if r.get('covariance'):
            r['covariance'] = [[factor * factor * x for x in row] for row in r['covariance']]
        if r.get('std'):
            r['std'] = [factor * x for x in r['std']]
        reports.append(r)
    out['contacts'] = reports
    return out


def rms(v):
    return math.sqrt(sum(x * x for x in v))


def evaluate_locate(truth, output, stderr=''):
    check = il.Check(truth['scenario'], truth['seed'])
    raw = il.Match(truth, output)
    match = il.Match(truth, inflated(output, INFLATION))
    plan = []
    for k in match.contact_indices():
        j = match.one_to_one(k)
        if j is None:
            continue
        d = match.items[k]
        moving = 'during_motion' in d
        plan.append(il.Assess(k, j, f'contact {k}', d['point'], d['crlb_covariance'], d['crlb_std_m'], tag='during a move' if moving else 'at rest'))
    located = il.Located(match, plan)
    # the table
    lines = [
        f'scenario {truth["scenario"]}, seed {truth["seed"]}: {truth["description"]}',
        f'{truth["samples"]} samples at {truth["sample_rate_hz"]:.0f} Hz, columns {",".join(truth["columns"][7:])}; '
        f'method {output.get("method")}, ftloc log.motion {(output.get("log") or {}).get("motion")}',
    ]
    header = (
        f'{"#":>3} {"kind":<7} {"truth [s]":<15} {"rep":>3} {"reported [s]":<15} {"dt0 ms":>7} {"dt1 ms":>7} '
        f'{"|e| mm":>8} {"sd mm":>7} {"crlb mm":>7} {"NEES":>8} {"/1.5^2":>7} {"z/1.5":>6}  flags'
    )
    lines += [header, '-' * len(header)]
    eff_errors, eff_covs, sd_ratio = [], [], []
    nees_raw = []
    for k, d in enumerate(raw.items):
        interval = f'{d["t_start"]:.3f}-{d["t_end"]:.3f}'
        kind = d['kind'] if d['kind'] == 'motion' else ('moving' if 'during_motion' in d else 'rest')
        crlb_rms = rms(d['crlb_std_m']) if d['kind'] == 'contact' else None
        reps = raw.by_item[k]
        if d['kind'] == 'motion':
            # a move's line shows the reports that are not those of a contact in it
            reps = [j for j in reps if not all(x == k or raw.related(x, k) for x in raw.by_report[j])]
        if not reps:
            missed = 'MISSED' if d['kind'] == 'contact' else ''
            lines.append(f'{k:>3} {kind:<7} {interval:<15} {"-":>3} {missed}'.ljust(48) + ' ' * 33 + f'{il.fmt_mm(crlb_rms):>7}')
            continue
        for j in reps:
            r = raw.reports[j]
            flags = il.flags_of(r)
            others = [x for x in raw.by_report[j] if x != k and not raw.related(k, x)]
            if others:
                flags.append(f'<MERGED with truth {",".join(map(str, others))}>')
            if len(reps) > 1 and d['kind'] == 'contact':
                flags.append('<SPLIT>')
            if d['kind'] == 'motion' and raw.only_other(j):
                flags.append('<EVENT IN FREE MOTION>')
            note = located.notes.get((k, j))
            if note:
                flags.append(f'<{note}>')
            pe = {}
            if d['kind'] == 'contact' and r.get('point') is not None:
                pe = il.point_error(r, d['point'])
                if (k, j) in located.assessed:
                    if pe.get('nees') is not None:
                        nees_raw.append(pe['nees'])
                    eff_errors.append(pe['err'])
                    eff_covs.append(d['crlb_covariance'])
                    if pe.get('sd'):
                        sd_ratio.append(pe['sd'] / crlb_rms)
            nees = pe.get('nees')
            zmax = pe.get('zmax')
            lines.append(
                f'{k:>3} {kind:<7} {interval:<15} {j:>3} {r["t_start"]:.3f}-{r["t_end"]:.3f}'.ljust(48)
                + f'{1000.0 * (r["t_start"] - d["t_start"]):>7.1f} {1000.0 * (r["t_end"] - d["t_end"]):>7.1f} '
                f'{il.fmt_mm(pe.get("err")):>8} {il.fmt_mm(pe.get("sd")):>7} {il.fmt_mm(crlb_rms):>7} '
                f'{il.fmt_num(nees):>8} {il.fmt_num(None if nees is None else nees / INFLATION**2):>7} '
                f'{il.fmt_num(None if zmax is None else zmax / INFLATION):>6}  {" ".join(flags)}'
            )
    for j, ks in enumerate(raw.by_report):
        if not ks:
            r = raw.reports[j]
            lines.append(f'{"-":>3} {"none":<7} {"":<15} {j:>3} {r["t_start"]:.3f}-{r["t_end"]:.3f}'.ljust(48) + ' ' * 60 + f'<SPURIOUS> {" ".join(il.flags_of(r))}')
    check.lines += lines
    # criteria
    contacts = match.contact_indices()
    missed = [k for k in contacts if not match.by_item[k]]
    split = [k for k in contacts if len(match.by_item[k]) > 1]
    found = len(contacts) - len(missed) - len(split)
    check.criterion(
        'found once',
        not missed and not split,
        f'{found}/{len(contacts)} contacts overlap exactly one report'
        + (f'; missed {missed}' if missed else '')
        + (f'; split {split}' if split else ''),
    )
    merged = [j for j in range(len(match.reports)) if match.merged(j)]
    check.criterion(
        'no merges',
        not merged,
        '; '.join(f'report {j} over truth {match.by_report[j]}' for j in merged) or 'no report spans a contact and another truth item',
    )
    in_motion = [j for j in range(len(match.reports)) if match.only_other(j)]
    moves = [k for k, d in enumerate(match.items) if d['kind'] == 'motion']
    check.criterion(
        'no events in free motion',
        not in_motion,
        f'{len(in_motion)} reports overlap only moves ({len(moves)} moves, {sum(1 for d in match.items if "during_motion" in d)} with a contact)'
        + (f': reports {in_motion} at ' + ', '.join(f'{match.reports[j]["t_start"]:.3f}-{match.reports[j]["t_end"]:.3f} s' for j in in_motion) if in_motion else ''),
    )
    spurious = [j for j, ks in enumerate(match.by_report) if not ks]
    check.criterion('no spurious events', not spurious, f'{len(spurious)} reports overlap no truth item' + (f' (reports {spurious})' if spurious else ''))
    worst = ''
    if located.nees:
        worst = f'; worst NEES/1.5^2 {max(located.nees):.2f}, worst max|z|/1.5 {max(located.zmax):.2f}'
    check.criterion(
        'located within 1.5x',
        not located.failures,
        f'{len(plan) - len(located.failures)}/{len(plan)} contacts matched one-to-one covered by 1.5^2 x their '
        f'covariance: NEES < {located.nees_max:.2f}, |e_i| < {located.z_max:.2f} sd_i (family-wise {il.FAMILY_ALPHA:g})'
        + worst
        + ('; ' + '; '.join(located.failures) if located.failures else ''),
    )
    # information
    rest = [a for a in plan if a.tag == 'at rest']
    mov = [a for a in plan if a.tag == 'during a move']
    info = []
    if eff_errors:
        mc = stream(truth['scenario'], truth['seed'], 'mc')
        scales = [il.median_norm_of_gaussian(c, mc) for c in eff_covs]
        info.append(f'efficiency median_k |e_k|/m_k against the Cramer-Rao bound {il.efficiency_ratio(eff_errors, scales):.3f}')
    if sd_ratio:
        info.append(f'reported sd / bound sd median {statistics.median(sd_ratio):.2f}, max {max(sd_ratio):.2f}')
    if nees_raw:
        info.append(f'raw NEES mean {statistics.fmean(nees_raw):.2f}, max {max(nees_raw):.2f}')
    info.append(f'{len(rest)} at rest and {len(mov)} during moves matched one-to-one')
    check.info = info
    check.stats.update(
        contacts=len(contacts),
        found_once=found,
        merged=len(merged),
        in_motion=len(in_motion),
        spurious=len(spurious),
        located=len(plan),
        located_ok=len(plan) - len(located.failures),
        max_error=max(located.errors) if located.errors else None,
        worst_nees_raw=max(nees_raw) if nees_raw else None,
        nees_raw=nees_raw,
        worst_nees=max(located.nees) if located.nees else None,
        worst_z=max(located.zmax) if located.zmax else None,
        efficiency=il.efficiency_ratio(eff_errors, scales) if eff_errors else None,
        sd_ratio=statistics.median(sd_ratio) if sd_ratio else None,
    )
    finish(check, stderr)
    return check


def finish(check, stderr=''):
    check.lines.append('')
    for name, ok, detail in check.criteria:
        check.lines.append(f'{"ok  " if ok else "FAIL"} {name}: {detail}')
    for line in getattr(check, 'info', []):
        check.lines.append(f'info {line}')
    if stderr.strip():
        check.lines.append('ftloc stderr: ' + ' | '.join(stderr.strip().splitlines()[:5]))
    check.lines.append('PASS' if check.passed else 'FAIL: ' + ', '.join(check.failing()))


def value_and_sd(output, field):
    """(value, sd) of a payload field in `ftloc calibrate`'s JSON; sd from "fit".std_<field> (None when absent)."""
    fit = output.get('fit') or {}
    return output.get(field), fit.get('std_' + field)


def evaluate_calibrate(truth, output, stderr, locate_output, locate_error):
    check = il.Check(truth['scenario'], truth['seed'])
    pay = truth['payload']
    bound = truth.get('calibration_bound') or {}
    exc = truth['excitation']
    check.lines += [
        f'scenario {truth["scenario"]}, seed {truth["seed"]}: {truth["description"]}',
        f'{truth["samples"]} samples at {truth["sample_rate_hz"]:.0f} Hz, columns {",".join(truth["columns"][7:])}; '
        f'motion: peak |w| {exc["peak_angular_velocity_radps"]:.2f} rad/s, rms |al| {exc["rms_angular_acceleration_radps2"]:.2f} rad/s2, '
        f'peak |a| {exc["peak_linear_acceleration_mps2"]:.2f} m/s2, gravity directions span {exc["gravity_direction_span_deg"]:.1f} deg',
        f'{"parameter":<16} {"truth":>12} {"ftloc":>12} {"error":>11} {"ftloc sd":>10} {"|e|/sd":>7} {"bound sd":>10}',
    ]
    rows = []  # (group, label, truth, value, sd, bound)
    rows.append(('mass', 'mass_kg', pay['mass_kg'], output.get('mass_kg'), value_and_sd(output, 'mass_kg')[1], bound.get('mass_kg')))
    for field, group in (('com_m', 'com'), ('force_bias_n', 'force bias'), ('torque_bias_nm', 'torque bias')):
        val, sd = value_and_sd(output, field)
        for i in range(3):
            rows.append(
                (
                    group,
                    f'{field}[{i}]',
                    pay[field][i],
                    val[i] if isinstance(val, list) else None,
                    sd[i] if isinstance(sd, list) else None,
                    (bound.get(field) or [None] * 3)[i],
                )
            )
    val, sd = value_and_sd(output, 'inertia_kgm2')
    bi = bound.get('inertia_kgm2')
    for i, j in ((0, 0), (0, 1), (0, 2), (1, 1), (1, 2), (2, 2)):
        rows.append(
            (
                'inertia',
                f'inertia[{i}][{j}]',
                pay['inertia_kgm2'][i][j],
                val[i][j] if isinstance(val, list) else None,
                sd[i][j] if isinstance(sd, list) and isinstance(sd[i], list) else None,
                bi[i][j] if bi else None,
            )
        )

    def cell(x, digits=6):
        return '-' if x is None else f'{x:.{digits}g}'

    for group, label, t, v, s, b in rows:
        e = None if v is None else v - t
        z = None if e is None or not s else abs(e) / s
        check.lines.append(f'{label:<16} {cell(t):>12} {cell(v):>12} {cell(e, 3):>11} {cell(s, 3):>10} {il.fmt_num(z):>7} {cell(b, 3):>10}')
    fit = output.get('fit') or {}
    if fit.get('not_identified'):
        check.lines.append(f'ftloc not identified: {json.dumps(fit["not_identified"])}')
    check.criterion('calibrate', True, 'exited 0 with a payload JSON')
    m = output.get('mass_kg')
    mass_rel = None if not isinstance(m, (int, float)) else abs(m - pay['mass_kg']) / pay['mass_kg']
    check.criterion(
        'mass within 0.5 %',
        mass_rel is not None and mass_rel < MASS_TOLERANCE,
        f'{"null" if mass_rel is None else f"{100 * mass_rel:.4f} %"} off {pay["mass_kg"]:.4f} kg',
    )
    c = output.get('com_m')
    com_err = norm(vsub(tuple(c), tuple(pay['com_m']))) if isinstance(c, list) and None not in c else None
    check.criterion(
        'centre of mass within 0.5 mm',
        com_err is not None and com_err < COM_TOLERANCE_M,
        f'{"null" if com_err is None else f"{1000 * com_err:.4f} mm"} off ({1000 * norm(tuple(pay["com_m"])):.1f} mm out)',
    )

    def within(group):
        bad, worst, n = [], 0.0, 0
        for g, label, t, v, s, _ in rows:
            if g != group:
                continue
            n += 1
            if v is None or s is None or not s > 0.0:
                bad.append(f'{label} {"null" if v is None else v} (sd {s})')
                continue
            z = abs(v - t) / s
            worst = max(worst, z)
            if not z < CALIBRATION_SD_LIMIT:
                bad.append(f'{label} off {v - t:.3g} = {z:.2f} sd')
        return bad, worst, n

    if truth['scenario'] == 'free-translation':
        inertia = output.get('inertia_kgm2', 'absent')
        check.criterion(
            'inertia null',
            inertia is None,
            'inertia_kgm2 is null (not identified)' if inertia is None else f'inertia_kgm2 is {json.dumps(inertia)} for a motion without rotation',
        )
    else:
        bad, worst, n = within('inertia')
        check.criterion('inertia within 4 sd', not bad, f'worst |e|/sd {worst:.2f} over {n} elements' + ('; ' + '; '.join(bad) if bad else ''))
    bad_f, worst_f, _ = within('force bias')
    bad_t, worst_t, _ = within('torque bias')
    check.criterion(
        'biases within 4 sd',
        not bad_f and not bad_t,
        f'worst |e|/sd force {worst_f:.2f}, torque {worst_t:.2f}' + ('; ' + '; '.join(bad_f + bad_t) if bad_f or bad_t else ''),
    )
    if locate_error:
        check.criterion('no events (locate)', False, f'ftloc locate failed: {locate_error}')
        n_events = None
    else:
        reports = locate_output.get('contacts', [])
        n_events = len(reports)
        check.criterion(
            'no events (locate)',
            not reports,
            f'locate --payload (the true payload) reports {len(reports)} contacts'
            + (': ' + ', '.join(f'{r["t_start"]:.3f}-{r["t_end"]:.3f} s' for r in reports[:8]) if reports else ''),
        )
    inertia_z = within('inertia')[1] if truth['scenario'] != 'free-translation' else None
    check.stats.update(
        mass_rel=mass_rel,
        com_err=com_err,
        inertia_z=inertia_z,
        inertia_null=output.get('inertia_kgm2', 'absent') is None,
        bias_z=max(worst_f, worst_t),
        events=n_events,
    )
    finish(check, stderr)
    return check


def check_one(scenario, seed, ftloc, method, keep=None, calibrate_args=(), locate_args=()):
    out_dir = keep or tempfile.mkdtemp(prefix=f'indep-motion-{scenario}-{seed}-')
    try:
        log = write_log(out_dir, scenario, seed)
        truth = log.truth
        if scenario in LOCATE_SCENARIOS:
            output, stderr = run_json([*locate_cmd(ftloc, out_dir, method), *locate_args])
            if keep:
                dump(os.path.join(out_dir, 'ftloc.json'), output)
            return evaluate_locate(truth, output, stderr)
        try:
            output, stderr = run_json(
                [ftloc, 'calibrate', os.path.join(out_dir, 'wrench.csv'), '--format', 'json', *calibrate_args]
            )
        except RunError as e:
            check = il.Check(scenario, seed)
            check.lines.append(f'scenario {scenario}, seed {seed}: {truth["description"]}')
            check.criterion('calibrate', False, str(e))
            check.stats.update(calibrate_error=str(e))
            finish(check)
            return check
        locate_output, locate_error = None, None
        try:
            locate_output, _ = run_json([*locate_cmd(ftloc, out_dir, method), *locate_args])
        except RunError as e:
            locate_error = str(e)
        if keep:
            dump(os.path.join(out_dir, 'ftloc-calibrate.json'), output)
            if locate_output is not None:
                dump(os.path.join(out_dir, 'ftloc.json'), locate_output)
        return evaluate_calibrate(truth, output, stderr, locate_output, locate_error)
    finally:
        if not keep:
            shutil.rmtree(out_dir, ignore_errors=True)


def dump(path, obj):
    with open(path, 'w', encoding='utf-8') as f:
        json.dump(obj, f, indent=1)
        f.write('\n')


# ----------------------------------------------------------------------------
# Command line
# ----------------------------------------------------------------------------


def cmd_gen(args):
    log = write_log(args.out, args.scenario, args.seed)
    truth = log.truth
    kinds = [d['kind'] for d in truth['contacts']]
    print(
        f'wrote {os.path.join(args.out, "wrench.csv")} ({truth["samples"]} samples, columns {",".join(truth["columns"])}; '
        f'{kinds.count("contact")} contacts, {kinds.count("motion")} moves), truth.json and payload.json'
    )
    return 0


def cmd_check(args):
    seeds = [int(x) for x in args.seeds.split(',')] if args.seeds else [args.seed]
    only = [x.strip() for x in args.only.split(',')] if args.only else None
    passed = True
    for seed in seeds:
        try:
            check = check_one(
                args.scenario,
                seed,
                args.ftloc,
                args.method,
                args.keep,
                shlex.split(args.calibrate_args or ''),
                shlex.split(args.locate_args or ''),
            )
        except RunError as e:
            print(f'FAIL: ftloc run (seed {seed}): {e}')
            return 1
        print('\n'.join(check.lines))
        if only is None:
            passed &= check.passed
        else:
            names = [name for name, _, _ in check.criteria]
            unknown = [x for x in only if x not in names]
            if unknown and 'calibrate' not in check.failing():
                print(
                    f'indep_motion.py check: --only names {unknown[0]!r}, not a criterion of {args.scenario} '
                    f'(its criteria: {", ".join(names)})',
                    file=sys.stderr,
                )
                return 2
            # a criterion that could not be evaluated (calibrate failed before it) counts as failed
            passed &= not unknown and all(ok for name, ok, _ in check.criteria if name in only)
    scope = '' if only is None else f' (criteria {", ".join(only)} only)'
    print(('PASS' if passed else 'FAIL') + scope)
    return 0 if passed else 1


def cmd_table(args):
    seeds = [int(s) for s in args.seeds.split(',')]
    scenarios = [x.strip() for x in args.scenarios.split(',')] if args.scenarios else list(SCENARIOS)
    unknown = [x for x in scenarios if x not in SCENARIOS]
    if unknown:
        print(f'indep_motion.py table: unknown scenario {unknown[0]!r}; use one of {", ".join(SCENARIOS)}', file=sys.stderr)
        return 2
    print(f'ftloc {args.ftloc}, method {args.method or "default"}, seeds {args.seeds}')
    results = {}
    for scenario in scenarios:
        checks = []
        for seed in seeds:
            try:
                checks.append(check_one(scenario, seed, args.ftloc, args.method))
            except RunError as e:
                c = il.Check(scenario, seed)
                c.criterion('ftloc run', False, str(e))
                checks.append(c)
        results[scenario] = checks

    def failing(checks):
        out = {}
        for c in checks:
            for name in c.failing():
                out.setdefault(name, []).append(str(c.seed))
        return '; '.join(f'{name} ({",".join(s)})' for name, s in out.items())

    def worst(checks, key):
        vals = [c.stats[key] for c in checks if c.stats.get(key) is not None]
        return max(vals) if vals else None

    def total(checks, key):
        return sum(c.stats.get(key, 0) or 0 for c in checks)

    def pooled_nees(checks):
        """The raw NEES mean over every located contact of the seeds, with the 99.8 % band of an honest
        Gaussian estimate (chi-square(3n)/n)."""
        nees = [x for c in checks for x in c.stats.get('nees_raw') or []]
        if not nees:
            return '-'
        lo, hi = chi2_band(len(nees))
        return f'{statistics.fmean(nees):.2f} ({len(nees)}; [{lo:.2f}, {hi:.2f}])'

    loc = [s for s in scenarios if s in LOCATE_SCENARIOS]
    if loc:
        print()
        print(
            '| scenario | pass | found once | merged | events in free motion | spurious | located ok (1.5x) | max err mm '
            '| worst NEES | worst NEES/1.5² | worst max z/1.5 | NEES mean | efficiency | sd/bound | failing (seeds) |'
        )
        print('|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|')
        for s in loc:
            cs = results[s]
            print(
                '| '
                + ' | '.join(
                    [
                        s,
                        f'{sum(c.passed for c in cs)}/{len(cs)}',
                        f'{total(cs, "found_once")}/{total(cs, "contacts")}',
                        str(total(cs, 'merged')),
                        str(total(cs, 'in_motion')),
                        str(total(cs, 'spurious')),
                        f'{total(cs, "located_ok")}/{total(cs, "contacts")}',
                        il.fmt_mm(worst(cs, 'max_error')),
                        il.fmt_num(worst(cs, 'worst_nees_raw'), 1),
                        il.fmt_num(worst(cs, 'worst_nees'), 1),
                        il.fmt_num(worst(cs, 'worst_z'), 2),
                        pooled_nees(cs),
                        '/'.join(il.fmt_num(c.stats.get('efficiency'), 2) for c in cs),
                        '/'.join(il.fmt_num(c.stats.get('sd_ratio'), 2) for c in cs),
                        failing(cs),
                    ]
                )
                + ' |'
            )
    cal = [s for s in scenarios if s in CALIBRATE_SCENARIOS]
    if cal:
        print()
        print('| scenario | pass | mass err % | com err mm | inertia worst \\|e\\|/sd | inertia null | biases worst \\|e\\|/sd | locate events | failing (seeds) |')
        print('|---|---|---|---|---|---|---|---|---|')
        for s in cal:
            cs = results[s]

            def joined(key, fmt):
                return '/'.join('-' if c.stats.get(key) is None else fmt(c.stats[key]) for c in cs)

            print(
                '| '
                + ' | '.join(
                    [
                        s,
                        f'{sum(c.passed for c in cs)}/{len(cs)}',
                        joined('mass_rel', lambda x: f'{100 * x:.4f}'),
                        joined('com_err', lambda x: f'{1000 * x:.4f}'),
                        joined('inertia_z', lambda x: f'{x:.2f}'),
                        joined('inertia_null', lambda x: 'yes' if x else 'no'),
                        joined('bias_z', lambda x: f'{x:.2f}'),
                        joined('events', str),
                        failing(cs),
                    ]
                )
                + ' |'
            )
    return 0


def cmd_list(_args):
    for name, (_, _, description) in SCENARIOS.items():
        print(f'{name:<21} {description}')
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog='indep_motion.py',
        description='Independent logs of a moving robot wrist with their truth, and checks of `ftloc locate` and `ftloc calibrate`.',
    )
    sub = parser.add_subparsers(dest='command', required=True)
    gen = sub.add_parser('gen', help='write DIR/wrench.csv, DIR/truth.json and DIR/payload.json')
    gen.add_argument('scenario', choices=list(SCENARIOS))
    gen.add_argument('--seed', type=int, required=True)
    gen.add_argument('--out', required=True)
    gen.set_defaults(run=cmd_gen)
    chk = sub.add_parser('check', help='generate, run ftloc, compare with the truth')
    chk.add_argument('scenario', choices=list(SCENARIOS))
    seed = chk.add_mutually_exclusive_group(required=True)
    seed.add_argument('--seed', type=int)
    seed.add_argument('--seeds', help='comma-separated seeds, each checked')
    chk.add_argument('--ftloc', required=True, help='path of the ftloc binary')
    chk.add_argument('--method', help="passed to ftloc locate --method (default: ftloc's default)")
    chk.add_argument('--keep', metavar='DIR', help='generate into DIR and keep it (with ftloc\'s JSON)')
    chk.add_argument('--only', metavar='NAMES', help='comma-separated criterion names: the exit status depends on these alone')
    chk.add_argument(
        '--calibrate-args',
        metavar='ARGS',
        help="more arguments for ftloc calibrate, e.g. '--motion-window-secs 0.03' (studies; the criteria are the same)",
    )
    chk.add_argument(
        '--locate-args',
        metavar='ARGS',
        help="more arguments for ftloc locate, e.g. '--motion-window-secs 0.02' (studies; the criteria are the same)",
    )
    chk.set_defaults(run=cmd_check)
    tab = sub.add_parser('table', help='every scenario for a few seeds: Markdown summary tables')
    tab.add_argument('--ftloc', required=True)
    tab.add_argument('--method')
    tab.add_argument('--seeds', default='1,2,3')
    tab.add_argument('--scenarios', help='comma-separated scenarios (default: every scenario)')
    tab.set_defaults(run=cmd_table)
    slf = sub.add_parser('selftest', help='the generator against finite differences and its own bounds (oracles)')
    slf.add_argument('scenarios', nargs='*', metavar='SCENARIO', help='default: every scenario')
    slf.add_argument('--seed', type=int, default=1)
    slf.set_defaults(run=cmd_selftest)
    lst = sub.add_parser('list', help='the scenarios')
    lst.set_defaults(run=cmd_list)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except BrokenPipeError:
        sys.stderr.close()
        return 0


if __name__ == '__main__':
    sys.exit(main())
