#!/usr/bin/env python3
"""A one-hour 1 kHz wrench log with 9 contacts, for the `--plot` timing of
benches/RESULTS.md ("Pictures"): quiet Gaussian noise at the level and
spread of the first 0.3 s of a `press` log, with that whole 6.2 s log (3
presses) pasted in at 1000, 2000 and 3000 s.

    ftloc simulate press --seed 1 --out press1
    python3 scripts/few_contacts_log.py press1/wrench.csv few/wrench.csv
"""
import random
import statistics
import sys

press_path, out_path = sys.argv[1], sys.argv[2]
with open(press_path) as f:
    header = f.readline()
    press = [[float(v) for v in line.split(",")] for line in f]
quiet = [row[1:] for row in press if row[0] < 0.3]
means = [statistics.fmean(c) for c in zip(*quiet)]
stds = [statistics.stdev(c) for c in zip(*quiet)]
pasted = {}
for at in (1000, 2000, 3000):
    for i, row in enumerate(press):
        pasted[at * 1000 + i] = row[1:]
rng = random.Random(1)
with open(out_path, "w") as out:
    out.write(header)
    for k in range(3_600_001):
        values = pasted.get(k) or [rng.gauss(m, s) for m, s in zip(means, stds)]
        out.write(f"{k / 1000:.3f}," + ",".join(f"{v:.6g}" for v in values) + "\n")
