#!/usr/bin/python3
"""Gauges of cases/coupled_seiche: the coupled run's level against the all-1D and all-2D runs.

usage: /usr/bin/python3 cases/coupled_seiche/chart_gauges.py COUPLED_OUT ALL_1D_OUT ALL_2D_OUT
       [--save-to-case]

Reads <OUT>/probes/gauge_<name>.csv of the three runs (x100, x190, x250, x310, x400, x480;
column 3 is the level in both models). Writes COUPLED_OUT/gauges.png (six panels, level against
time, the interfaces' positions in the titles) and prints per gauge the largest and the rms
level difference from the all-1D run over 0-200 s and 0-400 s, for the coupled and the all-2D
run. --save-to-case also copies the PNG to this folder as gauges.png.
"""
import argparse
import os
import shutil

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
GAUGES = [("x100", "upper reach"), ("x190", "upper reach, 10 m before the 1D -> 2D line"),
          ("x250", "region, y = 5 m"), ("x310", "lower reach, 10 m past the 2D -> 1D line"),
          ("x400", "lower reach"), ("x480", "lower reach")]


def level(out, name):
    data = np.loadtxt(os.path.join(out, "probes", f"gauge_{name}.csv"), delimiter=",", comments="#",
                      skiprows=1)
    return data[:, 0], data[:, 2]


def differences(run, reference, name, until):
    t, a = level(run, name)
    tr, b = level(reference, name)
    keep = t <= until + 1e-9
    d = a[keep] - np.interp(t[keep], tr, b)
    return np.abs(d).max(), np.sqrt(np.mean(d * d))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("coupled")
    parser.add_argument("all_1d")
    parser.add_argument("all_2d")
    parser.add_argument("--save-to-case", action="store_true")
    args = parser.parse_args()

    fig, axes = plt.subplots(3, 2, figsize=(12, 9), sharex=True)
    for ax, (name, where) in zip(axes.flat, GAUGES):
        for out, label, style in ((args.all_1d, "all-1D", "k-"), (args.all_2d, "all-2D", "b:"),
                                  (args.coupled, "coupled", "r-")):
            t, z = level(out, name)
            ax.plot(t, z, style, lw=1, label=label)
        ax.set_title(f"{name}: {where}", fontsize=9)
        ax.set_ylabel("level [m]")
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    axes[0][0].legend(fontsize=8)
    fig.suptitle("coupled_seiche: 1D 0-200 m | 2D 200-300 m | 1D 300-500 m, closed basin")
    fig.tight_layout()
    png = os.path.join(args.coupled, "gauges.png")
    fig.savefig(png, dpi=110)

    print("| gauge | coupled 0-200 s: largest / rms [mm] | all-2D | coupled 0-400 s | all-2D |")
    print("|---|---|---|---|---|")
    for name, _ in GAUGES:
        cells = []
        for until in (200, 400):
            for run in (args.coupled, args.all_2d):
                worst, rms = differences(run, args.all_1d, name, until)
                cells.append(f"{1e3 * worst:.0f} / {1e3 * rms:.1f}")
        print(f"| {name} | " + " | ".join(cells) + " |")
    print(f"wrote {png}")
    if args.save_to_case:
        shutil.copy(png, os.path.join(HERE, "gauges.png"))


if __name__ == "__main__":
    main()
