#!/usr/bin/python3
"""The wave each interface of coupled_dambreak reflects, at several time steps and spacings.

usage: /usr/bin/python3 cases/coupled_dambreak/reflection_sweep.py [--cfl 0.8 0.4 0.2]
       [--spacing 0.5] [--threads 2] [--out out/reflection_sweep] [--sphswe build/sphswe]

For each Courant number and spacing, runs case.toml (coupled), first_line_only.toml (the region
extended to 800 m: the first interface without the second) and all_1d.toml at that step and
spacing (frames off), and prints, as the test does (tests/couple/test_coupler_validation.cpp),
the largest difference from the run without that interface once the bore has passed, over the
incident height (Stoker: 0.227 m):
  1D -> 2D line: x = 590 m, the coupled run against all-1D;
  2D -> 1D line: x = 680 m (section mean of five gauges), the coupled run against
                 first_line_only.toml (the test uses all_2d.toml, which carries the first
                 line's offset too and costs 25 s a run: first_line_only holds only that line).
The references are run at the same step and spacing, so the figures show whether a reflection
shrinks as the step or the spacing does (cases/coupled_dambreak/README.md, "The coupler twice a
step"). A run of the three at cfl 0.2 takes about a minute on 2 cores; at spacing 0.25 m, two.
"""
import argparse
import pathlib
import subprocess
import sys

import numpy as np

CASE = pathlib.Path(__file__).resolve().parent
HM, H0, X_DAM, SHOCK = 0.7269, 0.5, 450.0, 2.957  # Stoker's middle state, bed depth, dam, bore speed (m, m/s)


def gauge(out, name):
    data = np.genfromtxt(out / "probes" / f"gauge_{name}.csv", delimiter=",", comments="#", skip_header=1)
    return data[:, 0], data[:, 1]


def section_mean(out, x):
    t, total = None, 0
    for y in (1, 3, 5, 7, 9):
        t, d = gauge(out, f"{x}_y{y}")
        total = total + d / 5
    return t, total


def reflection(coupled, reference, x):
    """Largest |coupled - reference| after the bore has passed x (+5 s), over the incident height."""
    t, d = coupled
    after = t > (x - X_DAM) / SHOCK + 5
    diff = d[after] - np.interp(t[after], reference[0], reference[1])
    k = int(np.argmax(np.abs(diff)))
    return abs(diff[k]) / (HM - H0), t[after][k], diff[k]


def run(sphswe, toml, out, cfl, spacing, threads):
    sets = ["output.frames=false", f"time.cfl={cfl}"]
    keys = ["reach[0].spacing"] if toml == "all_1d.toml" else ["reach[0].spacing", "reach[1].spacing", "region[0].spacing"]
    sets += [f"{k}={spacing}" for k in keys]
    cmd = [sphswe, "run", str(CASE / toml), "--out", str(out), "--quiet", "--threads", str(threads)]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--cfl", type=float, nargs="+", default=[0.8, 0.4, 0.2])
    parser.add_argument("--spacing", type=float, nargs="+", default=[0.5])
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", type=pathlib.Path, default=pathlib.Path("out/reflection_sweep"))
    parser.add_argument("--sphswe", default="build/sphswe")
    args = parser.parse_args()
    if not pathlib.Path(args.sphswe).exists():
        sys.exit(f"error: {args.sphswe} does not exist (build first, or give --sphswe)")
    print("| spacing [m] | cfl | 1D -> 2D (x = 590 m, vs all-1D) | 2D -> 1D (x = 680 m, vs first_line_only) |")
    print("|---|---|---|---|")
    for spacing in args.spacing:
        for cfl in args.cfl:
            outs = {}
            for toml in ("case.toml", "first_line_only.toml", "all_1d.toml"):
                outs[toml] = args.out / f"dx{spacing}_cfl{cfl}_{toml.removesuffix('.toml')}"
                run(args.sphswe, toml, outs[toml], cfl, spacing, args.threads)
            first = reflection(gauge(outs["case.toml"], "x590"), gauge(outs["all_1d.toml"], "x590"), 590)
            second = reflection(section_mean(outs["case.toml"], "x680"), section_mean(outs["first_line_only.toml"], "x680"), 680)
            cell = lambda r: f"{100 * r[0]:.1f} % ({1000 * r[2]:+.1f} mm at {r[1]:.1f} s)"
            print(f"| {spacing} | {cfl} | {cell(first)} | {cell(second)} |", flush=True)


if __name__ == "__main__":
    main()
