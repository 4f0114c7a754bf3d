#!/usr/bin/python3
"""Coupled runs of the FSI scenes with gates and a breaking baffle (fluid_solver + solid_solver +
coupler through scripts/run_case.py). One scenario per invocation (one CTest each):

    scene_runs.py SCENARIO --build-dir BUILD --source-dir SRC --work-dir DIR [--full]

Scenarios (case files in cases/):
    dam_break_elastic_plate  dam break on an elastic plate (§4.4)
    antoci_gate     Antoci et al. (2007) rubber gate
    elastic_gate    the paper's sluice gate (§4.5)
    breaking_baffle dam break on a Drucker-Prager baffle with bond failure (§4.4)

Without --full: a short run (label integration, well under a minute each): the first
hundredths of a second at a coarser fluid spacing. With --full: the case as it is, to its
t_end (label slow).

Checks, on every probe row and every snapshot:
  - every process exits 0 and the probe files reach t_end;
  - no NaN/Inf in any probe column;
  - the fluid's wall guard never acted (diagnostics.wall_guard_events = 0; full runs:
    counted only, see GUARD_ALLOWED_FULL) and no fluid particle lies beyond a tank face
    (diagnostics.wall_penetration = 0);
  - no fluid particle inside a rigid wall ([[fluid.wall]] boxes) or inside the solid: its
    centre where the solid volume fraction c(x) = sum_s dx_s^2 W(|x - x_s|) of the intact
    solid particles (damage < 1; a particle with every bond broken is a free point in the
    water) exceeds 1/2, W the Gaussian kernel (2-17) with h = 1.2 dx_s and support 3 h. On a
    flat face c = 1/2 half a spacing outside the last row, so {c > 1/2} is the body as the
    union of its particles' cells (smoothed at the corners); it is the same test as the fluid's
    solid guard (FluidParameters::guard_solid), whose events are counted and reported;
  - the breaking baffle, full run: the damage field grows (broken bonds, a crack).
Prints the figures it checked.
"""

import argparse
import math
import os
import subprocess
import sys
import tomllib
from pathlib import Path

os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")
import h5py  # noqa: E402
import numpy as np  # noqa: E402

# Short runs: fewer particles and a few hundredths of a second (each < ~60 s on two cores).
SHORT = {
    # the impact and the run-up of the water along the plate's face (the solid guard acts from
    # t = 0.162 s; without it a fluid particle is inside the plate from 0.1675 s)
    "dam_break_elastic_plate": ["case.t_end=0.17", "case.output_interval=0.005"],
    "antoci_gate": ["case.t_end=0.02", "fluid.dx=0.004", "solid.dx=0.00125",
                    "coupling.window=6e-4", "case.output_interval=0.01"],
    # water moved up to 1 cm from the gate so that it is hit within the short run
    "elastic_gate": ["case.t_end=0.03", "fluid.dx=0.00625", "coupling.window=6e-4",
                     "fluid.block[0].upper=[0.79, 0.2]",
                     "case.output_interval=0.01"],
    # a column 0.28 m wide (1.2 cm from the plate) so that the plate is hit at once
    "breaking_baffle": ["case.t_end=0.025", "case.output_interval=0.005",
                        "fluid.column.width=0.28"],
}
DEADLINE_SHORT = 240.0  # [s] one short coupled run on a loaded two-core machine
# The plate's short run is the whole collapse up to the run-up (~50 s on a quiet machine,
# four times that at a load of 13 on two cores).
DEADLINE_SHORT_SCENE = {"dam_break_elastic_plate": 900.0}
DEADLINE_FULL = 3600.0
INSIDE_SOLID = 0.5      # solid volume fraction above which a point is inside the body
SOLID_H = 1.2           # [solid dx] smoothing length of the solid volume fraction
# Full runs: the wall guard may act and its events are only counted. The baffle's water hits
# the far wall of the reference's 4 L tank from t ~ 0.3 s as in every dam break here, and in
# the gates' runs particles of the thin sheet of water downstream of the gate settle onto the
# floor (Antoci, dx = 2 mm: from t = 0.33 s, x = 0.15-0.5 m, |v_y| < 0.07 m/s; docs/fsi.md).
# The guard keeps them in: wall_penetration stays 0 and is required to.
GUARD_ALLOWED_FULL = {"breaking_baffle", "antoci_gate", "elastic_gate",
                      "dam_break_elastic_plate"}


class Failure(Exception):
    pass


def read_probes(path):
    with open(path) as f:
        header = f.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, k] for k, name in enumerate(header)}


def snapshots(path):
    with h5py.File(path, "r") as h5:
        for name, group in sorted(h5["snapshots"].items()):
            arrays = {key: group[key][()] for key in group}
            yield float(group.attrs["time"]), arrays


def run(args, case, overrides, output, deadline):
    command = [sys.executable, str(args.source_dir / "scripts" / "run_case.py"),
               "--build-dir", str(args.build_dir), str(case), "--output", str(output),
               "--force", "--quiet"]
    for text in overrides:
        command += ["--set", text]
    result = subprocess.run(command, capture_output=True, text=True, timeout=deadline)
    if result.returncode != 0:
        raise Failure(f"run_case.py exited with {result.returncode}:\n{result.stdout}\n"
                      f"{result.stderr}")
    return result.stdout + result.stderr


def check_probes(path, t_end, name):
    probes = read_probes(path)
    t = probes["t"]
    if t[-1] < t_end * (1.0 - 1e-6) - 2e-3:
        raise Failure(f"{path}: the probes end at t = {t[-1]} s, before t_end = {t_end} s")
    for column, values in probes.items():
        if not np.all(np.isfinite(values)):
            raise Failure(f"{path}: column {column} holds NaN/Inf")
    print(f"{name}: {len(t)} probe rows to t = {t[-1]:.4f} s, all finite")
    return probes


def solid_volume_fraction(distance2, solid_dx):
    """dx_s^2 W(r) of the Gaussian kernel (2-17)/(2-18) in 2D, h = SOLID_H dx_s, support 3 h."""
    h = SOLID_H * solid_dx
    offset = math.exp(-9.0)
    alpha = 1.0 / (math.pi * h * h * (1.0 - 10.0 * offset))
    w = alpha * (np.exp(-distance2 / (h * h)) - offset)
    return np.where(distance2 < 9.0 * h * h, solid_dx ** 2 * w, 0.0)


def check_fluid_positions(fluid_h5, solid_h5, walls, solid_dx):
    solid_series = list(snapshots(solid_h5))
    solid_times = np.array([t for t, _ in solid_series])
    worst_wall, worst_solid, checked = 0, 0, 0
    closest = math.inf
    deepest = 0.0
    for t, fluid in snapshots(fluid_h5):
        x = fluid["position"][:, :2]
        kind = fluid.get("kind")
        water = x[kind == 0] if kind is not None else x
        for lower, upper in walls:
            inside = np.all((water > np.array(lower)) & (water < np.array(upper)), axis=1)
            worst_wall = max(worst_wall, int(inside.sum()))
        # The programs write at the first window end past each output time: nearest snapshot.
        j = int(np.argmin(np.abs(solid_times - t))) if len(solid_times) else -1
        solid = solid_series[j][1] if j >= 0 and abs(solid_times[j] - t) < 1e-3 else None
        if solid is not None:
            xs = solid["position"][:, :2]
            if "damage" in solid:
                # Fully broken particles are free points in the water, not part of a body.
                xs = xs[solid["damage"] < 1.0]
            lo, hi = xs.min(axis=0) - 4 * solid_dx, xs.max(axis=0) + 4 * solid_dx
            near = water[np.all((water > lo) & (water < hi), axis=1)]
            if len(near):
                d2 = ((near[:, None, :] - xs[None, :, :]) ** 2).sum(axis=2)
                closest = min(closest, float(np.sqrt(d2.min())))
                fraction = solid_volume_fraction(d2, solid_dx).sum(axis=1)
                worst_solid = max(worst_solid, int((fraction > INSIDE_SOLID).sum()))
                deepest = max(deepest, float(fraction.max()))
        checked += 1
    print(f"{checked} snapshots: at most {worst_wall} fluid particles inside a rigid wall, "
          f"{worst_solid} inside the solid (largest solid volume fraction at a fluid "
          f"particle {deepest:.3f}); closest fluid-solid distance {closest / solid_dx:.2f} "
          f"solid dx")
    if checked == 0:
        raise Failure(f"{fluid_h5}: no snapshot")
    if worst_wall:
        raise Failure(f"{worst_wall} fluid particles inside a rigid wall")
    if worst_solid:
        raise Failure(f"{worst_solid} fluid particles inside the solid "
                      f"(solid volume fraction > {INSIDE_SOLID})")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("scenario", choices=sorted(SHORT))
    parser.add_argument("--build-dir", type=Path, required=True)
    parser.add_argument("--source-dir", type=Path, required=True)
    parser.add_argument("--work-dir", type=Path, required=True)
    parser.add_argument("--full", action="store_true")
    args = parser.parse_args()
    case = args.source_dir / "cases" / f"{args.scenario}.toml"
    overrides = [] if args.full else SHORT[args.scenario]
    output = args.work_dir / ("full" if args.full else "short")
    try:
        deadline = DEADLINE_FULL if args.full else DEADLINE_SHORT_SCENE.get(args.scenario,
                                                                            DEADLINE_SHORT)
        log = run(args, case, overrides, output, deadline)
        for line in log.splitlines():
            if "finished" in line or "released" in line:
                print(line)
        with open(output / "fluid" / "config.resolved.toml", "rb") as f:
            fluid_config = tomllib.load(f)
        with open(output / "solid" / "config.resolved.toml", "rb") as f:
            solid_config = tomllib.load(f)
        t_end = fluid_config["case"]["t_end"]
        fluid = check_probes(output / "fluid" / "probes.csv", t_end, "fluid")
        solid = check_probes(output / "solid" / "probes.csv", t_end, "solid")
        guard = fluid["diagnostics.wall_guard_events"].max()
        depth = fluid["diagnostics.wall_penetration"].max()
        print(f"fluid: {guard:.0f} wall-guard events, deepest particle beyond a tank face "
              f"{depth:.3g} m")
        if depth > 0 or (guard > 0 and not (args.full and args.scenario in GUARD_ALLOWED_FULL)):
            raise Failure("the fluid crossed a tank wall (guard events or penetration)")
        solid_guard = fluid.get("diagnostics.solid_guard_events", np.zeros(1)).max()
        print(f"fluid: {solid_guard:.0f} solid-guard events (fluid particles put back out of "
              f"the solid)")
        walls = [(w["lower"], w["upper"]) for w in fluid_config["fluid"].get("wall", [])]
        check_fluid_positions(output / "fluid" / "fluid.h5", output / "solid" / "solid.h5",
                              walls, solid_config["solid"]["dx"])
        ux, uy = solid["tip.ux"], solid["tip.uy"]
        k = int(np.argmax(np.abs(ux)))
        print(f"tip: max |ux| = {abs(ux[k]):.4g} m at t = {solid['t'][k]:.3f} s, "
              f"uy there {uy[k]:.4g} m")
        if args.scenario == "breaking_baffle" and args.full:
            damage = solid["damage.max"]
            broken = solid["damage.broken_bonds"]
            print(f"damage: max {damage[-1]:.3f}, {broken[-1]:.0f} broken bonds, "
                  f"{solid['damage.released'][-1]:.0f} released particles at t_end")
            if broken[-1] <= 0 or damage[-1] < 0.3:
                raise Failure("the baffle did not fracture (no crack in the damage field)")
    except (Failure, subprocess.TimeoutExpired, OSError, KeyError) as error:
        print(f"FAIL: {error}")
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
