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
    up = len(fluid["tank"]["lower"]) - 1  # the vertical: y in 2D, z in 3D
    g = abs(fluid.get("gravity", [0.0] * up + [-9.81])[up])
    blocks = fluid["block"]
    depth = max(b["upper"][up] for b in blocks) - fluid["tank"]["lower"][up]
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
    print(f"hydrostatic: H = {depth} m, rho g H = {p_ref:.2f} Pa ({up + 1}D)")
    if "mid.pressure" in probes:
        p_mid = probes["mid.pressure"][late].mean()
        print(f"info: half-depth pressure {p_mid:.2f} Pa = "
              f"{100 * (p_mid / (0.5 * p_ref) - 1):+.2f} % of rho g H / 2 (not a criterion)")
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
    guard_depth = probes.get("diagnostics.wall_guard_depth", np.full(1, np.nan)).max() / dx
    return dict(a=a, n2=n2, dx=dx, g=g, T=big_t, Z=z, tau=tau, H=height, t=t, guard=guard,
                guard_depth=guard_depth)


def compare(x_sim, y_sim, ref, x_max):
    sel = (ref[:, 0] <= x_max) & (ref[:, 0] <= x_sim.max())
    return np.mean(np.abs(np.interp(ref[sel, 0], x_sim, y_sim) - ref[sel, 1])), int(sel.sum())


def depth_front(x, dx, a, depth):
    """Surge front at a physical depth [in units of a]: the last x where the water on the floor
    is at least `depth` deep. The depth of a bin of width 2 dx is the area of its particles
    (dx^2 each) over the bin width; linear between bin centres. None without such a bin."""
    width = 2.0 * dx
    bins = np.maximum((x[:, 0] / width).astype(int), 0)
    column = np.bincount(bins, minlength=bins.max() + 2) * dx * dx / width
    deep = np.nonzero(column >= depth)[0]
    if len(deep) == 0:
        return None
    k = deep.max()
    d0, d1 = column[k], column[k + 1]
    return ((k + 0.5) * width + width * (d0 - depth) / (d0 - d1)) / a


def depth_fronts(run, a, dx, g, n2, depths):
    """Depth fronts Z_b(T) from the snapshots of a run, for each depth b [m] in `depths`."""
    times, fronts = [], {b: [] for b in depths}
    for time, x, _, kind, _ in snapshots(run):
        fluid = x[kind == 0]
        times.append(math.sqrt(n2) * time * math.sqrt(g / a))
        for b in depths:
            z = depth_front(fluid, dx, a, b)
            fronts[b].append(np.nan if z is None else z)
    return np.array(times), {b: np.array(v) for b, v in fronts.items()}


# Tall-column convergence study: grids of the self-convergence differences.
FRONT_T_MAX = 3.0  # Martin & Moyce Table 2 is compared over T <= 3 (before the far wall)
SELF_T = np.linspace(0.1, FRONT_T_MAX, 30)  # T grid of |Z_h - Z_h/2|
FRONT_DEPTHS = (1.0 / 40, 1.0 / 20, 1.0 / 10)  # depth fronts, in units of a


def self_differences(series, key_x, key_y, grid):
    """Mean |y_h - y_h/2| on `grid` for consecutive resolutions (coarse to fine)."""
    out = []
    for coarse, fine in zip(series, series[1:]):
        yc = np.interp(grid, coarse[key_x], coarse[key_y])
        yf = np.interp(grid, fine[key_x], fine[key_y])
        out.append((fine["dx"], coarse["dx"] / fine["dx"], float(np.mean(np.abs(yf - yc)))))
    return out


def observed_orders(differences):
    """Observed order from consecutive self-convergence differences (refinement ratio r)."""
    return [math.log(e0 / e1) / math.log(r) if e0 > 0 and e1 > 0 else float("nan")
            for (_, r, e0), (_, _, e1) in zip(differences, differences[1:])]


def richardson(series, key_x, key_y, grid, order):
    """Richardson estimate of the converged curve from the two finest runs and `order`."""
    coarse, fine = series[-2], series[-1]
    r = coarse["dx"] / fine["dx"]
    yc = np.interp(grid, coarse[key_x], coarse[key_y])
    yf = np.interp(grid, fine[key_x], fine[key_y])
    return yf + (yf - yc) / (r**order - 1.0)


def mean_abs_against(grid, values, ref, x_max):
    sel = (ref[:, 0] <= x_max) & (ref[:, 0] >= grid[0]) & (ref[:, 0] <= grid[-1])
    error = np.abs(np.interp(ref[sel, 0], grid, values) - ref[sel, 1])
    return float(np.mean(error)), int(sel.sum())


def experiment_spread(front, others, t_max):
    """Largest |Z_other - Z_MM| over T <= t_max between the Martin & Moyce table and the other
    experimental front series (the experiments' own scatter)."""
    spread = 0.0
    for other in others:
        sel = (other[:, 0] <= t_max) & (other[:, 0] >= front[0, 0])
        spread = max(spread, float(np.max(np.abs(other[sel, 1] -
                                                 np.interp(other[sel, 0], front[:, 0],
                                                           front[:, 1])))))
    return spread


def dambreak(args):
    refdata = Path(args.refdata)
    front = load_ref(refdata / "mm1952_n2eq2_a225in_front_table2.csv")
    height = load_ref(refdata / "mm1952_n2eq2_a225in_height_table6.csv")
    front_small = load_ref(refdata / "mm1952_n2eq2_a1125in_front_pysph.csv")
    front_ko = load_ref(refdata / "ko1996_front_pysph.csv")
    series = sorted((dict(dam_series(r), run=r) for r in args.runs), key=lambda s: -s["dx"])
    tau_max = min(s["tau"].max() for s in series)
    t_max_all = min(s["T"].max() for s in series)
    if t_max_all < FRONT_T_MAX:
        print(f"note: the shortest run ends at T = {t_max_all:.2f} < {FRONT_T_MAX}; "
              "front compared up to there")
    self_t = SELF_T[SELF_T <= t_max_all]
    self_tau = np.linspace(0.1, tau_max, 30)
    failures = []
    spread = experiment_spread(front, [front_small, front_ko], FRONT_T_MAX)
    print("tall column (n^2 = 2). Front Z = tip: rightmost fluid particle within 2 dx of the "
          "floor, + dx/2 (probe 'front').")
    print(f"experiments' own scatter: largest |Z - Z_MM Table 2| over T <= {FRONT_T_MAX} of MM "
          f"a = 1.125 in (Fig. 3) and Koshizuka & Oka = {spread:.3f}")
    for s in series:
        s["ZT"] = np.interp(self_t, s["T"], s["Z"])
        dz, nz = compare(s["T"], s["Z"], front, FRONT_T_MAX)
        dz_small, n_small = compare(s["T"], s["Z"], front_small, FRONT_T_MAX)
        dz_ko, n_ko = compare(s["T"], s["Z"], front_ko[front_ko[:, 0] > 0], FRONT_T_MAX)
        dh, nh = compare(s["tau"], s["H"], height, tau_max)
        s.update(dz=dz, dh=dh)
        print(f"a/dx = {s['a'] / s['dx']:.0f}: mean |dZ| vs MM Table 2 = {dz:.4f} ({nz} points), "
              f"vs MM a = 1.125 in = {dz_small:.4f} ({n_small}), vs K&O = {dz_ko:.4f} ({n_ko}); "
              f"mean |dH| vs Table 6 = {dh:.4f} ({nh} points, tau <= {tau_max:.2f}); "
              f"wall-guard events {s['guard']:.0f} (deepest {s['guard_depth']:.2g} dx beyond a "
              "face)")
    have_snapshots = all((Path(s["run"]) / "fluid.h5").exists() for s in series)
    if have_snapshots:
        for s in series:
            td, zd = depth_fronts(s["run"], s["a"], s["dx"], s["g"], s["n2"],
                                  [b * s["a"] for b in FRONT_DEPTHS])
            for b, z in zip(FRONT_DEPTHS, zd.values()):
                ok = np.isfinite(z)
                s[f"Td{b}"] = td[ok]
                s[f"Zd{b}"] = z[ok]
    fig, ax = plt.subplots(1, 3, figsize=(16, 4.6))
    ax[0].plot(front[:, 0], front[:, 1], "ko", label="Martin & Moyce, a = 2.25 in (Table 2)")
    ax[0].plot(front_small[:, 0], front_small[:, 1], "ks", mfc="none",
               label="Martin & Moyce, a = 1.125 in (Fig. 3)")
    ax[0].plot(front_ko[:, 0], front_ko[:, 1], "k^", mfc="none", label="Koshizuka & Oka")
    ax[1].plot(height[:, 0], height[:, 1], "ko", label="Martin & Moyce (Table 6)")
    for s in series:
        label = f"ULPH a/dx = {s['a'] / s['dx']:.0f}"
        ax[0].plot(s["T"], s["Z"], lw=1.2, label=label)
        ax[1].plot(s["tau"], s["H"], lw=1.2, label=label)
    if len(series) >= 2:
        studies = [("tip front Z", "T", "Z", self_t, "o-"),
                   ("height H", "tau", "H", self_tau, "s-")]
        if have_snapshots:
            studies += [(f"front at depth a/{1 / b:.0f}", f"Td{b}", f"Zd{b}", self_t, "^--")
                        for b in FRONT_DEPTHS]
        results = {}
        for name, kx, ky, grid, style in studies:
            diffs = self_differences(series, kx, ky, grid)
            orders = observed_orders(diffs)
            results[name] = (diffs, orders)
            text = ", ".join(f"a/dx {s0['a'] / s0['dx']:.0f}->{s1['a'] / s1['dx']:.0f}: {e:.4f}"
                             for (s0, s1), (_, _, e) in zip(zip(series, series[1:]), diffs))
            print(f"self-convergence of {name}, mean |y_h - y_h/2|: {text}; observed order "
                  + (", ".join(f"{p:.2f}" for p in orders) if orders else "- (3 runs needed)"))
            ax[2].loglog([d[0] / series[0]["a"] for d in diffs], [d[2] for d in diffs], style,
                         label=name)
        diffs, orders = results["tip front Z"]
        verdict(all(e1 < e0 for (_, _, e0), (_, _, e1) in zip(diffs, diffs[1:]))
                if len(diffs) >= 2 else False,
                "self-convergence of the tip front shrinks with every refinement", failures)
        hd, _ = results["height H"]
        verdict(hd[-1][2] < 0.5 * series[-1]["dh"],
                f"residual height: self-difference at the finest pair {hd[-1][2]:.4f} < half its "
                f"mean |dH| against Table 6 ({series[-1]['dh']:.4f}): the discretisation error is "
                "small beside the model-experiment difference", failures)
        # Richardson extrapolation from the two finest runs with each observed order: when the
        # order drifts (not yet asymptotic) the spread of these estimates is the uncertainty.
        fine, coarse = series[-1], series[-2]
        zf = np.interp(self_t, fine["T"], fine["Z"])
        for k, p in enumerate(o for o in orders if o > 0):
            z_rich = richardson(series, "T", "Z", self_t, p)
            disc = float(np.mean(np.abs(zf - z_rich)))
            dz_rich, n_rich = mean_abs_against(self_t, z_rich, front, FRONT_T_MAX)
            sel = front[:, 0] <= self_t[-1]
            signed = float(np.mean(np.interp(front[sel, 0], self_t, z_rich) - front[sel, 1]))
            print(f"Richardson estimate of the converged tip front with order {p:.2f} (a/dx "
                  f"{coarse['a'] / coarse['dx']:.0f} and {fine['a'] / fine['dx']:.0f}): "
                  f"mean |Z_R - Z_MM| = {dz_rich:.4f} over {n_rich} points (signed "
                  f"{signed:+.4f}); discretisation error left at the finest run "
                  f"mean |Z_h - Z_R| = {disc:.4f}")
            ax[0].plot(self_t, z_rich, "k--" if k == 0 else "k:", lw=1.2,
                       label=f"Richardson estimate, order {p:.2f}")
        if not any(o > 0 for o in orders):
            print("Richardson estimate: needs three runs with a positive observed order")
        # The front must converge one way: each refinement moves it the same direction (the
        # sign of the mean Z_h/2 - Z_h over T <= 3 the same for every pair, and that mean at
        # least half the mean |Z_h/2 - Z_h|, i.e. a shift, not noise about zero), what a
        # converging method gives and what the Richardson estimate above assumes. Not asserted: that distance against the experiments' scatter. It grows with
        # refinement (docs/fluid.md: the model runs ahead of Martin & Moyce, further the finer),
        # so a coarse run inside the scatter says nothing about the model.
        shifts = []
        for coarse, fine in zip(series, series[1:]):
            delta = (np.interp(self_t, fine["T"], fine["Z"]) -
                     np.interp(self_t, coarse["T"], coarse["Z"]))
            shifts.append((float(np.mean(delta)), float(np.mean(np.abs(delta)))))
        text = ", ".join(f"{m:+.4f} (mean |.| {a:.4f})" for m, a in shifts)
        verdict(len(shifts) >= 2 and len({np.sign(m) for m, _ in shifts}) == 1
                and all(abs(m) >= 0.5 * a for m, a in shifts),
                f"every refinement moves the tip front the same way: mean Z_h/2 - Z_h = {text}",
                failures)
    # The wall guard is a net the shipped case must not need: with particle shifting no
    # particle reaches a wall face (docs/fluid.md "Particle shifting"; before it, 683 / 4668 /
    # 11634 events at a/dx = 10 / 20 / 40). A case run without shifting fails here.
    for s in series:
        verdict(s["guard"] == 0, f"a/dx = {s['a'] / s['dx']:.0f}: no wall-guard event "
                f"({s['guard']:.0f})", failures)
    finest = series[-1]
    print(f"mean |dZ| of the finest run against MM Table 2 = {finest['dz']:.4f}, the "
          f"experiments' own scatter {spread:.3f} (reported, not asserted: see above)")
    ax[0].set_xlabel("T = n t sqrt(g/a)")
    ax[0].set_ylabel("Z = x_front / a")
    ax[0].set_xlim(0, 3.5)
    ax[0].set_ylim(1, 4.2)
    ax[1].set_xlabel("tau = t sqrt(g/a)")
    ax[1].set_ylabel("H = eta / (n^2 a)")
    ax[1].set_xlim(0, max(s["tau"].max() for s in series))
    ax[2].set_xlabel("dx / a of the finer run")
    ax[2].set_ylabel("mean |y_h - y_h/2|")
    if len(series) >= 2:
        tip = results["tip front Z"][0]
        hx = np.array([tip[0][0], tip[-1][0]]) / series[0]["a"]
        ref0 = tip[0][2]
        ax[2].loglog(hx, ref0 * (hx / hx[0]) ** 0.5, "k:", lw=0.8, label="slope 1/2")
        ax[2].loglog(hx, ref0 * (hx / hx[0]), "k-.", lw=0.8, label="slope 1")
    for axis in ax:
        axis.legend(fontsize=7)
        axis.grid(alpha=0.3)
    fig.suptitle("Tall water column (n^2 = 2): surge front, residual height, self-convergence")
    fig.tight_layout()
    out = Path(args.out or args.runs[0])
    fig.savefig(out / "dam_break_tall.png", dpi=120)
    print(f"figure: {out / 'dam_break_tall.png'}")
    return failures


SQUARE_GUARD_DEPTH = 0.01  # [dx] deepest position beyond a wall face that is still contact
SQUARE_HEIGHT_BOUND = 0.035  # mean |dH|: the model-experiment difference of the tall column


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
          f"{s['guard']:.0f} (deepest {s['guard_depth']:.2g} dx beyond a face)")
    print(f"figure: {out / 'dam_break_square.png'}")
    failures = []
    t_end = cfg["case"]["t_end"]
    verdict(probes["t"][-1] >= t_end - 1e-9 and all(np.all(np.isfinite(v))
                                                     for v in probes.values()),
            f"reaches t_end = {t_end} s with finite probes (t = {probes['t'][-1]:.4f} s)", failures)
    # The guard puts a particle found beyond a wall face back; one found deeper than 1 % of dx
    # would be a particle through the wall, not a contact (docs/fluid.md: 0.00037 dx here).
    verdict(not s["guard_depth"] > SQUARE_GUARD_DEPTH,
            f"deepest particle beyond a wall face {s['guard_depth']:.2g} dx <= "
            f"{SQUARE_GUARD_DEPTH:g} dx", failures)
    # No particle reaches a wall face: the wall guard is a net the shipped case does not use
    # (with particle shifting; 241031 events before it, docs/fluid.md "Particle shifting").
    verdict(s["guard"] == 0, f"no wall-guard event ({s['guard']:.0f})", failures)
    # The residual height against the (third-hand) square-column points: within the difference
    # the model keeps from Martin & Moyce's own table in the tall column at every resolution
    # (fluid_dam_break_tall_validation, a/dx = 10, 20, 40 to 0.25 s: mean |dH| 0.0335, 0.0329,
    # 0.0341 over tau <= 3.28; its discretisation error a third of that): the paper's own
    # scene should be no further from its data.
    verdict(nh > 0 and dh <= SQUARE_HEIGHT_BOUND,
            f"mean |dH| = {dh:.4f} over {nh} points <= {SQUARE_HEIGHT_BOUND:g}", failures)
    return failures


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
    failures = []
    t_end = cfg["case"]["t_end"]
    verdict(t[-1] >= t_end - 1e-9 and all(np.all(np.isfinite(v)) for v in probes.values()),
            f"reaches t_end = {t_end} s with finite probes (t = {t[-1]:.3f} s)", failures)
    # Nothing may cross the moving walls, and the walls need no repair: the tank moves
    # slowly (below 0.11 m/s) beside the sound speed, so a guard event would be a fault.
    verdict(probes["diagnostics.wall_penetration"].max() == 0.0
            and probes["diagnostics.wall_guard_events"].max() == 0.0,
            "no particle beyond a wall, no wall-guard event", failures)
    verdict(probes["diagnostics.shape_fallbacks"].max() == 0.0,
            "no shape-tensor fallback", failures)
    # The wave gauge answers at the frequencies of linear sloshing theory: the forcing and the
    # first mode, f1 = sqrt(g k tanh(k h)) / (2 pi), k = pi / L (Faltinsen & Timokha 2009). A
    # 6 s record resolves frequencies to 1 / 6 s: the peak of its spectrum must lie within half
    # of that of the band between the two.
    length = cfg["fluid"]["tank"]["upper"][0] - cfg["fluid"]["tank"]["lower"][0]
    g = abs(cfg["fluid"].get("gravity", [0.0, -9.81])[1])
    k = math.pi / length
    f1 = math.sqrt(g * k * math.tanh(k * depth)) / (2 * math.pi)
    f_force = 1.0 / cfg["fluid"]["tank"]["motion"]["period"]
    duration = t[-1] - t[0]
    spectrum = np.abs(np.fft.rfft((e - e.mean()) * np.hanning(e.size), n=16 * e.size))
    freqs = np.fft.rfftfreq(16 * e.size, d=float(np.mean(np.diff(t))))
    f_peak = float(freqs[np.argmax(spectrum[1:]) + 1])
    lo, hi = min(f1, f_force) - 0.5 / duration, max(f1, f_force) + 0.5 / duration
    verdict(lo <= f_peak <= hi, f"FS1 spectrum peaks at {f_peak:.3f} Hz, within [{lo:.3f}, "
            f"{hi:.3f}] Hz (forcing {f_force:.3f} Hz, first mode {f1:.3f} Hz, resolution "
            f"{1 / duration:.3f} Hz)", failures)
    return failures


# --- Poiseuille ---------------------------------------------------------------------------------
POISEUILLE_ORDER = 2.0  # observed order of convergence required between successive runs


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
            # The viscous term is the Morris-type Laplacian, second order on the particle
            # lattice, which this flow keeps (a parallel shear flow: the particles move along
            # the lattice rows); the no-slip ghosts mirror the velocity about the wall face,
            # also second order. A rate below 2 is a lost order, not noise (docs/fluid.md:
            # 2.33 and 2.90 measured for dx = 0.1 -> 0.05 -> 0.025).
            verdict(rate >= POISEUILLE_ORDER, text + f" (required >= {POISEUILLE_ORDER:g})",
                    failures)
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
