#!/usr/bin/python3
"""The two solids on one problem: the St.VK beam under sudden gravity (cases/beam_gravity_stvk.toml,
NOSB-PD, and cases/beam_gravity_stvk_fem.toml, finite elements; docs/fem_solid.md §4).

Runs solid_solver at several particle spacings and fem_solid at one element size (or reads the
output directories of earlier runs with --reuse), measures the tip's u_y as
fem_solid/scripts/beam_gravity_study.py does (first trough, mean, amplitude and period over the
first period) and writes a table (comparison.md) and tip_uy_pd_fem.png into OUTPUT.

usage: solid_comparison.py --build-dir BUILD --output OUTPUT [--dx 0.01 0.005 0.0025]
                           [--element-size 0.01] [--reuse]
"""
import argparse
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "fem_solid" / "scripts"))
import beam_gravity_study as study  # noqa: E402


def run(command, output, reuse):
    if reuse and (output / "probes.csv").is_file():
        return
    env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    subprocess.run([*command, "--output", str(output), "--force", "--quiet"], check=True, env=env)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", required=True)
    parser.add_argument("--output", required=True)
    parser.add_argument("--dx", type=float, nargs="+", default=[0.01, 0.005, 0.0025])
    parser.add_argument("--element-size", type=float, default=0.01)
    parser.add_argument("--reuse", action="store_true", help="use existing outputs")
    args = parser.parse_args()
    build, out = Path(args.build_dir), Path(args.output)
    out.mkdir(parents=True, exist_ok=True)

    fem_dir = out / f"fem_q2_{args.element_size}"
    run([str(build / "fem_solid/fem_solid"), "--case", str(ROOT / "cases/beam_gravity_stvk_fem.toml"),
         "--set", f"solid.fem.element_size={args.element_size}"], fem_dir, args.reuse)
    fem, fem_series = study.measure(fem_dir / "probes.csv")
    rows, series = [], []
    for dx in args.dx:
        pd_dir = out / f"pd_dx{dx}"
        run([str(build / "solid_solver/solid_solver"), "--case", str(ROOT / "cases/beam_gravity_stvk.toml"),
             "--set", f"solid.dx={dx}"], pd_dir, args.reuse)
        m, s = study.measure(pd_dir / "probes.csv")
        rows.append((dx, m))
        series.append((dx, s))

    keys = ("peak", "mean", "amplitude", "period")
    lines = ["| solid | " + " | ".join(f"{k}" for k in keys) + " |",
             "|---|" + "---|" * len(keys),
             f"| FEM Q2, element {args.element_size} m | " +
             " | ".join(f"{fem[k]:.6g}" for k in keys) + " |"]
    for dx, m in rows:
        cells = [f"{m[k]:.6g} ({100 * (m[k] - fem[k]) / abs(fem[k]):+.2f} %)" for k in keys]
        lines.append(f"| PD, dx = {dx} m ({round(0.04 / dx)} across) | " + " | ".join(cells) + " |")
    (out / "comparison.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not found: no figure")
        return 0
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(fem_series[0], fem_series[1], "k-", lw=2, label=f"FEM Q2, h = {args.element_size} m")
    for dx, (t, u) in series:
        ax.plot(t, u, lw=1, label=f"PD, dx = {dx} m")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tip u_y [m]")
    ax.set_title("St.VK beam under sudden gravity (L = 1 m, D = 0.04 m, plane strain)")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "tip_uy_pd_fem.png", dpi=120)
    print(f"wrote {out / 'tip_uy_pd_fem.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
