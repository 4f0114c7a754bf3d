#!/usr/bin/python3
"""Stability tests: the classic failures of particle methods and of partitioned coupling
(docs/stability.md). One subcommand per test; with --check the exit code is 1 when an
acceptance criterion (printed as PASS/FAIL lines) fails.

  stability.py still RUN_DIR [--check] [--out DIR]
      still water (fluid_solver on cases/hydrostatic_tank.toml run to 20 s): kinetic energy
      and peak speed do not grow after the start-up, particle pressures stay hydrostatic, no
      particle crosses a wall. Figures still_water_pressure.png, still_water_energy.png.
  stability.py still-compare LABEL=RUN_DIR... --png FILE
      kinetic energy against time of several still-water runs (e.g. density-filter variants)
      in one log-scale figure, with the energy ratio of each printed (no assertion).
  stability.py tensile --driver BIN --case CASE --workdir DIR [--gradient ulph sph] [--check]
      the sealed box under tension (tests/stability/tensile_box.*) once per run (ulph, sph;
      ulph_as, sph_as = with the artificial stress): nearest-neighbour distances at the end,
      each run's state asserted by --expect RUN:regular|unclumped|clumped. Figure --png.
  stability.py coupling --build-dir BUILD --case CASE --workdir DIR --ratio R... --window W...
      [--expect R:W:stable|unstable ...] [--png FILE] [--csv FILE]
      coupled runs over the solid-to-fluid density ratio and the coupling window, each
      classified stable or unstable; a PNG map; --expect asserts the class of given points.
  stability.py blowup KIND RUN_DIR --log LOG [--program NAME] [--check]
      a run stopped by its solver: non-zero exit recorded, a clear message in LOG, the HDF5
      file opens and its last snapshot is finite (the last good state).

Python: /usr/bin/python3 with numpy, matplotlib (Agg), h5py.
"""
import argparse
import csv
import math
import re
import subprocess
import sys
import time
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


# --- helpers ------------------------------------------------------------------------------------
def verdict(ok, text, failures):
    print(("PASS " if ok else "FAIL ") + text, flush=True)
    if not ok:
        failures.append(text)


def load_probes(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:] if r])
    if data.size == 0:
        return {name: np.zeros(0) for name in header}
    return {name: data[:, k] for k, name in enumerate(header)}


def load_config(run):
    with open(Path(run) / "config.resolved.toml", "rb") as f:
        return tomllib.load(f)


def snapshots(h5_path):
    """(time, step, position, fields dict) of every snapshot, in time order."""
    with h5py.File(h5_path, "r") as f:
        group = f["snapshots"]
        names = sorted(group.keys(), key=lambda n: float(group[n].attrs["time"]))
        for name in names:
            s = group[name]
            fields = {key: s[key][:] for key in s.keys() if key != "position"}
            yield float(s.attrs["time"]), name, s["position"][:], fields


def last_snapshot(h5_path):
    last = None
    for snap in snapshots(h5_path):
        last = snap
    return last


def nearest_distances(x):
    """Distance of every point to its nearest other point (brute force in row blocks)."""
    n = len(x)
    out = np.empty(n)
    for start in range(0, n, 512):
        block = x[start:start + 512]
        d2 = ((block[:, None, :] - x[None, :, :]) ** 2).sum(axis=2)
        d2[np.arange(len(block)), np.arange(start, start + len(block))] = np.inf
        out[start:start + 512] = np.sqrt(d2.min(axis=1))
    return out


# --- 1. still water ---------------------------------------------------------------------------
# "Does not grow": the late maxima may exceed the early ones by at most 25 % (the maximum of
# an oscillating signal over a 5 s window varies by that much); a growing current exceeds it.
STILL_GROWTH_LIMIT = 1.25
# RMS of (p - rho g depth) over the fluid particles at the end, fraction of rho g H: the
# coarse dx = H/10 lattice has a first-layer pressure error near the free surface of this
# order; a noisy (checkerboard) pressure field is several times larger.
STILL_PRESSURE_RMS_LIMIT = 0.05


def still(args):
    run = Path(args.run)
    cfg = load_config(run)
    fluid = cfg["fluid"]
    rho0 = fluid.get("density", 1000.0)
    g = abs(fluid.get("gravity", [0.0, -9.81])[1])
    tank = fluid["tank"]
    lower, upper = np.array(tank["lower"]), np.array(tank["upper"])
    surface = max(b["upper"][1] for b in fluid["block"])
    depth = surface - lower[1]
    p_ref = rho0 * g * depth
    u_ref = math.sqrt(g * depth)
    t_end = cfg["case"]["t_end"]
    probes = load_probes(run / "probes.csv")
    t = probes["t"]
    energy = probes["energy.energy"]

    times, vmax, outside = [], [], 0
    final = None
    for time_s, _, x, fields in snapshots(run / "fluid.h5"):
        fluid_mask = fields["kind"] == 0
        xf = x[fluid_mask]
        vf = fields["velocity"][fluid_mask]
        times.append(time_s)
        vmax.append(np.linalg.norm(vf, axis=1).max())
        inside = np.all((xf > lower) & (xf < upper), axis=1)
        outside = max(outside, int((~inside).sum()))
        final = (time_s, xf, fields["pressure"][fluid_mask], x[~fluid_mask],
                 fields["pressure"][~fluid_mask], vf)
    times, vmax = np.array(times), np.array(vmax)

    failures = []
    print(f"still water: H = {depth:.4g} m, dx = {fluid['dx']} m, t_end = {t_end} s, "
          f"rho g H = {p_ref:.1f} Pa, sqrt(g H) = {u_ref:.3f} m/s")
    verdict(t[-1] >= t_end * (1 - 1e-9), f"the run reached t_end: t = {t[-1]:.4g} s", failures)
    # The windows are fractions of t_end, so a shortened run (e.g. --set case.t_end=4) keeps
    # their meaning: early = [t_end/4, t_end/2], late = [3 t_end/4, t_end].
    early_t = (0.25 * t_end, 0.5 * t_end)
    late_t = (0.75 * t_end, t_end)

    def window_max(series_t, series, lo_hi):
        sel = (series_t >= lo_hi[0]) & (series_t <= lo_hi[1] + 1e-12)
        return series[sel].max()

    e_early, e_late = window_max(t, energy, early_t), window_max(t, energy, late_t)
    v_early, v_late = window_max(times, vmax, early_t), window_max(times, vmax, late_t)
    verdict(e_late <= STILL_GROWTH_LIMIT * e_early,
            f"kinetic energy max over {late_t[0]:.4g}-{late_t[1]:.4g} s = {e_late:.3e} J/m, "
            f"over {early_t[0]:.4g}-{early_t[1]:.4g} s = {e_early:.3e} J/m: ratio "
            f"{e_late / e_early:.3f} (limit {STILL_GROWTH_LIMIT})", failures)
    verdict(v_late <= STILL_GROWTH_LIMIT * v_early,
            f"peak speed max over the late window {v_late / u_ref * 100:.3f} % of sqrt(gH), "
            f"early {v_early / u_ref * 100:.3f} %: ratio {v_late / v_early:.3f} "
            f"(limit {STILL_GROWTH_LIMIT})", failures)
    t_final, xf, pf, xg, pg, vf = final
    p_exact = rho0 * g * (surface - xf[:, 1])
    rms = math.sqrt(np.mean((pf - p_exact) ** 2)) / p_ref
    worst = np.abs(pf - p_exact).max() / p_ref
    verdict(rms < STILL_PRESSURE_RMS_LIMIT,
            f"particle pressure at t = {t_final:.4g} s: RMS of p - rho g (H - y) = "
            f"{100 * rms:.2f} % of rho g H (limit {100 * STILL_PRESSURE_RMS_LIMIT:.0f} %), "
            f"max {100 * worst:.2f} %", failures)
    guard = probes["diagnostics.wall_guard_events"].max()
    penetration = probes["diagnostics.wall_penetration"].max()
    verdict(guard == 0, f"wall-guard events: {guard:.0f} (limit 0)", failures)
    verdict(penetration <= 0.0 and outside == 0,
            f"deepest particle beyond a wall face {penetration:.3g} m, particles outside the "
            f"tank in any snapshot: {outside} (limit 0)", failures)

    out = Path(args.out or run)
    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    s0 = ax[0].scatter(xf[:, 0], xf[:, 1], c=pf / p_ref, cmap="viridis", s=30, vmin=0, vmax=1.05)
    ax[0].scatter(xg[:, 0], xg[:, 1], c="0.7", s=6, marker="s")
    fig.colorbar(s0, ax=ax[0], label="p / (rho g H)")
    ax[0].set_title(f"pressure at t = {t_final:.3g} s (grey: wall ghosts)")
    ax[0].set_aspect("equal")
    ax[0].set_xlabel("x [m]")
    ax[0].set_ylabel("y [m]")
    s1 = ax[1].scatter(xf[:, 0], xf[:, 1], c=(pf - p_exact) / p_ref, cmap="RdBu_r", s=30,
                       vmin=-0.1, vmax=0.1)
    fig.colorbar(s1, ax=ax[1], label="(p - rho g (H - y)) / (rho g H)")
    ax[1].set_title(f"deviation from hydrostatic: RMS {100 * rms:.2f} %")
    ax[1].set_aspect("equal")
    ax[1].set_xlabel("x [m]")
    fig.tight_layout()
    fig.savefig(out / "still_water_pressure.png", dpi=120)
    plt.close(fig)

    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    shown = t > 0.0  # E = 0 at rest at t = 0
    ax[0].semilogy(t[shown], energy[shown])
    ax[0].set_ylim(bottom=0.3 * energy[t >= 0.05 * t_end].min())
    for lo_hi, colour in ((early_t, "tab:green"), (late_t, "tab:red")):
        ax[0].axvspan(*lo_hi, color=colour, alpha=0.15)
    ax[0].set_xlabel("t [s]")
    ax[0].set_ylabel("kinetic energy [J/m]")
    ax[0].set_title("kinetic energy (shaded: compared windows)")
    ax[1].semilogy(times, vmax / u_ref)
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("max |v| / sqrt(g H)")
    ax[1].set_title("peak particle speed")
    for axis in ax:
        axis.grid(alpha=0.3, which="both")
    fig.suptitle(f"still water, dx = H/{depth / fluid['dx']:.0f}")
    fig.tight_layout()
    fig.savefig(out / "still_water_energy.png", dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4.4))
    speed = np.linalg.norm(vf, axis=1)
    q = ax.quiver(xf[:, 0], xf[:, 1], vf[:, 0], vf[:, 1], speed / u_ref, cmap="viridis")
    fig.colorbar(q, ax=ax, label="|v| / sqrt(g H)")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"velocity at t = {t_final:.3g} s: mean |v| = {speed.mean() * 1e3:.3g} mm/s, "
                 f"max {speed.max() * 1e3:.3g} mm/s")
    fig.tight_layout()
    fig.savefig(out / "still_water_velocity.png", dpi=120)
    plt.close(fig)
    print(f"mean particle speed at t = {t_final:.4g} s: {speed.mean():.3e} m/s")
    print(f"figures: {out / 'still_water_pressure.png'}, {out / 'still_water_energy.png'}, "
          f"{out / 'still_water_velocity.png'}")
    return failures


# --- 2. tensile instability ---------------------------------------------------------------------
# Nearest-neighbour distance / dx at the end. The start is a lattice at 0.99-1.0 dx (1 % jitter,
# 1 % stretch); a lattice that only deforms keeps every distance above ~0.7 dx, while the tensile
# instability pulls particles into pairs and clumps whose nearest distance falls to a few
# hundredths of dx.
REGULAR_MIN_NN = 0.7   # "regular": the smallest nearest distance stays above this
CLUMPED_P1_NN = 0.5    # "clumped": the 1st percentile of nearest distances falls below this


def tensile_run(args, run, out):
    """run: "ulph" | "sph" (artificial stress off) or "ulph_as" | "sph_as" (on, --artificial-stress)."""
    gradient, _, remedy = run.partition("_")
    epsilon = args.artificial_stress if remedy == "as" else 0.0
    command = [str(args.driver), "--case", str(args.case), "--output", str(out), "--force",
               "--quiet", "--set", f'fluid.pressure_gradient="{gradient}"',
               "--set", f"fluid.artificial_stress={epsilon!r}",
               "--set", f"tension.initial_density_ratio={args.density_ratio!r}"]
    for text in args.set or []:
        command += ["--set", text]
    start = time.monotonic()
    result = subprocess.run(command, capture_output=True, text=True, timeout=1800)
    return result.returncode, result.stdout + result.stderr, time.monotonic() - start


def tensile(args):
    work = Path(args.workdir)
    work.mkdir(parents=True, exist_ok=True)
    expect = dict(e.split(":") for e in (args.expect or []))
    failures = []
    results = {}
    for gradient in args.gradient:
        out = work / gradient
        rc, text, wall = tensile_run(args, gradient, out)
        (work / f"{gradient}.log").write_text(text)
        fluid_cfg = load_config(out)["fluid"]
        dx = fluid_cfg["dx"]
        series = []
        for t, _, x, fields in snapshots(out / "fluid.h5"):
            fluid = fields["kind"] == 0
            nn = nearest_distances(x[fluid]) / dx
            series.append((t, nn.min(), np.percentile(nn, 1), np.median(nn), x[fluid], nn,
                           x[~fluid]))
        t, nn_min, nn_p1, nn_med = series[-1][:4]
        state = ("regular" if nn_min >= REGULAR_MIN_NN else
                 "clumped" if nn_p1 < CLUMPED_P1_NN else "disordered")
        stop = "" if rc == 0 else " (stopped by the solver: " + text.strip().splitlines()[-1] + ")"
        print(f"{label(gradient)}: exit {rc}, t = {t:.4g} s, nearest distance / dx: min "
              f"{nn_min:.3f}, 1st percentile {nn_p1:.3f}, median {nn_med:.3f} -> {state}; "
              f"{wall:.0f} s wall{stop}", flush=True)
        results[gradient] = dict(series=series, state=state, rc=rc, dx=dx, fluid=fluid_cfg)
        wanted = expect.get(gradient)
        if wanted == "regular":
            verdict(rc == 0 and state == "regular",
                    f"{label(gradient)} runs to t_end and keeps its particles apart: min nearest "
                    f"distance {nn_min:.3f} dx (limit >= {REGULAR_MIN_NN})", failures)
        elif wanted == "unclumped":
            verdict(rc == 0 and nn_p1 >= CLUMPED_P1_NN,
                    f"{label(gradient)} runs to t_end without clumping: 1st percentile of nearest "
                    f"distances {nn_p1:.3f} dx (limit >= {CLUMPED_P1_NN})", failures)
        elif wanted == "clumped":
            verdict(state == "clumped",
                    f"{label(gradient)} clumps: 1st percentile of nearest distances "
                    f"{nn_p1:.3f} dx (limit < {CLUMPED_P1_NN})", failures)
    if args.png:
        draw_tensile(results, args)
    return failures


def label(run):
    """Display name of a tensile run: ULPH, SPH, ULPH + artificial stress, ..."""
    gradient, _, remedy = run.partition("_")
    return gradient.upper() + (" + artificial stress" if remedy == "as" else "")


def draw_tensile(results, args):
    n = len(results)
    columns = 2 if n + 1 == 4 else min(n + 1, 3)
    rows = (n + columns) // columns
    fig, axes = plt.subplots(rows, columns, figsize=(5.2 * columns, 4.6 * rows), squeeze=False)
    ax = axes.ravel()
    for extra in ax[n + 1:]:
        extra.set_visible(False)
    for k, (gradient, r) in enumerate(results.items()):
        t, nn_min, nn_p1, _, xf, nn, xg = r["series"][-1]
        ax[k].scatter(xg[:, 0], xg[:, 1], s=1, c="0.75")
        sc = ax[k].scatter(xf[:, 0], xf[:, 1], s=3, c=nn, cmap="viridis", vmin=0.0, vmax=1.0)
        fig.colorbar(sc, ax=ax[k], label="nearest-neighbour distance / dx", shrink=0.8)
        ax[k].set_aspect("equal")
        ax[k].set_title(f"{label(gradient)} at t = {t:.3g} s: {r['state']}\n"
                        f"nearest distance min {nn_min:.2f} dx, 1 % {nn_p1:.2f} dx", fontsize=10)
        times = [s[0] for s in r["series"]]
        line = ax[n].plot(times, [s[2] for s in r["series"]],
                          label=f"{label(gradient)} 1st percentile")
        ax[n].plot(times, [s[1] for s in r["series"]], "--", color=line[0].get_color(),
                   label=f"{label(gradient)} minimum")
    ax[n].axhline(REGULAR_MIN_NN, color="tab:green", lw=0.8)
    ax[n].axhline(CLUMPED_P1_NN, color="tab:red", lw=0.8)
    ax[n].set_xlabel("t [s]")
    ax[n].set_ylabel("nearest-neighbour distance / dx")
    ax[n].set_ylim(0, 1.1)
    ax[n].legend(fontsize=8)
    ax[n].grid(alpha=0.3)
    fluid = next(iter(results.values()))["fluid"]
    alpha = fluid.get("artificial_viscosity", 0.0)
    interval = fluid.get("density_filter_interval", 20)
    damping = (f"artificial viscosity {alpha:g}" if alpha > 0 else "no artificial viscosity") + \
        (f", density filter every {interval} steps" if interval > 0 else ", no density filter")
    remedy = (f"; artificial stress epsilon = {args.artificial_stress:g}, n = 4"
              if any(run.endswith("_as") for run in results) else "")
    fig.suptitle(f"sealed box under tension, rho(0) = {args.density_ratio:g} rho0, {damping}"
                 f"{remedy}")
    fig.tight_layout()
    fig.savefig(args.png, dpi=90)
    plt.close(fig)
    print(f"figure: {args.png}")


# --- 4. coupling stability ----------------------------------------------------------------------
# A run is stable when it reaches t_end with every process exiting 0 and the fluid load on the
# solid stays of the hydrostatic order: |F_x| <= COUPLING_LOAD_LIMIT * rho g H^2 / 2 at every
# probe row. Stable runs of the plate scene peak at about 1.3 times it (the sudden start);
# the added-mass instability multiplies it window after window until a solver stops.
COUPLING_LOAD_LIMIT = 5.0
# ... and its largest tip displacement stays within 25 % of that of the smallest window at the
# same density ratio (stable windows agree within ~15 %; the unstable ones exceed it by 35 % to
# several times).
COUPLING_TIP_LIMIT = 1.25
# A stable run asserted with "stable_energy" keeps its interface energy below this multiple of
# the available energy, a tenth of the check's default trigger (coupling.energy_factor = 1):
# the plate at rho_s/rho_f = 0.5 with one-fluid-step windows reaches 0.014 in 0.2 s.
ENERGY_MARGIN = 0.1
COUPLING_DEADLINE = 600.0  # [s] wall per coupled run on a loaded two-core machine
# A stopped run must say who stopped and why: "<program> ... failed ... <cause>", or the
# coupler's interface-energy check: "coupler: interface energy in window N ... exceeds ...".
FAILURE_MESSAGE = re.compile(r"(fluid|solid)[ _a-z']* failed in window \d+: .*(unstable|NaN|"
                             r"density|outside|left the domain|non-finite)|"
                             r"coupler: interface energy in window \d+ .*exceeds.*unstable.*|"
                             r"coupler: interface residual in window \d+ .*added-mass instability.*",
                             re.IGNORECASE)
ENERGY_MESSAGE = re.compile(r"coupler: interface energy in window \d+ \(t = [0-9.e-]+ s\).*"
                            r"exceeds coupling.energy_factor.*explicit coupling unstable - "
                            r"reduce coupling.window")
# ... or by its interface-residual check (coupling.residual_check, off by default).
RESIDUAL_MESSAGE = re.compile(r"coupler: interface residual in window \d+ \(t = [0-9.e-]+ s\).*"
                              r"above coupling.residual_growth.*added-mass instability")


def max_energy_ratio(run, column="energy_ratio"):
    """Largest max(work on the solid, energy created) / available energy over the windows of
    run/coupler/windows.csv (NaN if absent); `column` = "residual_amplification": the largest
    amplification factor of the alternating interface residual."""
    path = run / "coupler" / "windows.csv"
    best = float("nan")
    try:
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                value = float(r.get(column) or "nan")
                if math.isfinite(value) and not (value <= best):
                    best = value
    except (OSError, ValueError):
        pass
    return best


def h5_last_is_finite(path):
    """(opens, snapshot count, time of the last snapshot, all its arrays finite)."""
    try:
        last = None
        count = 0
        for snap in snapshots(path):
            last = snap
            count += 1
        if last is None:
            return True, 0, float("nan"), False
        finite = np.all(np.isfinite(last[2])) and all(np.all(np.isfinite(v))
                                                     for v in last[3].values())
        return True, count, last[0], bool(finite)
    except (OSError, KeyError) as e:
        print(f"  cannot read {path}: {e}")
        return False, 0, float("nan"), False


def coupled_run(args, ratio, window, rho_f, out):
    command = [sys.executable, str(ROOT / "scripts" / "run_case.py"), "--build-dir",
               str(args.build_dir), str(args.case), "--output", str(out), "--force", "--quiet",
               "--set", f"solid.material.density={ratio * rho_f!r}",
               "--set", f"coupling.window={window!r}",
               "--set", f'coupling.scheme="{args.scheme}"']
    if args.t_end:
        command += ["--set", f"case.t_end={args.t_end!r}"]
    for item in args.set or []:
        command += ["--set", item]
    start = time.monotonic()
    try:
        result = subprocess.run(command, capture_output=True, text=True,
                                timeout=COUPLING_DEADLINE)
        rc, text = result.returncode, result.stdout + result.stderr
    except subprocess.TimeoutExpired as e:
        rc, text = None, f"HUNG: no exit within {COUPLING_DEADLINE} s\n{e.stdout or ''}"
    return rc, text, time.monotonic() - start


def classify(args, ratio, window, cfg, out, rc, text, wall):
    rho_f = cfg["fluid"].get("density", 1000.0)
    g = abs(cfg["fluid"].get("gravity", [0.0, -9.81])[1])
    depth = max(b["upper"][1] for b in cfg["fluid"]["block"]) - cfg["fluid"]["tank"]["lower"][1]
    load_ref = 0.5 * rho_f * g * depth ** 2
    t_end = args.t_end or cfg["case"]["t_end"]
    row = dict(ratio=ratio, window=window, rc=rc, wall=wall, t=float("nan"), load=float("nan"),
               tip=float("nan"), message="")
    probes_path = out / "solid" / "probes.csv"
    if probes_path.exists():
        probes = load_probes(probes_path)
        if probes["t"].size:
            row["t"] = probes["t"][-1]
            row["load"] = np.abs(probes["fluid_load.fx"]).max() / load_ref
            tip = [k for k in probes if k.endswith(".ux")]
            row["tip"] = np.abs(probes[tip[0]]).max() if tip else float("nan")
            row["finite_probes"] = bool(all(np.all(np.isfinite(v)) for v in probes.values()))
    match = FAILURE_MESSAGE.search(text)
    row["message"] = match.group(0) if match else ""
    row["energy_ratio"] = max_energy_ratio(out)
    row["energy_stop"] = bool(ENERGY_MESSAGE.search(row["message"]))
    row["amplification"] = max_energy_ratio(out, "residual_amplification")
    row["residual_stop"] = bool(RESIDUAL_MESSAGE.search(row["message"]))
    reached = rc == 0 and row["t"] >= t_end * (1 - 1e-9)
    row["stable"] = bool(reached and row["load"] <= COUPLING_LOAD_LIMIT)
    return row


def classify_against_reference(rows, reference_rows=None):
    """Final class: the load bound passed and the tip within COUPLING_TIP_LIMIT of the reference
    of the same density ratio: its smallest window that passed the load bound, in
    `reference_rows` if given (e.g. the serial sweep for the parallel one), else in `rows`."""
    for ratio in sorted({r["ratio"] for r in rows}):
        same = sorted((r for r in rows if r["ratio"] == ratio), key=lambda r: r["window"])
        pool = same if reference_rows is None else sorted(
            (r for r in reference_rows if r["ratio"] == ratio), key=lambda r: r["window"])
        ref = next((r for r in pool if r["stable"]), None)
        for r in same:
            r["tip_ratio"] = r["tip"] / ref["tip"] if ref else float("nan")
            r["stable"] = bool(r["stable"] and ref is not None
                               and r["tip_ratio"] <= COUPLING_TIP_LIMIT)


def rows_from_csv(path, t_end, reference_rows=None):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            rc = None if r["exit"] in ("", "None") else int(r["exit"])
            row = dict(ratio=float(r["ratio"]), window=float(r["window"]), rc=rc,
                       t=float(r["t_reached"]), load=float(r["max_load_over_hydro"]),
                       tip=float(r["max_tip_ux"]), wall=float(r["wall_s"]), message=r["message"],
                       energy_ratio=float(r.get("max_energy_ratio") or "nan"),
                       amplification=float(r.get("max_residual_amplification") or "nan"))
            row["energy_stop"] = bool(ENERGY_MESSAGE.search(row["message"]))
            row["residual_stop"] = bool(RESIDUAL_MESSAGE.search(row["message"]))
            row["stable"] = bool(rc == 0 and row["t"] >= t_end * (1 - 1e-9)
                                 and row["load"] <= COUPLING_LOAD_LIMIT)
            rows.append(row)
    classify_against_reference(rows, reference_rows)
    return rows


def coupling(args):
    args.case = Path(args.case).resolve()
    with open(args.case, "rb") as f:
        cfg = tomllib.load(f)
    rho_f = cfg["fluid"].get("density", 1000.0)
    t_end = args.t_end or cfg["case"]["t_end"]
    reference = rows_from_csv(args.reference_csv, t_end) if args.reference_csv else None
    if args.from_csv:  # redraw a finished sweep
        rows = rows_from_csv(args.from_csv, t_end, reference)
        failures = []
        if args.check_map:
            check_map(rows, reference, failures)
        draw_coupling_map(rows, args)
        return failures
    work = Path(args.workdir)
    work.mkdir(parents=True, exist_ok=True)
    points = [(r, w) for r in args.ratio for w in args.window]
    expect = {}
    for text in args.expect or []:
        r, w, what = text.split(":")
        expect[(float(r), float(w))] = what
        if (float(r), float(w)) not in points:
            points.append((float(r), float(w)))
    rows = []
    failures = []
    for ratio, window in points:
        out = work / f"ratio{ratio:g}_window{window:g}"
        rc, text, wall = coupled_run(args, ratio, window, rho_f, out)
        (work / f"ratio{ratio:g}_window{window:g}.log").write_text(text)
        row = classify(args, ratio, window, cfg, out, rc, text, wall)
        row["out"] = out
        rows.append(row)
        print(f"ratio {ratio:5g} window {window:9.3g} s: exit {rc}, t = {row['t']:.4g} s, "
              f"max |F_x| = {row['load']:.3g} rho g H^2/2, max |tip u_x| = {row['tip']:.3g} m, "
              f"interface energy {row['energy_ratio']:.3g} x available, "
              f"{wall:.1f} s wall" + (f"\n    {row['message']}" if row["message"] else ""),
              flush=True)
    classify_against_reference(rows, reference)
    print(f"classification (stable: t_end reached, |F_x| <= {COUPLING_LOAD_LIMIT:g} rho g H^2/2, "
          f"max |tip u_x| <= {COUPLING_TIP_LIMIT:g} x that of the smallest stable window):")
    for row in rows:
        ratio, window, rc, out = row["ratio"], row["window"], row["rc"], row["out"]
        print(f"  ratio {ratio:5g} window {window:9.3g} s: "
              f"{'stable' if row['stable'] else 'UNSTABLE'} (tip / reference "
              f"{row['tip_ratio']:.3f}, interface energy {row['energy_ratio']:.3g} x available"
              f"{', stopped by the energy check' if row['energy_stop'] else ''}"
              f", residual amplification {row['amplification']:.3g}"
              f"{', stopped by the residual check' if row['residual_stop'] else ''})")
        wanted = expect.get((ratio, window))
        if wanted == "stable":
            verdict(row["stable"], f"ratio {ratio:g}, window {window:g} s is stable", failures)
        elif wanted == "stable_energy":
            # Stable, and the interface-energy check stays below its trigger with margin.
            verdict(row["stable"], f"ratio {ratio:g}, window {window:g} s is stable", failures)
            verdict(row["energy_ratio"] < ENERGY_MARGIN, f"its interface energy "
                    f"{row['energy_ratio']:.3g} x available < {ENERGY_MARGIN:g}", failures)
        elif wanted in ("unstable", "energy", "residual"):
            verdict(not row["stable"], f"ratio {ratio:g}, window {window:g} s is unstable",
                    failures)
            if wanted == "energy":
                verdict(row["energy_stop"], "stopped by the coupler's interface-energy check "
                        f"(ratio {row['energy_ratio']:.3g}): '{row['message'][:300]}'", failures)
            if wanted == "residual":
                verdict(row["residual_stop"], "stopped by the coupler's interface-residual check "
                        f"(amplification {row['amplification']:.3g}): '{row['message'][:300]}'",
                        failures)
            verdict(rc not in (0, None), f"the unstable run exited non-zero (exit {rc}; None = "
                    "hung past the deadline)", failures)
            verdict(bool(row["message"]), "a message names the process that stopped and the "
                    f"cause: '{row['message'][:200]}'", failures)
            stopped = re.search(r"(fluid|solid)[ _a-z']* failed in window \d+: .*?step (\d+)",
                                row["message"])
            for side in ("fluid", "solid"):
                # The side that stopped writes its restored state (>= 2 snapshots); the other,
                # aborted by the coupler, keeps its periodic snapshots (>= the initial one).
                least = 2 if stopped and stopped.group(1) == side else 1
                opens, count, t_last, finite = h5_last_is_finite(out / side / f"{side}.h5")
                verdict(opens and count >= least and finite,
                        f"{side}.h5 opens, {count} snapshots (limit >= {least}), the last "
                        f"(t = {t_last:.4g} s) is finite", failures)
            verdict(row.get("finite_probes", False), "solid probes.csv holds no NaN/Inf",
                    failures)
            # The participant that stopped restores the state of the failing step's start and
            # writes it: its last snapshot must be that step's predecessor.
            if stopped:
                side, step = stopped.group(1), int(stopped.group(2))
                with h5py.File(out / side / f"{side}.h5", "r") as f:
                    group = f["snapshots"]
                    last = max(group.keys(), key=lambda n: float(group[n].attrs["time"]))
                    last_step = int(group[last].attrs["step"])
                verdict(last_step == step - 1, f"{side}.h5 ends with the last good state: step "
                        f"{last_step} = failing step {step} - 1", failures)
    if args.check_map:
        check_map(rows, reference, failures)
    if args.csv:
        with open(args.csv, "w", newline="") as f:
            writer = csv.writer(f)
            writer.writerow(["ratio", "window", "stable", "exit", "t_reached", "max_load_over_hydro",
                             "max_tip_ux", "wall_s", "message", "max_energy_ratio",
                             "max_residual_amplification"])
            for r in rows:
                writer.writerow([r["ratio"], r["window"], int(r["stable"]), r["rc"], r["t"],
                                 r["load"], r["tip"], f"{r['wall']:.1f}", r["message"],
                                 r["energy_ratio"], r["amplification"]])
        print(f"table: {args.csv}")
    if args.png:
        draw_coupling_map(rows, args)
    return failures


def check_map(rows, reference, failures):
    """What the method guarantees of a whole map (--check-map), not the place of its limits:
    - stability never lost with a heavier solid: stable at (ratio, window) means stable at every
      larger ratio with the same window (the added-mass instability of explicit partitioned
      coupling weakens as rho_s / rho_f grows; Causin, Gerbeau & Nobile 2005);
    - no stable run stopped by the interface-energy check: its trigger is a physical bound (the
      work on the solid cannot exceed the energy the fluid has, the interface creates none),
      which a stable run keeps, so a stop there is a false alarm;
    - with a reference sweep (the parallel scheme against the serial one): no point stable
      that the reference has unstable: the parallel scheme is the serial one with the forces a
      window late, a lag that only adds to the energy the interface creates."""
    stable = {(r["ratio"], r["window"]): r["stable"] for r in rows}
    for (ratio, window), ok in sorted(stable.items()):
        if not ok:
            continue
        lost = [r for (r, w) in stable if w == window and r > ratio and not stable[(r, w)]]
        verdict(not lost, f"window {window:g} s: stable at ratio {ratio:g} and at every larger "
                f"one" + (f" (unstable at {', '.join(f'{r:g}' for r in lost)})" if lost else ""),
                failures)
    false_alarms = [r for r in rows if r["stable"] and r["energy_stop"]]
    verdict(not false_alarms, f"no stable run stopped by the energy check ({len(false_alarms)} of "
            f"{sum(r['stable'] for r in rows)})", failures)
    if reference is not None:
        ref = {(r["ratio"], r["window"]): r["stable"] for r in reference}
        better = [k for k, ok in stable.items() if ok and k in ref and not ref[k]]
        verdict(not better, "no point stable that the reference sweep has unstable" +
                (": " + ", ".join(f"ratio {r:g} window {w:g} s" for r, w in better)
                 if better else ""), failures)


def draw_coupling_map(rows, args):
    ratios = sorted({r["ratio"] for r in rows})
    windows = sorted({r["window"] for r in rows})
    fig, ax = plt.subplots(figsize=(8.5, 5.8))
    for r in rows:
        i, j = ratios.index(r["ratio"]), windows.index(r["window"])
        colour = "tab:green" if r["stable"] else "tab:red"
        ax.add_patch(plt.Rectangle((i - 0.45, j - 0.45), 0.9, 0.9, color=colour, alpha=0.8))
        energy = (f"\nE x{r['energy_ratio']:.2g}" if math.isfinite(r.get("energy_ratio", math.nan))
                  else "")
        if math.isfinite(r.get("amplification", math.nan)):
            energy += f", A {r['amplification']:.2g}"
        if r["stable"]:
            text = f"stable\ntip x{r['tip_ratio']:.2f}" + energy
        elif r["rc"] not in (0, None):
            by = ("energy check" if r.get("energy_stop") else
                  "residual check" if r.get("residual_stop") else "solver")
            text = f"stopped by\n{by}\nt = {r['t']:.3g} s"
        else:
            measure = (f"tip x{r['tip_ratio']:.2f}" if math.isfinite(r["tip_ratio"])
                       else f"load x{r['load']:.3g}")  # no stable reference at this ratio
            text = f"UNDETECTED\nexit {r['rc']}\n{measure}" + energy
        ax.text(i, j, text, ha="center", va="center", fontsize=6.5)
    ax.set_xticks(range(len(ratios)), [f"{x:g}" for x in ratios])
    ax.set_yticks(range(len(windows)), [f"{w:.3g}" for w in windows])
    ax.set_xlim(-0.5, len(ratios) - 0.5)
    ax.set_ylim(-0.5, len(windows) - 0.5)
    ax.set_xlabel("solid-to-fluid density ratio rho_s / rho_f")
    ax.set_ylabel("coupling window [s]")
    ax.set_title(f"explicit {args.scheme} coupling: {Path(args.case).name}\n"
                 f"green: t_end reached, |F_x| <= {COUPLING_LOAD_LIMIT:g} rho g H^2/2, max tip u_x <= "
                 f"{COUPLING_TIP_LIMIT:g} x reference\nred: stopped by a solver or by the coupler's "
                 "interface-energy check, or UNDETECTED (exit 0, wrong)\n"
                 "E: largest max(work on the solid, energy created) / available energy\n"
                 "A: largest amplification of the interface residual while it alternates",
                 fontsize=9)
    fig.tight_layout()
    fig.savefig(args.png, dpi=120)
    plt.close(fig)
    print(f"figure: {args.png}")


# --- 5. blow-ups --------------------------------------------------------------------------------
BLOWUP_DEADLINE = 600.0  # [s] wall: a blow-up run that has not ended by then is "hung"
CAUSE = re.compile(r"unstable|density collapse|NaN|non-finite|left the domain|lies outside",
                   re.IGNORECASE)


def blowup(args):
    """Run COMMAND (a run that must blow up); check that the blow-up is detected and reported,
    and that the HDF5 file keeps the last good state."""
    failures = []
    command = args.command_line[1:] if args.command_line[:1] == ["--"] else args.command_line
    start = time.monotonic()
    try:
        result = subprocess.run(command, capture_output=True, text=True,
                                timeout=BLOWUP_DEADLINE)
        rc, text = result.returncode, result.stdout + result.stderr
    except subprocess.TimeoutExpired:
        rc, text = None, ""
    wall = time.monotonic() - start
    print(f"command exited with {rc} after {wall:.1f} s")
    verdict(rc is not None, f"the run ended by itself within {BLOWUP_DEADLINE:.0f} s (no hang)",
            failures)
    verdict(rc is not None and rc > 0,
            f"exit code {rc}: non-zero and not a signal (the solver stopped the run)", failures)
    lines = [line for line in text.splitlines() if args.program in line and "error" in line]
    message = lines[-1] if lines else ""
    cause = CAUSE.search(message)
    step_match = re.search(r"step (\d+)", message)
    verdict(bool(message and cause and step_match),
            f"an error line from {args.program} names the step and the cause: '{message[:300]}'",
            failures)
    opens, count, t_last, finite = h5_last_is_finite(args.h5)
    verdict(opens and count >= 2 and finite,
            f"{Path(args.h5).name} opens, {count} snapshots, the last (t = {t_last:.6g} s) holds "
            "only finite values", failures)
    if step_match and opens and count:
        failing_step = int(step_match.group(1))
        with h5py.File(args.h5, "r") as f:
            group = f["snapshots"]
            last = max(group.keys(), key=lambda n: float(group[n].attrs["time"]))
            last_step = int(group[last].attrs["step"])
        print(f"failing step {failing_step}, last snapshot: step {last_step}, t = {t_last:.6g} s")
        if args.early_steps:
            verdict(failing_step <= args.early_steps,
                    f"detected early: at step {failing_step} (limit {args.early_steps})", failures)
        if args.last_good:
            verdict(last_step == failing_step - 1,
                    f"the last snapshot is the last good state: step {last_step} = failing step "
                    f"{failing_step} - 1", failures)
    return failures


def still_compare(args):
    fig, ax = plt.subplots(figsize=(8, 4.4))
    for item in args.runs:
        label, _, run = item.partition("=")
        probes = load_probes(Path(run) / "probes.csv")
        t, energy = probes["t"], probes["energy.energy"]
        t_end = load_config(Path(run))["case"]["t_end"]
        early = energy[(t >= 0.25 * t_end) & (t <= 0.5 * t_end + 1e-12)].max()
        late = energy[(t >= 0.75 * t_end) & (t <= t_end + 1e-12)].max()
        print(f"{label}: max KE over the late window {late:.3e} J/m, early {early:.3e} J/m, "
              f"ratio {late / early:.3f}, reached t = {t[-1]:.4g} s")
        shown = t > 0.0
        ax.semilogy(t[shown], energy[shown], label=f"{label} (ratio {late / early:.2f})", lw=1)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("kinetic energy [J/m]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    ax.set_title("still water: kinetic energy (ratio = max over the last quarter / second quarter)")
    fig.tight_layout()
    fig.savefig(args.png, dpi=120)
    plt.close(fig)
    print(f"figure: {args.png}")
    return []


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("still")
    p.add_argument("run")
    p.add_argument("--out")
    p.add_argument("--check", action="store_true")
    p = sub.add_parser("still-compare")
    p.add_argument("runs", nargs="+", metavar="LABEL=RUN_DIR")
    p.add_argument("--png", required=True)
    p = sub.add_parser("tensile")
    p.add_argument("--driver", required=True)
    p.add_argument("--case", required=True)
    p.add_argument("--workdir", required=True)
    p.add_argument("--gradient", nargs="+", default=["ulph", "sph"],
                   choices=["ulph", "sph", "ulph_as", "sph_as"],
                   help="runs: pressure gradient, _as = with the artificial stress")
    p.add_argument("--artificial-stress", type=float, default=0.2,
                   help="epsilon of the _as runs (fluid.artificial_stress)")
    p.add_argument("--density-ratio", type=float, default=0.99)
    p.add_argument("--set", action="append", metavar="KEY=VALUE")
    p.add_argument("--expect", nargs="*", metavar="RUN:regular|unclumped|clumped")
    p.add_argument("--png")
    p.add_argument("--check", action="store_true")
    p = sub.add_parser("coupling")
    p.add_argument("--build-dir", required=True)
    p.add_argument("--case", required=True)
    p.add_argument("--workdir")
    p.add_argument("--ratio", type=float, nargs="+", default=[])
    p.add_argument("--window", type=float, nargs="+", default=[])
    p.add_argument("--scheme", default="serial", choices=["serial", "parallel"])
    p.add_argument("--t-end", type=float)
    p.add_argument("--expect", nargs="*", metavar="RATIO:WINDOW:stable|stable_energy|unstable|energy|residual")
    p.add_argument("--png")
    p.add_argument("--csv")
    p.add_argument("--check-map", action="store_true",
                   help="assert what the method guarantees of the whole map (check_map)")
    p.add_argument("--reference-csv", help="table of a sweep whose smallest stable window at "
                   "each ratio is the reference tip displacement (default: this sweep)")
    p.add_argument("--from-csv", help="draw --png from the table of an earlier sweep, run nothing")
    p.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="extra case override for every run (e.g. coupling.energy_check=false)")
    p.add_argument("--check", action="store_true")
    p = sub.add_parser("blowup")
    p.add_argument("--program", required=True, help="name in the error line, e.g. fluid")
    p.add_argument("--h5", required=True, help="HDF5 file that must keep the last good state")
    p.add_argument("--last-good", action="store_true",
                   help="require the last snapshot to be the step before the failing one")
    p.add_argument("--early-steps", type=int, help="the failing step must be at most this")
    p.add_argument("--check", action="store_true")
    p.add_argument("command_line", nargs=argparse.REMAINDER)
    args = parser.parse_args(argv)
    failures = {"blowup": blowup, "still": still, "still-compare": still_compare,
                "tensile": tensile, "coupling": coupling}[args.command](args)
    if failures:
        print(f"{len(failures)} criterion/criteria failed")
    return 1 if (failures and args.check) else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
