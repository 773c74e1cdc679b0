"""What scripts/mujoco_contacts.py and scripts/mujoco_moving.py share: the
command line and the F/T sensor's sign."""

import argparse

import numpy as np


def arguments(doc, extra=()):
    """The parsed command line: --out, --seed, the wrench noise, and
    `extra` (name, default, help) float options."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--force-noise", type=float, default=0.03, help="N per axis")
    ap.add_argument("--torque-noise", type=float, default=0.0015, help="N*m per axis")
    for name, default, text in extra:
        ap.add_argument(name, type=float, default=default, help=text)
    return ap.parse_args()


def sensor_wrench(sensordata):
    """The F/T sensor's reading from MuJoCo's `force` and `torque` sensors
    (the first six values): MuJoCo gives the wrench the wrist (the parent)
    exerts on the tool; an F/T sensor reports the tool's wrench on it, the
    opposite (a tool at rest reads its weight, downward)."""
    return -np.array(sensordata[:6])
