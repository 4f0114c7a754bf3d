"""Checkpoint and restart of coupled runs (docs/coupling.md, "Checkpoint and restart"), through
scripts/run_case.py exactly as a user's run.

    checkpoint_runs.py SCENARIO --build-dir B --source-dir S --work-dir W [--reference-dir R]

Scenarios:
  reference      the plate scene, uninterrupted, with checkpoints every 10 windows, into R; its
                 outputs must equal those of the same run without checkpoints (written once into
                 R/../no_checkpoints): checkpoints do not perturb a run
  kill_fluid     the same run, kill -9 of the fluid at a window drawn from a fixed seed (after the
  kill_solid     first complete checkpoint), then ./fsi run --restart: every output equal to R's
  kill_coupler   (probes.csv byte for byte, every HDF5 dataset, windows.csv but its wall times)
  restart_errors --restart without a complete checkpoint, with another configuration, from a
                 truncated participant file: exit code 2, a message naming the file or the key,
                 and the outputs as they were
"""
import argparse
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from compare_runs import compare  # noqa: E402

CASE = "cases/dam_break_elastic_plate.toml"
SETTINGS = ["--set", "case.t_end=0.02"]  # 50 windows of 0.4 ms
CHECKPOINTS = ["--set", "coupling.checkpoint_interval=10"]
SEED = 20260101  # the kill windows are drawn from it: the same in every run of the test
DEADLINE = 240.0  # [s] for any one run (the plate to 0.02 s takes ~8 s on one core)


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def run_script(ctx, *args, expect=0, relative_case=False):
    """run_case.py on the plate; relative_case: the case file by a relative path (as another
    user's command line would give it: that is no difference of configuration)."""
    case = os.path.relpath(ctx.source / CASE, ctx.work) if relative_case else ctx.source / CASE
    command = [sys.executable, str(ctx.source / "scripts/run_case.py"), "--build-dir", str(ctx.build),
               str(case), *SETTINGS, *args]
    done = subprocess.run(command, capture_output=True, text=True, timeout=DEADLINE, env=ctx.env,
                          cwd=ctx.work)
    text = done.stdout + done.stderr
    if expect is not None:
        check(done.returncode == expect,
              f"{' '.join(command)}: exit code {done.returncode}, expected {expect}:\n{text[-3000:]}")
    return done.returncode, text


def windows_done(run):
    """Windows logged in windows.csv so far (the header is line 1)."""
    try:
        with open(run / "coupler" / "windows.csv") as rows:
            return max(sum(1 for _ in rows) - 1, 0)
    except FileNotFoundError:
        return 0


def kill_during_run(ctx, run, program, window):
    """Start the checkpointing run, kill -9 `program` once `window` windows are logged and a
    checkpoint is complete; returns the window it was killed in."""
    command = [sys.executable, str(ctx.source / "scripts/run_case.py"), "--build-dir", str(ctx.build),
               str(ctx.source / CASE), *SETTINGS, *CHECKPOINTS, "--output", str(run)]
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                               env=ctx.env, cwd=ctx.work)
    pid = None
    lines = []
    names = {"fluid": "fluid_solver", "solid": "solid_solver", "coupler": "coupler"}
    for line in process.stdout:  # "started <name> (pid N): ..." of each program
        lines.append(line)
        found = re.search(r"started (\S+) \(pid (\d+)\)", line)
        if found and found.group(1) == names[program]:
            pid = int(found.group(2))
            break
    check(pid is not None, f"no pid of {program} in the run's output:\n{''.join(lines)}")
    index = run / "coupler" / "checkpoint" / "complete.toml"
    started = time.monotonic()
    while windows_done(run) < window or not index.is_file():
        check(process.poll() is None, f"the run ended before window {window}")
        check(time.monotonic() - started < DEADLINE, f"window {window} not reached in time")
        time.sleep(0.01)  # polling the run's progress, not waiting for a result
    killed_at = windows_done(run)
    os.kill(pid, signal.SIGKILL)
    rest, _ = process.communicate(timeout=DEADLINE)
    check(process.returncode != 0, f"the run survived kill -9 of {program}:\n{rest[-2000:]}")
    return killed_at


def scenario_reference(ctx):
    reference = ctx.reference
    plain = reference.parent / "no_checkpoints"
    for directory in (reference, plain):
        shutil.rmtree(directory, ignore_errors=True)
    run_script(ctx, *CHECKPOINTS, "--output", str(reference), "--quiet")
    run_script(ctx, "--output", str(plain), "--quiet")
    problems = compare(str(plain), str(reference))
    check(not problems, "checkpoints changed the run:\n" + "\n".join(problems))
    for program in ("fluid", "solid"):
        kept = sorted(p.name for p in (reference / program / "checkpoint").iterdir())
        check(kept == ["window_40.h5"], f"{program} keeps {kept}, expected the last one only")
    kept = sorted(p.name for p in (reference / "coupler" / "checkpoint").iterdir())
    check(kept == ["complete.toml", "coupler_window_40.h5"], f"coupler keeps {kept}")


def scenario_kill(ctx, program):
    check((ctx.reference / "coupler" / "windows.csv").is_file(),
          f"no reference run in {ctx.reference} (the fixture test checkpoint_reference)")
    window = random.Random(f"{SEED}-{program}").randint(12, 47)
    run = ctx.work / f"killed_{program}"
    shutil.rmtree(run, ignore_errors=True)
    killed_at = kill_during_run(ctx, run, program, window)
    rc, text = run_script(ctx, *CHECKPOINTS, "--restart", str(run))
    restarted = re.search(r"restarting after window (\d+)", text)
    check(restarted is not None, f"no restart line:\n{text[-2000:]}")
    print(f"{program} killed in window {killed_at}; restarted after window "
          f"{restarted.group(1)}")
    problems = compare(str(ctx.reference), str(run))
    check(not problems, f"the restarted run differs from the uninterrupted one:\n" +
          "\n".join(problems))


def snapshot(directory):
    """{relative path: bytes} of every output file of a run (the checkpoints included)."""
    return {str(p.relative_to(directory)): p.read_bytes()
            for p in sorted(directory.rglob("*")) if p.is_file() and p.name != "run.log"}


def scenario_restart_errors(ctx):
    # A participant that cannot checkpoint (the fakes) stops a run that asks for checkpoints.
    fakes = [sys.executable, str(ctx.source / "scripts/run_case.py"), "--build-dir",
             str(ctx.build), str(ctx.source / "tests/integration/coupling/fake_fsi.toml"),
             "--fluid-solver", str(ctx.build / "coupler/fake_fluid"), "--solid-solver",
             str(ctx.build / "coupler/fake_solid"), "--set", "coupling.checkpoint_interval=5",
             "--output", str(ctx.work / "fakes"), "--force", "--quiet"]
    done = subprocess.run(fakes, capture_output=True, text=True, timeout=DEADLINE, env=ctx.env)
    check(done.returncode == 2 and "cannot write checkpoints" in done.stdout + done.stderr,
          f"fakes with checkpoint_interval: rc {done.returncode}:\n{done.stdout}{done.stderr}")

    empty = ctx.work / "never_checkpointed"
    shutil.rmtree(empty, ignore_errors=True)
    (empty / "coupler").mkdir(parents=True)
    _, text = run_script(ctx, "--restart", str(empty), expect=2)
    check("complete.toml" in text and "no complete checkpoint" in text, text)

    check((ctx.reference / "coupler" / "windows.csv").is_file(), "no reference run")
    other = ctx.work / "other_case"
    shutil.rmtree(other, ignore_errors=True)
    shutil.copytree(ctx.reference, other)
    before = snapshot(other)
    _, text = run_script(ctx, *CHECKPOINTS, "--set", "fluid.viscosity=2.0e-3", "--restart",
                         str(other), expect=2, relative_case=True)
    check("another configuration" in text and "viscosity = 0.002" in text, text)
    check(snapshot(other) == before, "a refused restart changed the outputs")

    truncated = ctx.work / "truncated"
    shutil.rmtree(truncated, ignore_errors=True)
    shutil.copytree(ctx.reference, truncated)
    file = truncated / "fluid" / "checkpoint" / "window_40.h5"
    os.truncate(file, file.stat().st_size // 3)
    before = snapshot(truncated)
    _, text = run_script(ctx, *CHECKPOINTS, "--restart", str(truncated), expect=2)
    check(str(file) in text or "window_40.h5" in text, text)
    check(snapshot(truncated) == before, "a refused restart changed the outputs")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("scenario")
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--work-dir", required=True)
    parser.add_argument("--reference-dir", required=True)
    args = parser.parse_args()
    ctx = argparse.Namespace(build=Path(args.build_dir).resolve(),
                             source=Path(args.source_dir).resolve(),
                             work=Path(args.work_dir).resolve(),
                             reference=Path(args.reference_dir).resolve(),
                             env=dict(os.environ, OMP_NUM_THREADS="1"))
    ctx.work.mkdir(parents=True, exist_ok=True)
    scenarios = {"reference": scenario_reference,
                 "kill_fluid": lambda c: scenario_kill(c, "fluid"),
                 "kill_solid": lambda c: scenario_kill(c, "solid"),
                 "kill_coupler": lambda c: scenario_kill(c, "coupler"),
                 "restart_errors": scenario_restart_errors}
    try:
        scenarios[args.scenario](ctx)
    except Failure as failure:
        print(f"FAIL {args.scenario}: {failure}")
        return 1
    print(f"PASS {args.scenario}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
