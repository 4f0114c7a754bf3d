#!/usr/bin/env python3
"""Resolution study of cases/beam_gravity_stvk_fem.toml (docs/fem_solid.md §4).

Runs fem_solid at several element sizes, measures from probes.csv the tip's first two
troughs of u_y (parabolic fit through the three samples around each), and reports

  peak    u_y at the first trough [m]
  mean    time average of u_y over the first period (trough to trough) [m]
  amplitude  (max - min) / 2 of u_y over that period [m]
  period  time between the two troughs [s]

With --check it fails unless every quantity converges (the change from the middle to the
finest size is smaller than from the coarsest to the middle one) and the finest pair agrees to
1 % (period, peak, mean). Writes study.md (table) and, if matplotlib is present, tip_uy.png.

usage: beam_gravity_study.py --program FEM_SOLID --case CASE --output DIR
                             [--sizes 0.02 0.01 0.005] [--degree 2] [--check]
"""
import argparse
import csv
import subprocess
import sys
from pathlib import Path


def trough_times(t, u):
    """Times and values of the local minima of u (parabola through 3 samples)."""
    found = []
    for k in range(1, len(u) - 1):
        if u[k] < u[k - 1] and u[k] <= u[k + 1]:
            denominator = u[k - 1] - 2.0 * u[k] + u[k + 1]
            shift = 0.5 * (u[k - 1] - u[k + 1]) / denominator if denominator > 0 else 0.0
            dt = t[k + 1] - t[k]
            value = u[k] - 0.25 * (u[k - 1] - u[k + 1]) * shift
            found.append((t[k] + shift * dt, value))
    return found


def measure(probes):
    rows = list(csv.DictReader(open(probes)))
    t = [float(r["t"]) for r in rows]
    u = [float(r["tip.uy"]) for r in rows]
    troughs = trough_times(t, u)
    # The sudden load excites higher modes too: keep the troughs of the first bending mode,
    # the deepest minimum in each half of the record.
    troughs = [m for m in troughs if m[1] < 0.5 * min(u)]
    if len(troughs) < 2:
        raise SystemExit(f"{probes}: fewer than two troughs of tip.uy; run longer")
    (t1, peak), (t2, _) = troughs[0], troughs[1]
    inside = [(ti, ui) for ti, ui in zip(t, u) if t1 <= ti <= t2]
    area = sum(0.5 * (a[1] + b[1]) * (b[0] - a[0]) for a, b in zip(inside, inside[1:]))
    mean = area / (inside[-1][0] - inside[0][0])
    amplitude = 0.5 * (max(x[1] for x in inside) - min(x[1] for x in inside))
    return {"peak": peak, "mean": mean, "amplitude": amplitude, "period": t2 - t1}, (t, u)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--program", required=True)
    parser.add_argument("--case", required=True)
    parser.add_argument("--output", required=True)
    parser.add_argument("--sizes", type=float, nargs="+", default=[0.02, 0.01, 0.005])
    parser.add_argument("--degree", type=int, default=2)
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args()
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)

    results, series = [], []
    for h in args.sizes:
        run_dir = out / f"q{args.degree}_h{h:g}"
        command = [args.program, "--case", args.case, "--output", str(run_dir), "--force",
                   "--quiet", "--set", f"solid.fem.element_size={h}",
                   "--set", f"solid.fem.degree={args.degree}"]
        print(" ".join(command), flush=True)
        subprocess.run(command, check=True)
        quantities, history = measure(run_dir / "probes.csv")
        results.append((h, quantities))
        series.append((h, history))

    names = ["peak", "mean", "amplitude", "period"]
    lines = [f"| element size [m] | " + " | ".join(names) + " |",
             "|---|" + "---|" * len(names)]
    for h, q in results:
        lines.append(f"| {h:g} | " + " | ".join(f"{q[n]:.6g}" for n in names) + " |")
    table = "\n".join(lines)
    print(table)
    (out / "study.md").write_text(table + "\n")

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(7, 3.5))
        for h, (t, u) in series:
            ax.plot(t, u, label=f"Q{args.degree}, h = {h:g} m")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("tip u_y [m]")
        ax.legend()
        ax.grid(True, alpha=0.3)
        fig.tight_layout()
        fig.savefig(out / "tip_uy.png", dpi=120)
    except ImportError:
        print("matplotlib not found: no figure")

    if args.check:
        failed = []
        for n in ["peak", "mean", "period"]:
            values = [q[n] for _, q in results]
            coarse, fine = abs(values[1] - values[0]), abs(values[2] - values[1])
            if not fine < coarse:
                failed.append(f"{n} does not converge: {values}")
            if not fine < 0.01 * abs(values[2]):
                failed.append(f"{n}: finest pair differs by {fine / abs(values[2]):.3%}")
        if failed:
            print("FAILED:\n  " + "\n  ".join(failed))
            sys.exit(1)
        print("converged")


if __name__ == "__main__":
    main()
