#!/bin/sh
# Whole-run timing with /usr/bin/time -v (docs/performance.md):
#   1. peak memory per particle: short runs of the tall dam break scaled to a = 1 m (the 1 m x 2 m
#      SPH benchmark) at dx = 0.01, 0.005, 0.0025 m; max RSS and its growth per particle;
#   2. 1 -> 2 thread speed-up of the fluid solver on the same scene at dx = 0.005 m, one run
#      with OMP_NUM_THREADS=1 and one with 2, back to back;
#   3. steps and particle-steps per second of each run (the fluid's own summary line), from
#      which the 2 s run of the 1 m x 2 m dam break at dx = 0.01 m is extrapolated.
#
#   bench/timed_runs.sh [BUILD_DIR] [WORK_DIR]     (default build/release, output/timed_runs)
#
# Prints one line per run and a summary; every report stays in WORK_DIR/<run>.time and the
# solver's log in WORK_DIR/<run>.log. The machine's load average is printed with each run:
# on a shared machine compare the figures of one invocation only.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
BUILD=${1:-$ROOT/build/release}
WORK=${2:-$ROOT/output/timed_runs}
SOLVER=$BUILD/fluid_solver/fluid_solver
[ -x "$SOLVER" ] || { echo "timed_runs.sh: $SOLVER not found; build it first (./fsi build)" >&2; exit 2; }
mkdir -p "$WORK"

# The 1 m x 2 m column: cases/dam_break_tall.toml scaled from a = 0.05715 m to a = 1 m; the
# sound speed and expected velocity scale with sqrt(a) (see the comment in the case file).
SCALE="--set fluid.column.width=1.0 --set fluid.column.height=2.0 \
 --set fluid.column.tank_length=4.0 --set fluid.column.tank_height=3.0 \
 --set fluid.sound_speed=104.6 --set fluid.expected_max_velocity=8.87"

# run NAME THREADS DX T_END
run() {
    name=$1 threads=$2 dx=$3 t_end=$4
    load=$(cut -d' ' -f1 /proc/loadavg)
    # shellcheck disable=SC2086
    OMP_NUM_THREADS=$threads /usr/bin/time -v -o "$WORK/$name.time" "$SOLVER" \
        --case "$ROOT/cases/dam_break_tall.toml" --output "$WORK/$name" --force --quiet \
        $SCALE --set fluid.dx="$dx" --set case.t_end="$t_end" \
        --set case.output_interval="$t_end" --set case.probe_interval="$t_end" \
        >"$WORK/$name.log" 2>&1
    wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$WORK/$name.time")
    rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$WORK/$name.time")
    summary=$(grep -o 'fluid run finished.*' "$WORK/$name.log" | tail -1)
    echo "$name: threads $threads, dx $dx, t_end $t_end, load $load: wall $wall, max RSS $rss kB; $summary"
}

if [ -z "${SUMMARY_ONLY:-}" ]; then  # SUMMARY_ONLY=1: only re-read the reports in WORK_DIR
    run mem_dx0.01 1 0.01 2e-3
    run mem_dx0.005 1 0.005 1e-3
    run mem_dx0.0025 1 0.0025 2.5e-4
    run threads1_dx0.005 1 0.005 2e-3
    run threads2_dx0.005 2 0.005 2e-3
fi

/usr/bin/python3 - "$WORK" <<'EOF'
import re, sys
from pathlib import Path
work = Path(sys.argv[1])
def parse(name):
    log = (work / f"{name}.log").read_text()
    rep = (work / f"{name}.time").read_text()
    m = re.search(r"t = ([0-9.e+-]+) s, (\d+) steps, (\d+) fluid \+ (\d+) ghost particles, "
                  r"([0-9.e+-]+) s wall, ([0-9.e+-]+) particle-steps/s", log)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", rep).group(1))
    cpu = sum(float(v) for v in re.findall(r"(?:User|System) time \(seconds\): ([0-9.]+)", rep))
    r = dict(t=float(m.group(1)), steps=int(m.group(2)), fluid=int(m.group(3)),
             ghosts=int(m.group(4)), wall=float(m.group(5)), rate=float(m.group(6)), rss=rss,
             cpu=cpu)
    # per CPU second of the whole process (set-up included): what a loaded machine can show
    r["cpu_rate"] = r["fluid"] * r["steps"] / cpu
    return r
mem = [parse(n) for n in ("mem_dx0.01", "mem_dx0.005", "mem_dx0.0025")]
for a, b in zip(mem, mem[1:]):
    n_a, n_b = a["fluid"] + a["ghosts"], b["fluid"] + b["ghosts"]
    print(f"memory growth {n_a} -> {n_b} particles (fluid + ghosts): "
          f"{(b['rss'] - a['rss']) * 1024 / (n_b - n_a):.0f} bytes per particle")
for r in mem:
    n = r["fluid"] + r["ghosts"]
    print(f"max RSS {r['rss'] / 1024:.1f} MB at {n} particles: {r['rss'] * 1024 / n:.0f} bytes "
          f"per particle including the fixed part; {r['rate']:.4g} fluid particle-steps per "
          f"wall second, {r['cpu_rate']:.4g} per CPU second (set-up included)")
one, two = parse("threads1_dx0.005"), parse("threads2_dx0.005")
print(f"1 -> 2 threads (dx 0.005, {one['fluid']} fluid particles, {one['steps']} steps): "
      f"{one['rate']:.4g} -> {two['rate']:.4g} particle-steps/s, speed-up "
      f"{two['rate'] / one['rate']:.2f}")
base = mem[0]
dt = base["t"] / base["steps"]
for r, label in ((base, "1 thread"),):
    steps_2s = 2.0 / dt
    minutes = steps_2s * base["fluid"] / r["cpu_rate"] / 60
    print(f"1 m x 2 m dam break, dx 0.01 ({base['fluid']} fluid particles), mean dt {dt:.3g} s "
          f"over the first {base['steps']} steps: 2 s = {steps_2s:.0f} steps; at "
          f"{r['cpu_rate']:.4g} particle-steps per CPU second ({label}) about {minutes:.0f} min "
          f"of one core (extrapolated; the time step shrinks when the front speeds up)")
EOF
