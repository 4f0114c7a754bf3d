#!/usr/bin/python3
"""Run one case: start exactly the processes its kind needs, supervise them, stop them together.

    run_case.py --build-dir BUILD CASE.toml [--output DIR] [--set key=value]... [--force] [--quiet]

case.kind (after any --set case.kind=...) decides what runs:
    fluid -> BUILD/fluid_solver/fluid_solver            writes into DIR
    solid -> BUILD/solid_solver/solid_solver            writes into DIR
             (solid.program = "fem_solid": BUILD/fem_solid/fem_solid, the finite-element solid,
             here and in an fsi run)
    fsi   -> BUILD/coupler/coupler + fluid_solver + solid_solver, connected over a private
             ipc:// endpoint; they write into DIR/coupler, DIR/fluid and DIR/solid

The output directory (default output/<case stem>) is checked once here: refused if it exists
and is not empty, unless --force; the programs are then started with --force. Every line a
program prints is shown prefixed with its name and kept in DIR/run.log. If a program fails or
is killed, the others are stopped (SIGTERM, then SIGKILL after a grace period) and this script
exits non-zero naming it and its last message. Ctrl-C stops everything the same way.

Exit codes: 0 success, 1 a program failed, 2 usage or case-file error, 130 interrupted.
"""

import argparse
import ctypes
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from pathlib import Path

KINDS = ("fluid", "solid", "fsi")
SOLID_PROGRAMS = ("solid_solver", "fem_solid")  # solid.program: the solid executable
GRACE_SECONDS = 5.0  # after SIGINT/SIGTERM, a program gets this long before SIGKILL
POLL_SECONDS = 0.05  # supervision cadence
SETTLE_SECONDS = 2.0  # after a failure, the others get this long to stop by themselves
IPC_PATH_LIMIT = 107  # longest ipc:// path: sockaddr_un::sun_path (108 bytes) less its NUL

_stop_signal = None  # set by the signal handler: the signal that asked us to stop


class UsageError(Exception):
    """A problem with the command line or the case file: exit code 2."""


_output_lock = threading.Lock()  # one writer at a time: our stdout/stderr and run.log


def emit(line, log=None, stream=None, show=True):
    """Print a line and append it to the run log. A closed stdout (e.g. `| head`) must not stop
    the supervision: the children are still drained into the log."""
    with _output_lock:
        if show:
            try:
                print(line, file=stream or sys.stdout, flush=True)
            except (OSError, ValueError):
                pass
        if log is not None:
            log.write(line + "\n")
            log.flush()


def say(message, log=None, quiet=False):
    emit(f"run_case: {message}", log, show=not quiet)


def error(message, log=None):
    emit(f"run_case: error: {message}", log, stream=sys.stderr)


def parse_arguments(argv):
    parser = argparse.ArgumentParser(
        prog="run_case.py",
        description="Run a case: the solver(s) its case.kind needs, supervised together.",
    )
    parser.add_argument("case", metavar="CASE.toml", help="case file")
    parser.add_argument("--build-dir", required=True, metavar="BUILD",
                        help="CMake build directory holding the executables")
    parser.add_argument("--output", metavar="DIR", help="output directory (default output/<case stem>)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", dest="overrides",
                        help="override a case-file value (TOML syntax), repeatable")
    parser.add_argument("--force", action="store_true", help="write into a non-empty output directory")
    parser.add_argument("--quiet", action="store_true", help="no progress lines")
    parser.add_argument("--fluid-solver", metavar="PATH", help="use this fluid executable instead")
    parser.add_argument("--solid-solver", metavar="PATH", help="use this solid executable instead")
    parser.add_argument("--coupler", metavar="PATH", help="use this coupler executable instead")
    parser.add_argument("--endpoint", metavar="ENDPOINT",
                        help="coupler endpoint for fsi runs (default: a private ipc:// socket)")
    parser.add_argument("--only", choices=("coupler", "fluid", "solid"),
                        help="fsi runs over several hosts: start only this program (with "
                             "--endpoint: the coupler binds it, a participant connects to it); "
                             "it writes into DIR/<program>")
    parser.add_argument("--keys", metavar="DIR",
                        help="CURVE keys (./fsi keys DIR) for a tcp:// endpoint: encrypted, and "
                             "only the listed keys are accepted, each for its own role")
    parser.add_argument("--record", metavar="FILE",
                        help="fsi runs: the coupler writes every message to and from the solid "
                             "to FILE (replay it against a solid alone: fsi_conform --replay FILE)")
    parser.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    parser.add_argument("--restart", metavar="DIR",
                        help="continue the fsi run whose output is in DIR from its last complete "
                             "checkpoint (coupling.checkpoint_interval); the outputs continue there")
    return parser.parse_args(argv)


def parse_override(text):
    """'case.kind=fsi' -> ('case.kind', 'fsi'); the value in TOML syntax or a bare word."""
    if "=" not in text:
        raise UsageError(f"--set {text}: expected KEY=VALUE (e.g. --set fluid.density=998)")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key:
        raise UsageError(f"--set {text}: empty key")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw.strip()
    return key, value


def load_case(case_file):
    """The parsed case file (a clear UsageError if it cannot be read)."""
    try:
        with open(case_file, "rb") as f:
            return tomllib.load(f)
    except FileNotFoundError:
        raise UsageError(f"case file '{case_file}' not found")
    except IsADirectoryError:
        raise UsageError(f"case file '{case_file}' is a directory")
    except tomllib.TOMLDecodeError as e:
        raise UsageError(f"{case_file}: invalid TOML: {e}")


def read_solid_program(case_file, document, overrides):
    """solid.program after the overrides: which solid executable runs the [solid] part."""
    solid = document.get("solid")
    program = solid.get("program", "solid_solver") if isinstance(solid, dict) else "solid_solver"
    source = f"{case_file}: solid.program"
    for text in overrides:
        key, value = parse_override(text)
        if key == "solid.program":
            program, source = value, "--set solid.program"
    if program not in SOLID_PROGRAMS:
        expected = " | ".join(f'"{k}"' for k in SOLID_PROGRAMS)
        raise UsageError(f"{source} = {program!r}: expected one of {expected}")
    return program


def read_kind(case_file, document, overrides):
    """case.kind of the case file after the overrides, validated."""
    kind = document.get("case", {}).get("kind") if isinstance(document.get("case"), dict) else None
    source = f"{case_file}: case.kind"
    for text in overrides:
        key, value = parse_override(text)
        if key == "case.kind":
            kind, source = value, f"--set case.kind"
    expected = " | ".join(f'"{k}"' for k in KINDS)
    if "case" not in document and kind is None:
        raise UsageError(f"{case_file}: no [case] table; every case needs [case] with "
                         f"kind = {expected}")
    if kind is None:
        raise UsageError(f"{case_file}: case.kind is missing: expected one of {expected}")
    if kind not in KINDS:
        raise UsageError(f"{source} = {kind!r}: expected one of {expected}")
    return kind


def check_output_directory(directory, force):
    if directory.exists():
        if not directory.is_dir():
            raise UsageError(f"output directory '{directory}' exists and is not a directory")
        if not force and any(directory.iterdir()):
            raise UsageError(f"output directory '{directory}' exists and is not empty; use "
                             f"--force to overwrite it or choose another --output")


def check_restart(args, kind):
    """The output directory of a restart (--restart DIR), checked: an fsi run with a complete
    checkpoint (DIR/coupler/checkpoint/complete.toml). The programs check the rest."""
    output = Path(args.restart)
    if args.output and Path(args.output).resolve() != output.resolve():
        raise UsageError(f"--restart {output} continues the outputs in that directory; "
                         f"--output {args.output} must be the same or omitted")
    if kind != "fsi":
        raise UsageError(f"--restart: only coupled (fsi) runs write checkpoints, this case is "
                         f"kind = \"{kind}\"")
    index = output / "coupler" / "checkpoint" / "complete.toml"
    if not index.is_file():
        raise UsageError(f"--restart {output}: no complete checkpoint ({index} does not exist; "
                         f"the run wrote none: coupling.checkpoint_interval = 0, or it stopped "
                         f"before its first checkpoint was complete)")
    return output


def find_executable(path, what):
    path = Path(path)
    if not path.is_file() or not os.access(path, os.X_OK):
        raise UsageError(f"{what} executable '{path}' not found; build it with ./fsi build")
    return path


def check_ipc_path_length(endpoint, what):
    """A UsageError if endpoint is ipc:// with a path longer than a Unix socket holds (the
    programs check the same up front, core/base/src/endpoint.cpp)."""
    if not endpoint.startswith("ipc://"):
        return
    length = len(endpoint[len("ipc://"):].encode())
    if length > IPC_PATH_LIMIT:
        raise UsageError(f"{what} '{endpoint}': its socket path is {length} bytes long, more "
                         f"than the {IPC_PATH_LIMIT} bytes a Unix socket path may have; use a "
                         f"shorter path (e.g. ipc:///tmp/NAME/coupler.ipc) or a tcp:// endpoint")


def private_endpoint():
    """A unique ipc:// endpoint in a fresh temporary directory (removed after the run)."""
    directory = tempfile.mkdtemp(prefix="fsi-run-")
    socket_path = os.path.join(directory, "coupler.ipc")
    if len(socket_path) > IPC_PATH_LIMIT:
        os.rmdir(directory)
        directory = tempfile.mkdtemp(prefix="fsi-", dir="/tmp")
        socket_path = os.path.join(directory, "coupler.ipc")
    return f"ipc://{socket_path}", directory


def plan(args):
    """The list of (name, command) to start, and the endpoint directory to clean up."""
    case_file = Path(args.case)
    if not case_file.is_file():
        raise UsageError(f"case file '{case_file}' not found")
    document = load_case(case_file)
    kind = read_kind(case_file, document, args.overrides)
    solid_program = read_solid_program(case_file, document, args.overrides)
    output = Path(args.output) if args.output else Path("output") / case_file.stem
    if args.only and kind != "fsi":
        raise UsageError(f"--only {args.only}: only fsi runs have several programs; this case "
                         f"is case.kind = \"{kind}\"")
    if args.only and args.only != "coupler" and not args.endpoint:
        raise UsageError(f"--only {args.only} needs --endpoint tcp://COUPLER_HOST:PORT (where "
                         f"the coupler listens)")
    if args.endpoint:
        check_ipc_path_length(args.endpoint, "--endpoint")
    if args.keys and not (args.endpoint or "").startswith("tcp://"):
        raise UsageError("--keys applies to a tcp:// --endpoint only (ipc:// runs stay on one "
                         "machine and are not encrypted)")
    if args.restart:
        output = check_restart(args, kind)
    elif args.only:
        check_output_directory(output / args.only, args.force)
    else:
        check_output_directory(output, args.force)
    build = Path(args.build_dir)
    common = []
    for text in args.overrides:
        parse_override(text)  # validated once here with a clear message
        common += ["--set", text]
    if args.quiet:
        common.append("--quiet")

    def solver(role):
        override = args.fluid_solver if role == "fluid" else args.solid_solver
        if override:
            return find_executable(override, f"{role} solver")
        name = "fluid_solver" if role == "fluid" else solid_program
        path = build / name / name
        if name == "fem_solid" and not path.is_file():
            raise UsageError(f"{case_file}: solid.program = \"fem_solid\", but {path} is not "
                             f"built: it needs deal.II (Debian libdeal.ii-dev; ./fsi setup "
                             f"installs it) and the CMake option FSI_BUILD_FEM=ON (the default)")
        return find_executable(path, f"{role} solver")

    commands = []
    endpoint_dir = None
    if kind in ("fluid", "solid"):
        exe = solver(kind)
        commands.append((exe.name, [str(exe), "--case", str(case_file), "--output", str(output),
                                    "--force", *common]))
    else:
        wanted = (args.only,) if args.only else ("coupler", "fluid", "solid")
        coupler = (find_executable(args.coupler or build / "coupler" / "coupler", "coupler")
                   if "coupler" in wanted else Path("coupler"))
        fluid = solver("fluid") if "fluid" in wanted else Path("fluid_solver")
        solid = solver("solid") if "solid" in wanted else Path(solid_program)
        if args.endpoint:
            endpoint = args.endpoint
        else:
            endpoint, endpoint_dir = private_endpoint()
        connect = endpoint.replace("tcp://*:", "tcp://127.0.0.1:")
        def restart(program):
            return ["--restart", str(output / program)] if args.restart else []

        keys = ["--keys", args.keys] if args.keys else []

        commands.append((coupler.name, [str(coupler), "--bind", endpoint, "--case", str(case_file),
                                        "--output", str(output / "coupler"), "--force",
                                        *restart("coupler"), *keys,
                                        *(["--record", args.record] if args.record else []),
                                        *common]))
        for role, exe in (("fluid", fluid), ("solid", solid)):
            commands.append((exe.name, [str(exe), "--case", str(case_file), "--output",
                                        str(output / role), "--force", "--coupler", connect,
                                        *restart(role), *keys, *common]))
        if args.only:
            index = {"coupler": 0, "fluid": 1, "solid": 2}[args.only]
            commands = [commands[index]]
    names = [name for name, _ in commands]
    if len(set(names)) != len(names):  # the same executable twice: keep the names apart
        commands = [(f"{name}#{i}", cmd) for i, (name, cmd) in enumerate(commands)]
    return kind, output, commands, endpoint_dir


def _load_prctl():
    # Resolved once, before any thread exists: nothing may be loaded between fork and exec.
    try:
        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


_PRCTL = _load_prctl()
_PR_SET_PDEATHSIG = 1


def _die_with_parent():
    """In the child: get SIGTERM if this script dies (Linux), so nothing is left behind."""
    if _PRCTL is not None:
        _PRCTL(_PR_SET_PDEATHSIG, int(signal.SIGTERM))


class Child:
    def __init__(self, name, command, sink):
        self.name = name
        self.command = command
        self.last_message = ""
        self.returncode = None
        self.process = subprocess.Popen(
            command, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
            text=True, errors="replace", bufsize=1, start_new_session=True,
            preexec_fn=_die_with_parent)
        self.reader = threading.Thread(target=self._read, args=(sink,), daemon=True)

    def start_reading(self):
        self.reader.start()

    def _read(self, sink):
        for line in iter(self.process.stdout.readline, ""):
            text = line.rstrip("\n")
            if text.strip():
                self.last_message = text.strip()
                # Programs already prefixing their lines with their own name are not stuttered.
                sink(text if text.startswith(f"[{self.name}] ") else f"[{self.name}] {text}")
        self.process.stdout.close()

    def poll(self):
        if self.returncode is None:
            self.returncode = self.process.poll()
        return self.returncode

    def signal(self, signum):
        if self.poll() is None:
            try:
                self.process.send_signal(signum)
            except ProcessLookupError:
                pass

    def describe_exit(self):
        rc = self.returncode
        if rc is not None and rc < 0:
            try:
                signame = signal.Signals(-rc).name
            except ValueError:
                signame = f"signal {-rc}"
            return f"was killed by signal {-rc} ({signame})"
        return f"exited with code {rc}"


def stop_all(children, signum, log):
    """Signal every running child, wait up to the grace period, then SIGKILL the rest."""
    running = [c for c in children if c.poll() is None]
    for child in running:
        child.signal(signum)
    deadline = time.monotonic() + GRACE_SECONDS
    while time.monotonic() < deadline and any(c.poll() is None for c in running):
        time.sleep(POLL_SECONDS)
    for child in running:
        if child.poll() is None:
            say(f"{child.name} did not stop within {GRACE_SECONDS:g} s: killing it", log)
            child.signal(signal.SIGKILL)
            child.process.wait()
            child.poll()
    return [c.name for c in running]


def root_cause(failed):
    """Of the children that failed, the one to blame: killed by a signal first (the others
    usually fail because it vanished), then one that refused its input (exit code 2: a bad case
    or checkpoint; the others fail because it gave up), else the first one seen to fail."""
    killed = [c for c in failed if c.returncode is not None and c.returncode < 0]
    refused = [c for c in failed if c.returncode == 2]
    return (killed or refused or failed)[0]


def supervise(children, log):
    """Wait for all children. Returns (exit code, failed child or None)."""
    failed = []  # in the order their failure was seen
    while True:
        if _stop_signal is not None:
            name = signal.Signals(_stop_signal).name
            say(f"{name} received: stopping " + ", ".join(c.name for c in children if c.poll() is None),
                log)
            stop_all(children, signal.SIGINT, log)
            return 130, None
        for child in children:
            rc = child.poll()
            if rc is not None and rc != 0 and child not in failed:
                failed.append(child)
        if failed:
            # The others usually stop by themselves within moments (the coupler propagates an
            # Abort): give them that chance, so that their own last words are shown, then stop
            # whoever is left.
            deadline = time.monotonic() + SETTLE_SECONDS
            while time.monotonic() < deadline and any(c.poll() is None for c in children):
                time.sleep(POLL_SECONDS)
            failed += [c for c in children if c.poll() not in (None, 0) and c not in failed]
            stopped = stop_all(children, signal.SIGTERM, log)
            if stopped:
                say("stopped " + ", ".join(stopped), log)
            cause = root_cause(failed)
            return (2 if cause.returncode == 2 else 1), cause
        if all(c.poll() == 0 for c in children):
            return 0, None
        time.sleep(POLL_SECONDS)


def _on_signal(signum, _frame):
    global _stop_signal
    _stop_signal = signum


def main(argv):
    args = parse_arguments(argv)
    try:
        kind, output, commands, endpoint_dir = plan(args)
    except UsageError as e:
        error(str(e))
        return 2
    if args.dry_run:
        for name, command in commands:
            print(f"{name}: {' '.join(command)}")
        if endpoint_dir:
            os.rmdir(endpoint_dir)
        return 0

    output.mkdir(parents=True, exist_ok=True)
    log = open(output / "run.log", "a", encoding="utf-8")

    def sink(line):
        emit(line, log)

    signal.signal(signal.SIGINT, _on_signal)
    signal.signal(signal.SIGTERM, _on_signal)
    if kind == "fsi" and "OMP_WAIT_POLICY" not in os.environ:
        # The participants take turns (a window each), so an OpenMP thread of the waiting one
        # must sleep, not spin on a core the other needs: passive waiting made the plate 5x
        # faster on 2 cores beside another job (docs/performance.md). Set the variable to
        # choose otherwise.
        os.environ["OMP_WAIT_POLICY"] = "passive"
    children = []
    try:
        for name, command in commands:
            children.append(Child(name, command, sink))
            say(f"started {name} (pid {children[-1].process.pid}): {' '.join(command)}", log,
                args.quiet)
        # Readers start once every child exists: no thread runs while a child is forked.
        for child in children:
            child.start_reading()
        code, failed = supervise(children, log)
    except OSError as e:
        error(f"cannot start {commands[len(children)][0]}: {e}", log)
        stop_all(children, signal.SIGTERM, log)
        code, failed = 1, None
    finally:
        for child in children:
            if child.reader.is_alive():
                child.reader.join(timeout=2.0)
        if endpoint_dir:
            for entry in Path(endpoint_dir).glob("*"):
                entry.unlink(missing_ok=True)
            os.rmdir(endpoint_dir)

    if failed is not None:
        last = f"; last message: {failed.last_message}" if failed.last_message else ""
        error(f"{failed.name} (pid {failed.process.pid}) {failed.describe_exit()}{last}", log)
    elif code == 130:
        error("interrupted", log)
    else:
        say(f"{kind} run finished; output in {output}", log, args.quiet)
    log.close()
    return code


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
