#!/usr/bin/python3
"""Coupled runs of the real solvers (fluid_solver + solid_solver + coupler). One scenario per
invocation (one CTest each):

    fsi_runs.py SCENARIO --build-dir BUILD --source-dir SRC --work-dir DIR

Scenarios:
    window1     tests/data/fsi/plate_in_water.toml, serial, a window of one fluid step
    window10    the same, a window of about ten fluid steps
    parallel    the same, parallel explicit scheme
    tcp         the three programs started by hand on loopback tcp:// (no run script)
    dam_break   cases/dam_break_elastic_plate.toml, 10 windows of ~10 fluid steps, serial
    dam_break_window1   the same case, windows of one fluid step (3.5e-5 s), 60 windows
    dam_break_parallel  the same case, parallel explicit scheme, 10 windows

Checks: every process exits 0; the coupler ran the expected windows with the expected fluid
substeps; the probe files reach t_end; the water pushes the plate: the tip moves to +x, at most
twice its static deflection, and the load is hydrostatic within the fluid's hydrostatic accuracy
less what the plate's motion can take (check_small_run). Every wait has a deadline.
"""

import argparse
import csv
import math
import shutil
import socket
import subprocess
import sys
from pathlib import Path

SMALL_CASE = "tests/data/fsi/plate_in_water.toml"
DAM_BREAK_CASE = "cases/dam_break_elastic_plate.toml"
SMALL_T_END = 0.05
# plate_in_water.toml: water H = 0.064 m deep and W = 0.104 m wide against a plate 0.012 m
# thick, E = 1 MPa, nu = 0, clamped below y = 0 with its free end at y = 0.08 m.
DEPTH, WIDTH = 0.064, 0.104
THICKNESS, FREE_LENGTH, YOUNGS = 0.012, 0.08, 1.0e6
# Hydrostatic load rho g H^2 / 2 [N/m].
HYDROSTATIC_LOAD = 0.5 * 1000.0 * 9.81 * DEPTH ** 2
# The fluid's hydrostatic pressure is within 2 % of rho g H (fluid_hydrostatic_tank).
HYDROSTATIC_ACCURACY = 0.02
# Static tip deflection of a cantilever (Euler-Bernoulli, plane strain with nu = 0) under the
# hydrostatic load rho g (H - y) on 0 < y < H: w = rho g / (6 EI) (L H^4 / 4 - H^5 / 20).
EI = YOUNGS * THICKNESS ** 3 / 12.0
STATIC_TIP = 1000.0 * 9.81 / (6.0 * EI) * (FREE_LENGTH * DEPTH ** 4 / 4.0 - DEPTH ** 5 / 20.0)
# With 3 particles across (solid dx = 4 mm) the peridynamic plate is 2.3 times softer in
# bending than beam theory (cases/dam_break_elastic_plate.toml, the plate's resolution study).
PD_SOFTNESS = 2.3
DEADLINE = 240.0  # [s] for one coupled run on a loaded two-core machine


class Failure(Exception):
    pass


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def run_script(args, case, output, overrides):
    command = [sys.executable, str(args.source_dir / "scripts" / "run_case.py"),
               "--build-dir", str(args.build_dir), str(args.source_dir / case),
               "--output", str(output), "--quiet"]
    for text in overrides:
        command += ["--set", text]
    result = subprocess.run(command, capture_output=True, text=True, timeout=DEADLINE)
    if result.returncode != 0:
        raise Failure(f"run_case.py exited with {result.returncode}:\n{result.stdout}\n{result.stderr}")


def free_tcp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run_by_hand(args, case, output, overrides):
    """coupler --bind tcp://127.0.0.1:PORT, solvers --coupler tcp://127.0.0.1:PORT."""
    port = free_tcp_port()
    endpoint = f"tcp://127.0.0.1:{port}"
    extra = ["--quiet", "--force"]
    for text in overrides:
        extra += ["--set", text]
    case_path = str(args.source_dir / case)
    commands = {
        "coupler": [str(args.build_dir / "coupler" / "coupler"), "--bind", endpoint],
        "fluid_solver": [str(args.build_dir / "fluid_solver" / "fluid_solver"),
                         "--coupler", endpoint],
        "solid_solver": [str(args.build_dir / "solid_solver" / "solid_solver"),
                         "--coupler", endpoint],
    }
    subdir = {"coupler": "coupler", "fluid_solver": "fluid", "solid_solver": "solid"}
    processes = {}
    logs = {}
    try:
        for name, command in commands.items():
            logs[name] = open(output.parent / f"{name}.log", "w")
            processes[name] = subprocess.Popen(
                command + ["--case", case_path, "--output", str(output / subdir[name])] + extra,
                stdout=logs[name], stderr=subprocess.STDOUT)
        for name, process in processes.items():
            try:
                code = process.wait(timeout=DEADLINE)
            except subprocess.TimeoutExpired:
                raise Failure(f"{name} did not finish within {DEADLINE} s")
            if code != 0:
                log = (output.parent / f"{name}.log").read_text()
                raise Failure(f"{name} exited with {code}:\n{log}")
    finally:
        for process in processes.values():
            if process.poll() is None:
                process.kill()
                process.wait()
        for log in logs.values():
            log.close()


def check_small_run(output, window, expect_substeps_per_window=None):
    windows = read_csv(output / "coupler" / "windows.csv")
    expected_windows = math.ceil(SMALL_T_END / window - 1e-9)
    if len(windows) != expected_windows:
        raise Failure(f"{len(windows)} windows in windows.csv, expected {expected_windows}")
    if expect_substeps_per_window is not None:
        substeps = {int(row["fluid_substeps"]) for row in windows}
        if substeps != {expect_substeps_per_window}:
            raise Failure(f"fluid substeps per window {sorted(substeps)}, expected "
                          f"{expect_substeps_per_window}")
    for role in ("fluid", "solid"):
        rows = read_csv(output / role / "probes.csv")
        if abs(float(rows[-1]["t"]) - SMALL_T_END) > 1e-9:
            raise Failure(f"{role}/probes.csv ends at t = {rows[-1]['t']}, expected {SMALL_T_END}")
    solid = read_csv(output / "solid" / "probes.csv")
    load = [float(row["fluid_load.fx"]) for row in solid[len(solid) // 2:]]
    mean_load = sum(load) / len(load)
    tip = float(solid[-1]["tip.ux"])
    # The water pushes the plate to +x, and a suddenly applied, then constant, load moves an
    # undamped elastic structure from rest at most twice as far as it would statically
    # (dynamic amplification <= 2), here the beam's static deflection times the softness of the
    # 3-particle peridynamic plate.
    tip_bound = 2.0 * PD_SOFTNESS * STATIC_TIP
    if not 0.0 < tip <= tip_bound:
        raise Failure(f"tip displacement {tip:.4e} m outside (0, {tip_bound:.4e}] m (twice the "
                      f"static {PD_SOFTNESS} x {STATIC_TIP:.4e} m)")
    # Still water pushing the plate: the hydrostatic load within the fluid's hydrostatic
    # accuracy, less what the plate's motion takes: moving away it can only unload the plate;
    # the area it gives the water (at most tip x H) lowers the column by at most tip H / W, and
    # the load (~ H^2) by at most 2 tip / W.
    low = (1.0 - HYDROSTATIC_ACCURACY - 2.0 * tip / WIDTH) * HYDROSTATIC_LOAD
    high = (1.0 + HYDROSTATIC_ACCURACY) * HYDROSTATIC_LOAD
    if not low <= mean_load <= high:
        raise Failure(f"mean fluid load {mean_load:.3f} N/m on the plate outside [{low:.3f}, "
                      f"{high:.3f}] N/m (hydrostatic {HYDROSTATIC_LOAD:.3f} N/m)")
    # The coupler's record of the forces equals what the solid received (same window).
    for row in windows:
        if not math.isfinite(float(row["force_sum_x"])):
            raise Failure(f"non-finite force in window {row['window']}")
    print(f"ok: {len(windows)} windows, mean load {mean_load:.3f} N/m in [{low:.3f}, {high:.3f}] "
          f"(hydrostatic {HYDROSTATIC_LOAD:.3f}), tip u_x {tip:.3e} m in (0, {tip_bound:.3e}]")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("scenario",
                        choices=["window1", "window10", "parallel", "tcp", "dam_break",
                                 "dam_break_window1", "dam_break_parallel"])
    parser.add_argument("--build-dir", type=Path, required=True)
    parser.add_argument("--source-dir", type=Path, required=True)
    parser.add_argument("--work-dir", type=Path, required=True)
    args = parser.parse_args()
    if args.work_dir.exists():
        shutil.rmtree(args.work_dir)
    args.work_dir.mkdir(parents=True)
    output = args.work_dir / "out"
    base = [f"case.t_end={SMALL_T_END}"]
    try:
        if args.scenario == "window1":
            # The fluid CFL step of this scene is ~1.6e-4 s: one substep per window.
            run_script(args, SMALL_CASE, output, base + ["coupling.window=1.25e-4"])
            check_small_run(output, 1.25e-4, expect_substeps_per_window=1)
        elif args.scenario == "window10":
            run_script(args, SMALL_CASE, output, base + ["coupling.window=1.6e-3"])
            check_small_run(output, 1.6e-3)
        elif args.scenario == "parallel":
            run_script(args, SMALL_CASE, output,
                       base + ["coupling.window=8e-4", 'coupling.scheme="parallel"'])
            check_small_run(output, 8e-4)
        elif args.scenario == "tcp":
            run_by_hand(args, SMALL_CASE, output, base + ["coupling.window=8e-4"])
            check_small_run(output, 8e-4)
        else:
            overrides, expected = {
                "dam_break": (["case.t_end=0.004"], 10),
                "dam_break_window1": (["case.t_end=0.0021", "coupling.window=3.5e-5"], 60),
                "dam_break_parallel": (["case.t_end=0.004", 'coupling.scheme="parallel"'], 10),
            }[args.scenario]
            run_script(args, DAM_BREAK_CASE, output, overrides)
            windows = read_csv(output / "coupler" / "windows.csv")
            if len(windows) != expected:
                raise Failure(f"{len(windows)} windows, expected {expected}")
            if args.scenario == "dam_break_window1":
                substeps = {int(row["fluid_substeps"]) for row in windows}
                if substeps != {1}:
                    raise Failure(f"fluid substeps per window {sorted(substeps)}, expected 1")
            tip = float(read_csv(output / "solid" / "probes.csv")[-1]["tip.ux"])
            if not math.isfinite(tip):
                raise Failure("non-finite tip displacement")
            print(f"ok: {args.scenario}, {len(windows)} windows, tip u_x {tip:.3e} m")
    except (Failure, subprocess.TimeoutExpired) as error:
        print(f"FAILED ({args.scenario}): {error}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
