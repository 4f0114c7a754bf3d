"""Bit-for-bit comparison of two coupled-run output directories (docs/coupling.md, "Checkpoint
and restart"): probes.csv byte-equal, every HDF5 dataset and attribute of the snapshot files
equal (values and shapes), windows.csv equal except its wall-time columns.

    /usr/bin/python3 compare_runs.py RUN_A RUN_B      (exit 0: identical, 1: the differences)
"""
import os
import sys

os.environ.setdefault("HDF5_USE_FILE_LOCKING", "FALSE")
import h5py  # noqa: E402
import numpy  # noqa: E402

# windows.csv columns that hold wall-clock times (differ between any two runs).
WALL_COLUMNS = ("fluid_wall_s", "solid_wall_s", "window_wall_s")


def h5_items(path):
    """{name: (kind, value)} for every group attribute, dataset and dataset attribute."""
    items = {}
    with h5py.File(path, "r") as h5:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                items[name] = ("dataset", obj[()])
            for key, value in obj.attrs.items():
                items[f"{name}@{key}"] = ("attribute", value)
        for key, value in h5.attrs.items():
            items[f"/@{key}"] = ("attribute", value)
        h5.visititems(visit)
    return items


def same_value(a, b):
    a, b = numpy.asarray(a), numpy.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    return a.tobytes() == b.tobytes()  # bit for bit (NaN == NaN, -0 != +0)


def compare_h5(a, b, problems):
    items_a, items_b = h5_items(a), h5_items(b)
    for name in sorted(set(items_a) | set(items_b)):
        if name not in items_a or name not in items_b:
            problems.append(f"{os.path.basename(a)}: '{name}' only in "
                            f"{'the first' if name in items_a else 'the second'} run")
        elif not same_value(items_a[name][1], items_b[name][1]):
            problems.append(f"{os.path.basename(a)}: '{name}' differs")
    return len(items_a)


def compare_windows(a, b, problems):
    rows_a = open(a).read().splitlines()
    rows_b = open(b).read().splitlines()
    header = rows_a[0].split(",") if rows_a else []
    keep = [i for i, column in enumerate(header) if column not in WALL_COLUMNS]
    if len(rows_a) != len(rows_b):
        problems.append(f"windows.csv: {len(rows_a)} vs {len(rows_b)} lines")
    for k, (ra, rb) in enumerate(zip(rows_a, rows_b)):
        fa, fb = ra.split(","), rb.split(",")
        if len(fa) != len(fb) or any(fa[i] != fb[i] for i in keep):
            problems.append(f"windows.csv line {k + 1} differs:\n  {ra}\n  {rb}")
            break


def compare(run_a, run_b):
    """List of differences between two run directories (empty: identical)."""
    problems = []
    for program in ("fluid", "solid"):
        probe_a = os.path.join(run_a, program, "probes.csv")
        probe_b = os.path.join(run_b, program, "probes.csv")
        if open(probe_a, "rb").read() != open(probe_b, "rb").read():
            problems.append(f"{program}/probes.csv differs")
        h5_a = os.path.join(run_a, program, f"{program}.h5")
        h5_b = os.path.join(run_b, program, f"{program}.h5")
        if compare_h5(h5_a, h5_b, problems) == 0:
            problems.append(f"{program}.h5 holds nothing")
    compare_windows(os.path.join(run_a, "coupler", "windows.csv"),
                    os.path.join(run_b, "coupler", "windows.csv"), problems)
    return problems


if __name__ == "__main__":
    found = compare(sys.argv[1], sys.argv[2])
    for line in found:
        print(line)
    print("identical" if not found else f"{len(found)} differences")
    sys.exit(1 if found else 0)
