"""Reading the output of a run and drawing common figures.

Run output (see core/include/fsi/core/output.hpp):
  <stem>.h5      particle snapshots, group /snapshots/NNNNNN (attributes time [s], step) with
                 datasets id (N), position (N x D) and one dataset per field (N or N x C);
                 each field has attributes `unit` and `components` (2D vectors are stored
                 padded to 3 columns; `components` = 2 tells us to drop the padding; a
                 symmetric tensor, e.g. stress, is stored as the full 3 x 3 tensor in 9
                 columns, `components` = 3 (2D) / 6 (3D) tells us to turn it back into its
                 Voigt components xx, yy, xy / xx, yy, zz, xy, yz, xz).
  probes.csv     header `t,<probe>.<quantity>,...`, one row per probe interval.
Reference data (../shared/refdata/*.csv): one `# source:` line, a header row, then numbers.

Import from a script in scripts/:
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import fsiplot
"""

import os

# A running solver keeps its .h5 file open; without this HDF5 1.10 refuses to open it.
os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")

import csv  # noqa: E402
import glob  # noqa: E402
from collections import namedtuple  # noqa: E402

import h5py  # noqa: E402
import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

__all__ = [
    "Snapshot", "ReferenceData", "snapshot_index", "load_snapshot", "load_snapshots",
    "load_probes", "probe_groups", "read_reference_csv", "find_snapshot_files",
    "find_probe_files", "field_values", "unit_of", "axis_label", "estimate_spacing",
    "particle_scatter", "fit_marker_sizes", "plot_reference", "save_figure", "new_figure",
]

# SI units of common field and probe quantity names, used when the file does not say.
KNOWN_UNITS = {
    "pressure": "Pa", "p": "Pa", "density": "kg/m^3", "rho": "kg/m^3",
    "velocity": "m/s", "v": "m/s", "vx": "m/s", "vy": "m/s", "vz": "m/s",
    "acceleration": "m/s^2", "ax": "m/s^2", "ay": "m/s^2",
    "displacement": "m", "u": "m", "ux": "m", "uy": "m", "uz": "m",
    "x": "m", "y": "m", "z": "m", "h": "m", "height": "m", "front": "m", "elevation": "m",
    "force": "N", "fx": "N", "fy": "N", "fz": "N", "mass": "kg", "volume": "m^3",
    "stress": "Pa", "von_mises": "Pa", "sxx": "Pa", "syy": "Pa", "sxy": "Pa",
    "damage": "-", "energy": "J", "kinetic_energy": "J", "t": "s", "time": "s", "dt": "s",
}


class Snapshot(dict):
    """Arrays of one snapshot by name ('id', 'position', fields), plus .time, .step, .units."""

    def __init__(self, arrays, time, step, units, group):
        super().__init__(arrays)
        self.time = time
        self.step = step
        self.units = units
        self.group = group

    def fields(self):
        """Names of the per-particle fields (everything except id and position)."""
        return [name for name in self if name not in ("id", "position")]


ReferenceData = namedtuple("ReferenceData", ["source", "columns", "data", "path"])
ReferenceData.__doc__ = """Reference curve: source line, column names (with units), N x C array."""


def _open_h5(path):
    try:
        return h5py.File(path, "r")
    except OSError as error:
        raise OSError(f"cannot read HDF5 file '{path}': {error}") from None


def snapshot_index(path):
    """List of (group name, time [s], step) of every snapshot in <stem>.h5, in time order."""
    with _open_h5(path) as h5:
        if "snapshots" not in h5:
            return []
        index = []
        for name, group in h5["snapshots"].items():
            index.append((name, float(group.attrs["time"]), int(group.attrs["step"])))
    index.sort(key=lambda item: (item[1], item[0]))
    return index


# Columns of the Voigt components in a stored 3 x 3 tensor (row by row: xx, xy, xz, yx, yy,
# yz, zx, zy, zz), by the number of components given: 2D xx, yy, xy; 3D xx, yy, zz, xy, yz, xz.
VOIGT_COLUMNS = {3: [0, 4, 1], 6: [0, 4, 8, 1, 5, 2]}


def load_snapshot(path, group):
    """One snapshot (a Snapshot) by its group name, e.g. '000012'."""
    with _open_h5(path) as h5:
        g = h5["snapshots"][group]
        arrays, units = {}, {}
        for name, dataset in g.items():
            data = dataset[()]
            columns = 1 if data.ndim == 1 else data.shape[1]
            components = int(dataset.attrs.get("components", columns))
            if data.ndim == 2 and data.shape[1] == 9 and components in VOIGT_COLUMNS:
                data = data[:, VOIGT_COLUMNS[components]]  # full tensor -> Voigt
            elif data.ndim == 2 and components < data.shape[1]:
                data = data[:, :components]  # drop the zero padding of 2D vectors
            arrays[name] = data
            unit = dataset.attrs.get("unit", None)
            if isinstance(unit, bytes):
                unit = unit.decode()
            if unit:
                units[name] = str(unit)
        if "position" in arrays:
            units.setdefault("position", "m")
        return Snapshot(arrays, float(g.attrs["time"]), int(g.attrs["step"]), units, group)


def load_snapshots(path, times=None):
    """List of (time [s], Snapshot) of a <stem>.h5 file.

    times=None loads every snapshot; otherwise, for each requested time, the snapshot
    nearest to it (duplicates removed), which keeps memory small for long runs.
    """
    index = snapshot_index(path)
    if not index:
        return []
    if times is None:
        chosen = [item[0] for item in index]
    else:
        stamps = np.array([item[1] for item in index])
        chosen = []
        for t in times:
            name = index[int(np.argmin(np.abs(stamps - t)))][0]
            if name not in chosen:
                chosen.append(name)
    snapshots = [load_snapshot(path, name) for name in chosen]
    return [(s.time, s) for s in snapshots]


def load_probes(path):
    """Probe CSV as a dict column name -> 1-D float array (including 't'), columns in order."""
    with open(path, newline="") as handle:
        reader = csv.reader(handle)
        try:
            header = next(reader)
        except StopIteration:
            raise ValueError(f"probe file '{path}' is empty (no header row)") from None
        rows = [row for row in reader if row]
    if not header or header[0] != "t":
        raise ValueError(f"probe file '{path}': first column must be 't', got {header[:1]}")
    values = np.full((len(rows), len(header)), np.nan)
    for i, row in enumerate(rows):
        if len(row) != len(header):
            # A run that crashed mid-row leaves a short last line: ignore only that one.
            if i == len(rows) - 1:
                values = values[:i]
                break
            raise ValueError(f"probe file '{path}', line {i + 2}: {len(row)} values for "
                             f"{len(header)} columns")
        values[i] = [float(cell) for cell in row]
    return {name: values[:, j] for j, name in enumerate(header)}


def probe_groups(columns):
    """{probe name: [quantity, ...]} from column names '<probe>.<quantity>' (t excluded)."""
    groups = {}
    for name in columns:
        if name == "t":
            continue
        probe, _, quantity = name.rpartition(".")
        if not probe:
            probe, quantity = name, name
        groups.setdefault(probe, []).append(quantity)
    return groups


def read_reference_csv(path):
    """A ../shared/refdata/*.csv file: '# source:' line, header row, data rows."""
    with open(path, newline="") as handle:
        first = handle.readline().rstrip("\n")
        if not first.startswith("# source:"):
            raise ValueError(f"reference file '{path}': first line must start with '# source:'")
        reader = csv.reader(handle)
        columns = [c.strip() for c in next(reader)]
        rows = [[float(cell) for cell in row] for row in reader
                if row and not row[0].lstrip().startswith("#")]
    data = np.array(rows, dtype=float).reshape(-1, len(columns))
    return ReferenceData(first[len("# source:"):].strip(), columns, data, str(path))


def find_snapshot_files(run_dir):
    """Every *.h5 file below run_dir (sorted: fluid first, then solid, then the rest)."""
    files = sorted(glob.glob(os.path.join(run_dir, "**", "*.h5"), recursive=True))

    def rank(path):
        stem = os.path.basename(path).lower()
        return (0 if "fluid" in stem else 1 if "solid" in stem else 2, path)

    return sorted(files, key=rank)


def find_probe_files(run_dir):
    """Every probe CSV (name containing 'probes', ending in .csv) below run_dir."""
    return sorted(glob.glob(os.path.join(run_dir, "**", "*probes*.csv"), recursive=True))


def field_values(snapshot, name):
    """Per-particle scalar of a field: the field itself, or its magnitude if it is a vector.

    Also accepts '<vector>_x'/'_y'/'_z' for one component. Returns None if absent."""
    if name in snapshot:
        data = np.asarray(snapshot[name], dtype=float)
        return data if data.ndim == 1 else np.linalg.norm(data, axis=1)
    base, _, axis = name.rpartition("_")
    if base in snapshot and axis in ("x", "y", "z"):
        data = np.asarray(snapshot[base], dtype=float)
        column = "xyz".index(axis)
        if data.ndim == 2 and column < data.shape[1]:
            return data[:, column]
    return None


def unit_of(name, snapshot=None):
    """SI unit of a field or probe quantity: from the file if it says, else a known table."""
    if snapshot is not None and name in snapshot.units:
        return snapshot.units[name]
    base = name.rpartition(".")[2]
    if base in KNOWN_UNITS:
        return KNOWN_UNITS[base]
    stem = base.rsplit("_", 1)[0]
    if snapshot is not None and stem in snapshot.units:
        return snapshot.units[stem]
    return KNOWN_UNITS.get(stem, "")


def axis_label(name, unit, vector=False):
    """'pressure [Pa]', '|displacement| [m]'."""
    text = f"|{name}|" if vector else name
    return f"{text} [{unit}]" if unit else text


def estimate_spacing(positions, sample=200):
    """Typical particle spacing [m]: median nearest-neighbour distance of a sample."""
    points = np.asarray(positions, dtype=float)[:, :2]
    n = len(points)
    if n < 2:
        return None
    step = max(1, n // sample)
    probes = points[::step][:sample]
    nearest = np.empty(len(probes))
    for i, p in enumerate(probes):
        d2 = np.sum((points - p) ** 2, axis=1)
        d2[d2 == 0.0] = np.inf  # itself (and exact duplicates)
        nearest[i] = np.sqrt(d2.min())
    finite = nearest[np.isfinite(nearest)]
    return float(np.median(finite)) if len(finite) else None


def particle_scatter(ax, positions, values, cmap=None, norm=None, color=None, **kwargs):
    """Scatter of particles (equal aspect). Marker sizes are fixed later by fit_marker_sizes."""
    points = np.asarray(positions, dtype=float)
    if points.size == 0:
        points = np.zeros((0, 2))
    if values is None:
        artist = ax.scatter(points[:, 0], points[:, 1], s=1.0, c=color or "0.5",
                            linewidths=0, **kwargs)
    else:
        artist = ax.scatter(points[:, 0], points[:, 1], s=1.0, c=values, cmap=cmap, norm=norm,
                            linewidths=0, **kwargs)
    ax.set_aspect("equal")
    return artist


def fit_marker_sizes(fig, ax, artists_and_spacings, fill=0.9):
    """Give each scatter markers about `fill` times its particle spacing across.

    artists_and_spacings: list of (PathCollection, spacing [m] or None). Call after the
    axis limits and colorbars are set: sizes depend on the final axes size."""
    fig.canvas.draw()
    bbox = ax.get_window_extent()
    x0, x1 = ax.get_xlim()
    points_per_metre = bbox.width * 72.0 / fig.dpi / max(abs(x1 - x0), 1e-300)
    for artist, spacing in artists_and_spacings:
        if spacing is None:
            size = 9.0
        else:
            size = max(0.05, (fill * spacing * points_per_metre) ** 2)
        artist.set_sizes([size])


def plot_reference(ax, reference, x_column=0, y_column=1, label=None, x_scale=1.0,
                   y_scale=1.0, **kwargs):
    """Reference points (markers, no line) from read_reference_csv."""
    style = {"marker": "o", "linestyle": "none", "markersize": 4, "markerfacecolor": "none"}
    style.update(kwargs)
    if label is None:
        label = os.path.splitext(os.path.basename(reference.path))[0]
    return ax.plot(reference.data[:, x_column] * x_scale, reference.data[:, y_column] * y_scale,
                   label=label, **style)


def new_figure(width=7.0, height=4.5, nrows=1, ncols=1, **kwargs):
    """Figure and axes (plt.subplots) of the project's default size and layout."""
    return plt.subplots(nrows, ncols, figsize=(width, height), constrained_layout=True, **kwargs)


def save_figure(fig, path, dpi=150):
    """Write a PNG and close the figure."""
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path
