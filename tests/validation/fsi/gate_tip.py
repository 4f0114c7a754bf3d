#!/usr/bin/python3
"""Free-end displacement of an elastic gate (cases/antoci_gate.toml, cases/elastic_gate.toml),
for one run or several (a resolution study).

    gate_tip.py RUN_DIR [RUN_DIR ...] [--labels L ...] [--time-logs LOG ...]
                [--title TEXT] [--png FILE]

Reads RUN_DIR/solid/probes.csv (columns tip.ux, tip.uy: point A). Prints, per run, the peak
u_x(A) and its time, the extreme u_y(A) and its time, the value of both at the end, and the
wall time from a log ending with the report of `/usr/bin/time -v` (--time-logs, one per run).
Draws u_x(A) and u_y(A) against t in two panels of one PNG. There is no reference data file
for either gate in ../shared/refdata/: the curves are shown on their own.
"""

import argparse
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from plate_tip import wall_time  # noqa: E402


def read_probe(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, data = rows[0], [r for r in rows[1:] if r]
    column = {name: k for k, name in enumerate(header)}
    t = [float(r[column["t"]]) for r in data]
    ux = [float(r[column["tip.ux"]]) for r in data]
    uy = [float(r[column["tip.uy"]]) for r in data]
    return t, ux, uy


def extreme(t, u):
    k = max(range(len(u)), key=lambda i: abs(u[i]))
    return u[k], t[k]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("run_dirs", type=Path, nargs="+")
    parser.add_argument("--labels", nargs="+")
    parser.add_argument("--time-logs", type=Path, nargs="+")
    parser.add_argument("--title", default="Elastic gate: free-end displacement (point A)")
    parser.add_argument("--png", type=Path)
    args = parser.parse_args()
    labels = args.labels or [d.name for d in args.run_dirs]
    if len(labels) != len(args.run_dirs):
        parser.error("give one label per run directory")
    if args.time_logs and len(args.time_logs) != len(args.run_dirs):
        parser.error("give one time log per run directory")
    fig, (ax_x, ax_y) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    styles = ["k-", "b-", "r-", "g-", "m-"]
    for k, (run_dir, label) in enumerate(zip(args.run_dirs, labels)):
        t, ux, uy = read_probe(run_dir / "solid" / "probes.csv")
        px, tx = extreme(t, ux)
        py, ty = extreme(t, uy)
        wall = f", wall {wall_time(args.time_logs[k]):.0f} s" if args.time_logs else ""
        print(f"{label}: peak u_x(A) = {px:.4f} m at t = {tx:.3f} s; extreme u_y(A) = "
              f"{py:.4f} m at t = {ty:.3f} s; at t = {t[-1]:.3f} s: u_x {ux[-1]:.4f} m, "
              f"u_y {uy[-1]:.4f} m{wall}")
        style = styles[k % len(styles)]
        ax_x.plot(t, ux, style, lw=1.5, label=label)
        ax_y.plot(t, uy, style, lw=1.5, label=label)
    ax_x.set_ylabel("u_x(A) [m]")
    ax_y.set_ylabel("u_y(A) [m]")
    ax_y.set_xlabel("t [s]")
    ax_x.set_title(args.title)
    for ax in (ax_x, ax_y):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    png = args.png or args.run_dirs[0] / "gate_tip.png"
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
