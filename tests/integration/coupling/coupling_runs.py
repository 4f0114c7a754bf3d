#!/usr/bin/python3
"""Integration tests of the coupling with real processes: coupler + fake participants, started
by scripts/run_case.py exactly as a user's run. One scenario per invocation (one CTest each):

    coupling_runs.py SCENARIO --build-dir BUILD --source-dir SRC --work-dir DIR

Every wait is a poll with a deadline; no sleep stands in for synchronisation.
"""

import argparse
import csv
import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

CASE = "tests/integration/coupling/fake_fsi.toml"
# The prescribed data of fake_fsi.toml (kept in one place: the checks below use them).
WINDOW = 1e-3
WINDOWS = 10
PARTICLES = 5
SPACING = 0.01
ORIGIN = (0.5, 0.0)
VELOCITY = (0.25, -0.125)
PRESSURE = 1000.0
PRESSURE_RATE = 2.5e5
OUTPUT_INTERVAL = 0.002
PROBE_INTERVAL = 0.001
# Relative tolerance on values both sides compute in a different order (window averages).
VALUE_TOLERANCE = 1e-12
IPC_PATH_LIMIT = 107  # [bytes] longest ipc:// path (sockaddr_un::sun_path less its NUL)
KILL_DEADLINE = 10.0  # [s] the run script must notice a killed process and stop within this
START_DEADLINE = 20.0  # [s] for the coupled run to get going on a loaded machine


class Failure(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


class Run:
    """scripts/run_case.py with the fakes, its output collected while it runs."""

    def __init__(self, ctx, name, overrides=(), extra=()):
        self.output = ctx.work / name
        shutil.rmtree(self.output, ignore_errors=True)
        coupler_dir = ctx.build / "coupler"
        command = [sys.executable, str(ctx.source / "scripts/run_case.py"), "--build-dir", str(ctx.build),
                   str(ctx.source / CASE), "--output", str(self.output),
                   "--fluid-solver", str(coupler_dir / "fake_fluid"),
                   "--solid-solver", str(coupler_dir / "fake_solid"), *extra]
        for item in overrides:
            command += ["--set", item]
        self.lines = []
        self.lock = threading.Lock()
        self.process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                        text=True, cwd=ctx.work)
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.process.stdout:
            with self.lock:
                self.lines.append(line.rstrip("\n"))

    def text(self):
        with self.lock:
            return "\n".join(self.lines)

    def wait(self, timeout):
        try:
            rc = self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()
            raise Failure(f"run_case.py did not finish within {timeout} s:\n{self.text()}")
        self.reader.join(timeout=5)
        return rc

    def pids(self):
        """{name: pid} from the 'started NAME (pid N)' lines."""
        found = {}
        for line in self.text().splitlines():
            if line.startswith("run_case: started "):
                name, rest = line[len("run_case: started "):].split(" (pid ", 1)
                found[name] = int(rest.split(")", 1)[0])
        return found

    def windows_done(self):
        try:
            with open(self.output / "coupler" / "windows.csv") as f:
                return max(0, sum(1 for _ in f) - 1)
        except FileNotFoundError:
            return 0

    def wait_until(self, predicate, what, timeout=START_DEADLINE):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if predicate():
                return
            if self.process.poll() is not None:
                raise Failure(f"run_case.py ended while waiting for {what}:\n{self.text()}")
            time.sleep(0.02)
        raise Failure(f"timed out after {timeout} s waiting for {what}:\n{self.text()}")


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def read_exchange(path):
    """{(direction, window, field, particle, component): (t, value)} of a fake's exchange.csv."""
    values = {}
    with open(path) as f:
        for row in csv.DictReader(f):
            key = (row["direction"], int(row["window"]), row["field"], int(row["particle"]),
                   int(row["component"]))
            values[key] = (float(row["t"]), float(row["value"]))
    return values


def read_events(path):
    """{event: [t, ...]} of the snapshot/probe rows of a fake's exchange.csv, in order."""
    events = {"snapshot": [], "probe": []}
    with open(path) as f:
        for row in csv.DictReader(f):
            if row["direction"] in events:
                events[row["direction"]].append(float(row["t"]))
    return events


def expect_close(actual, expected, what):
    check(math.isclose(actual, expected, rel_tol=VALUE_TOLERANCE, abs_tol=1e-14),
          f"{what}: got {actual!r}, expected {expected!r}")


# ---- scenarios -------------------------------------------------------------------------------

def scenario_scheme(ctx, scheme):
    run = Run(ctx, scheme, [f"coupling.scheme={scheme}"])
    rc = run.wait(60)
    check(rc == 0, f"{scheme} run failed (rc {rc}):\n{run.text()}")
    fluid = read_exchange(run.output / "fluid" / "exchange.csv")
    solid = read_exchange(run.output / "solid" / "exchange.csv")
    lag = 1 if scheme == "parallel" else 0
    # The fluid's ghost requirements (its defaults: spacing 0.01 m, band depth 3.6 spacings,
    # 2D, lattice origin 0) reach the solid in its Welcome, bit for bit.
    for i, expected in enumerate((0.01, 3.6 * 0.01, 2.0, 0.0, 0.0)):
        got = solid.get(("received", 0, "ghost_requirements", i, 0))
        check(got is not None and got[1] == expected,
              f"ghost requirement {i}: the solid received {got}, the fluid stated {expected!r}")
    for n in range(1, WINDOWS + 1):
        t_begin = (n - 1) * WINDOW
        for i in range(PARTICLES):
            for d in range(2):
                # Solid -> fluid: the fluid's window n starts from the solid state at t_{n-1},
                # bit for bit what the solid sent, and equal to the prescribed motion.
                for field in ("position", "velocity", "acceleration"):
                    got = fluid.get(("received", n, field, i, d))
                    sent = solid.get(("sent", n - 1, field, i, d))
                    check(got is not None and sent is not None,
                          f"window {n}: {field}[{i}][{d}] missing (received {got}, sent {sent})")
                    check(got[1] == sent[1], f"window {n}: {field}[{i}][{d}] changed in transit: "
                                             f"sent {sent[1]!r}, received {got[1]!r}")
                x0 = ORIGIN[d] + (SPACING * i if d == 1 else 0.0)
                t_state = solid[("sent", n - 1, "position", i, d)][0]
                expect_close(t_state, t_begin, f"window {n}: time of the solid state")
                expect_close(fluid[("received", n, "position", i, d)][1], x0 + VELOCITY[d] * t_begin,
                             f"window {n}: position[{i}][{d}]")
                expect_close(fluid[("received", n, "velocity", i, d)][1], VELOCITY[d],
                             f"window {n}: velocity[{i}][{d}]")
                # Fluid -> solid: serial: the forces of window n; parallel: of window n-1.
                got = solid.get(("received", n, "force", i, d))
                sent = fluid.get(("sent", n - lag, "force", i, d))
                check(got is not None and sent is not None, f"window {n}: force[{i}][{d}] missing")
                check(got[1] == sent[1], f"window {n}: force[{i}][{d}] changed in transit: "
                                         f"sent {sent[1]!r}, received {got[1]!r}")
            source = n - lag  # window whose fluid load the solid received
            mean_p = PRESSURE + PRESSURE_RATE * ((source - 0.5) * WINDOW if source > 0 else 0.0)
            expect_close(solid[("received", n, "force", i, 0)][1], mean_p * SPACING,
                         f"window {n}: force[{i}].x ({scheme}: load of window {source})")
            expect_close(solid[("received", n, "pressure", i, 0)][1], mean_p,
                         f"window {n}: pressure[{i}]")
    check(("received", WINDOWS + 1, "position", 0, 0) not in fluid, "more windows than t_end allows")
    # Output cadence of the coupled loop: t_begin and every multiple of the interval, once.
    for side in ("fluid", "solid"):
        events = read_events(run.output / side / "exchange.csv")
        for event, interval in (("snapshot", OUTPUT_INTERVAL), ("probe", PROBE_INTERVAL)):
            expected = [k * interval for k in range(round(WINDOWS * WINDOW / interval) + 1)]
            got = events[event]
            check(len(got) == len(expected) and
                  all(math.isclose(a, b, abs_tol=1e-12) for a, b in zip(got, expected)),
                  f"{side} {event} times {got}, expected {expected}")
    check(run.windows_done() == WINDOWS, f"windows.csv has {run.windows_done()} rows, expected {WINDOWS}")


def scenario_rejected(ctx, override, needle):
    run = Run(ctx, "rejected", [override])
    rc = run.wait(30)
    text = run.text()
    check(rc != 0, f"a mismatched participant was accepted:\n{text}")
    check(needle in text, f"no '{needle}' message:\n{text}")
    check("rejected by the coupler" in text, f"the participant did not report its Reject:\n{text}")


def scenario_oversized_message(ctx):
    """A fluid that sends 100 times the data of the interface in window 3 (a broken peer): the
    coupler refuses the message by name before decoding it, and the run stops."""
    run = Run(ctx, "oversized", ["fluid.oversize_at_window=3"])
    rc = run.wait(30)
    text = run.text()
    check(rc != 0, f"an oversized message was accepted:\n{text}")
    needle = "refused a message of "
    check(needle in text and "from fluid 'fake_fluid' in window 3" in text
          and "an interface of 5 points needs at most" in text,
          f"no '{needle}... from fluid ... in window 3' message:\n{text}")


def scenario_participant_failure(ctx):
    run = Run(ctx, "failure", ["solid.fail_at_window=2"])
    rc = run.wait(30)
    text = run.text()
    check(rc == 1, f"expected exit code 1, got {rc}:\n{text}")
    check("failing in window 2" in text, f"the solid's failure is not shown:\n{text}")
    check("run aborted by the coupler" in text, f"the fluid was not told to abort:\n{text}")


def interface_work(windows):
    """Work of the prescribed load on the piston column after each of `windows` serial windows
    [J/m]: force p_n SPACING on each particle along VELOCITY, p_n the window mean of p(t)."""
    work, total = [], 0.0
    for n in range(1, windows + 1):
        mean_p = PRESSURE + PRESSURE_RATE * (n - 0.5) * WINDOW
        total += PARTICLES * mean_p * SPACING * VELOCITY[0] * WINDOW
        work.append(total)
    return work


def scenario_energy_check(ctx):
    # The fake fluid announces less energy than its prescribed load does on the moving piston:
    # the solid receives energy the fluid does not have. With the check off the run completes
    # and windows.csv holds the interface work of the prescribed data; with it on (the default)
    # the coupler stops the run in the first window whose work exceeds the bound, names the
    # numbers and the cause, and both participants are aborted.
    work = interface_work(WINDOWS)
    factor = 1.0  # the default coupling.energy_factor (kDefaultEnergyFactor)
    bound = 0.5 * (work[3] + work[4]) / factor  # trips between windows 4 and 5
    run = Run(ctx, "energy_off", [f"fluid.available_energy={bound!r}",
                                  "coupling.energy_check=false"])
    rc = run.wait(60)
    check(rc == 0, f"the run with coupling.energy_check = false failed (rc {rc}):\n{run.text()}")
    with open(run.output / "coupler" / "windows.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    check(len(rows) == WINDOWS, f"windows.csv has {len(rows)} rows, expected {WINDOWS}")
    for n, row in enumerate(rows, start=1):
        expect_close(float(row["work_solid"]), work[n - 1], f"window {n}: work on the solid")
        # Constant velocity: the fluid's kinematic prediction is exact, nothing is created.
        check(abs(float(row["energy_created"])) <= 1e-12 * work[n - 1],
              f"window {n}: energy created {row['energy_created']} (exact prediction: 0)")
        expect_close(float(row["energy_ratio"]), work[n - 1] / bound, f"window {n}: ratio")

    run = Run(ctx, "energy_on", [f"fluid.available_energy={bound!r}"])
    rc = run.wait(60)
    text = run.text()
    check(rc == 1, f"expected exit code 1, got {rc}:\n{text}")
    needles = ["coupler: interface energy in window 5 (t = 0.005 s)",
               f"work on the solid {work[4]:.4g} J/m",
               f"the energy the fluid can supply ({bound:.4g} J/m)",
               f"exceeds coupling.energy_factor = {factor:g}: explicit coupling unstable - reduce "
               "coupling.window"]
    for needle in needles:
        check(needle in text, f"the stop message lacks '{needle}':\n{text}")
    for role in ("fluid", "solid"):
        aborted = [line for line in text.splitlines() if line.startswith(f"[fake_{role}] error:")
                   and "run aborted by the coupler: coupler: interface energy in window 5" in line]
        check(aborted, f"fake_{role} was not aborted by the coupler with the message:\n{text}")
    check(run.windows_done() == 5, f"windows.csv has {run.windows_done()} rows, expected 5")


def scenario_silent(ctx, role):
    # The fake stops answering in window 3; the coupler's deadline must name it.
    run = Run(ctx, f"silent_{role}", [f"{role}.stall_at_window=3", "coupling.timeout=3.0",
                                      "coupling.heartbeat_interval=0.25"])
    rc = run.wait(40)
    text = run.text()
    check(rc == 1, f"expected exit code 1, got {rc}:\n{text}")
    last = [l for l in text.splitlines() if l.startswith("run_case: error:")]
    check(last, f"run_case.py did not report a failure:\n{text}")
    message = last[-1]
    check(f"no message from {role} 'fake_{role}'" in message and "window 3" in message,
          f"the failure does not name the silent {role} and window 3: {message}\n{text}")
    check("coupler" in message, f"the coupler's deadline is not what stopped the run: {message}")


def scenario_silent_coupler(ctx):
    # SIGSTOP freezes the coupler: the participants' own deadlines must fire and name it.
    run = Run(ctx, "silent_coupler", ["fluid.work_per_step=0.01", "case.t_end=10.0",
                                      "coupling.timeout=1.5", "coupling.heartbeat_interval=0.25"])
    run.wait_until(lambda: run.windows_done() >= 2, "two coupled windows")
    pid = run.pids()["coupler"]
    os.kill(pid, signal.SIGSTOP)
    try:
        rc = run.wait(30)
    finally:
        if alive(pid):
            os.kill(pid, signal.SIGKILL)
    text = run.text()
    check(rc == 1, f"expected exit code 1, got {rc}:\n{text}")
    check("no message from the coupler" in text, f"no participant named the silent coupler:\n{text}")


def scenario_kill(ctx, target):
    run = Run(ctx, f"kill_{target}", ["fluid.work_per_step=0.01", "case.t_end=10.0"])
    run.wait_until(lambda: run.windows_done() >= 2, "two coupled windows")
    pids = run.pids()
    check(set(pids) == {"coupler", "fake_fluid", "fake_solid"}, f"unexpected processes {pids}")
    killed_at = time.monotonic()
    os.kill(pids[target], signal.SIGKILL)
    rc = run.wait(KILL_DEADLINE + 5)
    elapsed = time.monotonic() - killed_at
    text = run.text()
    check(elapsed < KILL_DEADLINE, f"run_case.py took {elapsed:.1f} s to stop after kill -9 {target}")
    check(rc == 1, f"expected exit code 1, got {rc}:\n{text}")
    check(f"{target} (pid {pids[target]}) was killed by signal 9 (SIGKILL)" in text,
          f"the failure does not name {target}:\n{text}")
    survivors = [name for name, pid in pids.items() if alive(pid)]
    check(not survivors, f"still running after the run script exited: {survivors}")
    print(f"run_case.py exited {elapsed:.2f} s after kill -9 {target}")


def scenario_coupler_lost_by_hand(ctx):
    # Without the run script: the participants themselves notice a killed coupler at once (not
    # at their 30 s deadline), even in the middle of a long window.
    out = ctx.work / "by_hand"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    # The socket lies in a short directory of its own, not in the work directory: that one is
    # under the build directory, wherever the checkout is, and may be longer than a Unix
    # socket path may be.
    socket_dir = Path(tempfile.mkdtemp(prefix="fsi-", dir="/tmp"))
    endpoint = f"ipc://{socket_dir}/coupler.ipc"
    case = str(ctx.source / CASE)
    sets = ["--set", "case.t_end=10.0", "--set", "coupling.window=0.1", "--quiet"]
    coupler = subprocess.Popen([str(ctx.build / "coupler/coupler"), "--bind", endpoint, "--case", case,
                                "--output", str(out / "coupler"), *sets])
    participants = {
        role: subprocess.Popen([str(ctx.build / f"coupler/fake_{role}"), "--case", case, "--coupler",
                                endpoint, "--output", str(out / role), *sets,
                                "--set", f"{role}.work_per_step=0.01"],
                               stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        for role in ("fluid", "solid")}
    try:
        deadline = time.monotonic() + START_DEADLINE
        windows = out / "coupler" / "windows.csv"
        while not (windows.exists() and windows.read_text().count("\n") >= 2):
            check(time.monotonic() < deadline, "the coupled run did not start")
            check(coupler.poll() is None, "the coupler ended early")
            time.sleep(0.02)
        coupler.kill()
        killed_at = time.monotonic()
        for role, process in participants.items():
            try:
                output, _ = process.communicate(timeout=KILL_DEADLINE)
            except subprocess.TimeoutExpired:
                raise Failure(f"fake_{role} still runs {KILL_DEADLINE} s after the coupler was killed")
            check(process.returncode == 1, f"fake_{role} exited with {process.returncode}:\n{output}")
            # What was observed (the local connection closed), not a guess about the process.
            check("the connection to the coupler at ipc://" in output and " closed " in output,
                  f"fake_{role} did not report the lost coupler:\n{output}")
        elapsed = time.monotonic() - killed_at
        check(elapsed < KILL_DEADLINE, f"the participants took {elapsed:.1f} s to notice the lost coupler")
    finally:
        for process in (coupler, *participants.values()):
            if process.poll() is None:
                process.kill()
                process.wait()
        shutil.rmtree(socket_dir, ignore_errors=True)


def scenario_long_ipc_path(ctx):
    # An ipc:// path longer than a Unix socket holds is refused by every program before it
    # binds or connects: exit 2 at once, naming the endpoint, its length, the limit and what
    # to do; nothing is left running and no socket file is made.
    out = ctx.work / "long_ipc"
    shutil.rmtree(out, ignore_errors=True)
    out.mkdir(parents=True)
    socket_dir = Path(tempfile.mkdtemp(prefix="fsi-", dir="/tmp"))
    try:
        path = socket_dir / ("s" * (IPC_PATH_LIMIT + 1 - len(str(socket_dir)) - 1))
        check(len(str(path)) == IPC_PATH_LIMIT + 1, f"test set-up: {len(str(path))} bytes")
        endpoint = f"ipc://{path}"
        case = str(ctx.source / CASE)
        programs = {
            "coupler": [str(ctx.build / "coupler/coupler"), "--bind", endpoint, "--case", case,
                        "--output", str(out / "coupler"), "--quiet"],
            "fluid_solver": [str(ctx.build / "fluid_solver/fluid_solver"), "--case", case,
                             "--coupler", endpoint, "--output", str(out / "fluid"), "--quiet"],
            "run_case.py": [sys.executable, str(ctx.source / "scripts/run_case.py"), case,
                            "--build-dir", str(ctx.build), "--endpoint", endpoint,
                            "--output", str(out / "run"), "--quiet"],
        }
        option = {"coupler": "--bind", "fluid_solver": "--coupler", "run_case.py": "--endpoint"}
        for name, command in programs.items():
            try:
                done = subprocess.run(command, capture_output=True, text=True, timeout=30)
            except subprocess.TimeoutExpired:
                raise Failure(f"{name} with a {IPC_PATH_LIMIT + 1}-byte ipc:// path did not stop")
            text = done.stdout + done.stderr
            check(done.returncode == 2, f"{name}: expected exit code 2, got {done.returncode}:\n{text}")
            for needle in (f"{option[name]} '{endpoint}'", f"{IPC_PATH_LIMIT + 1} bytes long",
                           f"{IPC_PATH_LIMIT} bytes", "shorter path", "tcp://"):
                check(needle in text, f"{name}: '{needle}' missing from:\n{text}")
            check(not path.exists(), f"{name} made the socket file {path}")
    finally:
        shutil.rmtree(socket_dir, ignore_errors=True)


def scenario_sigint(ctx):
    run = Run(ctx, "sigint", ["fluid.work_per_step=0.01", "case.t_end=10.0"])
    run.wait_until(lambda: run.windows_done() >= 2, "two coupled windows")
    pids = run.pids()
    run.process.send_signal(signal.SIGINT)
    rc = run.wait(KILL_DEADLINE + 5)
    text = run.text()
    check(rc == 130, f"expected exit code 130 after SIGINT, got {rc}:\n{text}")
    check("interrupted" in text, f"no 'interrupted' message:\n{text}")
    survivors = [name for name, pid in pids.items() if alive(pid)]
    check(not survivors, f"still running after Ctrl-C: {survivors}")


def scenario_run_script_errors(ctx):
    script = [sys.executable, str(ctx.source / "scripts/run_case.py"), "--build-dir", str(ctx.build)]
    ctx.work.mkdir(parents=True, exist_ok=True)

    def run_script(*args):
        done = subprocess.run([*script, *args], capture_output=True, text=True, cwd=ctx.work,
                              timeout=30)
        return done.returncode, done.stdout + done.stderr

    def expect(args, code, needle):
        rc, out = run_script(*args)
        check(rc == code and needle in out,
              f"run_case.py {' '.join(args)}: expected rc {code} and '{needle}', got rc {rc}:\n{out}")
        return out

    case = str(ctx.source / CASE)
    expect(["missing.toml"], 2, "case file 'missing.toml' not found")
    no_kind = ctx.work / "no_kind.toml"
    no_kind.write_text('[case]\nname = "x"\n')
    expect([str(no_kind)], 2, "case.kind is missing")
    no_case = ctx.work / "no_case.toml"
    no_case.write_text('[fluid]\ndensity = 1000.0\n')
    expect([str(no_case)], 2, "no [case] table")
    bad_toml = ctx.work / "bad.toml"
    bad_toml.write_text('[case\n')
    expect([str(bad_toml)], 2, "invalid TOML")
    expect([case, "--set", "case.kind=plasma"], 2, "--set case.kind = 'plasma'")
    expect([case, "--build-dir", str(ctx.work / "nowhere"), "--set", "case.kind=fluid", "--dry-run"],
           2, "build it with ./fsi build")
    busy = ctx.work / "busy"
    busy.mkdir(exist_ok=True)
    (busy / "old.txt").write_text("x")
    expect([case, "--output", str(busy)], 2, "exists and is not empty")
    expect([case, "--set", "solid.program=abaqus"], 2,
           "--set solid.program = 'abaqus': expected one of \"solid_solver\" | \"fem_solid\"")
    fake = ["--fluid-solver", str(ctx.build / "coupler/fake_fluid"),
            "--solid-solver", str(ctx.build / "coupler/fake_solid")]
    for kind, processes in (("fluid", ["fake_fluid:"]), ("solid", ["fake_solid:"]),
                            ("fsi", ["coupler:", "fake_fluid:", "fake_solid:"])):
        out = expect([case, *fake, "--set", f"case.kind={kind}", "--dry-run"], 0, processes[0])
        started = [line.split()[0] for line in out.splitlines() if line.strip()]
        check(started == processes, f"kind {kind} starts {started}, expected {processes}")


SCENARIOS = {
    "serial": lambda ctx: scenario_scheme(ctx, "serial"),
    "parallel": lambda ctx: scenario_scheme(ctx, "parallel"),
    "version_mismatch": lambda ctx: scenario_rejected(
        ctx, "fluid.protocol_version=99", "protocol version mismatch: fluid 'fake_fluid' speaks "
                                          "protocol version 99 (fsi.v99)"),
    "version_one": lambda ctx: scenario_rejected(
        ctx, "solid.protocol_version=1", "protocol version mismatch: solid 'fake_solid' speaks "
                                         "protocol version 1 (fsi.v1), the coupler speaks "
                                         "version 2 (fsi.v2"),
    "dimension_mismatch": lambda ctx: scenario_rejected(
        ctx, "solid.dim=3", "dimension mismatch: solid 'fake_solid' was built for 3D"),
    "participant_failure": scenario_participant_failure,
    "oversized_message": scenario_oversized_message,
    "energy_check": scenario_energy_check,
    "silent_fluid": lambda ctx: scenario_silent(ctx, "fluid"),
    "silent_solid": lambda ctx: scenario_silent(ctx, "solid"),
    "silent_coupler": scenario_silent_coupler,
    "kill_coupler": lambda ctx: scenario_kill(ctx, "coupler"),
    "kill_fluid": lambda ctx: scenario_kill(ctx, "fake_fluid"),
    "kill_solid": lambda ctx: scenario_kill(ctx, "fake_solid"),
    "sigint": scenario_sigint,
    "coupler_lost_by_hand": scenario_coupler_lost_by_hand,
    "long_ipc_path": scenario_long_ipc_path,
    "run_script_errors": scenario_run_script_errors,
}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", choices=sorted(SCENARIOS))
    parser.add_argument("--build-dir", required=True, type=Path)
    parser.add_argument("--source-dir", required=True, type=Path)
    parser.add_argument("--work-dir", required=True, type=Path)
    args = parser.parse_args()
    ctx = argparse.Namespace(build=args.build_dir.resolve(), source=args.source_dir.resolve(),
                             work=args.work_dir.resolve())
    ctx.work.mkdir(parents=True, exist_ok=True)
    try:
        SCENARIOS[args.scenario](ctx)
    except Failure as e:
        print(f"FAILED {args.scenario}: {e}", file=sys.stderr)
        return 1
    print(f"passed {args.scenario}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
