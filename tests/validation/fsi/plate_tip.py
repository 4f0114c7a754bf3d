#!/usr/bin/python3
"""Tip displacement of the dam break on an elastic plate against the published histories.

    plate_tip.py RUN_DIR [RUN_DIR ...] [--labels L ...] [--time-logs LOG ...] [--png FILE]

RUN_DIR is the output of `./fsi run cases/dam_break_elastic_plate.toml` (it reads
RUN_DIR/solid/probes.csv, column tip.ux). Prints the peak u_x(A), its time and the first time
|u_x| exceeds 1 mm, for each run and for each reference
(../shared/refdata/walhorn_plate_tip_xdisp_*.csv), and draws them in one PNG. Several runs
(e.g. a resolution study) are drawn together, labelled by --labels; --time-logs gives, per
run, a file ending with the report of `/usr/bin/time -v` (its wall time is printed).
"""

import argparse
import csv
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

REFDATA = Path(__file__).resolve().parents[3].parent / "shared" / "refdata"


def read_columns(path, x_key=None, y_key=None):
    with open(path, newline="") as f:
        rows = [row for row in csv.reader(f) if row and not row[0].startswith("#")]
    header, data = rows[0], rows[1:]
    xi = header.index(x_key) if x_key else 0
    yi = header.index(y_key) if y_key else 1
    return [float(r[xi]) for r in data], [float(r[yi]) for r in data]


def summary(t, u):
    k = max(range(len(u)), key=lambda i: u[i])
    onset = next((ti for ti, ui in zip(t, u) if abs(ui) > 1e-3), float("nan"))
    return u[k], t[k], onset


def wall_time(log):
    """Elapsed wall time [s] from the report of /usr/bin/time -v at the end of a log."""
    for line in Path(log).read_text(errors="replace").splitlines():
        if "Elapsed (wall clock) time" in line:
            parts = [float(p) for p in line.rsplit(" ", 1)[1].split(":")]
            seconds = 0.0
            for p in parts:
                seconds = 60.0 * seconds + p
            return seconds
    return float("nan")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("run_dirs", type=Path, nargs="+")
    parser.add_argument("--labels", nargs="+")
    parser.add_argument("--time-logs", type=Path, nargs="+")
    parser.add_argument("--png", type=Path)
    args = parser.parse_args()
    labels = args.labels or ["this run" if len(args.run_dirs) == 1 else d.name
                             for d in args.run_dirs]
    if len(labels) != len(args.run_dirs):
        parser.error("give one label per run directory")
    if args.time_logs and len(args.time_logs) != len(args.run_dirs):
        parser.error("give one time log per run directory")
    fig, ax = plt.subplots(figsize=(7, 4))
    styles = ["k-", "b-", "r-", "g-", "m-"]
    for k, (run_dir, label) in enumerate(zip(args.run_dirs, labels)):
        t, u = read_columns(run_dir / "solid" / "probes.csv", "t", "tip.ux")
        peak, t_peak, onset = summary(t, u)
        wall = f", wall {wall_time(args.time_logs[k]):.0f} s" if args.time_logs else ""
        print(f"{label}: peak u_x(A) = {peak:.4f} m at t = {t_peak:.3f} s, onset {onset:.3f} s, "
              f"end t = {t[-1]:.3f} s{wall}")
        ax.plot(t, u, styles[k % len(styles)], lw=2 if k == 0 else 1.5,
                label=f"ULPH-NOSBPD ({label})" if args.labels is None else f"ULPH + {label}")
    for ref in sorted(REFDATA.glob("walhorn_plate_tip_xdisp_*.csv")):
        rt, ru = read_columns(ref)
        p, tp, o = summary(rt, ru)
        name = ref.stem.replace("walhorn_plate_tip_xdisp_", "")
        print(f"{name}: peak {p:.4f} m at t = {tp:.3f} s, onset {o:.3f} s")
        ax.plot(rt, ru, "--", label=name)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("u_x(A) [m]")
    ax.set_title("Dam break on an elastic plate: tip displacement")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    png = args.png or args.run_dirs[0] / "plate_tip.png"
    fig.savefig(png, dpi=120)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
