"""A moving robot simulated by MuJoCo (PyPI `mujoco`): free motion to
calibrate the tool's payload, then contacts while the wrist turns, written
as ftloc logs with IMU and pose columns. None of ftloc's code or physics.

The scene (MJCF below): a wrist on a free joint, held by a stiff weld to a
mocap target that follows a scripted trajectory (so MuJoCo integrates the
real rigid-body dynamics of the wrist and its load), carrying a welded tool
(a 0.8 kg box off-centre and a 0.1 kg capsule finger: mass 0.9 kg, centre
of mass and inertia from MuJoCo's model). The sensor is a site at the
wrist-tool interface with MuJoCo's `force`, `torque`, `accelerometer` and
`gyro` sensors (the IMU at the sensor, in its frame) and its pose.

1. `free.csv`: 12 s of free motion (sums of sines in all six axes,
   rotations up to about 60 deg, accelerations up to a few m/s^2) for
   `ftloc calibrate`.
2. `contacts.csv`: the tool presses three of its points against a fixed 5 mm
   sphere; while pressed the wrist turns the tool by +-15 deg about the
   contact point (the contact force, fixed in the world, turns in the
   sensor frame: the wrench alone fixes the point) and between contacts it
   moves freely. The truth of a contact is the force-weighted mean of
   MuJoCo's `contact.pos` in the sensor frame, with its RMS spread.

Columns: t, fx..fz, tx..tz (sensor frame, N and N*m: the tool's wrench on
the sensor, the negative of MuJoCo's `force`/`torque` reading, which is the
wrist's wrench on the tool; with seeded Gaussian noise and a constant
bias), ax..az (the accelerometer: specific force,
+9.81 m/s^2 upward at rest), wx..wz (gyro, rad/s), qw..qz, px..pz (the
sensor's pose in the world), at 1 kHz. `truth.json`: the payload (mass,
centre of mass and inertia about it in sensor axes), the noise, and the
contact events.
"""

import json
import math
import os

import mujoco
import numpy as np

import mujoco_common

SCENE = """
<mujoco model="ftloc-moving">
  <option timestep="0.0005" gravity="0 0 -9.81" cone="elliptic"/>
  <default>
    <geom solref="0.002 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001"/>
  </default>
  <worldbody>
    <body name="target" mocap="true" pos="0 0 0.6"/>
    <body name="obstacle" pos="0.3 0 0.4">
      <geom name="ball" type="sphere" size="0.005"/>
    </body>
    <body name="wrist" pos="0 0 0.6">
      <freejoint/>
      <geom type="cylinder" size="0.03 0.01" pos="0 0 0.012" mass="0.3" contype="0" conaffinity="0"/>
      <body name="tool">
        <site name="ft" pos="0 0 0" size="0.005"/>
        <geom name="box" type="box" size="0.03 0.02 0.015" pos="0.005 -0.004 -0.08" mass="0.8"/>
        <geom name="finger" type="capsule" fromto="0.01 0 -0.095 0.01 0 -0.14" size="0.006" mass="0.1"/>
      </body>
    </body>
  </worldbody>
  <equality>
    <weld body1="wrist" body2="target" solref="0.005 1"/>
  </equality>
  <sensor>
    <force site="ft"/>
    <torque site="ft"/>
    <accelerometer site="ft"/>
    <gyro site="ft"/>
  </sensor>
</mujoco>
"""

RATE_HZ = 1000.0
OBSTACLE = np.array([0.3, 0.0, 0.4])
OBSTACLE_RADIUS = 0.005
# Points on the tool (sensor frame) pressed against the obstacle, with the
# outward normal there and how far past touching the target pushes (the
# weld's sag under the tool's weight adds to it where the tool hangs into
# the sphere).
TARGETS = [
    ((0.035, 0.000, -0.080), (1.0, 0.0, 0.0), 0.0003),
    ((0.005, 0.016, -0.075), (0.0, 1.0, 0.0), 0.0003),
    ((0.010, 0.000, -0.146), (0.0, 0.0, -1.0), 0.0),
]


def quat_of_rotvec(r):
    angle = float(np.linalg.norm(r))
    if angle < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    axis = r / angle
    return np.concatenate([[math.cos(angle / 2)], axis * math.sin(angle / 2)])


def rotmat(q):
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, q)
    return m.reshape(3, 3)


def qmul(a, b):
    out = np.zeros(4)
    mujoco.mju_mulQuat(out, a, b)
    return out


def ramp(s):
    return 0.5 * (1 - math.cos(math.pi * min(max(s, 0.0), 1.0)))


HOME = np.array([0.0, 0.0, 0.6])


def free_pose(t):
    """The mocap pose (position, quaternion) of the free motion at t (its
    amplitude ramps in over the first second)."""
    env = ramp(t)
    p = HOME + env * np.array([
        0.08 * math.sin(1.3 * t) + 0.03 * math.sin(3.1 * t + 1.0),
        0.07 * math.sin(1.1 * t + 0.5) + 0.02 * math.sin(2.7 * t),
        0.06 * math.sin(0.9 * t + 1.5) + 0.02 * math.sin(3.7 * t + 0.3),
    ])
    r = env * np.array([
        0.6 * math.sin(0.8 * t) + 0.2 * math.sin(2.3 * t + 0.4),
        0.5 * math.sin(0.7 * t + 1.0) + 0.2 * math.sin(2.9 * t + 1.2),
        0.9 * math.sin(0.5 * t + 0.2) + 0.2 * math.sin(1.9 * t),
    ])
    return p, quat_of_rotvec(r)


def contact_plan(start):
    """Segments (duration, f(s) -> (position, quaternion), event index),
    from the pose `start`."""
    plan = []
    previous = start
    for k, (point, normal, press) in enumerate(TARGETS):
        point, normal = np.array(point), np.array(normal)
        # The tool orientation that turns the point's outward normal to +x:
        # the tool comes at the obstacle from its -x side.
        want = np.array([1.0, 0.0, 0.0])
        axis = np.cross(normal, want)
        if np.linalg.norm(axis) < 1e-9:
            q = np.array([1.0, 0.0, 0.0, 0.0]) if normal @ want > 0 else quat_of_rotvec(np.array([0.0, 0.0, math.pi]))
        else:
            q = quat_of_rotvec(axis / np.linalg.norm(axis) * math.acos(max(-1.0, min(1.0, normal @ want))))
        r = rotmat(q)
        touch = OBSTACLE - want * OBSTACLE_RADIUS  # the contact point in the world
        p_touch = touch - r @ point
        p_far = p_touch - want * 0.02
        p_press = p_touch + want * press
        u = np.cross(want, [0.0, 0.0, 1.0])
        u /= np.linalg.norm(u)
        v = np.cross(want, u)

        def move(a, b, duration):
            (pa, qa), (pb, qb) = a, b
            def f(s, pa=pa, qa=qa, pb=pb, qb=qb):
                w = ramp(s)
                qd = qmul(qb, np.array([qa[0], -qa[1], -qa[2], -qa[3]]))
                if qd[0] < 0:
                    qd = -qd
                angle = 2 * math.acos(min(1.0, qd[0]))
                axis = qd[1:] / (np.linalg.norm(qd[1:]) or 1.0)
                return pa + (pb - pa) * w, qmul(quat_of_rotvec(axis * angle * w), qa)
            return (duration, f, None)

        plan.append(move(previous, (p_far, q), 1.2))
        plan.append(move((p_far, q), (p_press, q), 0.3))
        plan[-1] = (plan[-1][0], plan[-1][1], k)

        def wobble(s, p_press=p_press, q=q, touch=OBSTACLE, u=u, v=v):
            # Turn about the sphere's centre, up to 15 deg with the axis going
            # round: the face stays tangent to the sphere at the same tool
            # point (the foot of the centre on the face turns with the tool),
            # while the tool slides over the sphere, so the friction and the
            # push along the turned normal turn the contact force in the
            # sensor frame.
            a = math.radians(15) * math.sin(math.pi * s) ** 2
            rv = a * (u * math.cos(2 * math.pi * s) + v * math.sin(2 * math.pi * s))
            dq = quat_of_rotvec(rv)
            rd = rotmat(dq)
            return touch + rd @ (p_press - touch), qmul(dq, q)

        plan.append((1.2, wobble, k))
        last = move((p_press, q), (p_far, q), 0.3)
        plan.append((last[0], last[1], k))
        previous = (p_far, q)
    plan.append(move(previous, start, 1.2))
    return plan


def main():
    args = mujoco_common.arguments(
        __doc__,
        [
        ("--accel-noise", 0.01, "m/s^2 per axis"),
        ("--gyro-noise", 0.002, "rad/s per axis"),
    ],
    )
    os.makedirs(args.out, exist_ok=True)
    rng = np.random.default_rng(args.seed)

    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    tool = model.body("tool").id
    site = model.site("ft").id
    ball = model.geom("ball").id
    tool_geoms = {model.geom("box").id, model.geom("finger").id}
    mocap = model.body("target").mocapid[0]
    decimate = round(1.0 / (RATE_HZ * model.opt.timestep))
    bias = rng.normal(0.0, 1.0, 6) * np.array([0.2, 0.2, 0.2, 0.01, 0.01, 0.01])
    noise = np.array([args.force_noise] * 3 + [args.torque_noise] * 3 + [args.accel_noise] * 3 + [args.gyro_noise] * 3)

    def set_target(p, q):
        data.mocap_pos[mocap] = p
        data.mocap_quat[mocap] = q

    p0, q0 = free_pose(0.0)
    data.qpos[:3], data.qpos[3:7] = p0, q0
    set_target(p0, q0)
    mujoco.mj_forward(model, data)
    step = 0
    logs = {"free": [], "contacts": []}
    contact_log = []

    def record(which, label):
        t = step * model.opt.timestep
        reading = np.concatenate([mujoco_common.sensor_wrench(data.sensordata), data.sensordata[6:12]])
        noisy = reading + np.concatenate([bias, np.zeros(6)]) + rng.normal(0.0, 1.0, 12) * noise
        q = np.zeros(4)
        mujoco.mju_mat2Quat(q, data.site_xmat[site])
        logs[which].append((t, *noisy, *q, *data.site_xpos[site]))
        if which == "contacts":
            r_site = data.site_xmat[site].reshape(3, 3)
            for j in range(data.ncon):
                c = data.contact[j]
                if ball in (c.geom1, c.geom2) and tool_geoms & {c.geom1, c.geom2}:
                    f6 = np.zeros(6)
                    mujoco.mj_contactForce(model, data, j, f6)
                    contact_log.append((t, label, r_site.T @ (np.array(c.pos) - data.site_xpos[site]), float(np.linalg.norm(f6[:3]))))

    # Settle at the start pose, then the free motion.
    for _ in range(round(0.5 / model.opt.timestep)):
        mujoco.mj_step(model, data)
    step = 0
    free_secs = 12.0
    for i in range(round(free_secs / model.opt.timestep)):
        t = (i + 1) * model.opt.timestep
        set_target(*free_pose(t))
        mujoco.mj_step(model, data)
        step += 1
        if step % decimate == 0:
            record("free", None)
    # The contacts, continuing from the free motion's end pose.
    step = 0
    plan = contact_plan(free_pose(free_secs))
    for duration, target, label in plan:
        n = round(duration / model.opt.timestep)
        for i in range(n):
            set_target(*target((i + 1) / n))
            mujoco.mj_step(model, data)
            step += 1
            if step % decimate == 0:
                record("contacts", label)

    header = "t,fx,fy,fz,tx,ty,tz,ax,ay,az,wx,wy,wz,qw,qx,qy,qz,px,py,pz\n"
    for which, rows in logs.items():
        with open(os.path.join(args.out, which + ".csv"), "w") as f:
            f.write(header)
            for r in rows:
                f.write("%.4f,%s\n" % (r[0], ",".join("%.9g" % x for x in r[1:])))
    # The payload as MuJoCo has it: the tool body's mass, centre of mass and
    # inertia about it (principal axes at body_iquat), in the sensor axes.
    mass = float(model.body_mass[tool])
    com = model.body_ipos[tool].copy()
    r_i = rotmat(model.body_iquat[tool])
    inertia = r_i @ np.diag(model.body_inertia[tool]) @ r_i.T
    events = []
    for k in range(len(TARGETS)):
        samples = [(t, p, w) for t, label, p, w in contact_log if label == k]
        if not samples:
            continue
        pts = np.array([p for _, p, _ in samples])
        w = np.array([x for _, _, x in samples])
        mean = (pts * w[:, None]).sum(axis=0) / w.sum()
        events.append({
            "index": k,
            "t_start": samples[0][0],
            "t_end": samples[-1][0],
            "samples": len(samples),
            "point_in_sensor": mean.tolist(),
            "spread_m": float(np.sqrt((((pts - mean) ** 2).sum(axis=1) * w).sum() / w.sum())),
            "median_contact_force_n": float(np.median(w)),
        })
    truth = {
        "generator": "scripts/mujoco_moving.py (MuJoCo %s)" % mujoco.__version__,
        "seed": args.seed,
        "rate_hz": RATE_HZ,
        "payload": {"mass_kg": mass, "com_m": com.tolist(), "inertia_kgm2": inertia.tolist(),
                    "force_bias_n": bias[:3].tolist(), "torque_bias_nm": bias[3:].tolist()},
        "noise_std": {"force_n": args.force_noise, "torque_nm": args.torque_noise,
                      "accel_mps2": args.accel_noise, "gyro_radps": args.gyro_noise},
        "events": events,
    }
    with open(os.path.join(args.out, "truth.json"), "w") as f:
        json.dump(truth, f, indent=1)
    print(json.dumps({"free_rows": len(logs["free"]), "contact_rows": len(logs["contacts"]), "events": len(events)}))


if __name__ == "__main__":
    main()
