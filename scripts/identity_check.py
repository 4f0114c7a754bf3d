#!/usr/bin/python3
"""Bit-identity check of the shipped scenes between two builds (docs/architecture.md, "Changing
the code without changing the results").

    /usr/bin/python3 scripts/identity_check.py run --build-dir BUILD --output DIR [--cases NAME ...]
        runs the short version of every shipped case (cases/*.toml, the overrides below) with
        the programs of BUILD, one subfolder of DIR per case;
    /usr/bin/python3 scripts/identity_check.py compare DIR_A DIR_B
        compares two such trees file by file: every HDF5 dataset and attribute bit for bit,
        every CSV, XDMF, VTU and PVD byte for byte (the wall-time columns of windows.csv
        excepted). Exit 0: identical; 1: the differences are listed.

A refactoring that claims "behaviour unchanged" runs this with the build before and the build
after, in one sitting.
"""
import argparse
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "integration", "checkpoint"))
import compare_runs  # noqa: E402

# Short runs: long enough to pass a density filter, a spatial sort and a Verlet rebuild in the
# fluid, a few coupling windows in a coupled scene, and a few snapshots everywhere.
SHORT = {
    "fluid": ["case.t_end=0.04", "case.output_interval=0.02", "case.probe_interval=0.002"],
    "fsi": ["case.t_end=0.01", "case.output_interval=0.005", "case.probe_interval=0.001"],
}
SOLID_SHORT = {
    "beam_gravity_stvk": ["case.t_end=0.02", "case.output_interval=0.01"],
    "beam_gravity_stvk_fem": ["case.t_end=0.02", "case.output_interval=0.01"],
    "beam_hourglass": ["case.t_end=0.02", "case.output_interval=0.01"],
    "beam_vibration": ["case.t_end=0.004", "case.output_interval=0.002"],
    "cantilever": ["case.t_end=400", "case.output_interval=200", "case.probe_interval=20"],
    "cantilever_fem": [],
    "drucker_prager_compression": ["case.t_end=0.005", "case.output_interval=0.0025"],
    "notched_plate": ["case.t_end=1e-5", "case.output_interval=5e-6"],
}
SKIP_FILES = ("log", ".txt", "timing.toml")  # timing.toml: wall-clock times
WALL_WORDS = ("wall_s", "wall_time")


def case_kind(path):
    for line in open(path):
        stripped = line.split("#")[0].strip()
        if stripped.startswith("kind"):
            return stripped.split("=", 1)[1].strip().strip('"')
    return "fsi"


def run(args):
    build = os.path.abspath(args.build_dir)
    cases = sorted(f[:-5] for f in os.listdir(os.path.join(ROOT, "cases")) if f.endswith(".toml"))
    if args.cases:
        cases = [c for c in cases if c in args.cases]
    failed = []
    for name in cases:
        path = os.path.join(ROOT, "cases", name + ".toml")
        kind = case_kind(path)
        sets = SOLID_SHORT.get(name, []) if kind == "solid" else SHORT[kind]
        if "fem" in name and not os.path.exists(os.path.join(build, "fem_solid", "fem_solid")):
            print(f"{name}: skipped (no fem_solid in {build})")
            continue
        command = [sys.executable, os.path.join(HERE, "run_case.py"), path, "--build-dir", build,
                   "--output", os.path.join(args.output, name), "--force", "--quiet"]
        for s in sets:
            command += ["--set", s]
        start = time.time()
        result = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        print(f"{name}: exit {result.returncode} in {time.time() - start:.1f} s")
        if result.returncode != 0:
            failed.append(name)
            print(result.stdout[-2000:])
    return 1 if failed else 0


def compare_csv(a, b, problems, rel):
    rows_a, rows_b = open(a).read().splitlines(), open(b).read().splitlines()
    header = rows_a[0].split(",") if rows_a else []
    keep = [i for i, c in enumerate(header) if not any(w in c for w in WALL_WORDS)]
    if len(rows_a) != len(rows_b):
        problems.append(f"{rel}: {len(rows_a)} vs {len(rows_b)} lines")
        return
    for k, (ra, rb) in enumerate(zip(rows_a, rows_b)):
        fa, fb = ra.split(","), rb.split(",")
        if len(fa) != len(fb) or any(fa[i] != fb[i] for i in keep if i < len(fa)):
            problems.append(f"{rel}: line {k + 1} differs:\n  {ra}\n  {rb}")
            return


def compare(args):
    problems, files = [], 0
    for top, _, names in os.walk(args.dir_a):
        for name in sorted(names):
            a = os.path.join(top, name)
            rel = os.path.relpath(a, args.dir_a)
            b = os.path.join(args.dir_b, rel)
            if name.endswith(SKIP_FILES) or "checkpoint" in rel:
                continue
            if not os.path.exists(b):
                problems.append(f"{rel}: only in {args.dir_a}")
                continue
            files += 1
            if name.endswith(".h5"):
                compare_runs.compare_h5(a, b, problems)
            elif name.endswith(".csv"):
                compare_csv(a, b, problems, rel)
            elif open(a, "rb").read() != open(b, "rb").read():
                problems.append(f"{rel}: differs")
    for line in problems:
        print(line)
    print(f"{files} files compared: " + ("identical" if not problems else f"{len(problems)} differences"))
    return 1 if problems else 0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run the short version of every shipped case")
    r.add_argument("--build-dir", required=True)
    r.add_argument("--output", required=True)
    r.add_argument("--cases", nargs="*", help="case names (default: all)")
    c = sub.add_parser("compare", help="compare two output trees")
    c.add_argument("dir_a")
    c.add_argument("dir_b")
    args = parser.parse_args()
    sys.exit(run(args) if args.command == "run" else compare(args))


if __name__ == "__main__":
    main()
