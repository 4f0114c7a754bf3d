#!/usr/bin/python3
"""Metrics and PNG figures of the fluid scenes against analytic solutions and reference data.

  fluid_validation.py hydrostatic RUN_DIR [--check]
  fluid_validation.py dambreak RUN_DIR [RUN_DIR ...] [--check]   (tall column, n^2 = 2)
  fluid_validation.py square RUN_DIR
  fluid_validation.py sloshing RUN_DIR
  fluid_validation.py poiseuille RUN_DIR [RUN_DIR ...] [--check]

RUN_DIR is an output directory of fluid_solver (probes.csv, fluid.h5, config.resolved.toml).
Figures go to --out (default: the first RUN_DIR). Reference data: ../shared/refdata relative
to the repository root (--refdata to override); see its README.md for the scalings.
With --check the exit code is 1 when an acceptance criterion (printed) fails.
"""
import argparse
import csv
import math
import sys
import tomllib
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import h5py  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
DEFAULT_REFDATA = ROOT / ".." / "shared" / "refdata"


def load_probes(run):
    with open(Path(run) / "probes.csv") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return {name: data[:, k] for k, name in enumerate(header)}


def load_config(run):
    with open(Path(run) / "config.resolved.toml", "rb") as f:
        return tomllib.load(f)


def load_ref(path):
    with open(path) as f:
        lines = [line for line in f if not line.startswith("#")]
    rows = list(csv.reader(lines))[1:]
    return np.array([[float(v) for v in r] for r in rows if r])


def snapshots(run):
    with h5py.File(Path(run) / "fluid.h5", "r") as f:
        for name in sorted(f["snapshots"].keys()):
            s = f["snapshots"][name]
            yield (float(s.attrs["time"]), s["position"][:], s["velocity"][:], s["kind"][:],
                   s["pressure"][:])


def verdict(ok, text, failures):
    print(("PASS " if ok else "FAIL ") + text)
    if not ok:
        failures.append(text)


# --- hydrostatic tank -------------------------------------------------------------------------
def hydrostatic(args):
    run = args.runs[0]
    cfg = load_config(run)
    fluid = cfg["fluid"]
    rho0 = fluid.get("density", 1000.0)
    g = abs(fluid.get("gravity", [0.0, -9.81])[1])
    blocks = fluid["block"]
    depth = max(b["upper"][1] for b in blocks) - fluid["tank"]["lower"][1]
    probes = load_probes(run)
    t = probes["t"]
    late = t >= 0.5 * t[-1]
    p_bottom = probes["bottom.pressure"][late].mean()
    p_ref = rho0 * g * depth
    times, vmax = [], []
    for time, _, v, kind, _ in snapshots(run):
        times.append(time)
        vmax.append(np.linalg.norm(v[kind == 0], axis=1).max())
    times, vmax = np.array(times), np.array(vmax)
    u_ref = math.sqrt(g * depth)
    after = times >= 0.5
    peak = vmax[after].max() / u_ref
    penetration = probes["diagnostics.wall_penetration"].max()
    guard = probes["diagnostics.wall_guard_events"].max()
    failures = []
    print(f"hydrostatic: H = {depth} m, rho g H = {p_ref:.2f} Pa")
    verdict(abs(p_bottom / p_ref - 1) < 0.02,
            f"bottom pressure (mean over t >= {0.5 * t[-1]:.2f} s) {p_bottom:.2f} Pa = "
            f"{100 * (p_bottom / p_ref - 1):+.2f} % of rho g H (limit 2 %)", failures)
    verdict(peak < 0.01, f"peak particle speed for t >= 0.5 s = {100 * peak:.3f} % of sqrt(g H)"
            " (limit 1 %)", failures)
    verdict(penetration <= 0.0, f"deepest fluid particle beyond a wall face: {penetration:.3g} m"
            " (limit 0)", failures)
    verdict(guard == 0, f"wall-guard events: {guard:.0f} (limit 0: no particle reached a wall face)",
            failures)
    out = Path(args.out or run)
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ax[0].plot(t, probes["bottom.pressure"] / p_ref, label="bottom")
    ax[0].plot(t, probes["mid.pressure"] / (0.5 * p_ref), label="half depth")
    ax[0].axhline(1.0, color="k", lw=0.8)
    ax[0].set_xlabel("t [s]")
    ax[0].set_ylabel("p / (rho g depth)")
    ax[0].legend()
    ax[1].semilogy(times, vmax / u_ref)
    ax[1].axhline(0.01, color="r", lw=0.8, label="1 % limit")
    ax[1].set_xlabel("t [s]")
    ax[1].set_ylabel("max |v| / sqrt(g H)")
    ax[1].legend()
    fig.tight_layout()
    fig.savefig(out / "hydrostatic.png", dpi=120)
    print(f"figure: {out / 'hydrostatic.png'}")
    return failures


# --- dam breaks ---------------------------------------------------------------------------------
def column_geometry(cfg):
    column = cfg["fluid"]["column"]
    a = column["width"]
    n2 = column.get("height", 2 * a) / a
    return a, n2, cfg["fluid"]["dx"], abs(cfg["fluid"].get("gravity", [0, -9.81])[1])


def dam_series(run):
    cfg = load_config(run)
    a, n2, dx, g = column_geometry(cfg)
    probes = load_probes(run)
    t = probes["t"]
    big_t = math.sqrt(n2) * t * math.sqrt(g / a)
    z = probes["front.x"] / a
    tau = t * math.sqrt(g / a)
    height = probes["column.height"] / (n2 * a)
    guard = probes.get("diagnostics.wall_guard_events", np.zeros(1)).max()
    return dict(a=a, n2=n2, dx=dx, T=big_t, Z=z, tau=tau, H=height, t=t, guard=guard)


def compare(x_sim, y_sim, ref, x_max):
    sel = (ref[:, 0] <= x_max) & (ref[:, 0] <= x_sim.max())
    return np.mean(np.abs(np.interp(ref[sel, 0], x_sim, y_sim) - ref[sel, 1])), int(sel.sum())


def dambreak(args):
    refdata = Path(args.refdata)
    front = load_ref(refdata / "mm1952_n2eq2_a225in_front_table2.csv")
    height = load_ref(refdata / "mm1952_n2eq2_a225in_height_table6.csv")
    series = sorted((dam_series(r) for r in args.runs), key=lambda s: -s["dx"])
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    ax[0].plot(front[:, 0], front[:, 1], "ko", label="Martin & Moyce 1952, Table 2")
    ax[1].plot(height[:, 0], height[:, 1], "ko", label="Martin & Moyce 1952, Table 6")
    failures = []
    errors = []
    for s in series:
        dz, nz = compare(s["T"], s["Z"], front, 3.0)
        dh, nh = compare(s["tau"], s["H"], height, s["tau"].max())
        errors.append((s["dx"], dz, dh))
        label = f"ULPH a/dx = {s['a'] / s['dx']:.0f}"
        print(f"{label}: mean |dZ| = {dz:.4f} over {nz} points (T <= 3), "
              f"mean |dH| = {dh:.4f} over {nh} points (tau <= {s['tau'].max():.2f}), "
              f"wall-guard events {s['guard']:.0f}")
        ax[0].plot(s["T"], s["Z"], label=label)
        ax[1].plot(s["tau"], s["H"], label=label)
    ax[0].set_xlabel("T = n t sqrt(g/a)")
    ax[0].set_ylabel("Z = x_front / a")
    ax[0].set_xlim(0, 3.5)
    ax[0].set_ylim(1, 4.2)
    ax[1].set_xlabel("tau = t sqrt(g/a)")
    ax[1].set_ylabel("H = eta / (n^2 a)")
    for axis in ax:
        axis.legend(fontsize=8)
        axis.grid(alpha=0.3)
    fig.suptitle("Tall water column (n^2 = 2): surge front and residual height")
    fig.tight_layout()
    out = Path(args.out or args.runs[0])
    fig.savefig(out / "dam_break_tall.png", dpi=120)
    print(f"figure: {out / 'dam_break_tall.png'}")
    if len(errors) >= 2:
        verdict(errors[-1][1] <= errors[0][1], "front error at the finest resolution <= coarsest",
                failures)
        verdict(errors[-1][2] <= errors[0][2], "height error at the finest resolution <= coarsest",
                failures)
    return failures


def square(args):
    refdata = Path(args.refdata)
    front = load_ref(refdata / "mm1952_square_a225in_front_xie2021digitised.csv")
    height = load_ref(refdata / "mm1952_square_a225in_height_xie2021digitised.csv")
    s = dam_series(args.runs[0])
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    ax[0].plot(front[:, 0], front[:, 1], "ko", label="MM 1952 square (Xie 2021 digitised)")
    ax[0].plot(s["T"], s["Z"], label=f"ULPH a/dx = {s['a'] / s['dx']:.0f}")
    ax[0].set_xlabel("T = t sqrt(g/a)")
    ax[0].set_ylabel("Z = x_front / a")
    ax[1].plot(height[:, 0], height[:, 1], "ko", label="MM 1952 square (Xie 2021 digitised)")
    ax[1].plot(s["tau"], s["H"], label="ULPH")
    ax[1].set_xlabel("tau = t sqrt(g/a)")
    ax[1].set_ylabel("H = eta / a")
    probes = load_probes(args.runs[0])
    ax[2].plot(probes["t"], probes["wall_base.pressure"])
    ax[2].set_xlabel("t [s]")
    ax[2].set_ylabel("pressure on the far wall, 0.1 H above the floor [Pa]")
    for axis in ax[:2]:
        axis.legend(fontsize=8)
    fig.tight_layout()
    out = Path(args.out or args.runs[0])
    fig.savefig(out / "dam_break_square.png", dpi=120)
    cfg = load_config(args.runs[0])
    z_tank = cfg["fluid"]["column"].get("tank_length", 4 * s["a"]) / s["a"]
    inside = front[front[:, 1] <= z_tank]
    dh, nh = compare(s["tau"], s["H"], height, s["tau"].max())
    if len(inside):
        dz, nz = compare(s["T"], s["Z"], inside, 1e9)
        print(f"square column: mean |dZ| = {dz:.4f} over {nz} points")
    else:
        print(f"square column: no reference front point inside the tank (data Z >= "
              f"{front[:, 1].min():.0f}, tank ends at Z = {z_tank:.0f}): front not compared")
    print(f"square column: mean |dH| = {dh:.4f} over {nh} points, wall-guard events "
          f"{s['guard']:.0f}")
    print(f"figure: {out / 'dam_break_square.png'}")
    return []


def sloshing(args):
    run = args.runs[0]
    probes = load_probes(run)
    cfg = load_config(run)
    depth = cfg["fluid"]["block"][0]["upper"][1]
    t = probes["t"]
    fig, ax = plt.subplots(2, 1, figsize=(10, 6), sharex=True)
    ax[0].plot(t, probes["FS1.elevation"] - depth, label="FS1 (0.05 m from the left wall)")
    ax[0].plot(t, probes["FS_right.elevation"] - depth, label="0.05 m from the right wall")
    ax[0].set_ylabel("free-surface elevation [m]")
    ax[0].legend()
    ax[1].plot(t, probes["left_wall.pressure"])
    ax[1].set_ylabel("left wall pressure, y = 0.2 m [Pa]")
    ax[1].set_xlabel("t [s]")
    fig.tight_layout()
    out = Path(args.out or run)
    fig.savefig(out / "sloshing_tank.png", dpi=120)
    e = probes["FS1.elevation"] - depth
    print(f"sloshing: t_end = {t[-1]:.3f} s, FS1 elevation range [{e.min():.4f}, {e.max():.4f}] m, "
          f"max fallbacks {probes['diagnostics.shape_fallbacks'].max():.0f}, "
          f"max wall penetration {probes['diagnostics.wall_penetration'].max():.4g} m, "
          f"wall-guard events {probes['diagnostics.wall_guard_events'].max():.0f}")
    print(f"figure: {out / 'sloshing_tank.png'}")
    return []


# --- Poiseuille ---------------------------------------------------------------------------------
def poiseuille_exact(y, t, g, nu, length, terms=200):
    u = g / (2 * nu) * y * (length - y)
    for n in range(terms):
        k = 2 * n + 1
        u -= (4 * g * length**2 / (nu * math.pi**3 * k**3) * np.sin(math.pi * y * k / length)
              * math.exp(-k**2 * math.pi**2 * nu * t / length**2))
    return u


def poiseuille(args):
    results = []
    fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    for run in args.runs:
        cfg = load_config(run)
        fluid = cfg["fluid"]
        g = fluid["gravity"][0]
        nu = fluid["viscosity"] / fluid.get("density", 1000.0)
        y0 = fluid["tank"]["lower"][1]
        length = fluid["tank"]["upper"][1] - y0
        last = None
        for snap in snapshots(run):
            last = snap
        t, x, v, kind, _ = last
        m = kind == 0
        y = x[m, 1] - y0
        u = v[m, 0]
        exact = poiseuille_exact(y, t, g, nu, length)
        scale = np.abs(exact).max()
        error = math.sqrt(np.mean((u - exact) ** 2)) / scale
        results.append((fluid["dx"], error))
        order = np.argsort(y)
        ax[0].plot(u[order], y[order], ".", ms=2, label=f"dx = {fluid['dx']}")
        if len(results) == 1:
            yy = np.linspace(0, length, 200)
            ax[0].plot(poiseuille_exact(yy, t, g, nu, length), yy, "k-", lw=1,
                       label=f"exact, t = {t:.2f} s")
    results.sort(key=lambda r: -r[0])
    failures = []
    for k, (dx, error) in enumerate(results):
        text = f"dx = {dx}: relative RMS velocity error {error:.3e}"
        if k > 0:
            rate = math.log(results[k - 1][1] / error) / math.log(results[k - 1][0] / dx)
            text += f", observed order {rate:.2f}"
            verdict(rate >= 1.0, text + " (required >= 1)", failures)
        else:
            print(text)
    ax[0].set_xlabel("u_x [m/s]")
    ax[0].set_ylabel("y [m]")
    ax[0].legend(fontsize=8)
    dxs = np.array([r[0] for r in results])
    errs = np.array([r[1] for r in results])
    ax[1].loglog(dxs, errs, "o-", label="ULPH")
    ax[1].loglog(dxs, errs[0] * (dxs / dxs[0]) ** 2, "k--", lw=0.8, label="slope 2")
    ax[1].set_xlabel("dx [m]")
    ax[1].set_ylabel("relative RMS error of u_x")
    ax[1].legend()
    fig.tight_layout()
    out = Path(args.out or args.runs[0])
    fig.savefig(out / "poiseuille.png", dpi=120)
    print(f"figure: {out / 'poiseuille.png'}")
    return failures


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scene", choices=["hydrostatic", "dambreak", "square", "sloshing",
                                          "poiseuille"])
    parser.add_argument("runs", nargs="+", help="fluid_solver output directories")
    parser.add_argument("--out", help="directory for the figures (default: first run)")
    parser.add_argument("--refdata", default=str(DEFAULT_REFDATA))
    parser.add_argument("--check", action="store_true", help="exit 1 if a criterion fails")
    args = parser.parse_args()
    for run in args.runs:
        if not (Path(run) / "probes.csv").exists():
            sys.exit(f"fluid_validation: {run}: no probes.csv (not a fluid_solver output)")
    failures = globals()[args.scene](args)
    if args.check and failures:
        sys.exit(1)


if __name__ == "__main__":
    main()
