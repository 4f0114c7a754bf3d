#!/usr/bin/python3
"""Integration tests of coupled runs over a real (virtual) network: coupler, fluid and solid
each in its own network namespace, joined by a bridge (tests/integration/network/netlab.py).
One scenario per invocation (one CTest each, tests/network.cmake):

    network_runs.py SCENARIO --build-dir BUILD --source-dir SRC --work-dir DIR

Needs root and `ip netns`; otherwise it prints "SKIPPED: <reason>" and exits 77 (CTest SKIP).
Every wait is a poll with a deadline; everything made (namespaces, links, processes) is
removed in a `finally`, also on failure or Ctrl-C. docs/network.md.
"""

import argparse
import csv
import os
import random
import shutil
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import netlab  # noqa: E402
from netlab import ADDRESS, PORT, Coupled, Failure, Lab, Proc, check, tail  # noqa: E402

PLATE = "cases/dam_break_elastic_plate.toml"
PLATE_SHORT = ["case.t_end=0.02"]
FAKES = "tests/integration/network/fake_network.toml"
FAKE_WINDOWS = 100
RUN_DEADLINE = 120.0   # [s] any single coupled run (a plate run to 0.02 s takes ~6 s alone)
EXIT_DEADLINE = 30.0   # [s] a refused participant must have exited by then


class Context:
    def __init__(self, args):
        self.build = Path(args.build_dir).resolve()
        self.source = Path(args.source_dir).resolve()
        self.work = Path(args.work_dir).resolve()
        self.lab = None

    def coupled(self, name, case, overrides=(), fakes=False, **kwargs):
        if fakes:
            kwargs.setdefault("fluid", self.build / "coupler" / "fake_fluid")
            kwargs.setdefault("solid", self.build / "coupler" / "fake_solid")
        return Coupled(self.lab, self.source, self.build, self.source / case, self.work / name,
                       overrides, **kwargs)

    def local_plate(self, name, overrides=PLATE_SHORT):
        """The plate scene through scripts/run_case.py's default (private ipc://), here."""
        output = self.work / name
        shutil.rmtree(output, ignore_errors=True)
        env = dict(os.environ, OMP_NUM_THREADS="1")
        command = [sys.executable, str(self.source / "scripts" / "run_case.py"), "--build-dir",
                   str(self.build), str(self.source / PLATE), "--output", str(output), "--quiet"]
        for item in overrides:
            command += ["--set", item]
        try:
            result = subprocess.run(command, capture_output=True, text=True, env=env,
                                    timeout=RUN_DEADLINE)
        except subprocess.TimeoutExpired:
            raise Failure(f"the local plate run did not finish within {RUN_DEADLINE} s")
        check(result.returncode == 0, f"the local plate run failed:\n{result.stdout}{result.stderr}")
        return output


# ---- comparisons -----------------------------------------------------------------------------

def same_bytes(a, b, what):
    da, db = Path(a).read_bytes(), Path(b).read_bytes()
    if da != db:
        at = next((i for i in range(min(len(da), len(db))) if da[i] != db[i]), min(len(da), len(db)))
        line = da[:at].count(b"\n") + 1
        raise Failure(f"{what}: {a} and {b} differ (sizes {len(da)} / {len(db)}, first difference "
                      f"at byte {at}, line {line})")


def same_windows(a, b):
    """windows.csv equal in every column but the wall-time ones (*wall*)."""
    def rows(path):
        with open(path) as f:
            reader = csv.reader(f)
            header = next(reader)
            keep = [i for i, name in enumerate(header) if "wall" not in name]
            return [header[i] for i in keep], [[row[i] for i in keep] for row in reader]
    ha, ra = rows(a)
    hb, rb = rows(b)
    check(ha == hb, f"windows.csv columns differ: {ha} / {hb}")
    check(len(ra) == len(rb), f"windows.csv: {len(ra)} rows in {a}, {len(rb)} in {b}")
    for n, (x, y) in enumerate(zip(ra, rb), start=1):
        check(x == y, f"windows.csv row {n} differs (wall columns excluded):\n{x}\n{y}")
    return len(ra)


def same_h5(a, b):
    """Every dataset (and attribute) of two HDF5 files bit for bit. Returns the dataset count."""
    import h5py
    import numpy as np
    count = 0
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        names_a, names_b = [], []
        fa.visit(names_a.append)
        fb.visit(names_b.append)
        check(sorted(names_a) == sorted(names_b), f"{a} and {b} hold different objects")
        for name in names_a:
            oa, ob = fa[name], fb[name]
            for key in oa.attrs:
                va, vb = np.asarray(oa.attrs[key]), np.asarray(ob.attrs.get(key))
                check(va.dtype == vb.dtype and va.tobytes() == vb.tobytes(),
                      f"{a}: attribute {name}@{key} differs")
            if isinstance(oa, h5py.Dataset):
                da, db = oa[()], ob[()]
                da, db = np.asarray(da), np.asarray(db)
                check(da.dtype == db.dtype and da.shape == db.shape and da.tobytes() == db.tobytes(),
                      f"dataset {name} differs between {a} and {b}")
                count += 1
    return count


def same_plate(a, b):
    """The plate scene's outputs in run directories a and b, bit for bit."""
    datasets = 0
    for side in ("fluid", "solid"):
        same_bytes(a / side / "probes.csv", b / side / "probes.csv", f"{side} probes.csv")
        datasets += same_h5(a / side / f"{side}.h5", b / side / f"{side}.h5")
    windows = same_windows(a / "coupler" / "windows.csv", b / "coupler" / "windows.csv")
    print(f"bit-identical: probes.csv (fluid, solid), {datasets} HDF5 datasets, {windows} windows")


def same_exchange(a, b):
    for side in ("fluid", "solid"):
        same_bytes(a / side / "exchange.csv", b / side / "exchange.csv", f"{side} exchange.csv")


def readable_outputs(run):
    """probes.csv parses (every row as long as the header), the .h5 files open and read."""
    import h5py
    for side in ("fluid", "solid"):
        with open(run / side / "probes.csv") as f:
            rows = list(csv.reader(f))
        check(len(rows) >= 2, f"{side} probes.csv has no data rows")
        check(all(len(r) == len(rows[0]) for r in rows), f"{side} probes.csv has a cut row")
        for value in rows[-1]:
            float(value)
        with h5py.File(run / side / f"{side}.h5", "r") as f:
            names = []
            f.visit(names.append)
            for name in names:
                if isinstance(f[name], h5py.Dataset):
                    f[name][()]
            check(names, f"{side}.h5 is empty")
    print("outputs readable: probes.csv of both sides, both .h5 files")


# ---- scenarios -------------------------------------------------------------------------------

def scenario_curve_bit_identical(ctx):
    keys = netlab.make_keys(ctx.build, ctx.work / "keys")
    local = ctx.local_plate("local")
    run = ctx.coupled("curve", PLATE, PLATE_SHORT, keys=keys)
    try:
        run.expect_success(RUN_DEADLINE)
    finally:
        run.close()
    log = run.text("coupler")
    check("refused" not in log, f"the coupler refused something:\n{tail(log)}")
    same_plate(local, run.output)


def scenario_refused_keys(ctx):
    keys = netlab.make_keys(ctx.build, ctx.work / "keys")
    # A stranger: a fluid key pair the coupler does not list (it knows the coupler's key).
    other = netlab.make_keys(ctx.build, ctx.work / "other_keys")
    stranger = ctx.work / "stranger_keys"
    shutil.rmtree(stranger, ignore_errors=True)
    stranger.mkdir()
    shutil.copy(keys / "coupler.public", stranger)
    for suffix in ("public", "secret"):
        shutil.copy(other / f"fluid.{suffix}", stranger / f"fluid.{suffix}")
    # An impostor: the fluid's real key pair, presented by a solid.
    impostor = ctx.work / "impostor_keys"
    shutil.rmtree(impostor, ignore_errors=True)
    impostor.mkdir()
    shutil.copy(keys / "coupler.public", impostor)
    for suffix in ("public", "secret"):
        shutil.copy(keys / f"fluid.{suffix}", impostor / f"solid.{suffix}")
    for directory in (stranger, impostor):
        os.chmod(directory / ("fluid.secret" if directory == stranger else "solid.secret"), 0o600)

    run = ctx.coupled("refused", FAKES, fakes=True, keys=keys, roles=("coupler",))
    case = str(ctx.source / FAKES)
    endpoint = f"tcp://{ADDRESS['coupler']}:{PORT}"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    bad = []
    try:
        for role, exe, key_dir in (("fluid", "fake_fluid", stranger), ("solid", "fake_solid", impostor)):
            proc = Proc(ctx.lab, role, f"{exe} ({key_dir.name})",
                        [str(ctx.build / "coupler" / exe), "--case", case, "--coupler", endpoint,
                         "--keys", str(key_dir), "--output", str(run.output / f"bad_{role}"),
                         "--force", "--quiet"], run.output / f"bad_{role}.log", env)
            bad.append(proc)
            rc = proc.wait(EXIT_DEADLINE)
            print(f"{proc.name}: exit {rc} after {proc.ended - proc.started:.2f} s: "
                  f"{tail(proc.text(), 2)}")
            check(rc == 1, f"{proc.name} should exit 1, got {rc}:\n{proc.text()}")
            check(run.procs["coupler"].poll() is None,
                  f"the coupler stopped after {proc.name}:\n{run.text('coupler')}")
        check("refused this participant's CURVE key" in bad[0].text(),
              f"the stranger's message does not say its key was refused:\n{bad[0].text()}")
        check("rejected by the coupler" in bad[1].text() and "connected with the fluid's key"
              in bad[1].text(), f"the impostor's message does not name the fluid's key:\n"
              f"{bad[1].text()}")
        stranger_key = (stranger / "fluid.public").read_text().strip()
        log = run.text("coupler")
        check(f"refused a connection from {ADDRESS['fluid']}" in log and stranger_key in log,
              f"the coupler does not log the stranger's address and key ({stranger_key}):\n{log}")
        # The real participants still get their run.
        for role in ("fluid", "solid"):
            exe = ctx.build / "coupler" / f"fake_{role}"
            command = [sys.executable, str(ctx.source / "scripts" / "run_case.py"), "--build-dir",
                       str(ctx.build), case, "--output", str(run.output), "--quiet",
                       "--fluid-solver", str(ctx.build / "coupler" / "fake_fluid"),
                       "--solid-solver", str(ctx.build / "coupler" / "fake_solid"),
                       "--keys", str(keys), "--only", role, "--endpoint", endpoint]
            run.procs[role] = Proc(ctx.lab, role, role, command, run.output / f"{role}.log", env)
        run.expect_success(RUN_DEADLINE)
        check(run.windows_done() == FAKE_WINDOWS, f"{run.windows_done()} windows, expected "
                                                  f"{FAKE_WINDOWS}")
        print(f"the real participants finished all {FAKE_WINDOWS} windows")
    finally:
        for proc in bad:
            proc.stop()
        run.close()


# ---- raw ZMTP 3.0 client (NULL mechanism) ----------------------------------------------------

def zmtp_greeting():
    return (b"\xff" + b"\x00" * 8 + b"\x7f" + b"\x03\x00" + b"NULL".ljust(20, b"\x00") +
            b"\x00" + b"\x00" * 31)


def zmtp_frame(body, command=False, more=False):
    flags = (0x04 if command else 0) | (0x01 if more else 0)
    if len(body) > 255:
        return bytes([flags | 0x02]) + struct.pack(">Q", len(body)) + body
    return bytes([flags, len(body)]) + body


def zmtp_ready(socket_type=b"DEALER"):
    prop = bytes([len(b"Socket-Type")]) + b"Socket-Type" + struct.pack(">I", len(socket_type)) + \
        socket_type
    return zmtp_frame(b"\x05READY" + prop, command=True)


def varint(value):
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def field(number, wire, payload):
    key = varint((number << 3) | wire)
    if wire == 0:
        return key + varint(payload)
    return key + varint(len(payload)) + payload


def envelope_v1_hello():
    """An Envelope of protocol version 1 carrying a Hello (role FLUID, version 1, dim 2), made by
    hand: Envelope.protocol_version = field 1, Envelope.hello = field 10."""
    hello = field(1, 0, 1) + field(2, 2, b"raw_client") + field(3, 0, 1) + field(4, 0, 2)
    return field(1, 0, 1) + field(10, 2, hello)


def read_exactly(sock, count, what):
    data = bytearray()
    while len(data) < count:
        chunk = sock.recv(count - len(data))
        if not chunk:
            raise Failure(f"the coupler closed the connection during {what} ({len(data)} bytes)")
        data += chunk
    return bytes(data)


def handshake(sock):
    """ZMTP 3.0 as a DEALER, step by step as libzmq does it: greeting, the peer's greeting, READY,
    the peer's READY (a ROUTER)."""
    sock.settimeout(10)
    sock.sendall(zmtp_greeting())
    peer = read_exactly(sock, 64, "the greeting")
    check(peer[0] == 0xFF and peer[10] == 3 and peer[12:16] == b"NULL",
          f"unexpected ZMTP greeting {peer!r}")
    sock.sendall(zmtp_ready())
    flags, size = read_exactly(sock, 2, "the READY command")
    check(flags & 0x04, f"expected a command frame, got flags {flags:#x}")
    body = read_exactly(sock, size, "the READY command")
    check(body.startswith(b"\x05READY") and b"ROUTER" in body, f"unexpected READY {body!r}")


def read_until_closed(sock, timeout):
    """Everything the peer sends until it closes (or `timeout`); (bytes, closed?)."""
    sock.settimeout(0.2)
    data = bytearray()
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            chunk = sock.recv(65536)
        except socket.timeout:
            continue
        except (ConnectionResetError, OSError):
            return bytes(data), True
        if not chunk:
            return bytes(data), True
        data += chunk
    return bytes(data), False


def raw_client(mode, host, port):
    """Runs in the fluid's namespace: one kind of bad input; prints one result line."""
    sock = socket.create_connection((host, port), timeout=10)
    sent = 0
    try:
        if mode == "garbage":
            noise = random.Random(5).randbytes(4096)
            sock.sendall(noise)
            sent = len(noise)
        else:
            handshake(sock)
            if mode == "junk_frame":
                payload = random.Random(7).randbytes(300)
                sock.sendall(zmtp_frame(payload))
                sent = len(payload)
            elif mode == "huge":
                size = 2 * 1024 * 1024
                sock.sendall(b"\x02" + struct.pack(">Q", size))
                block = b"\x00" * 65536
                sock.settimeout(5)
                try:
                    while sent < size:
                        sent += sock.send(block[:min(len(block), size - sent)])
                except (ConnectionResetError, BrokenPipeError, OSError, socket.timeout) as e:
                    print(f"raw {mode}: sending stopped after {sent} of {size} bytes: {e!r}")
            elif mode == "version":
                sock.sendall(zmtp_frame(envelope_v1_hello()))
                sent = 1
        data, closed = read_until_closed(sock, 3.0)
        text = "".join(chr(c) if 32 <= c < 127 else "." for c in data)
        print(f"raw {mode}: sent {sent} bytes; peer {'closed' if closed else 'kept'} the "
              f"connection; received {len(data)} bytes: {text[-400:]}")
    finally:
        sock.close()
    return 0


def scenario_bad_input(ctx):
    """Bad input on a plain (non-CURVE) tcp:// coupler: raw garbage, an undecodable frame and a
    2 MiB frame over coupling.max_message_mb = 1 leave the run alone; a Hello of protocol
    version 1 is refused by name and the run goes on with the real participants."""
    env = dict(os.environ, OMP_NUM_THREADS="1")
    me = str(Path(__file__).resolve())
    target = [ADDRESS["coupler"], str(PORT)]

    def raw(run, mode):
        proc = Proc(ctx.lab, "fluid", f"raw {mode}", [sys.executable, me, "raw", mode, *target],
                    run.output / f"raw_{mode}.log", env)
        rc = proc.wait(30)
        print(proc.text().strip())
        check(rc == 0, f"raw client {mode} failed:\n{proc.text()}")
        check(run.procs["coupler"].poll() is None,
              f"the coupler stopped after raw {mode}:\n{run.text('coupler')}")
        return proc.text()

    # 1. garbage, junk frame, huge frame: the coupler goes on, the real run finishes.
    # The coupler waits coupling.timeout for the Hellos; the raw clients take ~10 s together.
    run = ctx.coupled("bad_input", FAKES, ["coupling.max_message_mb=1", "coupling.timeout=30"],
                      fakes=True, roles=("coupler",))
    try:
        wait_listening(ctx, run)
        # Noise is not a ZMTP greeting: libzmq keeps the connection until its handshake
        # interval (ZMQ_HANDSHAKE_IVL, 30 s by default) runs out; nothing reaches the coupler.
        raw(run, "garbage")
        raw(run, "junk_frame")
        check("ignored: malformed message from a new peer" in run.text("coupler"),
              f"the coupler did not report the junk frame:\n{tail(run.text('coupler'))}")
        out = raw(run, "huge")
        check("peer closed" in out, "the coupler kept a connection sending a 2 MiB frame")
        for role in ("fluid", "solid"):
            run.procs[role] = participant(ctx, run, role, FAKES, env)
        run.expect_success(RUN_DEADLINE)
        check(run.windows_done() == FAKE_WINDOWS, "the run did not finish all windows")
        log = run.text("coupler")
        warnings = [l for l in log.splitlines() if "warning" in l]
        print(f"the coupler went on and finished; {len(warnings)} warnings, e.g. "
              f"{warnings[:1]} ... {warnings[-1:]}")
        # The 2 MiB frame is dropped by ZeroMQ (ZMQ_MAXMSGSIZE) before the coupler sees it: the
        # connection is reset, and nothing is logged for it.
        check(not any("2097152" in l for l in warnings), "unexpected: a 2 MiB message arrived")
    finally:
        run.close()

    # 2. a Hello of another protocol version: refused by name; the run goes on with the real
    # participants (whoever reaches the port cannot end a run).
    run = ctx.coupled("bad_version", FAKES, fakes=True, roles=("coupler",))
    try:
        wait_listening(ctx, run)
        proc = Proc(ctx.lab, "fluid", "raw version", [sys.executable, me, "raw", "version", *target],
                    run.output / "raw_version.log", env)
        check(proc.wait(30) == 0, f"raw client failed:\n{proc.text()}")
        out = proc.text()
        print(out.strip())
        check("protocol version 1" in out, f"the Reject does not name version 1:\n{out}")
        check(run.procs["coupler"].poll() is None,
              f"the coupler stopped after a foreign Hello:\n{run.text('coupler')}")
        log = run.text("coupler")
        check("protocol version 1" in log, f"the coupler's message does not name version 1:\n{log}")
        for role in ("fluid", "solid"):
            run.procs[role] = participant(ctx, run, role, FAKES, env)
        run.expect_success(RUN_DEADLINE)
        check(run.windows_done() == FAKE_WINDOWS, "the run did not finish all windows")
    finally:
        run.close()


def wait_listening(ctx, run, timeout=20.0):
    deadline = time.monotonic() + timeout
    while True:
        result = ctx.lab.run("coupler", ["ss", "-l", "-t", "-n", "sport", "=", f":{PORT}"])
        if f":{PORT}" in result.stdout:
            return
        check(run.procs["coupler"].poll() is None, f"the coupler exited:\n{run.text('coupler')}")
        check(time.monotonic() < deadline, f"the coupler does not listen within {timeout} s")
        time.sleep(0.05)


def participant(ctx, run, role, case, env, keys=None):
    command = [sys.executable, str(ctx.source / "scripts" / "run_case.py"), "--build-dir",
               str(ctx.build), str(ctx.source / case), "--output", str(run.output), "--quiet",
               "--fluid-solver", str(ctx.build / "coupler" / "fake_fluid"),
               "--solid-solver", str(ctx.build / "coupler" / "fake_solid"),
               "--only", role, "--endpoint", f"tcp://{ADDRESS['coupler']}:{PORT}"]
    if keys is not None:
        command += ["--keys", str(keys)]
    return Proc(ctx.lab, role, role, command, run.output / f"{role}.log", env)


def disturb(run, lab, action, at_window, timeout=60.0):
    """Wait for window `at_window`, then break the network in one way; prints what it did."""
    run.wait_windows(at_window, timeout)
    t0 = time.monotonic()
    kind, role = action
    if kind == "reset":
        count = lab.kill_connections(role)
        check(count >= 1, f"ss -K in the {role}'s namespace found no connection to reset")
        print(f"window {run.windows_done()}: ss -K in the {role}'s namespace reset {count} "
              f"connection(s)")
    elif kind == "flap":
        lab.link(role, up=False)
        time.sleep(2.0)
        lab.link(role, up=True)
        print(f"window {at_window}: the {role}'s eth0 was down for {time.monotonic() - t0:.2f} s")
    elif kind == "down":
        lab.link(role, up=False)
        print(f"window {run.windows_done()}: the {role}'s eth0 taken down (and left down)")


def scenario_reset(ctx):
    keys = netlab.make_keys(ctx.build, ctx.work / "keys")
    reference = ctx.coupled("undisturbed", FAKES, fakes=True, keys=keys)
    try:
        reference.expect_success(RUN_DEADLINE)
    finally:
        reference.close()
    for name, action in (("reset_fluid", ("reset", "fluid")), ("reset_solid", ("reset", "solid")),
                         ("flap_fluid", ("flap", "fluid"))):
        run = ctx.coupled(name, FAKES, fakes=True, keys=keys)
        started = time.monotonic()
        try:
            disturb(run, ctx.lab, action, 30)
            run.expect_success(RUN_DEADLINE)
        finally:
            run.close()
        logs = "\n".join(run.text(r) for r in netlab.ROLES)
        remade = [l.strip() for l in logs.splitlines() if "re-made" in l or "lost the conn" in l]
        print(f"{name}: finished in {time.monotonic() - started:.1f} s; " + " | ".join(remade))
        same_exchange(reference.output, run.output)
        print(f"{name}: exchange.csv of both fakes bit-identical to the undisturbed run")


def scenario_reset_plate(ctx):
    keys = netlab.make_keys(ctx.build, ctx.work / "keys")
    local = ctx.local_plate("local")
    run = ctx.coupled("disturbed", PLATE, PLATE_SHORT, keys=keys)
    try:
        disturb(run, ctx.lab, ("reset", "fluid"), 10)
        disturb(run, ctx.lab, ("reset", "solid"), 20)
        disturb(run, ctx.lab, ("flap", "fluid"), 30)
        run.expect_success(RUN_DEADLINE)
    finally:
        run.close()
    same_plate(local, run.output)


def scenario_link_lost(ctx):
    timeout = 3.0
    keys = netlab.make_keys(ctx.build, ctx.work / "keys")
    run = ctx.coupled("link_lost", PLATE, PLATE_SHORT + [f"coupling.timeout={timeout:g}"],
                      keys=keys)
    try:
        disturb(run, ctx.lab, ("down", "fluid"), 15)
        t_down = time.monotonic()
        codes = run.wait(timeout + 10.0 + 5.0)
        for role, proc in run.procs.items():
            print(f"{role}: exit {codes[role]} {proc.ended - t_down:.1f} s after the link went "
                  f"down: {tail(proc.text(), 2)}")
            check(codes[role] not in (0, None) and codes[role] > 0,
                  f"{role} should fail (rc {codes[role]})")
            check(proc.ended - t_down <= timeout + 10.0,
                  f"{role} took {proc.ended - t_down:.1f} s to stop (> timeout + 10 s)")
        check("fluid" in run.text("coupler") and ("lost the connection to fluid" in run.text(
            "coupler") or "no message from fluid" in run.text("coupler")),
              f"the coupler does not name the lost fluid:\n{tail(run.text('coupler'))}")
        fluid = run.text("fluid")
        check("lost the connection to the coupler" in fluid or "no message from the coupler" in
              fluid, f"the fluid does not name the lost coupler:\n{tail(fluid)}")
        check("fluid" in run.text("solid"), f"the solid's message does not name the fluid:\n"
                                            f"{tail(run.text('solid'))}")
    finally:
        run.close()
    readable_outputs(run.output)


def scenario_delay(ctx, delay_ms, plate):
    """Through the delaying relay: the run finishes bit-identical to the undisturbed one, also
    with a reset of the participant's connection to the relay."""
    keys = netlab.make_keys(ctx.build, ctx.work / "keys")
    if plate:
        reference = ctx.local_plate("local")
    else:
        reference = ctx.coupled("direct", FAKES, fakes=True, keys=keys)
        try:
            reference.expect_success(RUN_DEADLINE)
        finally:
            reference.close()
        reference = reference.output
    run = ctx.coupled(f"relay_{delay_ms:g}ms", PLATE if plate else FAKES,
                      PLATE_SHORT if plate else (), fakes=not plate, keys=keys, relay_ms=delay_ms)
    started = time.monotonic()
    try:
        run.wait_windows(10 if plate else 30, 60)
        count = ctx.lab.kill_connections("fluid", port=netlab.RELAY_PORT)
        check(count >= 1, "ss -K found no connection of the fluid to the relay")
        print(f"window {run.windows_done()}: reset the fluid's connection to the relay")
        run.expect_success(RUN_DEADLINE)
    finally:
        run.close()
    remade = [l.strip() for r in netlab.ROLES for l in run.text(r).splitlines() if "re-made" in l]
    check(remade, "no program reported a re-made connection after the reset behind the relay")
    print(f"relay {delay_ms:g} ms: finished in {time.monotonic() - started:.1f} s; " +
          " | ".join(remade))
    if plate:
        same_plate(reference, run.output)
    else:
        same_exchange(reference, run.output)
        print("exchange.csv of both fakes bit-identical to the direct run")


SCENARIOS = {
    "curve_bit_identical": scenario_curve_bit_identical,
    "refused_keys": scenario_refused_keys,
    "bad_input": scenario_bad_input,
    "reset": scenario_reset,
    "reset_plate": scenario_reset_plate,
    "link_lost": scenario_link_lost,
    "delay_1ms": lambda ctx: scenario_delay(ctx, 1.0, plate=False),
    "delay_10ms": lambda ctx: scenario_delay(ctx, 10.0, plate=False),
    "delay_10ms_plate": lambda ctx: scenario_delay(ctx, 10.0, plate=True),
}


def main(argv):
    if argv and argv[0] == "raw":
        return raw_client(argv[1], argv[2], int(argv[3]))
    if argv and argv[0] == "relay":
        return netlab.relay_main(argv[1:])
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", choices=sorted(SCENARIOS))
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--source-dir", required=True)
    parser.add_argument("--work-dir", required=True)
    args = parser.parse_args(argv)
    reason = netlab.requirements()
    if reason:
        print(f"SKIPPED: {reason}")
        return netlab.SKIP
    ctx = Context(args)
    ctx.work.mkdir(parents=True, exist_ok=True)
    # SIGTERM (CTest's timeout) unwinds like Ctrl-C, so the finally below runs.
    def on_term(_signum, _frame):
        raise KeyboardInterrupt()
    signal.signal(signal.SIGTERM, on_term)
    started = time.monotonic()
    try:
        with Lab() as lab:
            ctx.lab = lab
            SCENARIOS[args.scenario](ctx)
    except Failure as e:
        print(f"FAILED: {args.scenario}: {e}")
        return 1
    except KeyboardInterrupt:
        print(f"INTERRUPTED: {args.scenario} (everything it made was removed)")
        return 130
    print(f"PASSED: {args.scenario} in {time.monotonic() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
