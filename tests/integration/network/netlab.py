#!/usr/bin/python3
"""A small network laboratory for coupled runs: network namespaces, a bridge, veth pairs, a
delaying TCP relay, and the programs started inside the namespaces. Python standard library
only; needs root and `ip netns`. Used by network_runs.py (the tests) and
scripts/network_figures.py (the figures).

Layout (names carry the pid of the process that made them, so runs can overlap):

    fsinet<pid>b   holds the bridge br0 and one veth end per program (veth_c, veth_f, veth_s)
    fsinet<pid>c   coupler, eth0 = 192.0.2.1/24 (and the relay, if any)
    fsinet<pid>f   fluid,   eth0 = 192.0.2.2/24
    fsinet<pid>s   solid,   eth0 = 192.0.2.3/24

192.0.2.0/24 is TEST-NET-1 (RFC 5737): reserved for documentation and tests, never routed.
Nothing is created in the namespace the tests are started from: deleting the four
namespaces removes every link, and every process left inside them is killed first.
"""

import asyncio
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

PREFIX = "fsinet"
ROLES = ("coupler", "fluid", "solid")
ADDRESS = {"coupler": "192.0.2.1", "fluid": "192.0.2.2", "solid": "192.0.2.3"}
PORT = 5555        # the coupler binds tcp://*:PORT in its namespace
RELAY_PORT = 5600  # the delaying relay listens on 192.0.2.1:RELAY_PORT
COMMAND_TIMEOUT = 20.0  # [s] for any `ip` / `ss` command
SKIP = 77  # CTest SKIP_RETURN_CODE


class Failure(Exception):
    pass


class Skip(Exception):
    pass


def check(condition, message):
    if not condition:
        raise Failure(message)


def ip(*args, check_rc=True):
    """Run `ip ARGS` (bounded in time); returns its stdout."""
    try:
        result = subprocess.run(["ip", *args], capture_output=True, text=True,
                                timeout=COMMAND_TIMEOUT)
    except subprocess.TimeoutExpired:
        raise Failure(f"`ip {' '.join(args)}` did not finish within {COMMAND_TIMEOUT} s")
    if check_rc and result.returncode != 0:
        raise Failure(f"`ip {' '.join(args)}` failed ({result.returncode}): {result.stderr.strip()}")
    return result.stdout


def requirements():
    """Why this machine cannot run the tests (a reason for SKIPPED), or None."""
    if os.geteuid() != 0:
        return "network namespaces need root (run the tests as root)"
    if shutil.which("ip") is None:
        return "the `ip` command (iproute2) is not installed"
    if shutil.which("ss") is None:
        return "the `ss` command (iproute2) is not installed"
    probe = f"{PREFIX}{os.getpid()}p"
    try:
        result = subprocess.run(["ip", "netns", "add", probe], capture_output=True, text=True,
                                timeout=COMMAND_TIMEOUT)
    except (OSError, subprocess.TimeoutExpired) as e:
        return f"`ip netns add` is not usable: {e}"
    if result.returncode != 0:
        return f"`ip netns add` is not usable here: {result.stderr.strip()}"
    subprocess.run(["ip", "netns", "del", probe], capture_output=True, timeout=COMMAND_TIMEOUT)
    return None


def namespace_pids(ns):
    out = ip("netns", "pids", ns, check_rc=False)
    return [int(p) for p in out.split() if p.isdigit()]


def kill_namespace(ns):
    """Kill every process inside the namespace `ns` (all of them were started by us), then
    delete it (its links go with it). Bounded: at most a few seconds."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        pids = namespace_pids(ns)
        for pid in pids:
            try:
                os.kill(pid, sig)
            except ProcessLookupError:
                pass
        deadline = time.monotonic() + 3.0
        while pids and time.monotonic() < deadline:
            pids = [p for p in pids if _alive(p)]
            time.sleep(0.05)
        if not pids:
            break
    ip("netns", "del", ns, check_rc=False)


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:  # a zombie counts as gone
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ", 1)[1][0] != "Z"
    except OSError:
        return False


def remove_leftovers():
    """Namespaces of our prefix whose maker is no longer running (a crashed or killed run)."""
    for line in ip("netns", "list", check_rc=False).splitlines():
        name = line.split()[0] if line.split() else ""
        match = re.fullmatch(PREFIX + r"(\d+)[bcfsp]", name)
        if match and not _alive(int(match.group(1))):
            kill_namespace(name)


class Lab:
    """The namespaces, the bridge and the links; `close()` removes all of it."""

    def __init__(self):
        tag = f"{PREFIX}{os.getpid()}"
        self.ns = {"bridge": tag + "b", "coupler": tag + "c", "fluid": tag + "f",
                   "solid": tag + "s"}
        self.made = []

    def __enter__(self):
        remove_leftovers()
        try:
            for ns in self.ns.values():
                ip("netns", "add", ns)
                self.made.append(ns)
                ip("-n", ns, "link", "set", "lo", "up")
            b = self.ns["bridge"]
            ip("-n", b, "link", "add", "br0", "type", "bridge")
            ip("-n", b, "link", "set", "br0", "up")
            for role in ROLES:
                end = "veth_" + role[0]
                ip("link", "add", end, "netns", b, "type", "veth", "peer", "name", "eth0",
                   "netns", self.ns[role])
                ip("-n", b, "link", "set", end, "master", "br0")
                ip("-n", b, "link", "set", end, "up")
                ip("-n", self.ns[role], "addr", "add", ADDRESS[role] + "/24", "dev", "eth0")
                ip("-n", self.ns[role], "link", "set", "eth0", "up")
            self.wait_reachable()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        for ns in reversed(self.made):
            kill_namespace(ns)
        self.made = []

    def wait_reachable(self, timeout=10.0):
        """Until the bridge forwards: a TCP connect from the fluid's and the solid's namespace to
        a listener in the coupler's (bounded)."""
        deadline = time.monotonic() + timeout
        code = ("import socket,sys\n"
                "s=socket.create_connection((sys.argv[1],int(sys.argv[2])),timeout=1)\n")
        listener = self.popen("coupler", [sys.executable, "-c",
                              "import socket,time\ns=socket.socket()\n"
                              "s.setsockopt(socket.SOL_SOCKET,socket.SO_REUSEADDR,1)\n"
                              f"s.bind(('0.0.0.0',{PORT}))\ns.listen(8)\ns.settimeout(15)\n"
                              "[s.accept() for _ in range(2)]\n"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            for role in ("fluid", "solid"):
                while True:
                    rc = self.run(role, [sys.executable, "-c", code, ADDRESS["coupler"], str(PORT)],
                                  timeout=5).returncode
                    if rc == 0:
                        break
                    check(time.monotonic() < deadline,
                          f"the {role}'s namespace cannot reach the coupler's within {timeout} s")
                    time.sleep(0.2)
        finally:
            listener.kill()
            listener.wait()

    def exec_prefix(self, role):
        return ["ip", "netns", "exec", self.ns[role]]

    def popen(self, role, command, **kwargs):
        return subprocess.Popen(self.exec_prefix(role) + list(command), stdin=subprocess.DEVNULL,
                                start_new_session=True, **kwargs)

    def run(self, role, command, timeout=COMMAND_TIMEOUT):
        try:
            return subprocess.run(self.exec_prefix(role) + list(command), capture_output=True,
                                  text=True, timeout=timeout)
        except subprocess.TimeoutExpired:
            raise Failure(f"`{' '.join(command)}` in the {role}'s namespace did not finish "
                          f"within {timeout} s")

    def kill_connections(self, role, port=PORT):
        """`ss -K` in `role`'s namespace: reset its TCP connections to the coupler's port (or,
        from the coupler's side, those of that local port). Returns how many were reset."""
        if role == "coupler":
            selector = ["sport", "=", f":{port}"]
        else:
            selector = ["dst", ADDRESS["coupler"], "dport", "=", f":{port}"]
        result = self.run(role, ["ss", "-K", "-t", "-n", *selector])
        check(result.returncode == 0, f"ss -K in the {role}'s namespace failed: {result.stderr}")
        lines = [l for l in result.stdout.splitlines() if l.strip() and not l.startswith("State")]
        return len(lines)

    def link(self, role, up):
        ip("-n", self.ns[role], "link", "set", "eth0", "up" if up else "down")


class Proc:
    """A program started in a namespace, its output (stdout + stderr) kept in a file."""

    def __init__(self, lab, role, name, command, log_path, env=None):
        self.name = name
        self.command = list(command)
        self.log_path = Path(log_path)
        self.log_path.parent.mkdir(parents=True, exist_ok=True)
        self.log = open(self.log_path, "w")
        self.started = time.monotonic()
        self.ended = None
        self.process = lab.popen(role, command, stdout=self.log, stderr=subprocess.STDOUT, env=env)

    def text(self):
        try:
            return self.log_path.read_text(errors="replace")
        except FileNotFoundError:
            return ""

    def poll(self):
        rc = self.process.poll()
        if rc is not None and self.ended is None:
            self.ended = time.monotonic()
        return rc

    def wait(self, timeout):
        try:
            rc = self.process.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.stop()
            raise Failure(f"{self.name} did not finish within {timeout:g} s; its output:\n"
                          f"{tail(self.text())}")
        self.poll()
        return rc

    def stop(self):
        if self.process.poll() is None:
            for sig, grace in ((signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
                try:
                    os.killpg(self.process.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    self.process.wait(timeout=grace)
                    break
                except subprocess.TimeoutExpired:
                    continue
        self.log.close()


def tail(text, lines=40):
    return "\n".join(text.splitlines()[-lines:])


# ---- the delaying relay ----------------------------------------------------------------------
# This kernel has no netem qdisc; a relay delays instead. Each chunk read from one side is
# written to the other `delay` seconds after it arrived, in order, both ways (so a round trip
# gains 2 x delay). A reset on either side resets the other (SO_LINGER 0: close sends RST), so a
# broken participant connection reaches the coupler as a broken connection, as it would without
# the relay; an orderly close is passed on as an orderly close.

def _reset(writer):
    sock = writer.get_extra_info("socket")
    if sock is not None:
        try:
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_LINGER, b"\x01\x00\x00\x00\x00\x00\x00\x00")
        except OSError:
            pass
    writer.transport.abort()


async def _pump(reader, writer, other, delay, state):
    queue = asyncio.Queue()

    async def feed():
        try:
            while True:
                data = await reader.read(65536)
                if not data:
                    break
                await queue.put((time.monotonic() + delay, data))
        except (ConnectionResetError, BrokenPipeError, OSError):
            state["reset"] = True
        await queue.put((time.monotonic() + delay, None))

    feeder = asyncio.ensure_future(feed())
    try:
        while True:
            due, data = await queue.get()
            if state.get("reset"):
                break
            wait = due - time.monotonic()
            if wait > 0:
                await asyncio.sleep(wait)
            if data is None:
                break
            writer.write(data)
            await writer.drain()
    except (ConnectionResetError, BrokenPipeError, OSError):
        state["reset"] = True
    finally:
        feeder.cancel()
    if state.get("reset"):
        _reset(writer)
        _reset(other)
    else:
        writer.close()


async def _serve(listen_host, listen_port, target_host, target_port, delay):
    async def handle(client_reader, client_writer):
        try:
            server_reader, server_writer = await asyncio.open_connection(target_host, target_port)
        except OSError:
            _reset(client_writer)
            return
        for w in (client_writer, server_writer):
            w.get_extra_info("socket").setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        state = {}
        await asyncio.gather(_pump(client_reader, server_writer, client_writer, delay, state),
                             _pump(server_reader, client_writer, server_writer, delay, state),
                             return_exceptions=True)

    server = await asyncio.start_server(handle, listen_host, listen_port, reuse_address=True)
    async with server:
        await server.serve_forever()


def relay_main(argv):
    """netlab.py relay LISTEN_HOST LISTEN_PORT TARGET_HOST TARGET_PORT DELAY_MS"""
    listen_host, listen_port, target_host, target_port, delay_ms = argv
    print(f"relay: {listen_host}:{listen_port} -> {target_host}:{target_port}, "
          f"{float(delay_ms):g} ms each way", flush=True)
    try:
        asyncio.run(_serve(listen_host, int(listen_port), target_host, int(target_port),
                           float(delay_ms) / 1000.0))
    except KeyboardInterrupt:
        pass
    return 0


# ---- coupled runs in the namespaces --------------------------------------------------------

class Coupled:
    """coupler, fluid and solid started by scripts/run_case.py --only ROLE, each in its own
    namespace, exactly as a run over three hosts. `relay_ms` (not None): the participants
    connect through the delaying relay in the coupler's namespace."""

    def __init__(self, lab, source, build, case, output, overrides=(), keys=None, relay_ms=None,
                 fluid=None, solid=None, roles=ROLES, env_extra=None):
        self.lab = lab
        self.output = Path(output)
        shutil.rmtree(self.output, ignore_errors=True)
        self.output.mkdir(parents=True)
        env = dict(os.environ)
        env.setdefault("OMP_NUM_THREADS", "1")
        env.update(env_extra or {})
        self.procs = {}
        self.relay = None
        port = PORT
        if relay_ms is not None:
            self.relay = Proc(lab, "coupler", "relay",
                              [sys.executable, str(Path(__file__).resolve()), "relay",
                               ADDRESS["coupler"], str(RELAY_PORT), "127.0.0.1", str(PORT),
                               str(relay_ms)], self.output / "relay.log", env)
            port = RELAY_PORT
        base = [sys.executable, str(Path(source) / "scripts" / "run_case.py"), "--build-dir",
                str(build), str(case), "--output", str(self.output)]
        for item in overrides:
            base += ["--set", item]
        if keys is not None:
            base += ["--keys", str(keys)]
        exes = []
        if fluid:
            exes += ["--fluid-solver", str(fluid)]
        if solid:
            exes += ["--solid-solver", str(solid)]
        for role in roles:
            endpoint = f"tcp://*:{PORT}" if role == "coupler" else \
                f"tcp://{ADDRESS['coupler']}:{port}"
            self.procs[role] = Proc(lab, role, role,
                                    base + exes + ["--only", role, "--endpoint", endpoint],
                                    self.output / f"{role}.log", env)
        if self.relay is not None:
            self.wait_relay()

    def wait_relay(self, timeout=10.0):
        deadline = time.monotonic() + timeout
        while "relay:" not in self.relay.text():
            check(self.relay.poll() is None, f"the relay exited: {self.relay.text()}")
            check(time.monotonic() < deadline, "the relay did not start within 10 s")
            time.sleep(0.05)

    def windows_done(self):
        try:
            with open(self.output / "coupler" / "windows.csv") as f:
                return max(0, sum(1 for _ in f) - 1)
        except FileNotFoundError:
            return 0

    def wait_windows(self, count, timeout):
        deadline = time.monotonic() + timeout
        while self.windows_done() < count:
            for proc in self.procs.values():
                check(proc.poll() is None, f"{proc.name} ended (rc {proc.poll()}) before window "
                                           f"{count}:\n{tail(proc.text())}")
            check(time.monotonic() < deadline, f"window {count} not reached within {timeout} s "
                                               f"({self.windows_done()} done)")
            time.sleep(0.02)

    def wait(self, timeout):
        """Wait for all three; returns {role: rc}."""
        deadline = time.monotonic() + timeout
        codes = {}
        for role, proc in self.procs.items():
            codes[role] = proc.wait(max(0.1, deadline - time.monotonic()))
        return codes

    def expect_success(self, timeout):
        codes = self.wait(timeout)
        check(all(rc == 0 for rc in codes.values()),
              f"run in {self.output} failed: {codes}\n" +
              "\n".join(f"--- {r}:\n{tail(p.text())}" for r, p in self.procs.items()))

    def text(self, role):
        return self.procs[role].text()

    def close(self):
        for proc in self.procs.values():
            proc.stop()
        if self.relay is not None:
            self.relay.stop()


def make_keys(build, directory):
    directory = Path(directory)
    shutil.rmtree(directory, ignore_errors=True)
    result = subprocess.run([str(Path(build) / "coupler" / "fsi_keys"), str(directory)],
                            capture_output=True, text=True, timeout=30)
    check(result.returncode == 0, f"fsi_keys failed: {result.stdout}{result.stderr}")
    return directory


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "relay":
        sys.exit(relay_main(sys.argv[2:]))
    print(__doc__)
    sys.exit(2)
