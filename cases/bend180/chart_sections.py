#!/usr/bin/python3
"""Charts of the 180-degree bend: transverse profiles, superelevation, volume against time.

Usage: /usr/bin/python3 cases/bend180/chart_sections.py OUT_2D [OUT_COUPLED] [--from T0] [--to T1]
       [--save-to-case]

OUT_2D is the output folder of `sphswe run cases/bend180/case.toml`, OUT_COUPLED that of
`coupled.toml` (optional). The sections are averaged over the profiles written between T0 and
T1 (default 100-150 s). Writes into OUT_2D (and with --save-to-case also into this folder):
  sections.png        depth-averaged streamwise velocity and water level across each section
  superelevation.png  level at the outer wall minus level at the inner wall along the bend, with
                      the range depth-averaged models are expected to give (MODEL.md section 5)
  volume.png          stored volume and ledger closure against time (the seed's mass chart)
  bend_figures.md     the numbers behind the charts; 2D against coupled at each section
"""
import argparse
import csv
import math
import pathlib
import shutil
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

SECTIONS = ["deg000", "deg045", "deg090", "deg135", "deg180", "down1B", "down2B"]
LABELS = {"deg000": "0°", "deg045": "45°", "deg090": "90°", "deg135": "135°", "deg180": "180°",
          "down1B": "1 B downstream", "down2B": "2 B downstream"}
WIDTH = 0.8          # m, B
Q = 0.0123           # m^3/s
R_CENTRE = 0.8       # m, centreline radius
G = 9.81
DEPTH = 0.06         # m, nominal


def read_profile(path):
    """Columns of a probe or ledger CSV (header names without units) as numpy arrays."""
    with open(path) as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    names = [h.split(" [")[0] for h in rows[0]]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return {n: data[:, i] for i, n in enumerate(names)}


def profile_paths(out, name, t_from, t_to):
    """The profile files of one section written at times in [t_from, t_to]."""
    matches = sorted((pathlib.Path(out) / "probes").glob(f"profile_{name}_t*.csv"))
    chosen = [m for m in matches if t_from - 1e-6 <= float(m.stem.split("_t")[-1]) <= t_to + 1e-6]
    if not chosen:
        sys.exit(f"error: {out}/probes has no profile {name} between t = {t_from} and {t_to} s "
                 f"(have: {[m.name for m in matches]})")
    return chosen


def in_reach(out, name):
    """Whether the run has this section in a 1D reach: a gauge of that name instead of profiles
    (coupled.toml: two widths downstream lies in the 1D lead-out)."""
    probes = pathlib.Path(out) / "probes"
    return not any(probes.glob(f"profile_{name}_t*.csv")) and (probes / f"gauge_{name}.csv").exists()


def section(out, name, t_from, t_to):
    """Distance from the inner wall / B, streamwise velocity, level, depth along one section,
    averaged over the profiles written in [t_from, t_to] (the flow is steady; the particles'
    noise is not, and the measurements it is compared with are time averages too). A section in
    a 1D reach is its gauge's mean over the same window, one value across the width."""
    if in_reach(out, name):
        g = read_profile(pathlib.Path(out) / "probes" / f"gauge_{name}.csv")
        window = (g["time"] >= t_from - 1e-6) & (g["time"] <= t_to + 1e-6)
        eta = np.linspace(0, 1, 81)
        across = lambda column: np.full_like(eta, float(np.mean(g[column][window])))
        return eta, across("u"), across("level"), across("d")
    profiles = [read_profile(p) for p in profile_paths(out, name, t_from, t_to)]
    p = {k: np.mean([q[k] for q in profiles], axis=0) for k in profiles[0]}
    x, y = p["x"], p["y"]
    sx, sy = x[-1] - x[0], y[-1] - y[0]
    length = math.hypot(sx, sy)
    sx, sy = sx / length, sy / length
    # The sections run from the inner to the outer wall; the flow is the line turned by +90°.
    tx, ty = -sy, sx
    eta = np.hypot(x - x[0], y - y[0]) / WIDTH
    return eta, p["u"] * tx + p["v"] * ty, p["level"], p["d"]


def read_ledger(out):
    """Time, stored volume (1D + 2D) and relative closure from the run's ledger.csv."""
    cols = read_profile(pathlib.Path(out) / "ledger.csv")
    return cols["time"], cols["volume_1d"] + cols["volume_2d"], cols["relative_closure"]


def wall_levels(eta, level):
    """Level at the inner and outer wall: the samples half a spacing (0.0125 m) inside."""
    inner = np.interp(0.0125 / WIDTH, eta, level)
    outer = np.interp(1 - 0.0125 / WIDTH, eta, level)
    return inner, outer


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out_2d")
    ap.add_argument("out_coupled", nargs="?")
    ap.add_argument("--from", dest="t_from", type=float, default=100.0,
                    help="average the profiles written from this time [s] (default 100)")
    ap.add_argument("--to", dest="t_to", type=float, default=150.0, help="... to this time [s] (default 150)")
    ap.add_argument("--save-to-case", action="store_true")
    ap.add_argument("--write-reference", metavar="CSV",
                    help="also write OUT_2D's averaged sections (section, eta, u_s, level, d) to CSV: the "
                         "self-convergence reference of bench/speed_accuracy.py (from the 0.0125 m run)")
    args = ap.parse_args()
    runs = [("2D", args.out_2d)] + ([("coupled", args.out_coupled)] if args.out_coupled else [])
    styles = {"2D": dict(color="tab:blue", lw=1.6), "coupled": dict(color="tab:red", lw=1.2, ls="--")}

    data = {label: {s: section(out, s, args.t_from, args.t_to) for s in SECTIONS} for label, out in runs}
    if args.write_reference:
        with open(args.write_reference, "w") as f:
            f.write(f"# averaged sections of {args.out_2d}, t = {args.t_from:g}-{args.t_to:g} s (chart_sections.py)\n")
            f.write("section,eta [1],u_s [m/s],level [m],d [m]\n")
            for s in SECTIONS:
                for row in zip(*data["2D"][s]):
                    f.write(s + "," + ",".join(f"{v:.8g}" for v in row) + "\n")
        print("wrote", args.write_reference, file=sys.stderr)

    # sections.png: two rows (velocity, level), one column per section.
    fig, axes = plt.subplots(2, len(SECTIONS), figsize=(2.4 * len(SECTIONS), 6), sharey="row")
    for j, s in enumerate(SECTIONS):
        for label, _ in runs:
            eta, us, level, _ = data[label][s]
            axes[0, j].plot(eta, us, label=label, **styles[label])
            axes[1, j].plot(eta, 1000 * level, label=label, **styles[label])
        axes[0, j].axhline(Q / (WIDTH * DEPTH), color="grey", lw=0.8, ls=":", label="Q / (B d)")
        in_1d = [label for label, out in runs if in_reach(out, s)]
        axes[0, j].set_title(LABELS[s] + "".join(f"\n({label}: 1D reach, section mean)" for label in in_1d),
                             fontsize=10 if in_1d else None)
        axes[1, j].set_xlabel("(r - r_inner) / B  [-]" if s.startswith("deg") else "distance from inner wall / B  [-]")
    axes[0, 0].set_ylabel("streamwise depth-averaged velocity [m/s]")
    axes[1, 0].set_ylabel("water level [mm]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"Rozovskii bend, transverse sections averaged over t = {args.t_from:g}-{args.t_to:g} s "
                 "(inner wall left, outer wall right)")
    fig.tight_layout()
    written = [pathlib.Path(args.out_2d) / "sections.png"]
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # superelevation.png: outer minus inner wall level along the bend.
    angles = {"deg000": 0, "deg045": 45, "deg090": 90, "deg135": 135, "deg180": 180}
    lo = 1000 * (Q / (WIDTH * DEPTH)) ** 2 * WIDTH / (G * R_CENTRE)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.axhspan(6.7, 11.9, color="tab:green", alpha=0.15, label="expected range, 6.7 mm (U²B/(g Rc)) to 11.9 mm (free vortex)")
    lines = ["| section | " + " | ".join(f"{label} superelevation [mm] | {label}: ∫u²/(g r) dr [mm]"
                                         for label, _ in runs) + " |",
             "|---|" + "---|---|" * len(runs)]
    super_by_run, balance_by_run = {}, {}
    for label, _ in runs:
        values, balance = [], []
        for s in angles:
            eta, us, level, _ = data[label][s]
            inner, outer = wall_levels(eta, level)
            values.append(1000 * (outer - inner))
            # The radial momentum balance of the run's own velocities (d level/dr = u²/(g r)):
            # what the level step should be for the velocity profile the model computed.
            r = 0.4 + eta * WIDTH
            inside = (eta >= 0.0125 / WIDTH) & (eta <= 1 - 0.0125 / WIDTH)
            f = us[inside] ** 2 / (G * r[inside])
            balance.append(1000 * float(np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(r[inside]))))
        super_by_run[label], balance_by_run[label] = values, balance
        ax.plot(list(angles.values()), values, marker="o", label=label, **styles[label])
        ax.plot(list(angles.values()), balance, marker="x", lw=0.8, color=styles[label]["color"], ls=":",
                label=f"{label}: ∫u²/(g r) dr of its velocities")
    for k, s in enumerate(angles):
        lines.append(f"| {LABELS[s]} | " + " | ".join(f"{super_by_run[label][k]:.2f} | {balance_by_run[label][k]:.2f}"
                                                    for label, _ in runs) + " |")
    ax.set_xlabel("angle into the bend [degrees]")
    ax.set_ylabel("level(outer wall) - level(inner wall) [mm]")
    ax.set_xticks(list(angles.values()))
    ax.set_title(f"Superelevation across the bend, mean over t = {args.t_from:g}-{args.t_to:g} s")
    ax.legend(fontsize=8, loc="lower center")
    fig.tight_layout()
    written.append(pathlib.Path(args.out_2d) / "superelevation.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # volume.png: the seed's mass-conservation chart.
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.5, 5.5), sharex=True)
    for label, out in runs:
        t, volume, closure = read_ledger(out)
        ax1.plot(t, volume, marker=".", label=label, **styles[label])
        ax2.semilogy(t, np.maximum(np.abs(closure), 1e-18), marker=".", label=label, **styles[label])
    ax1.set_ylabel("water volume stored [m³]")
    ax2.set_ylabel("|ledger closure| / volume [-]")
    ax2.set_xlabel("time [s]")
    ax1.legend(fontsize=8)
    ax1.set_title("Volume against time (storage changes by inflow - outflow; closure = what is unaccounted)")
    fig.tight_layout()
    written.append(pathlib.Path(args.out_2d) / "volume.png")
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    lines.append("")
    if args.out_coupled:
        lines += ["| section | mean U, 2D [m/s] | max \\|U_coupled - U_2D\\| / mean U | rms / mean U | "
                  "noise floor: 2D's two half windows, max / rms | max \\|level difference\\| / depth |",
                  "|---|---|---|---|---|---|"]
        reach_sections = []
        middle = 0.5 * (args.t_from + args.t_to)
        for s in SECTIONS:
            eta, u2, l2, d2 = data["2D"][s]
            etac, uc, lc, _ = data["coupled"][s]
            # Compare away from the walls' half spacing, where both sample the same fluid.
            inside = (eta > 0.0125 / WIDTH) & (eta < 1 - 0.0125 / WIDTH)
            ucc = np.interp(eta, etac, uc)
            lcc = np.interp(eta, etac, lc)
            mean_u = np.mean(u2[inside])
            diff = np.abs(ucc - u2)[inside]
            # How far the 2D run's own averages over the two halves of the window differ: the
            # particles' noise left in an average of this length.
            _, ua, _, _ = section(args.out_2d, s, args.t_from, middle - 1e-3)
            _, ub, _, _ = section(args.out_2d, s, middle + 1e-3, args.t_to)
            halves = np.abs(ua - ub)[inside]
            if in_reach(args.out_coupled, s):
                # One velocity and one level across: the section means are what a reach carries.
                reach_sections.append(
                    f"- {LABELS[s]} lies in the coupled run's 1D reach: its mean velocity {uc[0]:.4f} m/s against "
                    f"the 2D run's section mean {mean_u:.4f} m/s ({100 * (uc[0] / mean_u - 1):+.2f} %), level "
                    f"{100 * (lc[0] - np.mean(l2[inside])) / np.mean(d2[inside]):+.2f} % of the depth from its mean; "
                    f"the 2D run's own spread across it, max |U - mean U| / mean U: "
                    f"{100 * np.max(np.abs(u2[inside] - mean_u)) / mean_u:.1f} %.")
                continue
            lines.append(f"| {LABELS[s]} | {mean_u:.4f} | {100 * diff.max() / mean_u:.2f} % | "
                         f"{100 * math.sqrt(np.mean(diff ** 2)) / mean_u:.2f} % | "
                         f"{100 * halves.max() / mean_u:.1f} / {100 * math.sqrt(np.mean(halves ** 2)) / mean_u:.1f} % | "
                         f"{100 * np.max(np.abs(lcc - l2)[inside] / d2[inside]):.2f} % |")
    if args.out_coupled and reach_sections:
        lines += [""] + reach_sections
    for label, out in runs:
        t, volume, closure = read_ledger(out)
        lines.append(f"\n{label}: worst |ledger closure| {np.max(np.abs(closure)):.2e} of the volume; "
                     f"volume {volume[0]:.5f} -> {volume[-1]:.5f} m³")
    text = "\n".join(lines) + "\n"
    print(text)
    written.append(pathlib.Path(args.out_2d) / "bend_figures.md")
    written[-1].write_text(text)
    if args.save_to_case:
        here = pathlib.Path(__file__).resolve().parent
        for w in written:
            if w.suffix == ".png":
                shutil.copy(w, here / w.name)
    for w in written:
        print("wrote", w, file=sys.stderr)


if __name__ == "__main__":
    main()
