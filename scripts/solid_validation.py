#!/usr/bin/python3
"""Validation of the NOSB-PD solid scenes against their references (docs/solid.md).

  solid_validation.py cantilever OUT [--png F] [--max-tip-error E] [--max-field-error E]
  solid_validation.py convergence --solver BIN --case CASE --dx 0.04 0.02 0.01 --workdir DIR
                                  [--png F] [--max-final-error E] [--monotone] [--set k=v ...]
  solid_validation.py vibration OUT [--png F] [--max-drift D]
  solid_validation.py notch OUT [--png F] [--check]
  solid_validation.py drucker_prager OUT [--png F] [--max-plateau-error E]
  solid_validation.py hourglass OFF_OUT ON_OUT [--png F] [--check]

OUT is the output directory of a finished solid_solver run. With a --max-* option (or
--check) the script exits with status 1 and a message when the figure is outside the bound,
so it doubles as a verification test.

Cantilever reference: Timoshenko & Goodier 2D elasticity field (../shared/refdata/
cantilever.md), plane stress as written there; for plane strain E -> E/(1-nu^2),
nu -> nu/(1-nu). Coordinates: x from the clamped root, y from the neutral axis. The tip error
is taken at the particle nearest to (L, 0), against the closed form at that particle's
reference position.
"""
import argparse
import pathlib
import subprocess
import sys
import tomllib

import h5py
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def fail(message):
    print("solid_validation: FAILED: " + message, file=sys.stderr)
    sys.exit(1)


def last_snapshot(out):
    with h5py.File(pathlib.Path(out) / "solid.h5", "r") as f:
        group = f["snapshots"]
        key = sorted(group.keys())[-1]
        snap = group[key]
        data = {name: snap[name][()] for name in snap.keys()}
        for name, value in data.items():  # vectors are stored with 3 components (XDMF)
            if value.ndim == 2 and value.shape[1] == 3 and name != "stress":
                data[name] = value[:, :2]
        data["time"] = float(snap.attrs["time"])
    for name in ("damage", "released"):
        if name in data and data[name].ndim > 1:
            data[name] = data[name][:, 0]
    return data


def resolved(out):
    with open(pathlib.Path(out) / "config.resolved.toml", "rb") as f:
        return tomllib.load(f)


def probes(out):
    return np.genfromtxt(pathlib.Path(out) / "probes.csv", delimiter=",", names=True)


# ---- cantilever -------------------------------------------------------------------------
def cantilever_setup(config):
    solid = config["solid"]
    material = solid["material"]
    E, nu = float(material["youngs_modulus"]), float(material["poisson_ratio"])
    if solid.get("plane", "strain") == "strain":
        E, nu = E / (1.0 - nu * nu), nu / (1.0 - nu)
    body = solid["body"][0]
    L = float(body["upper"][0])
    D = float(body["upper"][1]) - float(body["lower"][1])
    P = -float(solid["load"][0]["force"][1])  # downward end load [N/m]
    return E, nu, L, D, P


def timoshenko_goodier(x, y, E, nu, L, D, P):
    """Displacement (ux, uy) for a downward end load P (u_y negative at the tip)."""
    inertia = D**3 / 12.0
    ux = P * y / (6.0 * E * inertia) * ((6.0 * L - 3.0 * x) * x + (2.0 + nu) * (y * y - D * D / 4.0))
    uy = -P / (6.0 * E * inertia) * (3.0 * nu * y * y * (L - x) + (4.0 + 5.0 * nu) * D * D * x / 4.0
                                      + (3.0 * L - x) * x * x)
    return ux, uy


def cantilever_errors(out):
    config = resolved(out)
    E, nu, L, D, P = cantilever_setup(config)
    snap = last_snapshot(out)
    X, u = snap["reference_position"], snap["displacement"]
    ux, uy = timoshenko_goodier(X[:, 0], X[:, 1], E, nu, L, D, P)
    beam = X[:, 0] > 0.0  # the clamped layers behind the root are not part of the beam
    tip = np.argmin((X[:, 0] - L) ** 2 + X[:, 1] ** 2)
    tip_error = u[tip, 1] / uy[tip] - 1.0
    exact = np.column_stack([ux, uy])[beam]
    field_error = np.linalg.norm(u[beam] - exact) / np.linalg.norm(exact)
    tip_closed = -P * L**3 / (3.0 * E * D**3 / 12.0) * (1.0 + (4.0 + 5.0 * nu) * D * D / (8.0 * L * L))
    return dict(config=config, X=X, u=u, ux=ux, uy=uy, beam=beam, tip=tip, tip_error=tip_error,
                field_error=field_error, tip_closed=tip_closed, dx=float(config["solid"]["dx"]))


def cantilever_png(r, png):
    X, u, uy, ux, beam = r["X"], r["u"], r["uy"], r["ux"], r["beam"]
    fig, axes = plt.subplots(3, 1, figsize=(9, 10), constrained_layout=True)
    scale = 1e3
    for ax, values, title in ((axes[0], u[:, 1], "NOSB-PD u_y [mm]"),
                              (axes[1], u[:, 1] - uy, "NOSB-PD - closed form, u_y [mm]")):
        sc = ax.scatter(X[beam, 0], X[beam, 1], c=scale * values[beam], s=6, cmap="viridis")
        fig.colorbar(sc, ax=ax)
        ax.set_aspect("equal")
        ax.set_title(title)
    ax = axes[2]
    dx = r["dx"]
    for yline, style in ((0.0, "o"), (X[beam, 1].max(), "s")):
        row = beam & (np.abs(X[:, 1] - X[np.argmin(np.abs(X[:, 1] - yline)), 1]) < 0.25 * dx)
        order = np.argsort(X[row, 0])
        xs = X[row, 0][order]
        ax.plot(xs, scale * u[row, 1][order], style, ms=3, label=f"PD u_y, y = {X[row, 1][0]:.3f}")
        ax.plot(xs, scale * uy[row][order], "k-", lw=1)
        ax.plot(xs, scale * u[row, 0][order], style, ms=3, label=f"PD u_x, y = {X[row, 1][0]:.3f}")
        ax.plot(xs, scale * ux[row][order], "k--", lw=1)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("displacement [mm]")
    ax.set_title(f"dx = {dx} m: tip error {100 * r['tip_error']:+.2f} %, field L2 error "
                 f"{100 * r['field_error']:.2f} % (lines: Timoshenko & Goodier)")
    ax.legend(fontsize=8)
    fig.savefig(png, dpi=110)
    plt.close(fig)


def cmd_cantilever(args):
    r = cantilever_errors(args.out)
    tip = r["tip"]
    print(f"cantilever dx = {r['dx']}: tip particle at ({r['X'][tip, 0]:.4f}, {r['X'][tip, 1]:.4f}) "
          f"u_y = {r['u'][tip, 1]:.6e} m, closed form there {r['uy'][tip]:.6e} m, error "
          f"{100 * r['tip_error']:+.2f} %; closed form at (L, 0) {r['tip_closed']:.6e} m; "
          f"field L2 error {100 * r['field_error']:.2f} %")
    if args.png:
        cantilever_png(r, args.png)
    if args.max_tip_error is not None and abs(r["tip_error"]) > args.max_tip_error:
        fail(f"cantilever tip error {r['tip_error']:+.4f} exceeds {args.max_tip_error}")
    if args.max_field_error is not None and r["field_error"] > args.max_field_error:
        fail(f"cantilever field error {r['field_error']:.4f} exceeds {args.max_field_error}")


def cmd_convergence(args):
    workdir = pathlib.Path(args.workdir)
    rows = []
    for dx in args.dx:
        out = workdir / f"dx_{dx}"
        command = [args.solver, "--case", args.case, "--output", str(out), "--force", "--quiet",
                   "--set", f"solid.dx={dx}"]
        for s in args.set or []:
            command += ["--set", s]
        subprocess.run(command, check=True)
        r = cantilever_errors(out)
        rows.append((dx, r["tip_error"], r["field_error"]))
        print(f"dx = {dx}: tip error {100 * r['tip_error']:+.2f} %, field L2 error "
              f"{100 * r['field_error']:.2f} %", flush=True)
    if args.png:
        fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
        d = np.array(rows)
        ax.loglog(d[:, 0], np.abs(d[:, 1]), "o-", label="|tip error|")
        ax.loglog(d[:, 0], d[:, 2], "s-", label="field L2 error")
        ax.loglog(d[:, 0], d[-1, 2] * d[:, 0] / d[-1, 0], "k:", label="first order")
        ax.set_xlabel("dx [m]")
        ax.set_ylabel("relative error vs Timoshenko & Goodier")
        ax.legend()
        ax.grid(True, which="both", alpha=0.3)
        fig.savefig(args.png, dpi=110)
    errors = [abs(r[1]) for r in rows]
    if args.monotone and any(b >= a for a, b in zip(errors, errors[1:])):
        fail(f"tip error does not shrink at every refinement: {errors}")
    if errors[-1] >= errors[0]:
        fail(f"tip error does not shrink from the coarsest to the finest dx: {errors}")
    if args.max_final_error is not None and errors[-1] > args.max_final_error:
        fail(f"finest tip error {errors[-1]:.4f} exceeds {args.max_final_error}")


# ---- vibration --------------------------------------------------------------------------
def cmd_vibration(args):
    d = probes(args.out)
    t, total, uy = d["t"], d["energytotal"], d["tipuy"]
    e0 = total[0]
    drift = np.max(np.abs(total - e0)) / e0
    up = np.where((uy[:-1] < 0) & (uy[1:] >= 0))[0]
    crossings = t[up] - uy[up] * (t[up + 1] - t[up]) / (uy[up + 1] - uy[up])
    period = np.diff(crossings).mean() if len(crossings) > 1 else float("nan")
    periods = (t[-1] - t[0]) / period if period == period else 0.0
    config = resolved(args.out)
    material = config["solid"]["material"]
    E, rho, nu = (float(material[k]) for k in ("youngs_modulus", "density", "poisson_ratio"))
    if config["solid"].get("plane", "strain") == "strain":
        E = E / (1.0 - nu * nu)
    body = config["solid"]["body"][0]
    L = float(body["upper"][0])
    D = float(body["upper"][1]) - float(body["lower"][1])
    euler = 2.0 * np.pi / (1.8751**2 * np.sqrt(E * D**2 / 12.0 / rho) / L**2)
    print(f"vibration: {periods:.1f} periods, period {period * 1e3:.3f} ms (Euler-Bernoulli "
          f"{euler * 1e3:.3f} ms), max |E_total - E0| / E0 = {drift:.3e}, hourglass indicator "
          f"max {d['hourglassindicator'].max():.3f}")
    if args.png:
        fig, axes = plt.subplots(2, 1, figsize=(8, 6), constrained_layout=True, sharex=True)
        axes[0].plot(t * 1e3, uy * 1e3)
        axes[0].set_ylabel("tip u_y [mm]")
        axes[1].plot(t * 1e3, d["energykinetic"], label="kinetic")
        axes[1].plot(t * 1e3, d["energystrain"], label="strain (incl. stabilisation)")
        axes[1].plot(t * 1e3, total, "k", label=f"total (max drift {drift:.1e})")
        axes[1].set_ylabel("energy [J/m]")
        axes[1].set_xlabel("t [ms]")
        axes[1].legend()
        fig.savefig(args.png, dpi=110)
    if args.max_drift is not None:
        if periods < 10.0:
            fail(f"only {periods:.1f} periods simulated (10 needed)")
        if drift > args.max_drift:
            fail(f"energy drift {drift:.3e} exceeds {args.max_drift}")


# ---- notched plate ----------------------------------------------------------------------
def cmd_notch(args):
    config = resolved(args.out)
    snap = last_snapshot(args.out)
    X, phi = snap["reference_position"], snap["damage"]
    notch = config["solid"]["notch"][0]
    y_notch = float(notch["start"][1])
    tip_x = max(float(notch["start"][0]), float(notch["end"][0]))
    delta = float(config["solid"]["dx"]) * float(config["solid"].get("horizon_factor", 3.015))
    finite = all(np.all(np.isfinite(snap[k])) for k in ("position", "displacement", "stress"))
    cracked = phi > 0.35
    # Grip zones (prescribed-velocity boxes and 2 delta around them) carry the load and are
    # not part of the crack-path check.
    grip = np.zeros(len(X), dtype=bool)
    for bc in config["solid"].get("boundary", []):
        lo, hi = np.array(bc["lower"], dtype=float), np.array(bc["upper"], dtype=float)
        grip |= np.all((X >= lo - 2.0 * delta) & (X <= hi + 2.0 * delta), axis=1)
    ahead = cracked & (X[:, 0] > tip_x + delta) & ~grip
    on_line = np.abs(X[:, 1] - y_notch) < 2.0 * delta
    fraction = ahead[on_line].sum() / max(ahead.sum(), 1)
    reach = X[ahead & on_line, 0].max() if (ahead & on_line).any() else tip_x
    width = float(config["solid"]["body"][0]["upper"][0])
    print(f"notch: t = {snap['time']:.3e} s, {int(ahead.sum())} damaged points (phi > 0.35) ahead "
          f"of the notch tip (outside the grips), {100 * fraction:.1f} % of them within 2 delta of the notch line; "
          f"crack reaches x = {reach:.4f} m of {width} m; released {int(snap['released'].sum())}; "
          f"all fields finite: {finite}")
    if args.png:
        fig, ax = plt.subplots(figsize=(6, 6), constrained_layout=True)
        pos = snap["position"]
        sc = ax.scatter(pos[:, 0], pos[:, 1], c=phi, s=5, cmap="jet", vmin=0, vmax=1)
        ax.plot([notch["start"][0], notch["end"][0]], [notch["start"][1], notch["end"][1]], "w-", lw=2)
        fig.colorbar(sc, ax=ax, label="damage phi (2-39)")
        ax.set_aspect("equal")
        ax.set_title(f"damage at t = {snap['time'] * 1e6:.0f} us (white: pre-notch)")
        fig.savefig(args.png, dpi=110)
    if args.check:
        if not finite:
            fail("non-finite values in the last snapshot")
        if ahead.sum() < 5:
            fail("the crack did not grow from the notch")
        if fraction < 0.9:
            fail(f"only {100 * fraction:.1f} % of the damage ahead of the notch lies on its line")
        if reach < tip_x + 0.5 * (width - tip_x):
            fail(f"the crack stopped at x = {reach:.4f} m")


# ---- Drucker-Prager compression ----------------------------------------------------------
def drucker_prager_limit(c, phi, psi):
    """Axial stress q of plane-strain compression with sigma_xx = 0 at the plastic limit:
    f = sqrt(J2) + alpha I1 - k = 0 and s_zz / (2 sqrt(J2)) + beta = 0 (no plastic eps_zz),
    with the plane-strain Mohr-Coulomb match of constitutive.hpp. Returns (q, sigma_zz).
    For associated flow (psi = phi) this is the Mohr-Coulomb unconfined strength
    2 c cos(phi) / (1 - sin(phi)), which the plane-strain match reproduces exactly."""
    tf, td = np.tan(phi), np.tan(psi)
    alpha = tf / np.sqrt(9.0 + 12.0 * tf * tf)
    k = 3.0 * c / np.sqrt(9.0 + 12.0 * tf * tf)
    beta = td / np.sqrt(9.0 + 12.0 * td * td)

    def residual(t):  # t = sqrt(J2): I1 from f = 0, s_zz from the flow rule, then J2(t) - t^2
        i1 = (k - t) / alpha if alpha > 0 else None
        m = i1 / 3.0
        s_xx, s_yy, s_zz = -m, 2.0 * beta * t + m, -2.0 * beta * t
        return 0.5 * (s_xx**2 + s_yy**2 + s_zz**2) - t * t, i1

    # Compressive root: I1 < 0, i.e. t > k (J2 - t^2 < 0 at t = k, > 0 for large t when
    # alpha < 1/3).
    lo, hi = k, 1e3 * k
    if not (residual(lo)[0] < 0 < residual(hi)[0]):
        fail("no compressive plastic limit for these Drucker-Prager parameters")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        (lo, hi) = (lo, mid) if residual(mid)[0] > 0 else (mid, hi)
    t = 0.5 * (lo + hi)
    i1 = residual(t)[1]
    q = -(2.0 * beta * t + 2.0 * i1 / 3.0)  # q = -sigma_yy = -(s_yy + I1 / 3)
    return q, -2.0 * beta * t + i1 / 3.0


def cmd_drucker_prager(args):
    config = resolved(args.out)
    solid = config["solid"]
    m = solid["material"]
    deg = np.pi / 180.0
    q, szz = drucker_prager_limit(float(m["cohesion"]), float(m["friction_angle"]) * deg,
                                  float(m["dilatancy_angle"]) * deg)
    E, nu = float(m["youngs_modulus"]), float(m["poisson_ratio"])
    body = solid["body"][0]
    width = float(body["upper"][0]) - float(body["lower"][0])
    d = probes(args.out)
    t, fy, top = d["t"], d["bottomfy"], d["topuy"]
    # Platens: the top and bottom particle rows; the strain is over the distance between them.
    dx = float(solid["dx"])
    height = float(body["upper"][1]) - float(body["lower"][1]) - dx
    strain = -top / height
    stress = np.abs(fy) / width
    elastic = (strain > 0) & (strain < 0.3 * q * (1.0 - nu * nu) / E)
    slope = np.polyfit(strain[elastic], stress[elastic], 1)[0] if elastic.sum() > 2 else float("nan")
    plateau_window = strain > 0.7 * strain.max()
    plateau = stress[plateau_window].mean()
    spread = (stress[plateau_window].max() - stress[plateau_window].min()) / q
    error = plateau / q - 1.0
    modulus = E / (1.0 - nu * nu)
    print(f"drucker_prager: analytic plateau q = {q / 1e3:.3f} kPa (sigma_zz = {szz / 1e3:.3f} kPa), "
          f"measured {plateau / 1e3:.3f} kPa over strain > {0.7 * strain.max():.4f}: error {100 * error:+.2f} %, "
          f"spread {100 * spread:.2f} % of q; elastic slope {slope / 1e6:.2f} MPa "
          f"(E/(1-nu^2) = {modulus / 1e6:.2f} MPa, {100 * (slope / modulus - 1):+.2f} %)")
    if args.png:
        fig, ax = plt.subplots(figsize=(6, 4.5), constrained_layout=True)
        ax.plot(100 * strain, stress / 1e3, "o-", ms=3, label="NOSB-PD, bottom reaction / width")
        ax.axhline(q / 1e3, color="k", ls="--", label=f"analytic limit q = {q / 1e3:.1f} kPa")
        e = np.linspace(0, q / modulus, 10)
        ax.plot(100 * e, modulus * e / 1e3, "k:", label="elastic E/(1-nu^2)")
        ax.set_xlabel("axial strain [%]")
        ax.set_ylabel("axial stress [kPa]")
        ax.set_title(f"plane-strain Drucker-Prager compression: plateau {100 * error:+.2f} %")
        ax.legend()
        fig.savefig(args.png, dpi=110)
    if args.max_plateau_error is not None:
        if abs(error) > args.max_plateau_error:
            fail(f"plateau {plateau:.1f} Pa differs from q = {q:.1f} Pa by {100 * error:+.2f} %")
        if spread > args.max_plateau_error:
            fail(f"stress not flat on the plateau: spread {100 * spread:.2f} % of q")
        if abs(slope / modulus - 1.0) > 0.05:
            fail(f"elastic slope {slope:.4g} Pa differs from E/(1-nu^2) = {modulus:.4g} Pa by more than 5 %")


# ---- hourglass over a long run -----------------------------------------------------------
def cmd_hourglass(args):
    off, on = probes(args.off), probes(args.on)
    n_off, n_on = len(off["t"]), len(on["t"])
    def summary(d):  # medians over the first and the last tenth of the run, overall max
        h = d["hourglassindicator"][1:]  # row 0 is the undeformed state (indicator 0)
        q = max(len(h) // 10, 1)
        return np.median(h[:q]), np.median(h[-q:]), h.max()
    first_off, last_off, max_off = summary(off)
    first_on, last_on, max_on = summary(on)
    print(f"hourglass indicator (median of the first / last tenth of the run), control off: "
          f"{first_off:.3g} -> {last_off:.3g} ({n_off} rows, t_end = {off['t'][-1]:.3g} s); control "
          f"on: {first_on:.3g} -> {last_on:.3g}, max {max_on:.3g} ({n_on} rows)")
    if args.png:
        fig, ax = plt.subplots(figsize=(7, 4.5), constrained_layout=True)
        ax.semilogy(off["t"] * 1e3, off["hourglassindicator"], label="control off (G_s = 0)")
        ax.semilogy(on["t"] * 1e3, on["hourglassindicator"], label="control on")
        ax.set_xlabel("t [ms]")
        ax.set_ylabel("hourglass indicator sqrt(sum|z|^2 / sum|Y - xi|^2)")
        ax.legend()
        fig.savefig(args.png, dpi=110)
    if args.check:
        if not (last_on < 0.1 and last_on < 2.0 * first_on + 0.02):
            fail(f"with control the indicator grows: {first_on:.3g} -> {last_on:.3g}")
        if not (last_off > 3.0 * first_off and last_off > 5.0 * last_on):
            fail(f"without control the indicator does not grow: {first_off:.3g} -> {last_off:.3g}")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("cantilever")
    p.add_argument("out")
    p.add_argument("--png")
    p.add_argument("--max-tip-error", type=float)
    p.add_argument("--max-field-error", type=float)
    p = sub.add_parser("convergence")
    p.add_argument("--solver", required=True)
    p.add_argument("--case", required=True)
    p.add_argument("--dx", type=float, nargs="+", required=True)
    p.add_argument("--workdir", required=True)
    p.add_argument("--png")
    p.add_argument("--max-final-error", type=float)
    p.add_argument("--monotone", action="store_true")
    p.add_argument("--set", action="append")
    p = sub.add_parser("vibration")
    p.add_argument("out")
    p.add_argument("--png")
    p.add_argument("--max-drift", type=float)
    p = sub.add_parser("notch")
    p.add_argument("out")
    p.add_argument("--png")
    p.add_argument("--check", action="store_true")
    p = sub.add_parser("drucker_prager")
    p.add_argument("out")
    p.add_argument("--png")
    p.add_argument("--max-plateau-error", type=float)
    p = sub.add_parser("hourglass")
    p.add_argument("off")
    p.add_argument("on")
    p.add_argument("--png")
    p.add_argument("--check", action="store_true")
    args = parser.parse_args()
    {"cantilever": cmd_cantilever, "convergence": cmd_convergence, "vibration": cmd_vibration,
     "notch": cmd_notch, "drucker_prager": cmd_drucker_prager,
     "hourglass": cmd_hourglass}[args.command](args)


if __name__ == "__main__":
    main()
