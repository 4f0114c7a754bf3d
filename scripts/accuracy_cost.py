#!/usr/bin/python3
"""Accuracy against cost, model cost and coupling overhead of the validated scenes.

    accuracy_cost.py [--build-dir build/release] [--runs output/perf] [--out docs/performance]
                     [--groups GROUP ...] [--existing NAME=RUN_DIR[,TIME_LOG]] ...
                     [--cost wall|cpu] [--threads N] [--no-run] [--list] [--dry-run]

Runs every case of the chosen groups that has no finished run directory yet (one at a time,
each through scripts/run_case.py under `/usr/bin/time -v`, OMP_NUM_THREADS=--threads, default
1), reuses the finished ones, then evaluates them and writes into --out:

    accuracy_cost_dam_break.png   mean |dZ| of the tall column's front (Martin & Moyce) vs cost
    accuracy_cost_cantilever.png  |tip error| (Timoshenko & Goodier) vs cost
    accuracy_cost_plate.png       plate peak u_x(A) and peak-time error vs cost (Walhorn band)
    coupling_overhead.png         overhead per window size, per exchange, tip peak per window
    model_cost.png                cost and validation figure of each optional model
    results.csv, results.md       one row per run: settings, wall, CPU, max RSS, error figures

Cost = wall time (default) or user + system CPU time of all processes of the run (--cost cpu,
the steadier figure on a shared machine).

Groups (default: all but fine): dam, cantilever, plate, window, models_fluid, models_solid, fast,
band; "fine" adds the long runs (tall column a/dx = 40, cantilever dx = 0.005, plate at fluid
dx = 3 and 2 mm, band 0.001 m) of the groups given. A run NAME is done when RUNS/NAME.time
(the `/usr/bin/time -v` report) says "Exit status: 0", or, for a coupled run that stopped by
itself, when its windows.csv exists (delete RUNS/NAME* to repeat it). --existing takes a run
made elsewhere (e.g. a long plate run): NAME is one of the names printed by --list, TIME_LOG a
file holding the `/usr/bin/time -v` report of that run (default RUN_DIR.time).

Wall times are those of whole runs (including start-up and output) on whatever machine runs
this; on a shared machine compare them within one invocation only.
"""

import argparse
import csv
import math
import os
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
REFDATA = ROOT / ".." / "shared" / "refdata"
sys.path.insert(0, str(ROOT / "scripts"))
import fluid_validation  # noqa: E402
import solid_validation  # noqa: E402

TALL_A = 0.05715  # [m] column width of cases/dam_break_tall.toml
TALL_T_END = 0.25  # [s] as the validation test in tests/fluid.cmake
PLATE_CASE = "cases/dam_break_elastic_plate.toml"

# Validation tolerances used to call a cheaper model setting "still valid" (docs/performance.md):
DAM_FRONT_TOLERANCE = 0.10  # mean |dZ| (T <= 3): the band of the validated runs (0.07-0.12)
CANTILEVER_TIP_TOLERANCE = 0.02  # |tip error| at dx = 0.02: solid_cantilever_coarse (tests/)
PEAK_TURNED = 0.005  # [s] a plate run stopped this long after its peak still has that peak
PLATE_PEAK_TOLERANCE = 0.10  # peak u_x(A) at most 10 % outside the published peaks' band


def tall(n, **more):
    sets = {"fluid.dx": TALL_A / n, "case.t_end": TALL_T_END}
    sets.update(more)
    return dict(case="cases/dam_break_tall.toml", scene="dam", sets=sets, resolution=f"a/dx={n}")


def cantilever(dx, **more):
    sets = {"solid.dx": dx}
    sets.update(more)
    return dict(case="cases/cantilever.toml", scene="cantilever", sets=sets, resolution=f"dx={dx}")


def plate(**sets):
    return dict(case=PLATE_CASE, scene="plate", sets=dict(sets), resolution="")


# name -> (group, definition, label in the model table). The plate at its default (fluid dx 4
# mm, window 4e-4 s) is "plate_default", shared by the plate, window and band groups.
RUNS = {
    "dam_n10": ("dam", tall(10), ""),
    "dam_n20": ("dam", tall(20), "default"),
    "dam_n30": ("dam", tall(30), ""),
    "dam_n40": ("dam", tall(40), ""),
    "dam_n20_av0": ("models_fluid", tall(20, **{"fluid.artificial_viscosity": 0.0}),
                    "artificial viscosity alpha = 0"),
    "dam_n20_av0.1": ("models_fluid", tall(20, **{"fluid.artificial_viscosity": 0.1}),
                      "artificial viscosity alpha = 0.1"),
    "dam_n20_visc0": ("models_fluid", tall(20, **{"fluid.viscosity": 0.0}),
                      "physical viscosity off"),
    "dam_n20_filter0": ("models_fluid", tall(20, **{"fluid.density_filter_interval": 0}),
                        "density filter off"),
    "dam_n20_filter100": ("models_fluid", tall(20, **{"fluid.density_filter_interval": 100}),
                          "density filter every 100 steps"),
    # The cheaper time integrator (one rate evaluation per step instead of two), at the
    # resolutions of the dam group: drawn on the dam chart as a second line.
    "dam_n10_verlet": ("fast", tall(10, **{"fluid.integrator": "verlet"}), ""),
    "dam_n20_verlet": ("fast", tall(20, **{"fluid.integrator": "verlet"}),
                       "velocity Verlet (1 evaluation per step)"),
    "dam_n30_verlet": ("fast", tall(30, **{"fluid.integrator": "verlet"}), ""),
    "dam_n40_verlet": ("fast", tall(40, **{"fluid.integrator": "verlet"}), ""),
    "cant_dx0.04": ("cantilever", cantilever(0.04), ""),
    "cant_dx0.02": ("cantilever", cantilever(0.02), "default"),
    "cant_dx0.01": ("cantilever", cantilever(0.01), ""),
    "cant_dx0.005": ("cantilever", cantilever(0.005), ""),
    "cant_dx0.02_gs0": ("models_solid",
                        cantilever(0.02, **{"solid.stabilisation.coefficient": 0.0}),
                        "zero-energy control G_s = 0"),
    "cant_dx0.02_gs0.5": ("models_solid",
                          cantilever(0.02, **{"solid.stabilisation.coefficient": 0.5}),
                          "zero-energy control G_s = 0.5"),
    "plate_default": ("plate", plate(), "default"),
    "plate_dx0.003": ("plate", plate(**{"fluid.dx": 0.003}), ""),
    "plate_dx0.002": ("plate", plate(**{"fluid.dx": 0.002}), ""),
    "plate_verlet": ("fast", plate(**{"fluid.integrator": "verlet"}),
                     "fluid velocity Verlet (1 evaluation per step)"),
    "plate_w1e-4": ("window", plate(**{"coupling.window": 1e-4}), "window 1e-4 s"),
    "plate_w2e-4": ("window", plate(**{"coupling.window": 2e-4}), "window 2e-4 s"),
    "plate_w8e-4": ("window", plate(**{"coupling.window": 8e-4}), "window 8e-4 s"),
    "plate_w1.6e-3": ("window", plate(**{"coupling.window": 1.6e-3}), "window 1.6e-3 s"),
    # The plate is 6 solid dx thick: the default band (3 h = 0.0144 m) and any width >= 2 solid
    # dx hold every particle; 0.002 m keeps 2 rows per face, 0.001 m the surface row only.
    "plate_band0.002": ("band", plate(**{"solid.coupling.band_width": 0.002}),
                        "exchanged band 0.002 m (2 rows per face)"),
    "plate_band0.001": ("band", plate(**{"solid.coupling.band_width": 0.001}),
                        "exchanged band 0.001 m (surface row)"),
}
GROUPS = ("dam", "cantilever", "plate", "window", "models_fluid", "models_solid", "band",
          "fast")
# Runs a group needs besides its own (the baseline it is compared with).
GROUP_NEEDS = {"models_fluid": ["dam_n20"], "models_solid": ["cant_dx0.02"],
               "window": ["plate_default"], "band": ["plate_default"],
               "fast": ["dam_n10", "dam_n20", "dam_n30", "plate_default"]}
# Runs done only when asked for by name or group "fine" (long on two shared cores).
FINE = {"plate_dx0.003", "plate_dx0.002", "cant_dx0.005", "dam_n40", "plate_band0.001",
        "dam_n40_verlet"}


# --- running ----------------------------------------------------------------------------------
def toml_value(v):
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, float):
        return repr(v)
    return str(v)


def time_report(path):
    """Wall seconds, max RSS [kB], exit status from a `/usr/bin/time -v` report (or None)."""
    if path is None or not Path(path).is_file():
        return None
    text = Path(path).read_text(errors="replace")
    wall = re.findall(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([0-9:.]+)", text)
    rss = re.findall(r"Maximum resident set size \(kbytes\): (\d+)", text)
    status = re.findall(r"Exit status: (\d+)", text)
    user = re.findall(r"User time \(seconds\): ([0-9.]+)", text)
    system = re.findall(r"System time \(seconds\): ([0-9.]+)", text)
    if not wall:
        return None
    seconds = 0.0
    for part in wall[-1].split(":"):
        seconds = 60.0 * seconds + float(part)
    return dict(wall=seconds, rss_kb=int(rss[-1]) if rss else 0,
                status=int(status[-1]) if status else -1,
                cpu=float(user[-1]) + float(system[-1]) if user and system else float("nan"))


def run_one(name, definition, args):
    out = Path(args.runs) / name
    timing = Path(args.runs) / f"{name}.time"
    command = ["/usr/bin/time", "-v", "-o", str(timing), "/usr/bin/python3",
               str(ROOT / "scripts" / "run_case.py"), "--build-dir", args.build_dir,
               str(ROOT / definition["case"]), "--output", str(out), "--force", "--quiet"]
    for key, value in definition["sets"].items():
        command += ["--set", f"{key}={toml_value(value)}"]
    print("run: " + " ".join(command), flush=True)
    if args.dry_run:
        return
    out.parent.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ)
    if args.threads > 0:
        env["OMP_NUM_THREADS"] = str(args.threads)
    result = subprocess.run(command, env=env)
    if result.returncode != 0:
        print(f"accuracy_cost: run {name} failed (exit {result.returncode}); see {out}/run.log",
              flush=True)


def locate(name, args, existing):
    """(run dir, time report path) of a run, or None when it has not finished successfully."""
    if name in existing:
        directory, report = existing[name]
    else:
        directory, report = Path(args.runs) / name, Path(args.runs) / f"{name}.time"
    t = time_report(report)
    if t is None or not directory.is_dir():
        return None
    if t["status"] != 0 and not (directory / "coupler" / "windows.csv").is_file():
        return None  # a failed fluid or solid run: nothing to evaluate
    return directory, t


# --- evaluation -------------------------------------------------------------------------------
def reference_band():
    peaks, times = [], []
    for ref in sorted(REFDATA.glob("walhorn_plate_tip_xdisp_*.csv")):
        with open(ref, newline="") as f:
            rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")][1:]
        t = np.array([float(r[0]) for r in rows])
        u = np.array([float(r[1]) for r in rows])
        k = int(np.argmax(u))
        peaks.append(u[k])
        times.append(t[k])
    return np.array(peaks), np.array(times)


def coupler_timing(run):
    """Coupler figures of a plate run: timing.toml, else the coupler's summary line."""
    timing = run / "coupler" / "timing.toml"
    if timing.is_file():
        with open(timing, "rb") as f:
            d = tomllib.load(f)
        return dict(wall=d["wall_seconds"], fluid=d["fluid_compute_seconds"],
                    solid=d["solid_compute_seconds"], windows=d["windows"])
    windows = run / "coupler" / "windows.csv"
    if windows.is_file():  # a run stopped early has no timing.toml: sum its windows
        with open(windows, newline="") as f:
            rows = list(csv.DictReader(f))
        if rows and "window_wall_s" in rows[0]:
            return dict(wall=sum(float(r["window_wall_s"]) for r in rows),
                        fluid=sum(float(r["fluid_wall_s"]) for r in rows),
                        solid=sum(float(r["solid_wall_s"]) for r in rows), windows=len(rows))
    log = run / "run.log"
    if log.is_file():
        m = re.findall(r"finished (\d+) windows in ([0-9.e+]+) s wall: fluid \d+ substeps, "
                       r"([0-9.e+]+) s; solid \d+ substeps, ([0-9.e+]+) s", log.read_text())
        if m:
            n, wall, fluid, solid = m[-1]
            return dict(wall=float(wall), fluid=float(fluid), solid=float(solid), windows=int(n))
    return None


def evaluate(name, definition, run):
    scene = definition["scene"]
    row = {}
    if scene == "dam":
        front = fluid_validation.load_ref(REFDATA / "mm1952_n2eq2_a225in_front_table2.csv")
        s = fluid_validation.dam_series(run)
        dz, nz = fluid_validation.compare(s["T"], s["Z"], front, 3.0)
        height = fluid_validation.load_ref(REFDATA / "mm1952_n2eq2_a225in_height_table6.csv")
        dh, _ = fluid_validation.compare(s["tau"], s["H"], height, s["tau"].max())
        row.update(error=dz, error_name="mean |dZ| (T <= 3)", points=nz, height_error=dh,
                   guard=int(s["guard"]), particles=int(round(s["a"] / s["dx"])) ** 2 * 2)
    elif scene == "cantilever":
        r = solid_validation.cantilever_errors(run)
        row.update(error=abs(r["tip_error"]), signed=r["tip_error"], field=r["field_error"],
                   error_name="|tip error|", particles=len(r["X"]))
        p = solid_validation.probes(run)
        hourglass = [n for n in p.dtype.names if n.startswith("hourglass")]
        if hourglass:
            row["hourglass"] = float(np.max(np.abs(p[hourglass[0]])))
    elif scene == "plate":
        with open(run / "solid" / "probes.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        t = np.array([float(r["t"]) for r in rows])
        u = np.array([float(r["tip.ux"]) for r in rows])
        k = int(np.argmax(u))
        peaks, times = reference_band()
        finished = t[-1] >= 0.4 - 1e-9
        row.update(peak=u[k], t_peak=t[k], t_last=t[-1], finished=finished,
                   error=abs(u[k] / peaks.mean() - 1.0),
                   time_error=abs(t[k] / times.mean() - 1.0),
                   in_band=bool(peaks.min() <= u[k] <= peaks.max()),
                   band_error=max(0.0, u[k] / peaks.max() - 1.0, 1.0 - u[k] / peaks.min()),
                   error_name="|peak / mean published peak - 1|")
        c = coupler_timing(run)
        if c:
            row.update(coupler_wall=c["wall"], fluid_compute=c["fluid"], solid_compute=c["solid"],
                       windows=c["windows"],
                       overhead=(c["wall"] - c["fluid"] - c["solid"]) / c["wall"])
    log = run / "run.log"
    steps = re.findall(r"(\d+) steps, ", log.read_text(errors="replace")) if log.is_file() else []
    if steps and scene != "plate":  # a plate log holds both solvers' lines
        row["steps"] = int(steps[-1])
    return row


# --- figures ----------------------------------------------------------------------------------
def loglog_chart(ax, points, xlabel, ylabel="", title="", color=None):
    for label, wall, err, marker in points:
        ax.loglog(wall, max(err, 1e-6), marker, ms=7, color=color)
        ax.annotate(label, (wall, max(err, 1e-6)), textcoords="offset points", xytext=(5, 4),
                    fontsize=8)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    widen_log_axes(ax)


def widen_log_axes(ax):
    """At least a factor 10 on each log axis (runs of similar cost bunch up otherwise), no
    minor tick labels."""
    for get, set_, axis in ((ax.get_xlim, ax.set_xlim, ax.xaxis), (ax.get_ylim, ax.set_ylim,
                                                                   ax.yaxis)):
        lo, hi = get()
        if hi / lo < 10.0:
            centre = math.sqrt(lo * hi)
            half = max(math.sqrt(10.0), 2.0 * math.sqrt(hi / lo))
            set_(centre / half, centre * half)
        axis.set_minor_formatter(matplotlib.ticker.NullFormatter())


def figures(results, out, cost="wall"):
    results = [dict(r, wall=r[cost]) for r in results]
    xlabel = "wall time [s]" if cost == "wall" else "CPU time (user + system) [s]"
    by = {r["name"]: r for r in results}
    written = []

    dam = [by[n] for n in ("dam_n10", "dam_n20", "dam_n30", "dam_n40") if n in by]
    if dam:
        fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
        loglog_chart(ax, [(r["resolution"], r["wall"], r["error"], "o") for r in dam], xlabel,
                     ylabel="mean |Z - Z_MM| over T <= 3",
                     title="Tall dam break (t <= 0.25 s): front error vs cost", color="C0")
        ax.plot([r["wall"] for r in dam], [r["error"] for r in dam], "-", color="C0", lw=0.8,
                label="predictor-corrector (default)")
        verlet = [by[n] for n in ("dam_n10_verlet", "dam_n20_verlet", "dam_n30_verlet",
                                  "dam_n40_verlet") if n in by]
        if verlet:
            for r in verlet:
                ax.loglog(r["wall"], max(r["error"], 1e-6), "s", color="C2", ms=7)
                ax.annotate(r["resolution"], (r["wall"], max(r["error"], 1e-6)),
                            textcoords="offset points", xytext=(5, -10), fontsize=8, color="C2")
            ax.plot([r["wall"] for r in verlet], [r["error"] for r in verlet], "-", color="C2",
                    lw=0.8, label="velocity Verlet (integrator = verlet)")
        ax.axhline(DAM_FRONT_TOLERANCE, color="r", lw=0.8, ls="--", label="tolerance")
        ax.legend(fontsize=8)
        fig.savefig(out / "accuracy_cost_dam_break.png", dpi=110)
        plt.close(fig)
        written.append("accuracy_cost_dam_break.png")

    cant = [by[n] for n in ("cant_dx0.04", "cant_dx0.02", "cant_dx0.01", "cant_dx0.005")
            if n in by]
    if cant:
        fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
        loglog_chart(ax, [(r["resolution"], r["wall"], r["error"], "s") for r in cant], xlabel,
                     ylabel="|tip error| vs Timoshenko & Goodier",
                     title="Cantilever: tip error vs cost")
        ax.plot([r["wall"] for r in cant], [r["error"] for r in cant], "-", color="C0", lw=0.8)
        ax.axhline(CANTILEVER_TIP_TOLERANCE, color="r", lw=0.8, ls="--",
                   label="tolerance 2 % (dx = 0.02)")
        ax.legend(fontsize=8)
        fig.savefig(out / "accuracy_cost_cantilever.png", dpi=110)
        plt.close(fig)
        written.append("accuracy_cost_cantilever.png")

    # A run that stopped well after its peak (the tip had turned) still has a peak to compare.
    plates = [r for r in results if r["scene"] == "plate" and (
        (r.get("finished") and not r["failure"])
        or r.get("t_last", 0.0) >= r.get("t_peak", 1e9) + PEAK_TURNED)]
    if plates:
        peaks, times = reference_band()
        fig, ax = plt.subplots(1, 2, figsize=(11, 4.5), constrained_layout=True)
        for r in plates:
            label = r["name"].replace("plate_", "").replace("default", "dx4mm,w4e-4")
            marker = {"plate": "o", "window": "^", "band": "d", "fast": "s"}[r["group"]]
            if r["failure"]:
                label += f" (stopped at {r['t_last']:.3f} s)"
            for axis, value in ((ax[0], r["error"]), (ax[1], r["time_error"])):
                colour = {"plate": "C0", "window": "C1", "band": "C2", "fast": "C3"}[r["group"]]
                axis.loglog(r["wall"], max(value, 1e-4), marker, ms=7, color=colour,
                            mfc="none" if r["failure"] else colour)
                axis.annotate(label, (r["wall"], max(value, 1e-4)), textcoords="offset points",
                              xytext=(5, 4), fontsize=7)
        ax[0].axhline((peaks.max() - peaks.min()) / 2 / peaks.mean(), color="k", ls=":", lw=0.8,
                      label="half-width of the published peaks")
        ax[1].axhline((times.max() - times.min()) / 2 / times.mean(), color="k", ls=":", lw=0.8,
                      label="half-width of the published peak times")
        ax[0].set_ylabel("|peak u_x(A) / mean published peak - 1|")
        ax[1].set_ylabel("|t_peak / mean published t_peak - 1|")
        for axis in ax:
            axis.set_xlabel(xlabel)
            axis.grid(True, which="both", alpha=0.3)
            widen_log_axes(axis)
            axis.plot([], [], "o", color="C0", label="fluid dx (window 4e-4 s)")
            axis.plot([], [], "^", color="C1", label="coupling window (dx 4 mm)")
            axis.plot([], [], "d", color="C2", label="exchanged band width")
            axis.plot([], [], "s", color="C3", label="fluid velocity Verlet")
            axis.legend(fontsize=7)
        fig.suptitle("Dam break on an elastic plate: error against the published band vs cost")
        fig.savefig(out / "accuracy_cost_plate.png", dpi=110)
        plt.close(fig)
        written.append("accuracy_cost_plate.png")

    windows = sorted((r for r in results if r["name"] in
                      ("plate_w1e-4", "plate_w2e-4", "plate_default", "plate_w8e-4",
                       "plate_w1.6e-3") and "coupler_wall" in r), key=lambda r: r["window"])
    if windows:
        fig, ax = plt.subplots(1, 3, figsize=(15, 4.2), constrained_layout=True)
        w = np.array([r["window"] for r in windows])
        ax[0].semilogx(w, [100 * r["overhead"] for r in windows], "o-",
                       label="(wall - fluid - solid compute) / wall")
        for r in windows:
            if r["failure"]:
                for axis, value in ((ax[0], 100 * r["overhead"]), (ax[2], r["peak"])):
                    axis.plot(r["window"], value, "o", ms=11, mfc="none", color="r")
                    axis.annotate(f"stopped at t = {r['t_last']:.3f} s", (r["window"], value),
                                  textcoords="offset points", xytext=(-60, 8), fontsize=7,
                                  color="r")
        ax[0].axhline(5.0, color="r", ls="--", lw=0.8, label="target 5 %")
        ax[0].set_ylim(bottom=0.0)
        ax[0].set_ylabel("coupling overhead [%]")
        ax[0].set_title("Coupling overhead (serial scheme)", fontsize=10)
        per_window = [1e3 * (r["coupler_wall"] - r["fluid_compute"] - r["solid_compute"])
                      / r["windows"] for r in windows]
        ax[1].semilogx(w, per_window, "s-", label="(wall - compute) / windows")
        ax[1].semilogx(w, [1e3 * r["solid_compute"] / r["windows"] for r in windows], "^-",
                       label="solid compute / windows")
        ax[1].set_ylim(bottom=0.0)
        ax[1].set_ylabel("milliseconds per window")
        ax[1].set_title("Overhead per exchange (and the solid's share)", fontsize=10)
        peaks, times = reference_band()
        ax[2].semilogx(w, [r["peak"] for r in windows], "o-", label="this code")
        ax[2].axhspan(peaks.min(), peaks.max(), color="0.85", label="published peaks")
        ax[2].set_ylabel("peak u_x(A) [m]")
        ax[2].set_title("Tip peak against window size", fontsize=10)
        for axis in ax:
            axis.set_xlabel("coupling window [s]")
            axis.grid(True, which="both", alpha=0.3)
            axis.legend(fontsize=8)
        fig.savefig(out / "coupling_overhead.png", dpi=110)
        plt.close(fig)
        written.append("coupling_overhead.png")

    models = [r for r in results if r["label"] and r["group"] in
              ("models_fluid", "models_solid", "band", "window", "dam", "cantilever", "plate",
               "fast")]
    scenes = [(s, [r for r in models if r["scene"] == s]) for s in ("dam", "cantilever", "plate")]
    scenes = [(s, rows) for s, rows in scenes if len(rows) > 1]
    if scenes:
        fig, ax = plt.subplots(len(scenes), 2, figsize=(12, 2.2 + 1.4 * max(
            len(rows) for _, rows in scenes) * len(scenes) / 2), constrained_layout=True,
            squeeze=False)
        tol = {"dam": DAM_FRONT_TOLERANCE, "cantilever": CANTILEVER_TIP_TOLERANCE,
               "plate": PLATE_PEAK_TOLERANCE}
        for k, (scene, rows) in enumerate(scenes):
            base = next(r for r in rows if r["label"] == "default")
            labels = [r["label"] + (f"\n(stopped at t = {r['t_last']:.3f} s)" if r["failure"]
                                    else "") for r in rows]
            y = np.arange(len(rows))
            colours = ["0.6" if r["failure"] else "C0" for r in rows]
            ax[k, 0].barh(y, [r["wall"] / base["wall"] for r in rows], color=colours)
            ax[k, 0].axvline(1.0, color="k", lw=0.8)
            ax[k, 0].set_yticks(y, labels, fontsize=8)
            ax[k, 0].set_xlabel(f"{xlabel.split(' [')[0]} / default ({base['wall']:.0f} s)")
            figure_of_merit = "band_error" if scene == "plate" else "error"
            ax[k, 1].barh(y, [r[figure_of_merit] for r in rows],
                          color=["0.6" if r["failure"] else "C1" for r in rows])
            ax[k, 1].axvline(tol[scene], color="r", ls="--", lw=0.8, label="tolerance")
            ax[k, 1].set_yticks(y, [""] * len(rows))
            ax[k, 1].set_xlabel("peak u_x(A) outside the published band (relative)"
                                if scene == "plate" else rows[0]["error_name"])
            ax[k, 1].legend(fontsize=7)
            ax[k, 0].set_title({"dam": "tall dam break a/dx = 20", "cantilever":
                                "cantilever dx = 0.02", "plate": "plate, fluid dx 4 mm"}[scene],
                               fontsize=10)
        fig.suptitle("What each optional model costs and changes")
        fig.savefig(out / "model_cost.png", dpi=110)
        plt.close(fig)
        written.append("model_cost.png")
    return written


# --- tables -----------------------------------------------------------------------------------
COLUMNS = ["name", "group", "scene", "resolution", "label", "settings", "wall", "cpu", "rss_mb",
           "particles", "error", "time_error", "peak", "t_peak", "window", "coupler_wall",
           "fluid_compute", "solid_compute", "overhead", "signed", "field", "hourglass",
           "band_error", "in_band", "finished", "failure", "height_error", "guard", "steps"]


def fmt(v):
    if isinstance(v, float):
        if math.isnan(v):
            return ""
        return f"{v:.4g}"
    return str(v)


def tables(results, out):
    with open(out / "results.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="ignore")
        writer.writeheader()
        for r in results:
            writer.writerow({k: fmt(r.get(k, "")) for k in COLUMNS})
    lines = ["| run | settings | wall [s] | CPU [s] | max RSS [MB] | error | more |",
             "|---|---|---|---|---|---|---|"]
    for r in results:
        more = []
        if "peak" in r:
            more.append(f"peak {r['peak']:.4f} m at {r['t_peak']:.3f} s, outside band "
                        f"{100 * r['band_error']:.1f} %, peak-time error {r['time_error']:.3f}")
        if "overhead" in r:
            more.append(f"overhead {100 * r['overhead']:.2f} %")
        if "signed" in r:
            more.append(f"tip {100 * r['signed']:+.2f} %, field {100 * r['field']:.2f} %")
        if "height_error" in r:
            more.append(f"mean abs dH {r['height_error']:.4f}, wall-guard events {r['guard']}")
        if "steps" in r:
            more.append(f"{r['steps']} steps")
        if "hourglass" in r:
            more.append(f"max hourglass {r['hourglass']:.3g}")
        if r["failure"]:
            more.append(f"FAILED at t = {r.get('t_last', float('nan')):.4f} s: {r['failure']}")
        lines.append(f"| {r['name']} | {r['settings']} | {r['wall']:.1f} | {r['cpu']:.1f} | "
                     f"{r['rss_mb']:.0f} | {r['error']:.4f} | {'; '.join(more)} |")
    (out / "results.md").write_text("\n".join(lines) + "\n")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--build-dir", default=str(ROOT / "build" / "release"))
    parser.add_argument("--runs", default=str(ROOT / "output" / "perf"),
                        help="where the runs are (and are written)")
    parser.add_argument("--out", default=str(ROOT / "docs" / "performance"))
    parser.add_argument("--groups", nargs="+", default=list(GROUPS),
                        help=f"of {', '.join(GROUPS)}; 'fine' adds {', '.join(sorted(FINE))}")
    parser.add_argument("--existing", action="append", default=[], metavar="NAME=DIR[,TIME]")
    parser.add_argument("--no-run", action="store_true", help="evaluate finished runs only")
    parser.add_argument("--list", action="store_true", help="list the runs and their state")
    parser.add_argument("--dry-run", action="store_true", help="print the commands only")
    parser.add_argument("--threads", type=int, default=1,
                        help="OMP_NUM_THREADS for the runs (default 1: a shared machine)")
    parser.add_argument("--cost", choices=("wall", "cpu"), default="wall",
                        help="x axis of the charts: wall time or user + system CPU time")
    args = parser.parse_args()

    existing = {}
    for text in args.existing:
        if "=" not in text:
            parser.error(f"--existing {text}: expected NAME=DIR[,TIME_LOG]")
        name, rest = text.split("=", 1)
        if name not in RUNS:
            parser.error(f"--existing {text}: unknown run name '{name}' (see --list)")
        directory, _, report = rest.partition(",")
        directory = Path(directory)
        if not report:
            report = directory.with_name(directory.name + ".time")  # RUN_DIR.time
        existing[name] = (directory, Path(report))
    for g in args.groups:
        if g not in GROUPS and g != "fine":
            parser.error(f"--groups {g}: expected one of {', '.join(GROUPS)}, fine")

    wanted = []
    for name, (group, _, _) in RUNS.items():
        if group in args.groups and (name not in FINE or "fine" in args.groups
                                     or name in existing):
            wanted.append(name)
    for g in args.groups:
        wanted += [n for n in GROUP_NEEDS.get(g, []) if n not in wanted]

    if args.list:
        for name in wanted:
            found = locate(name, args, existing)
            state = ("missing" if found is None else "finished" if found[1]["status"] == 0
                     else f"stopped by itself (exit {found[1]['status']})")
            print(f"{name:20s} {RUNS[name][0]:13s} {state}")
        return 0
    for name in wanted:
        if locate(name, args, existing) is None:
            if name in existing:
                print(f"accuracy_cost: --existing {name}: no finished run with a time report "
                      f"at {existing[name][0]} ({existing[name][1]}); skipped")
                continue
            if not args.no_run:
                run_one(name, RUNS[name][1], args)
    if args.dry_run:
        return 0

    results = []
    for name in wanted:
        found = locate(name, args, existing)
        if found is None:
            print(f"accuracy_cost: {name}: not available, left out")
            continue
        run, t = found
        group, definition, label = RUNS[name]
        failure = ""
        if t["status"] != 0:
            log_file = run / "run.log"
            log = log_file.read_text(errors="replace") if log_file.is_file() else ""
            m = re.findall(r"failed in window \d+: (.*?)(?: \(time step|$)", log, re.M)
            failure = (m[-1] if m else f"exit status {t['status']}")[:160]
        row = dict(name=name, group=group, scene=definition["scene"], failure=failure,
                   resolution=definition["resolution"], label=label, wall=t["wall"],
                   cpu=t["cpu"], rss_mb=t["rss_kb"] / 1024.0,
                   settings=" ".join(f"{k}={toml_value(v)}" for k, v in definition["sets"].items())
                   or "case defaults")
        if definition["scene"] == "plate":
            with open(run / "coupler" / "config.resolved.toml", "rb") as f:
                row["window"] = tomllib.load(f)["coupling"]["window"]
        try:
            row.update(evaluate(name, definition, run))
        except (OSError, KeyError, ValueError) as e:
            print(f"accuracy_cost: {name}: cannot evaluate {run}: {e}")
            continue
        results.append(row)
        extra = ""
        if "peak" in row:
            extra = (f", peak {row['peak']:.4f} m at {row['t_peak']:.3f} s"
                     f"{'' if row['finished'] else ' (stopped at t = %.3f s)' % row['t_last']}")
        if "overhead" in row:
            extra += (f", coupler wall {row['coupler_wall']:.1f} s, fluid "
                      f"{row['fluid_compute']:.1f} s, solid {row['solid_compute']:.1f} s, overhead "
                      f"{100 * row['overhead']:.2f} %")
        if failure:
            extra += f"; FAILED: {failure}"
        print(f"{name}: wall {row['wall']:.1f} s, max RSS {row['rss_mb']:.0f} MB, "
              f"{row['error_name']} = {row['error']:.4g}{extra}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for png in figures(results, out, args.cost):
        print(f"figure: {out / png}")
    tables(results, out)
    print(f"tables: {out / 'results.csv'}, {out / 'results.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
