#!/usr/bin/python3
"""Tip displacement of the dam break on an elastic plate against the published histories.

    plate_tip.py RUN_DIR [RUN_DIR ...] [--labels L ...] [--time-logs LOG ...] [--png FILE]
                 [--check [--whole-span]]

RUN_DIR is the output of `./fsi run cases/dam_break_elastic_plate.toml` (it reads
RUN_DIR/solid/probes.csv, column tip.ux). Prints the peak u_x(A), its time and the first time
|u_x| exceeds 1 mm, for each run and for each reference
(../shared/refdata/walhorn_plate_tip_xdisp_*.csv), and draws them in one PNG. Several runs
(e.g. a resolution study) are drawn together, labelled by --labels; --time-logs gives, per
run, a file ending with the report of `/usr/bin/time -v` (its wall time is printed).

It also prints, for each run, the RMS difference of u_x(A) from the mean of the four published
histories over the span the run and the histories share, and over its first and second halves,
beside the same figure for each published history against the mean of the other three.

--check (exit 1 if one fails, for the first RUN_DIR; CTest fsi_validation_plate_tip_*):
  - peak u_x(A) within the published scatter of the published peaks: from 4 % below the lowest
    to 4 % above the highest (0.0450-0.0483 m, ../shared/refdata/README.md: the codes differ by
    about +-4 % in peak, +-0.02 s in timing; the band a good result falls in);
  - its time within 0.02 s of the published peak times (0.217-0.260 s), for the same reason;
  - the RMS difference from the mean of the four over the span covered no larger than the
    largest RMS difference of one published history from the mean of the other three over the
    same span: the run is no further from the published consensus than the codes that make it.
    The bound comes from the published histories alone: each of them, held out, is an
    independent code against the consensus of the others, the question asked of the run (held
    out, a history is not part of the mean it is compared with, as the run is not part of the
    mean of the four);
    over the whole span they share (0.001-0.695 s) the four held-out figures are 0.0038-0.0081
    m, so the bound is 0.0081 m (Bogaers 2016 QN-LS against the other three); 0.0034-0.0039 m
    over the first half and 0.0042-0.0108 m over the second, where the codes differ most after
    the plate's first swing (the halves are printed, not asserted).
The run must reach past the latest published peak time + 0.02 s, or the peak is not judged.
With --whole-span (CTest fsi_validation_plate_tip_full) it must also cover the whole span the
published histories share (to their earliest end, 0.695 s, less one probe interval), so that
a run that stopped early fails instead of being judged on what it covers.
Without the reference data (--refdata, default ../shared/refdata beside the checkout) --check
exits 77, which CTest reports as skipped.
"""

import argparse
import csv
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

REFDATA = Path(__file__).resolve().parents[3].parent / "shared" / "refdata"
PEAK_SCATTER = 0.04  # relative spread of the published peaks (refdata README: about +-4 %)
TIME_SCATTER = 0.02  # [s] spread of the published peak times (refdata README: about +-0.02 s)
RMS_STEP = 1e-3  # [s] grid of the RMS comparison (the probe interval of the plate case)
SKIPPED = 77  # exit code of --check without reference data (CTest SKIP_RETURN_CODE)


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


def interpolate(t, u, x):
    """Piecewise-linear u(x) of the samples (t, u), t increasing, x inside [t0, t_end]."""
    k = 0
    out = []
    for xi in x:
        while k + 1 < len(t) - 1 and t[k + 1] < xi:
            k += 1
        w = (xi - t[k]) / (t[k + 1] - t[k])
        out.append(u[k] + w * (u[k + 1] - u[k]))
    return out


def rms(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)) / len(a))


def rms_table(run, references):
    """RMS of the run and of each reference (against the mean of the other three) from the
    mean of the references, over [t0, t1] (the span all of them cover) and its two halves."""
    t0 = max([run[0][0]] + [r[0][0] for r in references.values()])
    t1 = min([run[0][-1]] + [r[0][-1] for r in references.values()])
    grid = [t0 + k * RMS_STEP for k in range(int((t1 - t0) / RMS_STEP) + 1)]
    values = {name: interpolate(t, u, grid) for name, (t, u) in references.items()}
    mean = [sum(v[k] for v in values.values()) / len(values) for k in range(len(grid))]
    mid = 0.5 * (t0 + t1)
    spans = {"whole": (t0, t1), "first half": (t0, mid), "second half": (mid, t1)}
    table = {}
    own = interpolate(run[0], run[1], grid)
    for span, (a, b) in spans.items():
        idx = [k for k, x in enumerate(grid) if a <= x <= b]
        row = {"run": rms([own[k] for k in idx], [mean[k] for k in idx])}
        for name, v in values.items():
            others = [sum(w[k] for n, w in values.items() if n != name) / (len(values) - 1)
                      for k in idx]
            row[name] = rms([v[k] for k in idx], others)
        table[span] = (a, b, row)
    return table


def check(run_t, run_u, references, whole_span=False):
    """The --check criteria (see the module doc); returns the list of failures."""
    failures = []
    if whole_span:
        common_end = min(t[-1] for t, _ in references.values())
        ok = run_t[-1] >= common_end - RMS_STEP
        print(f"check: the run ends at t = {run_t[-1]:.3f} s, the published histories share "
              f"0-{common_end:.3f} s: {'PASS' if ok else 'FAIL'}")
        if not ok:
            failures.append(f"the run ends at t = {run_t[-1]:.3f} s, before the end of the span "
                            f"the published histories share ({common_end:.3f} s)")
    peaks = [summary(t, u)[:2] for t, u in references.values()]
    lo = min(p for p, _ in peaks) * (1.0 - PEAK_SCATTER)
    hi = max(p for p, _ in peaks) * (1.0 + PEAK_SCATTER)
    t_lo = min(tp for _, tp in peaks) - TIME_SCATTER
    t_hi = max(tp for _, tp in peaks) + TIME_SCATTER
    if run_t[-1] < t_hi:
        return failures + [f"the run ends at t = {run_t[-1]:.3f} s, before {t_hi:.3f} s (latest "
                           f"published peak + {TIME_SCATTER} s): its peak cannot be judged"]
    peak, t_peak, _ = summary(run_t, run_u)
    ok = lo <= peak <= hi
    print(f"check: peak u_x(A) = {peak:.4f} m in [{lo:.4f}, {hi:.4f}] m: "
          f"{'PASS' if ok else 'FAIL'}")
    if not ok:
        failures.append(f"peak u_x(A) = {peak:.4f} m outside [{lo:.4f}, {hi:.4f}] m")
    ok = t_lo <= t_peak <= t_hi
    print(f"check: peak time {t_peak:.3f} s in [{t_lo:.3f}, {t_hi:.3f}] s: "
          f"{'PASS' if ok else 'FAIL'}")
    if not ok:
        failures.append(f"peak time {t_peak:.3f} s outside [{t_lo:.3f}, {t_hi:.3f}] s")
    a, b, row = rms_table((run_t, run_u), references)["whole"]
    bound = max(v for name, v in row.items() if name != "run")
    ok = row["run"] <= bound
    print(f"check: RMS from the mean of the four over {a:.3f}-{b:.3f} s = {row['run']:.4f} m "
          f"<= largest published {bound:.4f} m: {'PASS' if ok else 'FAIL'}")
    if not ok:
        failures.append(f"RMS {row['run']:.4f} m > {bound:.4f} m over {a:.3f}-{b:.3f} s")
    return failures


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
    parser.add_argument("--check", action="store_true",
                        help="exit 1 unless the first run meets the criteria of the module doc")
    parser.add_argument("--whole-span", action="store_true",
                        help="with --check: fail unless the first run covers the whole span the "
                             "published histories share")
    parser.add_argument("--refdata", type=Path, default=REFDATA,
                        help="the reference data folder (default ../shared/refdata beside the "
                             "checkout)")
    args = parser.parse_args()
    labels = args.labels or ["this run" if len(args.run_dirs) == 1 else d.name
                             for d in args.run_dirs]
    if len(labels) != len(args.run_dirs):
        parser.error("give one label per run directory")
    if args.time_logs and len(args.time_logs) != len(args.run_dirs):
        parser.error("give one time log per run directory")
    references = {ref.stem.replace("walhorn_plate_tip_xdisp_", ""): read_columns(ref)
                  for ref in sorted(args.refdata.glob("walhorn_plate_tip_xdisp_*.csv"))}
    if len(references) != 4:
        message = (f"expected the four published histories walhorn_plate_tip_xdisp_*.csv in "
                   f"{args.refdata}, found {len(references)}")
        if args.check and not references:
            # A checkout without the reference data beside it: nothing to judge against.
            print(f"plate_tip: SKIPPED: {message} (give --refdata DIR)")
            return SKIPPED
        parser.error(message)
    fig, ax = plt.subplots(figsize=(7, 4))
    styles = ["k-", "b-", "r-", "g-", "m-"]
    runs = []
    for k, (run_dir, label) in enumerate(zip(args.run_dirs, labels)):
        t, u = read_columns(run_dir / "solid" / "probes.csv", "t", "tip.ux")
        runs.append((t, u))
        peak, t_peak, onset = summary(t, u)
        wall = f", wall {wall_time(args.time_logs[k]):.0f} s" if args.time_logs else ""
        print(f"{label}: peak u_x(A) = {peak:.4f} m at t = {t_peak:.3f} s, onset {onset:.3f} s, "
              f"end t = {t[-1]:.3f} s{wall}")
        for span, (a, b, row) in rms_table((t, u), references).items():
            published = ", ".join(f"{n} {v:.4f}" for n, v in row.items() if n != "run")
            print(f"  RMS from the mean of the four, {span} {a:.3f}-{b:.3f} s: {row['run']:.4f} m "
                  f"(each published one from the mean of the other three: {published})")
        ax.plot(t, u, styles[k % len(styles)], lw=2 if k == 0 else 1.5,
                label=f"ULPH-NOSBPD ({label})" if args.labels is None else f"ULPH + {label}")
    for name, (rt, ru) in references.items():
        p, tp, o = summary(rt, ru)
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
    if args.check:
        failures = check(*runs[0], references, args.whole_span)
        for failure in failures:
            print(f"plate_tip: FAILED: {failure}", file=sys.stderr)
        return 1 if failures else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
