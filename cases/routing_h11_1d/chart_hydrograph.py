"""Hydrograph at 50 000 ft of the H11 routing run against Sobey's reference.

usage: /usr/bin/python3 cases/routing_h11_1d/chart_hydrograph.py OUT_DIR   (writes OUT_DIR/hydrograph.png)
"""
import csv
import pathlib
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "out/routing_h11_1d")
here = pathlib.Path(__file__).resolve().parent
reference = np.loadtxt(here.parents[1] / "tests/data/california_water_olympics/waterolympics.csv", delimiter=",", skiprows=1)

def gauge(name):
    rows = [r for r in csv.reader(open(out / "probes" / name)) if r and not r[0].startswith("#")][1:]
    return np.array([[float(v) for v in r] for r in rows])

g50, g100 = gauge("gauge_x50000ft.csv"), gauge("gauge_x100000ft.csv")
inflow = gauge("boundary_inflow.csv")
fig, ax = plt.subplots(figsize=(8, 4.5))
ax.plot(inflow[:, 0] / 3600, inflow[:, 3], color="0.6", label="inflow (imposed)")
ax.plot(g50[:, 0] / 3600, g50[:, 5], label="sphswe, 50 000 ft")
ax.plot(g100[:, 0] / 3600, g100[:, 5], "--", label="sphswe, 100 000 ft")
ax.plot(reference[:, 0] / 3600, reference[:, 3], "o", ms=4, color="k", label="Sobey (2001), 50 000 ft")
ax.set_xlabel("time (h)")
ax.set_ylabel("discharge (m$^3$/s)")
ax.set_title("H11 hydrograph routing: 30.48 m x 45.72 km channel, S = 0.001, n = 0.045")
ax.legend()
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(out / "hydrograph.png", dpi=120)
print(f"wrote {out / 'hydrograph.png'}")
