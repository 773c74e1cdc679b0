"""Contacts on a tool simulated by MuJoCo (PyPI `mujoco`), written as an
ftloc wrench log: a physics engine's contacts, not ftloc's own simulator.

The scene (MJCF below): a wrist fixed in the world, turned 30 deg about z
and tilted 20 deg about x, carrying a welded tool: a 60 x 40 x 30 mm box
8 cm below the wrist and a 6 mm-radius capsule finger under it. The
force/torque sensor is a MuJoCo `force` + `torque` pair on a site at the
wrist origin (the interaction between the tool and the wrist, in the site
frame: the frame ftloc reports in). A pusher (a 4 mm sphere on three slide
joints driven by stiff position actuators, friction 1, elliptic cones)
presses each target point on the tool: it approaches along the surface
normal, pushes 4 mm past the surface (about 8 N), then circles 1.5 mm
tangentially (the actuator's pull, held by friction below the cone,
turns the contact force by about 20 deg: the wrench alone then fixes the
point), and withdraws. MuJoCo applies each contact force at its
`contact.pos`; the truth of an event is the mean `contact.pos` over the
samples with a contact weighted by the contact force, in the sensor frame,
with its force-weighted RMS spread (the contact creeps a little under the
soft friction).

Output (`--out DIR`): `wrench.csv` (t, fx..fz, tx..tz: N and N*m, the
sensor's reading plus seeded Gaussian noise of `--force-noise` N and
`--torque-noise` N*m per axis and a constant bias), `truth.json`
(events: t_start, t_end, point_in_sensor, spread_m (force-weighted RMS),
max_deviation_m, peak_force_n, cone_half_angle_deg of the force
directions). The sign of MuJoCo's sensor reading
does not matter to ftloc: a line of action is the same for (f, m) and
(-f, -m).
"""

import json
import math
import os

import mujoco
import numpy as np

import mujoco_common

SCENE = """
<mujoco model="ftloc-tool">
  <option timestep="0.0005" gravity="0 0 -9.81" cone="elliptic"/>
  <default>
    <geom solref="0.002 1" solimp="0.95 0.99 0.001" friction="1 0.005 0.0001"/>
  </default>
  <worldbody>
    <body name="wrist" pos="0 0 0.6" euler="20 0 30">
      <site name="ft" pos="0 0 0" size="0.005"/>
      <body name="tool">
        <geom name="box" type="box" size="0.03 0.02 0.015" pos="0.005 -0.004 -0.08" mass="0.4"/>
        <geom name="finger" type="capsule" fromto="0.01 0 -0.095 0.01 0 -0.14" size="0.006" mass="0.05"/>
      </body>
    </body>
    <body name="pusher" pos="0 0 0" gravcomp="1">
      <joint name="px" type="slide" axis="1 0 0" damping="20"/>
      <joint name="py" type="slide" axis="0 1 0" damping="20"/>
      <joint name="pz" type="slide" axis="0 0 1" damping="20"/>
      <geom name="tip" type="sphere" size="0.004" mass="0.05" contype="1" conaffinity="1"/>
    </body>
  </worldbody>
  <actuator>
    <position joint="px" kp="2000" ctrlrange="-1 1"/>
    <position joint="py" kp="2000" ctrlrange="-1 1"/>
    <position joint="pz" kp="2000" ctrlrange="-1 1"/>
  </actuator>
  <sensor>
    <force site="ft"/>
    <torque site="ft"/>
  </sensor>
</mujoco>
"""

# Target points in the tool frame (the wrist's), with the outward normal of
# the surface there: faces of the box and the finger's side and tip.
TARGETS = [
    ((0.035, 0.000, -0.080), (1, 0, 0)),
    ((0.005, 0.016, -0.075), (0, 1, 0)),
    ((-0.015, -0.024, -0.085), (0, -1, 0)),
    ((-0.025, 0.006, -0.080), (-1, 0, 0)),
    ((0.016, 0.000, -0.120), (1, 0, 0)),
    ((0.010, 0.000, -0.146), (0, 0, -1)),
]
TIP_RADIUS = 0.004
CLEAR = 0.006  # m off the surface between contacts
DEPTH = 0.004  # m past the surface: the press
CIRCLE = 0.0015  # m, tangential circle radius
RATE_HZ = 1000.0


def tangents(n):
    n = np.asarray(n, float)
    a = np.array([0.0, 0.0, 1.0]) if abs(n[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    u = np.cross(n, a)
    u /= np.linalg.norm(u)
    return u, np.cross(n, u)


TOOL_CENTRE = np.array([0.005, -0.004, -0.1])
SAFE_RADIUS = 0.15  # m from TOOL_CENTRE: the whole tool is within 0.06 m


def smooth(s):
    return 0.5 * (1 - math.cos(math.pi * s))


def transit(a, b):
    """Segments from point a to point b around the tool: out to the safe
    sphere, along it, and in."""
    da = (a - TOOL_CENTRE) / np.linalg.norm(a - TOOL_CENTRE)
    db = (b - TOOL_CENTRE) / np.linalg.norm(b - TOOL_CENTRE)
    oa, ob = TOOL_CENTRE + SAFE_RADIUS * da, TOOL_CENTRE + SAFE_RADIUS * db
    angle = math.acos(max(-1.0, min(1.0, float(da @ db))))
    axis = np.cross(da, db)
    if np.linalg.norm(axis) < 1e-9:
        axis = np.cross(da, [0.0, 0.0, 1.0]) if abs(da[2]) < 0.9 else np.cross(da, [1.0, 0.0, 0.0])
    axis /= np.linalg.norm(axis)

    def arc(s):
        th = angle * smooth(s)
        d = da * math.cos(th) + np.cross(axis, da) * math.sin(th) + axis * (axis @ da) * (1 - math.cos(th))
        return TOOL_CENTRE + SAFE_RADIUS * d

    return [
        (0.2, lambda s: a + (oa - a) * smooth(s), None),
        (0.4, arc, None),
        (0.2, lambda s: ob + (b - ob) * smooth(s), None),
    ]


def schedule(quiet_secs=0.4):
    """Segments (duration, f(s) -> target in the tool frame, event index or None)."""
    plan = []
    previous = None
    for k, (p, n) in enumerate(TARGETS):
        p, n = np.asarray(p, float), np.asarray(n, float)
        u, v = tangents(n)
        centre = p + n * TIP_RADIUS  # the sphere's centre touching the surface
        far = centre + n * CLEAR
        press = centre - n * DEPTH
        if previous is not None:
            plan.extend(transit(previous, far))
        plan.append((quiet_secs, lambda s, far=far: far, None))
        plan.append((0.15, lambda s, far=far, press=press: far + (press - far) * smooth(s), k))
        plan.append((0.6, lambda s, press=press, u=u, v=v: press + CIRCLE * math.sin(math.pi * s) ** 2
                     * (u * math.cos(4 * math.pi * s) + v * math.sin(4 * math.pi * s)), k))
        plan.append((0.15, lambda s, far=far, press=press: press + (far - press) * smooth(s), k))
        plan.append((quiet_secs, lambda s, far=far: far, None))
        previous = far
    return plan


def main():
    args = mujoco_common.arguments(__doc__)
    os.makedirs(args.out, exist_ok=True)
    rng = np.random.default_rng(args.seed)

    model = mujoco.MjModel.from_xml_string(SCENE)
    data = mujoco.MjData(model)
    wrist = model.body("wrist").id
    site = model.site("ft").id
    tip = model.geom("tip").id
    tool_geoms = {model.geom("box").id, model.geom("finger").id}
    mujoco.mj_forward(model, data)
    r_world_tool = data.xmat[wrist].reshape(3, 3).copy()
    p_world_tool = data.xpos[wrist].copy()
    r_site = data.site_xmat[site].reshape(3, 3).copy()
    p_site = data.site_xpos[site].copy()

    def tool_to_world(x):
        return p_world_tool + r_world_tool @ x

    plan = schedule()
    # Start the pusher at the first far point.
    data.qpos[:3] = tool_to_world(plan[0][1](0.0))
    data.ctrl[:3] = data.qpos[:3]
    mujoco.mj_forward(model, data)
    decimate = round(1.0 / (RATE_HZ * model.opt.timestep))
    rows, contact_log = [], []
    t = 0.0
    step = 0
    bias = rng.normal(0.0, 1.0, 6) * np.array([0.2, 0.2, 0.2, 0.01, 0.01, 0.01])
    for duration, target, label in plan:
        n_steps = round(duration / model.opt.timestep)
        for i in range(n_steps):
            s = (i + 1) / n_steps
            data.ctrl[:3] = tool_to_world(target(s))
            mujoco.mj_step(model, data)
            step += 1
            if step % decimate:
                continue
            t = step * model.opt.timestep
            wrench = mujoco_common.sensor_wrench(data.sensordata)
            noisy = wrench + bias + rng.normal(0.0, 1.0, 6) * np.array([args.force_noise] * 3 + [args.torque_noise] * 3)
            rows.append((t, *noisy))
            for j in range(data.ncon):
                c = data.contact[j]
                if tip in (c.geom1, c.geom2) and tool_geoms & {c.geom1, c.geom2}:
                    p = r_site.T @ (np.array(c.pos) - p_site)
                    in_contact_frame = np.zeros(6)
                    mujoco.mj_contactForce(model, data, j, in_contact_frame)
                    contact_log.append((t, label, p, wrench[:3].copy(), float(np.linalg.norm(in_contact_frame[:3]))))
    # Force directions of each event, from the noiseless contact frames.
    events = []
    for k in range(len(TARGETS)):
        samples = [(t, p, f, w) for t, label, p, f, w in contact_log if label == k]
        if not samples:
            continue
        pts = np.array([p for _, p, _, _ in samples])
        # The point the wrench fixes is force-weighted: weigh by each sample's
        # contact force (the contact creeps a little under soft friction).
        weights = np.array([w for _, _, _, w in samples])
        mean = (pts * weights[:, None]).sum(axis=0) / weights.sum()
        rms = float(np.sqrt((((pts - mean) ** 2).sum(axis=1) * weights).sum() / weights.sum()))
        forces = np.array([f for _, _, f, _ in samples]) - np.array(rows[0][1:4]) + bias[:3]
        norms = np.linalg.norm(forces, axis=1)
        strong = forces[norms > 0.5 * norms.max()]
        unit = strong / np.linalg.norm(strong, axis=1)[:, None]
        mean_dir = unit.mean(axis=0) / np.linalg.norm(unit.mean(axis=0))
        events.append({
            "index": k,
            "t_start": samples[0][0],
            "t_end": samples[-1][0],
            "samples": len(samples),
            "point_in_sensor": mean.tolist(),
            "spread_m": rms,
            "max_deviation_m": float(np.sqrt(((pts - mean) ** 2).sum(axis=1).max())),
            "peak_force_n": float(norms.max()),
            "cone_half_angle_deg": float(np.degrees(np.arccos(np.clip(unit @ mean_dir, -1, 1)).max())),
        })
    with open(os.path.join(args.out, "wrench.csv"), "w") as f:
        f.write("t,fx,fy,fz,tx,ty,tz\n")
        for r in rows:
            f.write("%.4f,%s\n" % (r[0], ",".join("%.6f" % x for x in r[1:])))
    truth = {
        "generator": "scripts/mujoco_contacts.py (MuJoCo %s)" % mujoco.__version__,
        "seed": args.seed,
        "rate_hz": RATE_HZ,
        "noise_std": {"force_n": args.force_noise, "torque_nm": args.torque_noise},
        "events": events,
    }
    with open(os.path.join(args.out, "truth.json"), "w") as f:
        json.dump(truth, f, indent=1)
    print(json.dumps({"rows": len(rows), "events": len(events)}))


if __name__ == "__main__":
    main()
