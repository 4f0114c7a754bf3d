#!/usr/bin/env python3
"""The fem_solid program on cases/cantilever_fem.toml: outputs, exit codes, error messages.

usage: program_checks.py FEM_SOLID SOURCE_DIR WORK_DIR
"""
import csv
import shutil
import subprocess
import sys
from pathlib import Path

program, source, work = sys.argv[1], Path(sys.argv[2]), Path(sys.argv[3])
case = source / "cases" / "cantilever_fem.toml"
shutil.rmtree(work, ignore_errors=True)
work.mkdir(parents=True)
failures = []


def run(*args):
    return subprocess.run([program, *args], capture_output=True, text=True, timeout=60)


def check(condition, what):
    if not condition:
        failures.append(what)


# A good run: exit 0 and the project's outputs.
out = work / "cantilever"
r = run("--case", str(case), "--output", str(out), "--quiet",
        "--set", "solid.fem.element_size=0.05")
check(r.returncode == 0, f"cantilever run exit code {r.returncode}: {r.stderr}")
for name in ("config.resolved.toml", "probes.csv", "solid.pvd", "solid_000000.vtu",
             "solid_000001.vtu"):
    check((out / name).is_file(), f"missing output {name}")
if (out / "probes.csv").is_file():
    rows = list(csv.DictReader(open(out / "probes.csv")))
    check(list(rows[0].keys())[:3] == ["t", "tip.ux", "tip.uy"], f"header {list(rows[0])}")
    tip = float(rows[-1]["tip.uy"])
    # Closed form -2.3352e-3 m; Q2 at h = 0.05 is within 1e-5 of it (docs/fem_solid.md).
    check(abs(tip + 2.3352e-3) < 1e-5 * 2.3352e-3 + 1e-9, f"tip deflection {tip}")
    check(abs(float(rows[-1]["root.fy"]) - 1e5) < 1e-3, f"root reaction {rows[-1]['root.fy']}")
if (out / "solid.pvd").is_file():
    pvd = (out / "solid.pvd").read_text()
    check("solid_000001.vtu" in pvd, "solid.pvd does not list the last snapshot")
if (out / "config.resolved.toml").is_file():
    check("max_iterations" in (out / "config.resolved.toml").read_text(),
          "config.resolved.toml lacks the recorded defaults")

# The output directory is not overwritten without --force.
r = run("--case", str(case), "--output", str(out), "--quiet")
check(r.returncode != 0, "an existing output directory was overwritten without --force")

# A typo in a key: exit 2, the message names the key.
r = run("--case", str(case), "--output", str(work / "typo"), "--quiet",
        "--set", "solid.fem.element_sise=0.05")
check(r.returncode == 2 and "element_sise" in r.stderr, f"typo: {r.returncode} {r.stderr}")

# A non-physical value: exit 2, file and key named.
r = run("--case", str(case), "--output", str(work / "bad"), "--quiet",
        "--set", "solid.fem.degree=3")
check(r.returncode == 2 and "solid.fem.degree" in r.stderr, f"degree: {r.returncode} {r.stderr}")

# A boundary box without nodes: exit 2, file:line of the table.
r = run("--case", str(case), "--output", str(work / "nobox"), "--quiet",
        "--set", "solid.boundary[0].upper=[-0.5, 1.0]")
check(r.returncode == 2 and "contains no node" in r.stderr and "solid.boundary[0]" in r.stderr,
      f"empty boundary box: {r.returncode} {r.stderr}")

# Non-convergence: exit 1 with the Newton message.
r = run("--case", str(case), "--output", str(work / "newton"), "--quiet",
        "--set", "solid.material.model=saint_venant_kirchhoff",
        "--set", "solid.load[0].force=[0.0, -1e10]", "--set", "solid.fem.max_iterations=3",
        "--set", "solid.fem.element_size=0.05")
check(r.returncode == 1 and "Newton did not converge" in r.stderr,
      f"non-convergence: {r.returncode} {r.stderr}")

# The shipped FSI case reads (stand-alone: a few steps of the unloaded plate).
r = run("--case", str(source / "cases" / "dam_break_elastic_plate_fem.toml"), "--output",
        str(work / "plate"), "--quiet", "--set", "solid.fem.time_step=1e-3",
        "--set", "case.t_end=2e-3")
check(r.returncode == 0, f"dam_break_elastic_plate_fem.toml: {r.returncode} {r.stderr}")
# ... and refuses a stand-alone dynamic run without a time step, naming the key.
r = run("--case", str(source / "cases" / "dam_break_elastic_plate_fem.toml"), "--output",
        str(work / "plate0"), "--quiet")
check(r.returncode == 2 and "solid.fem.time_step" in r.stderr, f"time_step 0: {r.stderr}")

# A missing case file: exit 2.
r = run("--case", str(work / "none.toml"), "--output", str(work / "none"), "--quiet")
check(r.returncode == 2, f"missing case: {r.returncode} {r.stderr}")

if failures:
    print("FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("fem_solid program checks passed")
