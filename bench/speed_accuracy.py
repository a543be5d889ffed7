#!/usr/bin/env python3
"""Speed against accuracy: error against wall time for a sweep of particle spacings and options.

usage (from the repository root):
    /usr/bin/python3 bench/speed_accuracy.py [--cases NAME ...] [--quick] [--threads N]
        [--binary build/sphswe] [--out out/speed_accuracy] [--max-run-s S] [--replot]
  e.g. the default sweep on 2 threads:   /usr/bin/python3 bench/speed_accuracy.py --threads 2
       a smoke test (under a minute):     /usr/bin/python3 bench/speed_accuracy.py --quick
       redraw the chart from points.csv:  /usr/bin/python3 bench/speed_accuracy.py --replot
  --threads defaults to 1. --quick runs each curve's two coarsest spacings (or its `quick` list).

What it sweeps. For each case in CASES (below) and each curve (a set of `--set` options, e.g.
`physics.depth_method=summation`) it runs `sphswe run CASE --out DIR --quiet --threads T --set
output.frames=false --set <spacing key>=<spacing> --set <options>` for each spacing, coarse to
fine, one run at a time. Before each run it estimates the wall time from the coarser points of
the same curve (wall ~ spacing^-p, p fitted to the last two points and kept within
[dim + 1, dim + 2], or p = dim + 1 from one point) and skips the point if the estimate exceeds
--max-run-s (default 180 s; 30 s with --quick), saying so on stderr, in the CSV (status
"skipped") and on the chart. A failed run (exit 3) is kept in the CSV with its status.

Metrics. Wall time, particles, steps, particle-steps per second, SIMD arch and threads come from
the run's summary.json. The error is measured against the exact solution from the run's profile:
  dambreak_wet_1d      mean |d - d_Stoker| [m] over the 2001 samples of the 1000 m reach, t = 20 s
  dambreak_channel_2d  the same along the centreline y = 10 m (1001 samples), t = 20 s
  bend180              mean |U - U_ref| / mean U_ref [%] of the streamwise velocity over the
                       seven sections, averaged over 100-150 s, against the 2D run at 0.0125 m
                       (cases/bend180/reference_2d_dx0.0125.csv): self-convergence, as there are
                       no open measurements
  thacker_2d           mean |d - d_exact| / h0 [%] over the exact wet disc at the last profile
                       time (3 periods), from the profile through the centre, each sample weighted
                       by its radius (so it is the mean over the disc if the flow is radially
                       symmetric); exact: Thacker 1981, SWASHES 4.2.2.
Stoker's middle state is solved here by bisection (see stoker_depth).

Output (in --out): points.csv (one row per point: case, option, spacing, particles, steps, wall
time, particle-steps/s, error metric and value, xsimd arch, threads, status; also the peer codes'
points for the 1D case, source "peer"), speed_accuracy.png, and runs/<case>/<option>/dx<spacing>/
(each run's own output folder).

Reading the chart. One panel per case, log-log: wall time on x, error on y; one line per option,
each point labelled with its spacing (m). Lower is more accurate, further left is cheaper; to pick
a resolution, take the cheapest point under the error you can accept. A curve that stops
falling as it moves right means the error is no longer set by the spacing (a bias of the method).
Peers (1D panel) are open markers labelled with their particle/cell count; they were measured on
this machine by an earlier session, not by this script.

Adding a case: append one CaseSpec to CASES (the bend180 entry shows one with a coupled variant): the
case file, the `--set` key of the spacing, the curves (label, options, spacings), and an error
function taking the run's output folder and returning the error value.
"""
import argparse
import csv
import glob
import json
import math
import os
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from typing import Callable, Dict, List, Optional, Union

G = 9.81  # the engine's default physics.gravity; none of the swept cases sets it


# ----------------------------------------------------------------------------- exact solutions

def stoker_state(hl, hr, g=G):
    """Stoker's wet dam break: middle depth h_m, velocity u_m, bore speed. Solves the middle-state
    equation -8 g hr cm^2 (cl - cm)^2 + (cm^2 - g hr)^2 (cm^2 + g hr) = 0 (SWASHES 4.1.1) for
    cm = sqrt(g h_m) in (sqrt(g hr), sqrt(g hl)) by bisection."""
    cl, cr2 = math.sqrt(g * hl), g * hr

    def f(cm):
        return -8 * cr2 * cm * cm * (cl - cm) ** 2 + (cm * cm - cr2) ** 2 * (cm * cm + cr2)

    a, b = math.sqrt(cr2), cl
    fa = f(a)
    for _ in range(200):
        m = 0.5 * (a + b)
        fm = f(m)
        if (fa <= 0) == (fm <= 0):
            a, fa = m, fm
        else:
            b = m
    cm = 0.5 * (a + b)
    hm, um = cm * cm / g, 2 * (cl - cm)
    return hm, um, 2 * cm * cm * (cl - cm) / (cm * cm - cr2)


def stoker_depth(x, t, x0, hl, hr, g=G):
    hm, _, bore = stoker_state(hl, hr, g)
    cl, cm = math.sqrt(g * hl), math.sqrt(g * hm)
    xi = x - x0
    if xi <= -t * cl:
        return hl
    if xi <= t * (2 * cl - 3 * cm):
        return (2 * cl - xi / t) ** 2 / (9 * g)
    if xi <= t * bore:
        return hm
    return hr


def thacker_depth(r, t, h0=0.1, a=1.0, r0=0.8, g=G):
    """Thacker's radially symmetric paraboloid (SWASHES 4.2.2), bed zb = -h0 (1 - r^2/a^2)."""
    A = (a * a - r0 * r0) / (a * a + r0 * r0)
    w = math.sqrt(8 * g * h0) / a
    c = 1 - A * math.cos(w * t)
    level = h0 * (math.sqrt(1 - A * A) / c - 1 - r * r / (a * a) * ((1 - A * A) / (c * c) - 1))
    return max(level + h0 * (1 - r * r / (a * a)), 0.0)


# ----------------------------------------------------------------------------- output readers

def read_profile(path):
    """A profile CSV: {column name: [values]} and the time from its '# time = ...' line."""
    with open(path) as f:
        header = f.readline().strip().split(",")
        cols = {name: [] for name in header}
        t = None
        for line in f:
            if line.startswith("#"):
                if "time" in line:
                    t = float(line.split("=")[1].split()[0])
                continue
            values = line.strip().split(",")
            if len(values) != len(header):
                continue
            for name, v in zip(header, values):
                cols[name].append(float(v))
    return cols, t


def last_profile(run_dir, name):
    files = glob.glob(os.path.join(run_dir, "probes", "profile_%s_t*.csv" % name))
    if not files:
        raise RuntimeError("no profile %s in %s" % (name, run_dir))
    profiles = [read_profile(p) for p in files]
    return max(profiles, key=lambda p: p[1])


# ----------------------------------------------------------------------------- error functions
# Each takes a run's output folder and returns the error value (the metric is named in CaseSpec).

def stoker_error(run_dir, name="centreline", x0=500.0, hl=10.0, hr=1.0):
    cols, t = last_profile(run_dir, name)
    xs, ds = cols["x [m]"], cols["d [m]"]
    return sum(abs(d - stoker_depth(x, t, x0, hl, hr)) for x, d in zip(xs, ds)) / len(xs)


def thacker_error(run_dir, name="through_centre", centre=(2.0, 2.0), h0=0.1):
    cols, t = last_profile(run_dir, name)
    num = den = 0.0
    for x, y, d in zip(cols["x [m]"], cols["y [m]"], cols["d [m]"]):
        r = math.hypot(x - centre[0], y - centre[1])
        exact = thacker_depth(r, t, h0=h0)
        if exact > 0:
            num += r * abs(d - exact)
            den += r
    return 100.0 * num / den / h0


BEND_REFERENCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cases", "bend180",
                              "reference_2d_dx0.0125.csv")


def bend_error(run_dir):
    """The bend's streamwise velocity across its seven sections (averaged over 100-150 s by
    cases/bend180/chart_sections.py) against the same from the 2D run at 0.0125 m (the case's
    reference_2d_dx0.0125.csv): mean |U - U_ref| over the sections' interior / mean U_ref, in %.
    There are no open measurements of this flume, so this is self-convergence."""
    import importlib.util
    here = os.path.dirname(BEND_REFERENCE)
    spec = importlib.util.spec_from_file_location("bend_sections", os.path.join(here, "chart_sections.py"))
    sections = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sections)
    ref = {}
    with open(BEND_REFERENCE) as f:
        for line in f:
            if line.startswith("#") or line.startswith("section"):
                continue
            name, eta, u, _, _ = line.strip().split(",")
            ref.setdefault(name, ([], []))
            ref[name][0].append(float(eta))
            ref[name][1].append(float(u))
    np = sections.np  # the chart script's numpy (the bend needs it anyway)
    num = den = 0.0
    for name in sections.SECTIONS:
        eta, u, _, _ = sections.section(run_dir, name, 100.0, 150.0)
        inside = (eta >= 0.02) & (eta <= 0.98)
        u_ref = np.interp(eta[inside], ref[name][0], ref[name][1])
        num += float(np.sum(np.abs(u[inside] - u_ref)))
        den += float(np.sum(np.abs(u_ref)))
    return 100.0 * num / den


# ----------------------------------------------------------------------------- registry

@dataclass
class Curve:
    label: str                       # legend / CSV "option"
    sets: Dict[str, str]             # --set key=value of this curve
    spacings: List[float]            # coarse to fine
    quick: Optional[List[float]] = None  # --quick spacings; default: the two coarsest
    case: Optional[str] = None       # another case file for this curve (default: the CaseSpec's)
    spacing_key: Union[str, List[str], None] = None  # its spacing key(s) (default: the CaseSpec's)


@dataclass
class Peer:
    label: str
    error: float
    wall_time_s: float
    size: str                        # e.g. "5500 particles"


@dataclass
class CaseSpec:
    name: str
    case: str                        # case file, relative to the repository root
    spacing_key: Union[str, List[str]]  # --set key(s) of the particle spacing, all set to it
    dim: int                         # 1 or 2: for the wall-time estimate (see estimate_wall)
    metric: str                      # error metric name (CSV and axis label)
    error: Callable[[str], float]    # run output folder -> error value
    curves: List[Curve]
    sets: Dict[str, str] = field(default_factory=dict)  # --set for every curve of the case
    peers: List[Peer] = field(default_factory=list)
    note: str = ""                   # shown under the panel title


CASES = [
    CaseSpec(
        name="dambreak_wet_1d",
        case="cases/dambreak_wet_1d/case.toml",
        spacing_key="reach[0].spacing",
        dim=1,
        metric="mean |d - d_Stoker| [m], t = 20 s",
        error=lambda run: stoker_error(run, "centreline"),
        curves=[
            Curve("continuity", {"physics.depth_method": "continuity"}, [2.0, 1.0, 0.5, 0.25, 0.125]),
            Curve("summation", {"physics.depth_method": "summation"}, [2.0, 1.0, 0.5, 0.25, 0.125]),
        ],
        peers=[
            Peer("PySPH SPH-SWE (serial)", 0.025, 124.0, "5500 particles"),
            Peer("Basilisk 2nd-order FV", 0.0043, 0.04, "1000 cells"),
        ],
        note="spacing at the 10 m side (equal_mass)",
    ),
    CaseSpec(
        name="dambreak_channel_2d",
        case="cases/dambreak_channel_2d/uniform.toml",
        spacing_key="region[0].spacing",
        dim=2,
        metric="centreline mean |d - d_Stoker| [m], t = 20 s",
        error=lambda run: stoker_error(run, "centreline"),
        curves=[
            Curve("dummy walls, continuity", {"region[0].wall": "dummy", "physics.depth_consistency_2d": "0"},
                  [4.0, 2.0, 1.0, 0.5]),
            Curve("dummy walls, continuity + consistency (uniform.toml)",
                  {"region[0].wall": "dummy", "physics.depth_consistency_2d": "0.1"},
                  [4.0, 2.0, 1.0, 0.5]),
            Curve("mirror walls, continuity + consistency",
                  {"region[0].wall": "mirror", "physics.depth_consistency_2d": "0.1"}, [4.0, 2.0, 1.0, 0.5]),
            Curve("equal-mass layout, continuity + consistency (equal_mass.toml; spacing in the 10 m water)",
                  {"region[0].layout": "equal_mass", "physics.depth_consistency_2d": "0.1"}, [2.0, 1.0, 0.5, 0.35]),
            Curve("equal-mass layout, mirror walls, consistency + shifting (the case's, case.toml)",
                  {"region[0].layout": "equal_mass", "region[0].wall": "mirror", "physics.depth_consistency_2d": "0.1",
                   "physics.shifting_2d": "1"}, [2.0, 1.0, 0.5, 0.35]),
            Curve("dummy walls, summation", {"region[0].wall": "dummy", "physics.depth_method": "summation"},
                  [5.0, 4.0, 2.0, 1.0], quick=[5.0, 4.0]),
        ],
    ),
    CaseSpec(
        name="thacker_2d",
        case="cases/thacker_2d/case.toml",
        spacing_key="region[0].spacing",
        dim=2,
        metric="mean |d - d_exact| / h0 [%] over the wet disc, 3 periods",
        error=lambda run: thacker_error(run, "through_centre"),
        curves=[
            Curve("continuity", {"physics.depth_method": "continuity", "physics.depth_consistency_2d": "0"},
                  [0.08, 0.04, 0.02, 0.01]),
            Curve("continuity + consistency (the case's)",
                  {"physics.depth_method": "continuity", "physics.depth_consistency_2d": "0.1"}, [0.08, 0.04, 0.02, 0.01]),
            Curve("summation", {"physics.depth_method": "summation", "physics.depth_consistency_2d": "0"},
                  [0.16, 0.08, 0.04, 0.02], quick=[0.16, 0.08]),
        ],
    ),
    CaseSpec(
        name="bend180",
        case="cases/bend180/case.toml",
        spacing_key="region[0].spacing",
        dim=2,
        metric="mean |U - U_ref| / mean U_ref [%], 7 sections (ref: 2D at 0.0125 m)",
        error=bend_error,
        curves=[
            Curve("2D, dummy walls", {"region[0].wall": "dummy"}, [0.1, 0.05, 0.025]),
            Curve("coupled 1D-2D", {}, [0.1, 0.05, 0.025], case="cases/bend180/coupled.toml",
                  spacing_key=["region[0].spacing", "reach[0].spacing", "reach[1].spacing"]),
        ],
        note="self-convergence: no open measurements; free-slip walls",
    ),
]


# ----------------------------------------------------------------------------- running

FIELDS = ["case", "option", "spacing_m", "particles", "steps", "wall_time_s", "particle_steps_per_s",
          "error_metric", "error", "xsimd_arch", "threads", "status", "source", "sets", "run_dir"]


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def fmt_spacing(s):
    return ("%g" % s)


def estimate_wall(done, spacing, dim):
    """Wall time at `spacing` from the completed coarser points [(spacing, wall), ...] of the curve."""
    if not done:
        return None
    if len(done) >= 2 and done[-1][0] != done[-2][0]:
        (s1, w1), (s2, w2) = done[-2], done[-1]
        p = math.log(w2 / w1) / math.log(s1 / s2)
        # particles ~ spacing^-dim, steps ~ spacing^-1 (CFL), up to spacing^-2 when the time step is
        # set by thin water (shores); a fit from two coarse points can be steeper (fixed costs, load)
        p = min(max(p, dim + 1.0), dim + 2.0)
    else:
        s2, w2 = done[-1]
        p = dim + 1.0
    return w2 * (s2 / spacing) ** p


def run_point(args, spec, curve, spacing):
    slug = "".join(ch if ch.isalnum() else "_" for ch in curve.label)
    run_dir = os.path.join(args.out, "runs", spec.name, slug, "dx" + fmt_spacing(spacing))
    if os.path.isdir(run_dir):
        shutil.rmtree(run_dir)  # stale probes of an earlier run must not be read
    sets = dict(spec.sets)
    sets.update(curve.sets)
    sets["output.frames"] = "false"
    keys = curve.spacing_key or spec.spacing_key
    for key in [keys] if isinstance(keys, str) else keys:
        sets[key] = fmt_spacing(spacing)
    cmd = [args.binary, "run", curve.case or spec.case, "--out", run_dir, "--quiet", "--threads", str(args.threads)]
    for k, v in sets.items():
        cmd += ["--set", "%s=%s" % (k, v)]
    row = dict(case=spec.name, option=curve.label, spacing_m=spacing, error_metric=spec.metric,
               threads=args.threads, source="sphswe", run_dir=run_dir,
               sets=" ".join("%s=%s" % kv for kv in sets.items()))
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    summary_path = os.path.join(run_dir, "summary.json")
    summary = json.load(open(summary_path)) if os.path.exists(summary_path) else {}
    row.update(particles=summary.get("particles_1d", 0) + summary.get("particles_2d", 0),
               steps=summary.get("steps", ""), wall_time_s=summary.get("wall_time_s", ""),
               particle_steps_per_s=summary.get("particle_steps_per_s", ""),
               xsimd_arch=summary.get("xsimd_arch", ""), threads=summary.get("threads", args.threads))
    if proc.returncode != 0:
        row["status"] = "failed (exit %d)" % proc.returncode
        row["error"] = ""
        log("    FAILED exit %d: %s" % (proc.returncode, proc.stderr.strip().splitlines()[-1:]))
        return row, cmd
    try:
        row["error"] = spec.error(run_dir)
        row["status"] = "completed"
    except Exception as e:  # e.g. a profile the run never reached
        row["error"] = ""
        row["status"] = "no error metric (%s)" % e
        log("    run completed but its error could not be measured: %s" % e)
    return row, cmd


def sweep(args, specs):
    rows, cmds = [], []
    t_start = time.monotonic()
    n_total = sum(len(c.quick or c.spacings[:2]) if args.quick else len(c.spacings)
                  for s in specs for c in s.curves)
    k = 0
    for spec in specs:
        for curve in spec.curves:
            spacings = (curve.quick or curve.spacings[:2]) if args.quick else curve.spacings
            done = []
            for spacing in spacings:
                k += 1
                head = "[%d/%d] %s | %s | dx = %s m" % (k, n_total, spec.name, curve.label, fmt_spacing(spacing))
                est = estimate_wall(done, spacing, spec.dim)
                if est is not None and est > args.max_run_s:
                    log("%s: SKIPPED, estimated %.0f s > --max-run-s %.0f" % (head, est, args.max_run_s))
                    rows.append(dict(case=spec.name, option=curve.label, spacing_m=spacing, error_metric=spec.metric,
                                     threads=args.threads, source="sphswe",
                                     status="skipped (estimated %.0f s)" % est))
                    continue
                log("%s%s ..." % (head, "" if est is None else " (estimated %.0f s)" % est))
                row, cmd = run_point(args, spec, curve, spacing)
                rows.append(row)
                cmds.append(" ".join(cmd))
                if row["status"] == "completed":
                    done.append((spacing, float(row["wall_time_s"])))
                    log("    %d particles, %s steps, wall %.2f s, error %.4g (%s)"
                        % (row["particles"], row["steps"], float(row["wall_time_s"]), row["error"], spec.metric))
        for peer in spec.peers:
            rows.append(dict(case=spec.name, option=peer.label, particles=peer.size, wall_time_s=peer.wall_time_s,
                             error_metric=spec.metric, error=peer.error, status="reference",
                             source="peer (measured on this machine by an earlier session)"))
    return rows, cmds, time.monotonic() - t_start


# ----------------------------------------------------------------------------- chart

def chart(rows, specs, path, threads, total_s):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import FuncFormatter

    n = len(specs)
    fig, axes = plt.subplots(1, n, figsize=(6.2 * n, 6.6), squeeze=False)
    archs = sorted({r.get("xsimd_arch") for r in rows if r.get("source") == "sphswe" and r.get("xsimd_arch")})
    markers = ["o", "s", "^", "D", "v", "P"]
    for ax, spec in zip(axes[0], specs):
        skipped = []
        for i, curve in enumerate(spec.curves):
            pts = [r for r in rows if r["case"] == spec.name and r["option"] == curve.label and r["source"] == "sphswe"]
            ok = sorted((r for r in pts if r["status"] == "completed"), key=lambda r: -r["spacing_m"])
            skipped += ["%s, dx = %s m (est. %s)" % (curve.label, fmt_spacing(r["spacing_m"]),
                                                     r["status"].split("estimated ")[-1].rstrip(")"))
                        for r in pts if r["status"].startswith("skipped")]
            skipped += ["%s, dx = %s m: %s" % (curve.label, fmt_spacing(r["spacing_m"]), r["status"])
                        for r in pts if r["status"].startswith("failed")]
            if not ok:
                continue
            xs = [float(r["wall_time_s"]) for r in ok]
            ys = [float(r["error"]) for r in ok]
            line, = ax.plot(xs, ys, "-" + markers[i % len(markers)], label="sphswe: " + curve.label)
            for r, x, y in zip(ok, xs, ys):
                ax.annotate("%s m" % fmt_spacing(r["spacing_m"]), (x, y), textcoords="offset points",
                            xytext=(5, 4), fontsize=7, color=line.get_color())
        for j, peer in enumerate(spec.peers):
            ax.plot([peer.wall_time_s], [peer.error], markers[(j + 3) % len(markers)], mfc="none", ms=10, mew=1.8,
                    color="C%d" % (j + 5), linestyle="none", label="%s (%s; earlier session)" % (peer.label, peer.size))
            ax.annotate("%s\n%s" % (peer.label, peer.size), (peer.wall_time_s, peer.error), textcoords="offset points",
                        xytext=(8, -4), fontsize=7, color="C%d" % (j + 5), va="top")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.margins(x=0.25, y=0.15)
        for axis, lim in ((ax.xaxis, ax.get_xlim()), (ax.yaxis, ax.get_ylim())):
            axis.set_major_formatter(FuncFormatter(lambda v, _: "%g" % v))
            few_decades = math.log10(lim[1] / lim[0]) < 1.6  # label 2, 3, 5 x 10^k too
            axis.set_minor_formatter(FuncFormatter(
                lambda v, _, few=few_decades: "%g" % v if few and round(v / 10 ** math.floor(math.log10(v) + 1e-9)) in (2, 3, 5) else ""))
        ax.set_xlabel("wall time [s]")
        ax.set_ylabel(spec.metric)
        title = spec.name + ("\n" + spec.note if spec.note else "")
        ax.set_title(title, fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7.5, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=1, frameon=False)
        if skipped:
            ax.text(0.01, 0.01, "skipped (too slow):\n" + "\n".join(skipped), transform=ax.transAxes,
                    fontsize=6.5, va="bottom", ha="left", color="0.35")
    fig.suptitle("sphswe: error against wall time, labels = particle spacing; %d thread(s), %s; sweep %.0f s"
                 % (threads, "/".join(archs) or "?", total_s), fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cases", nargs="+", metavar="NAME", help="subset of: " + ", ".join(c.name for c in CASES))
    ap.add_argument("--quick", action="store_true", help="two coarse spacings per curve (smoke test)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--binary", default="build/sphswe")
    ap.add_argument("--out", default="out/speed_accuracy")
    ap.add_argument("--max-run-s", type=float, default=None,
                    help="skip a point whose estimated wall time exceeds this (default 180; 30 with --quick)")
    ap.add_argument("--replot", action="store_true",
                    help="run nothing: redraw the chart from --out's points.csv and sweep.json")
    args = ap.parse_args()
    if args.max_run_s is None:
        args.max_run_s = 30.0 if args.quick else 180.0
    specs = CASES
    if args.cases:
        names = {c.name for c in CASES}
        unknown = [c for c in args.cases if c not in names]
        if unknown:
            ap.error("unknown case(s): %s (known: %s)" % (", ".join(unknown), ", ".join(sorted(names))))
        specs = [c for c in CASES if c.name in args.cases]
    csv_path = os.path.join(args.out, "points.csv")
    png_path = os.path.join(args.out, "speed_accuracy.png")
    if args.replot:
        with open(csv_path) as f:
            rows = list(csv.DictReader(f))
        for r in rows:
            if r["spacing_m"]:
                r["spacing_m"] = float(r["spacing_m"])
        info = json.load(open(os.path.join(args.out, "sweep.json")))
        present = {r["case"] for r in rows}
        chart(rows, [c for c in specs if c.name in present], png_path, info["threads"], info["total_s"])
        log("redrew " + png_path)
        return
    if not os.access(args.binary, os.X_OK):
        ap.error("binary not found or not executable: " + args.binary)
    os.makedirs(args.out, exist_ok=True)

    rows, cmds, total = sweep(args, specs)

    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k, "") for k in FIELDS})
    with open(os.path.join(args.out, "commands.txt"), "w") as f:
        f.write("\n".join(cmds) + "\n")
    with open(os.path.join(args.out, "sweep.json"), "w") as f:
        json.dump(dict(total_s=total, threads=args.threads, quick=args.quick, max_run_s=args.max_run_s,
                       cases=[c.name for c in specs], runs=len(cmds), argv=sys.argv), f, indent=1)
    chart(rows, specs, png_path, args.threads, total)
    log("sweep: %d runs in %.1f s (%s); wrote %s, %s" % (len(cmds), total, "quick" if args.quick else "full",
                                                         csv_path, png_path))


if __name__ == "__main__":
    main()
