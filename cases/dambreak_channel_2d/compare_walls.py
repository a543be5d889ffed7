#!/usr/bin/env python3
"""Runs the 2D dam break laid out as a uniform lattice (uniform.toml) with each kind of wall
(dummy, mirror, repellent) and prints, for each, the centreline mean |d - Stoker| at t = 20 s,
the middle-state depth and the depth spread across the width at x = 400, 600, 650 m (sampled at
y = 2..18 m), plus the wall time.

usage: /usr/bin/python3 cases/dambreak_channel_2d/compare_walls.py [build/sphswe] [out-dir]
"""
import json, math, os, subprocess, sys

sphswe = sys.argv[1] if len(sys.argv) > 1 else "build/sphswe"
out_root = sys.argv[2] if len(sys.argv) > 2 else "out/compare_walls"
case = os.path.join(os.path.dirname(os.path.abspath(__file__)), "uniform.toml")
g, hl, hr, x0, t = 9.81, 10.0, 1.0, 500.0, 20.0


def stoker_depth(x):
    def f(c):
        h = c * c / g
        return 2 * (math.sqrt(g * hl) - c) - (h - hr) * math.sqrt(g * (h + hr) / (2 * h * hr))
    a, b = math.sqrt(g * hr), math.sqrt(g * hl)
    for _ in range(200):
        m = 0.5 * (a + b)
        a, b = (a, m) if f(a) * f(m) <= 0 else (m, b)
    cm = 0.5 * (a + b)
    hm = cm * cm / g
    um = 2 * (math.sqrt(g * hl) - cm)
    shock = hm * um / (hm - hr)
    if x <= x0 - t * math.sqrt(g * hl):
        return hl
    if x <= x0 + t * (2 * math.sqrt(g * hl) - 3 * cm):
        return (2 * math.sqrt(g * hl) - (x - x0) / t) ** 2 / (9 * g)
    if x <= x0 + t * shock:
        return hm
    return hr


def profile(path):
    rows = []
    with open(path) as f:
        for line in f:
            if line[0].isdigit() or line[0] == "-":
                v = line.split(",")
                rows.append((float(v[1]), float(v[2]), float(v[3])))  # x, y, d
    return rows


print("%-10s %12s %10s %8s %8s %8s %8s" % ("wall", "centre err", "middle", "x=400", "x=600", "x=650", "wall s"))
for kind in ("dummy", "mirror", "repellent"):
    out = os.path.join(out_root, kind)
    subprocess.run([sphswe, "run", case, "--out", out, "--quiet", "--set", "region[0].wall=" + kind,
                    "--set", "output.frames=false"], check=True)
    centre = profile(os.path.join(out, "probes", "profile_centreline_t20.000.csv"))
    error = sum(abs(d - stoker_depth(x)) for x, _, d in centre) / len(centre)
    middle = [d for x, _, d in centre if 600 <= x <= 640]
    spreads = []
    for x in ("400", "600", "650"):
        across = [d for _, y, d in profile(os.path.join(out, "probes", "profile_across_x%s_t20.000.csv" % x)) if 2 <= y <= 18]
        spreads.append(100 * (max(across) - min(across)) / (sum(across) / len(across)))
    wall = json.load(open(os.path.join(out, "summary.json")))["wall_time_s"]
    print("%-10s %10.4f m %8.3f m %7.2f%% %7.2f%% %7.2f%% %8.1f" % (kind, error, sum(middle) / len(middle), *spreads, wall))
