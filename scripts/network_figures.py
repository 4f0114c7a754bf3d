#!/usr/bin/python3
"""Figures of docs/network.md: the coupling overhead of a run over a (virtual) network, and the
cost of CURVE per exchanged megabyte. As root (network namespaces, tests/integration/network/
netlab.py); the machine's other load shows in the numbers, so each point is repeated.

    /usr/bin/python3 scripts/network_figures.py --build-dir build/release [--out docs/network]
        [--repeat 2] [--only overhead|curve]

overhead: the plate scene (cases/dam_break_elastic_plate.toml, case.t_end = 0.02, one thread)
  with coupling.window = 1e-4, 4e-4, 1.6e-3, through the delaying relay at 0, 1 and 10 ms each
  way, with and without CURVE; overhead_fraction of the coupler's timing.toml (wall time of the
  windows minus the solvers' compute time, over the wall time). -> overhead.png, overhead.csv
curve: the fake participants with [solid] particles = 100000 (one substep per window, no
  work), 20 windows, directly across the namespaces, with and without --keys; the coupler's
  wall time of the windows against the bytes exchanged. -> curve_cost.csv
"""

import argparse
import csv
import os
import sys
import time
import tomllib
from pathlib import Path

SOURCE = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(SOURCE / "tests" / "integration" / "network"))
import netlab  # noqa: E402

PLATE = SOURCE / "cases" / "dam_break_elastic_plate.toml"
FAKES = SOURCE / "tests" / "integration" / "network" / "fake_network.toml"
WINDOWS = (1e-4, 4e-4, 1.6e-3)
DELAYS = (0.0, 1.0, 10.0)
CURVE_PARTICLES = 100000
CURVE_WINDOWS = 20
DIM = 2


def timing(run):
    with open(run.output / "coupler" / "timing.toml", "rb") as f:
        return tomllib.load(f)


def overhead(lab, build, work, out, repeat):
    keys = netlab.make_keys(build, work / "keys")
    rows = []
    for window in WINDOWS:
        for delay in DELAYS:
            for curve in (False, True):
                for attempt in range(repeat):
                    name = f"w{window:g}_d{delay:g}_{'curve' if curve else 'plain'}_{attempt}"
                    run = netlab.Coupled(lab, SOURCE, build, PLATE, work / name,
                                         ["case.t_end=0.02", f"coupling.window={window!r}"],
                                         keys=keys if curve else None, relay_ms=delay)
                    try:
                        run.expect_success(600)
                    finally:
                        run.close()
                    t = timing(run)
                    rows.append({"window": window, "delay_ms": delay, "curve": int(curve),
                                 "attempt": attempt, "windows": t["windows"],
                                 "wall_s": t["wall_seconds"],
                                 "compute_s": t["critical_compute_seconds"],
                                 "overhead_s": t["overhead_seconds"],
                                 "overhead_fraction": t["overhead_fraction"]})
                    print(rows[-1], flush=True)
    with open(out / "overhead.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    plot_overhead(rows, out / "overhead.png")
    return rows


def plot_overhead(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, curve in zip(axes, (0, 1)):
        for delay, marker in zip(DELAYS, "osD"):
            xs, mean, lo, hi = [], [], [], []
            for window in WINDOWS:
                values = [r["overhead_fraction"] * 100 for r in rows if r["window"] == window and
                          r["delay_ms"] == delay and r["curve"] == curve]
                if values:
                    xs.append(window)
                    mean.append(sum(values) / len(values))
                    lo.append(min(values))
                    hi.append(max(values))
            ax.plot(xs, mean, marker=marker, label=f"{delay:g} ms each way")
            ax.fill_between(xs, lo, hi, alpha=0.2)
        ax.axhline(5.0, color="grey", linestyle=":", linewidth=1)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("coupling.window [s]")
        ax.set_title("CURVE (--keys)" if curve else "plain tcp://")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("coupler overhead_fraction [%]")
    axes[0].legend()
    fig.suptitle("Plate scene to t = 0.02 s across network namespaces, through the delaying relay")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def curve_cost(lab, build, work, out, repeat):
    keys = netlab.make_keys(build, work / "keys")
    n = CURVE_PARTICLES
    window = 1e-3
    # Per window: the solid's Advanced (x, v, a) reaches the coupler and goes on to the fluid in
    # its AdvanceRequest; the fluid's Advanced (forces, pressures) reaches the coupler and goes on
    # to the solid. Each crosses the network twice (payload doubles; protobuf framing aside).
    per_window = 2 * (3 * DIM * n + (DIM + 1) * n) * 8
    overrides = [f"solid.particles={n}", "solid.spacing=1e-5", f"solid.time_step={window!r}",
                 "solid.work_per_step=0.0", f"fluid.time_step={window!r}",
                 "fluid.work_per_step=0.0", f"case.t_end={CURVE_WINDOWS * window!r}",
                 "case.output_interval=1.0", "case.probe_interval=1.0", "coupling.timeout=60"]
    rows = []
    for attempt in range(repeat):
        for curve in (False, True):
            name = f"curve_{'on' if curve else 'off'}_{attempt}"
            run = netlab.Coupled(lab, SOURCE, build, FAKES, work / name, overrides,
                                 keys=keys if curve else None,
                                 fluid=build / "coupler" / "fake_fluid",
                                 solid=build / "coupler" / "fake_solid")
            try:
                run.expect_success(600)
            finally:
                run.close()
            t = timing(run)
            rows.append({"curve": int(curve), "attempt": attempt, "windows": t["windows"],
                         "megabytes": t["windows"] * per_window / 1e6,
                         "wall_s": t["wall_seconds"], "compute_s": t["critical_compute_seconds"],
                         "overhead_s": t["overhead_seconds"]})
            print(rows[-1], flush=True)
    with open(out / "curve_cost.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    plain = [r for r in rows if not r["curve"]]
    secure = [r for r in rows if r["curve"]]
    mb = plain[0]["megabytes"]
    per_mb = lambda rs: [1000 * r["overhead_s"] / r["megabytes"] for r in rs]
    print(f"{mb:.0f} MB per run; overhead ms/MB plain {per_mb(plain)}, CURVE {per_mb(secure)}")
    return rows


def main(argv):
    parser = argparse.ArgumentParser(description="figures of docs/network.md")
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--out", default=str(SOURCE / "docs" / "network"))
    parser.add_argument("--work", default="/tmp/fsi-network-figures")
    parser.add_argument("--repeat", type=int, default=2)
    parser.add_argument("--only", choices=("overhead", "curve"))
    args = parser.parse_args(argv)
    reason = netlab.requirements()
    if reason:
        print(f"SKIPPED: {reason}")
        return 77
    build, out, work = Path(args.build_dir).resolve(), Path(args.out), Path(args.work)
    out.mkdir(parents=True, exist_ok=True)
    work.mkdir(parents=True, exist_ok=True)
    started = time.monotonic()
    with netlab.Lab() as lab:
        if args.only in (None, "curve"):
            curve_cost(lab, build, work, out, max(args.repeat, 3))
        if args.only in (None, "overhead"):
            overhead(lab, build, work, out, args.repeat)
    print(f"done in {time.monotonic() - started:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
