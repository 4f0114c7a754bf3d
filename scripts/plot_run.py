#!/usr/bin/python3
"""PNG figures of a run: particle snapshots coloured by a field, and probe time series.

    scripts/plot_run.py OUTPUT_DIR [--field pressure] [--times t1 t2 ... | --count 5 | --all]
                        [--xlim X0 X1] [--ylim Y0 Y1] [--all-particles] [--out DIR]

Reads every *.h5 below OUTPUT_DIR (fluid, solid or both, drawn in the same axes with
different colormaps) and every *probes*.csv. Writes into --out (default OUTPUT_DIR/plots):
  snapshot_NNNN_t<time>.png one per chosen time
  probe_<probe>.png         one per probe, a panel per quantity against t (with several
                            probe files, e.g. fluid/ and solid/ of an FSI run:
                            probe_<dir>_probes_<probe>.png)
Colour field per file: --field if that file has it, else pressure, else |displacement|,
else the first scalar field. A vector field is drawn as its magnitude. If a file has a
scalar field `kind`, particles with kind != 0 (wall/ghost particles) are drawn light grey
and left out of the colour range (--all-particles colours them too).
"""

import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import fsiplot  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import Normalize  # noqa: E402

DEFAULT_FIELDS = ("pressure", "displacement", "damage", "density", "velocity")
FIELD_COLORMAPS = {"pressure": "viridis", "displacement": "plasma", "density": "cividis",
                   "velocity": "magma", "damage": "inferno"}
SPARE_COLORMAPS = ("viridis", "plasma", "cividis", "inferno", "magma", "turbo")


def parse_arguments(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("output_dir", help="run output directory (contains *.h5, probes.csv)")
    parser.add_argument("--field", default=None,
                        help="field to colour particles by (default: pressure for fluid, "
                             "|displacement| for solid)")
    parser.add_argument("--times", type=float, nargs="+", default=None,
                        help="snapshot times [s] to draw (nearest snapshot is used)")
    parser.add_argument("--count", type=int, default=5,
                        help="number of snapshots spread over the run when --times is not "
                             "given (default 5)")
    parser.add_argument("--all", action="store_true", help="draw every snapshot (e.g. for a movie)")
    parser.add_argument("--xlim", type=float, nargs=2, metavar=("X0", "X1"), default=None,
                        help="x range [m] of the snapshot figures (default: all particles)")
    parser.add_argument("--ylim", type=float, nargs=2, metavar=("Y0", "Y1"), default=None,
                        help="y range [m] of the snapshot figures")
    parser.add_argument("--out", default=None, help="figure directory (default OUTPUT_DIR/plots)")
    parser.add_argument("--all-particles", action="store_true",
                        help="colour particles with kind != 0 (walls, ghosts) as well")
    return parser.parse_args(argv)


def choose_field(snapshot, requested):
    """Name of the field to colour by, or None (plain grey particles)."""
    candidates = ([requested] if requested else []) + list(DEFAULT_FIELDS)
    for name in candidates:
        if fsiplot.field_values(snapshot, name) is not None:
            return name
    for name in snapshot.fields():
        if np.asarray(snapshot[name]).ndim == 1:
            return name
    return None


def real_mask(snapshot, all_particles):
    """True for the particles to colour: kind == 0 if the file has a `kind` field."""
    n = len(snapshot["position"])
    kind = snapshot.get("kind")
    if all_particles or kind is None or np.asarray(kind).ndim != 1 or len(kind) != n:
        return np.ones(n, dtype=bool)
    return np.asarray(kind) == 0


def pick_colormap(field, used):
    preferred = FIELD_COLORMAPS.get(field.rpartition("_")[0] if field.endswith(("_x", "_y", "_z"))
                                    else field, SPARE_COLORMAPS[0])
    if preferred not in used:
        return preferred
    for name in SPARE_COLORMAPS:
        if name not in used:
            return name
    return preferred


def spread_times(all_times, count):
    """`count` times evenly over the run, snapped to existing snapshot times."""
    stamps = np.unique(np.asarray(all_times, dtype=float))
    if len(stamps) <= count:
        return list(stamps)
    targets = np.linspace(stamps[0], stamps[-1], count)
    chosen = []
    for t in targets:
        nearest = float(stamps[np.argmin(np.abs(stamps - t))])
        if nearest not in chosen:
            chosen.append(nearest)
    return chosen


class SnapshotSeries:
    """One .h5 file: its chosen snapshots, colour field, colormap, limits and spacing."""

    def __init__(self, path, times, requested_field, used_colormaps, all_particles=False):
        self.path = path
        self.name = os.path.splitext(os.path.basename(path))[0]
        self.index = fsiplot.snapshot_index(path)
        stamps = np.array([item[1] for item in self.index]) if self.index else np.array([])
        # Half the typical output interval: times farther than that from every snapshot of
        # this file (e.g. after it stopped) are not drawn for it.
        gaps = np.diff(stamps)
        self.tolerance = 0.5 * float(np.median(gaps)) if len(gaps) else np.inf
        self.snapshots = {}
        for t in times:
            if len(stamps) == 0:
                break
            k = int(np.argmin(np.abs(stamps - t)))
            if abs(stamps[k] - t) <= self.tolerance + 1e-12 * max(1.0, abs(t)):
                self.snapshots[t] = fsiplot.load_snapshot(path, self.index[k][0])
        first = next((s for s in self.snapshots.values() if len(s.get("id", []))), None)
        self.field = choose_field(first, requested_field) if first is not None else None
        self.vector = False
        self.all_particles = all_particles
        self.unit = ""
        self.norm = None
        self.cmap = None
        self.spacing = None
        if first is None:
            return
        self.spacing = fsiplot.estimate_spacing(first["position"])
        if "volume" in first and np.asarray(first["position"]).shape[1] == 2:
            # 2D particle volume is an area dx^2 [m^2]
            self.spacing = float(np.sqrt(np.median(first["volume"]))) or self.spacing
        if self.field is None:
            return
        data = first.get(self.field)
        self.vector = data is not None and np.asarray(data).ndim == 2
        self.unit = fsiplot.unit_of(self.field, first)
        values = []
        for snapshot in self.snapshots.values():
            field = fsiplot.field_values(snapshot, self.field)
            if field is not None and len(field):
                values.append(field[real_mask(snapshot, all_particles)])
        values = np.concatenate(values or [[0.0]])
        values = values[np.isfinite(values)]
        low, high = (np.percentile(values, [0.5, 99.5]) if len(values) else (0.0, 1.0))
        if high <= low:
            high = low + max(abs(low) * 1e-6, 1e-12)
        self.norm = Normalize(vmin=low, vmax=high)
        self.cmap = pick_colormap(self.field, used_colormaps)
        used_colormaps.add(self.cmap)

    def bounds(self):
        boxes = [(s["position"][:, :2].min(axis=0), s["position"][:, :2].max(axis=0))
                 for s in self.snapshots.values() if len(s["position"])]
        if not boxes:
            return None
        pad = self.spacing or 0.0
        return (np.min([b[0] for b in boxes], axis=0) - pad,
                np.max([b[1] for b in boxes], axis=0) + pad)


def draw_snapshots(series, times, out_dir, run_name, xlim=None, ylim=None):
    written = []
    boxes = [b for b in (s.bounds() for s in series) if b is not None]
    if not boxes:
        return written
    lower = np.min([b[0] for b in boxes], axis=0)
    upper = np.max([b[1] for b in boxes], axis=0)
    if xlim:
        lower[0], upper[0] = min(xlim), max(xlim)
    if ylim:
        lower[1], upper[1] = min(ylim), max(ylim)
    width, height = upper - lower
    aspect = height / width if width > 0 else 1.0
    bars = sum(1 for s in series if s.field is not None and s.snapshots)
    fig_width = 8.0
    # Axes width left after the y label and the colorbars; height to match the domain.
    axes_width = fig_width - 1.0 - 1.25 * bars
    fig_height = float(np.clip(axes_width * aspect + 1.1, 2.5, 10.0))
    for number, t in enumerate(times):
        fig, ax = fsiplot.new_figure(fig_width, fig_height)
        artists = []
        for s in series:
            snapshot = s.snapshots.get(t)
            if snapshot is None:
                continue
            values = fsiplot.field_values(snapshot, s.field) if s.field else None
            positions = np.asarray(snapshot["position"])
            if values is not None:
                real = real_mask(snapshot, s.all_particles)
                if not real.all():
                    walls = fsiplot.particle_scatter(ax, positions[~real], None, color="0.8")
                    artists.append((walls, s.spacing))
                positions, values = positions[real], values[real]
            artist = fsiplot.particle_scatter(ax, positions, values, cmap=s.cmap, norm=s.norm)
            artists.append((artist, s.spacing))
            if values is not None:
                bar = fig.colorbar(artist, ax=ax, shrink=0.9, pad=0.02)
                bar.set_label(f"{s.name}: " + fsiplot.axis_label(s.field, s.unit, s.vector))
        ax.set_xlim(lower[0], upper[0])
        ax.set_ylim(lower[1], upper[1])
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_title(f"{run_name}   t = {t:.4g} s")
        fsiplot.fit_marker_sizes(fig, ax, artists)
        path = os.path.join(out_dir, f"snapshot_{number:04d}_t{t:.4f}s.png")
        written.append(fsiplot.save_figure(fig, path))
    return written


def draw_probes(probe_files, out_dir, run_dir):
    written = []
    several = len(probe_files) > 1
    for csv_path in probe_files:
        columns = fsiplot.load_probes(csv_path)
        t = columns["t"]
        # An FSI run has fluid/probes.csv and solid/probes.csv: name figures after the path.
        relative = os.path.relpath(csv_path, run_dir)
        prefix = os.path.splitext(relative)[0].replace(os.sep, "_") + "_" if several else ""
        for probe, quantities in fsiplot.probe_groups(columns).items():
            # Energy terms share one panel (their balance is the point); other quantities
            # get a panel each, as their scales differ (u_x and u_y of a tip, say).
            energy = "energy" in probe.lower() and len(quantities) > 1
            panels = [quantities] if energy else [[q] for q in quantities]
            height = float(np.clip(1.0 + 1.9 * len(panels), 3.0, 16.0))
            fig, axes = fsiplot.new_figure(7.0, height, nrows=len(panels), sharex=True,
                                           squeeze=False)
            axes = axes[:, 0]
            for ax, panel in zip(axes, panels):
                for quantity in panel:
                    key = f"{probe}.{quantity}"
                    key = key if key in columns else probe  # a column without a '.'
                    ax.plot(t, columns[key], linewidth=1.2, label=quantity)
                if energy:
                    ax.set_ylabel("energy [J] (per m of thickness in 2D)")
                    ax.legend(fontsize="small")
                else:
                    ax.set_ylabel(fsiplot.axis_label(panel[0], fsiplot.unit_of(panel[0])))
                ax.grid(True, alpha=0.3)
            axes[-1].set_xlabel("t [s]")
            axes[0].set_title(f"probe {probe}  ({relative})")
            safe = "".join(c if c.isalnum() or c in "-_." else "_" for c in probe)
            path = os.path.join(out_dir, f"probe_{prefix}{safe}.png")
            written.append(fsiplot.save_figure(fig, path))
    return written


def main(argv):
    args = parse_arguments(argv)
    run_dir = args.output_dir
    if not os.path.isdir(run_dir):
        print(f"plot_run: error: output directory '{run_dir}' does not exist", file=sys.stderr)
        return 2
    if args.count < 1:
        print(f"plot_run: error: --count must be at least 1, got {args.count}", file=sys.stderr)
        return 2
    h5_files = fsiplot.find_snapshot_files(run_dir)
    probe_files = fsiplot.find_probe_files(run_dir)
    if not h5_files and not probe_files:
        print(f"plot_run: error: no *.h5 snapshots or *probes*.csv found in '{run_dir}'",
              file=sys.stderr)
        return 2
    out_dir = args.out or os.path.join(run_dir, "plots")
    run_name = os.path.basename(os.path.normpath(run_dir))

    try:
        all_times = [item[1] for path in h5_files for item in fsiplot.snapshot_index(path)]
        if args.times:
            times = list(args.times)
        elif args.all:
            times = sorted(set(all_times))
        else:
            times = spread_times(all_times, args.count) if all_times else []
        used = set()
        series = [SnapshotSeries(path, times, args.field, used, args.all_particles)
                  for path in h5_files]
        if args.times and all_times:
            # Snap the requested times to the nearest snapshot of any file for the titles.
            stamps = np.unique(all_times)
            snapped = {t: float(stamps[np.argmin(np.abs(stamps - t))]) for t in times}
            for s in series:
                s.snapshots = {snapped[t]: snap for t, snap in s.snapshots.items()}
            times = sorted(set(snapped.values()))
        if args.field and not any(s.field == args.field for s in series) and series:
            print(f"plot_run: warning: no snapshot file has field '{args.field}'; "
                  "using each file's default", file=sys.stderr)
        written = draw_snapshots(series, times, out_dir, run_name, args.xlim, args.ylim)
        written += draw_probes(probe_files, out_dir, run_dir)
    except (OSError, ValueError, KeyError) as error:
        print(f"plot_run: error: {error}", file=sys.stderr)
        return 1
    for path in written:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
