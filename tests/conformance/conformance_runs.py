#!/usr/bin/python3
"""Runs fsi_conform once and asserts its exit code and verdict lines (tests/conformance.cmake):

    conformance_runs.py --kit FSI_CONFORM --exit N [--expect REGEX]... [--reject REGEX]...
                        [--timeout S] -- KIT ARGUMENTS...

--expect: a line of the kit's output must match (re.search); --reject: no line may match.
The kit bounds every wait itself; --timeout is the last resort (the kit is killed).
"""

import argparse
import re
import subprocess
import sys


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--kit", required=True)
    parser.add_argument("--exit", type=int, required=True)
    parser.add_argument("--expect", action="append", default=[])
    parser.add_argument("--reject", action="append", default=[])
    parser.add_argument("--timeout", type=float, default=120.0)
    parser.add_argument("arguments", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    command = [args.kit] + [a for a in args.arguments if a != "--"]
    try:
        run = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             timeout=args.timeout)
    except subprocess.TimeoutExpired as error:
        print(error.stdout or "")
        print(f"FAILED: fsi_conform did not finish within {args.timeout} s")
        return 1
    print(run.stdout)
    lines = run.stdout.splitlines()
    problems = []
    if run.returncode != args.exit:
        problems.append(f"fsi_conform exited with {run.returncode}, expected {args.exit}")
    for pattern in args.expect:
        if not any(re.search(pattern, line) for line in lines):
            problems.append(f"no line matches {pattern!r}")
    for pattern in args.reject:
        bad = [line for line in lines if re.search(pattern, line)]
        if bad:
            problems.append(f"unexpected line matching {pattern!r}: {bad[0]}")
    for problem in problems:
        print("FAILED: " + problem)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
