#!/usr/bin/env python3
"""Charts accuracy against cost for the depth methods on the cylindrical dam break: depth by
the continuity equation alone, the same tied to the particles' arrangement
(physics.depth_consistency_2d = 0.1, the case's setting), and by kernel summation with Newton
iterations on h (the peer method, SWE-SPHysics / PySPH), at several spacings. For each run it prints the
mean |d - reference| over the three reference profiles (t = 0.1, 0.2, 0.3 s), the wall time and
the particle count, and writes error-vs-wall-time to OUT/depth_methods.png.

usage: /usr/bin/python3 cases/cylindrical_dambreak_2d/chart_depth_methods.py [build/sphswe] [OUT] [--threads N]
"""
import json, os, subprocess, sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

args = [a for a in sys.argv[1:] if not a.startswith("--")]
sphswe = args[0] if args else "build/sphswe"
out_root = args[1] if len(args) > 1 else "out/depth_methods"
threads = sys.argv[sys.argv.index("--threads") + 1] if "--threads" in sys.argv else "1"
here = os.path.dirname(os.path.abspath(__file__))
case = os.path.join(here, "case.toml")
reference_dir = os.path.join(here, "..", "..", "tests", "data", "pysph_swe")

# name: (depth_method, depth_consistency_2d), spacings
runs = {"continuity": (("continuity", "0"), [0.04, 0.02, 0.01]),
        "continuity + consistency": (("continuity", "0.1"), [0.04, 0.02, 0.01]),
        "summation": (("summation", "0"), [0.04, 0.02, 0.01])}
results = {}
print("%-24s %8s %10s %10s %12s" % ("method", "spacing", "particles", "wall s", "mean error"))
for method, ((depth_method, consistency), spacings) in runs.items():
    for dx in spacings:
        out = os.path.join(out_root, "%s_%g" % (method.replace(" + ", "_"), dx))
        subprocess.run([sphswe, "run", case, "--out", out, "--quiet", "--threads", threads,
                        "--set", "physics.depth_method=" + depth_method,
                        "--set", "physics.depth_consistency_2d=" + consistency, "--set", "region[0].spacing=%g" % dx,
                        "--set", "output.frames=false"], check=True)
        errors = []
        for k, tag in ((1, "0.100"), (2, "0.200"), (3, "0.300")):
            ref = np.genfromtxt(os.path.join(reference_dir, "cyl_dam_t0%d.csv" % k), delimiter=",")
            prof = np.genfromtxt(os.path.join(out, "probes", "profile_diameter_t%s.csv" % tag), delimiter=",",
                                 comments="#", skip_header=1)
            errors.append(np.mean(np.abs(np.interp(ref[:, 0], prof[:, 1], prof[:, 3]) - ref[:, 1])))
        summary = json.load(open(os.path.join(out, "summary.json")))
        error = float(np.mean(errors))
        results.setdefault(method, []).append((summary["wall_time_s"], error, dx))
        print("%-24s %8g %10d %10.2f %10.4f m" % (method, dx, summary["particles_2d"], summary["wall_time_s"], error))

plt.figure(figsize=(6, 4.5))
for method, points in results.items():
    wall, error, dx = zip(*points)
    plt.loglog(wall, error, "o-", label=method)
    for w, e, d in points:
        plt.annotate("dx = %g" % d, (w, e), textcoords="offset points", xytext=(4, 4), fontsize=8)
plt.xlabel("wall time (s, %s thread%s)" % (threads, "" if threads == "1" else "s"))
plt.ylabel("mean |d - reference| (m)")
plt.title("Cylindrical dam break: accuracy against cost")
plt.legend()
plt.grid(True, which="both", alpha=0.3)
plt.tight_layout()
plt.savefig(os.path.join(out_root, "depth_methods.png"), dpi=120)
print("chart:", os.path.join(out_root, "depth_methods.png"))
