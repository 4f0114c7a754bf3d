#!/bin/sh
# The speed benchmark of docs/performance.md: the 1 m x 2 m dam break (cases/dam_break_tall.toml
# at a = 1 m, dx = 0.01 m: 20,000 fluid particles, c0 = 88.6 m/s), 0.3 s of physical time,
# two OpenMP threads -- the command of the speed target, whole runs under /usr/bin/time -v.
# Builds (and integrators) are run interleaved, ROUNDS times, so that a change of the machine's
# load hits every variant alike; compare the figures of one invocation only.
#
#   bench/dam_break_1x2.sh [--rounds N] [--t-end T] [--threads N] [--case FILE] WORK_DIR VARIANT...
#   VARIANT = NAME=BUILD_DIR[:INTEGRATOR]    (INTEGRATOR: predictor_corrector | verlet; without
#             it the case's default, and no fluid.integrator key for builds that predate it)
#
# e.g. bench/dam_break_1x2.sh output/speed base=../base/build/dev new=build/dev \
#          new_verlet=build/dev:verlet
# Prints one line per run (wall, user, steps, load average before it) and, per variant, the
# median wall time and its ratio to the first variant's. Every variant reads this checkout's
# cases/dam_break_tall.toml (or --case FILE): a build older than one of its keys refuses it,
# so compare such a build with a copy of the case file it knows.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
ROUNDS=2
T_END=0.3
THREADS=2
CASE=$ROOT/cases/dam_break_tall.toml
while [ $# -gt 0 ]; do
    case $1 in
    --rounds) ROUNDS=$2; shift 2 ;;
    --t-end) T_END=$2; shift 2 ;;
    --threads) THREADS=$2; shift 2 ;;
    --case) CASE=$2; shift 2 ;;
    *) break ;;
    esac
done
[ $# -ge 2 ] || { sed -n '2,14p' "$0" >&2; exit 2; }
WORK=$1
shift
mkdir -p "$WORK"
for variant in "$@"; do
    build=${variant#*=}
    build=${build%%:*}
    [ -x "$build/fluid_solver/fluid_solver" ] || {
        echo "dam_break_1x2.sh: $build/fluid_solver/fluid_solver not found (variant $variant)" >&2
        exit 2
    }
done

round=1
while [ "$round" -le "$ROUNDS" ]; do
    for variant in "$@"; do
        name=${variant%%=*}
        spec=${variant#*=}
        build=${spec%%:*}
        # The integrator key only when the variant names one (a build from before the key
        # would refuse it).
        integrator_key=""
        [ "$spec" != "$build" ] && integrator_key="--set fluid.integrator=${spec#*:}"
        load=$(cut -d' ' -f1 /proc/loadavg)
        out=$WORK/${name}_$round
        # shellcheck disable=SC2086
        OMP_NUM_THREADS=$THREADS /usr/bin/time -v -o "$out.time" \
            "$build/fluid_solver/fluid_solver" --case "$CASE" \
            --output "$out" --force --quiet \
            --set fluid.column.width=1 --set fluid.column.height=2 \
            --set fluid.column.tank_length=4 --set fluid.column.tank_height=3 \
            --set fluid.tank.headroom=6 --set fluid.dx=0.01 --set fluid.sound_speed=88.6 \
            --set fluid.expected_max_velocity=8.86 --set case.t_end="$T_END" \
            --set case.output_interval=0.1 --set case.probe_interval=0.01 \
            $integrator_key >"$out.log" 2>&1 || {
            echo "dam_break_1x2.sh: run $name round $round failed; see $out.log" >&2
            exit 1
        }
        wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$out.time" |
            awk -F: '{ s = 0; for (i = 1; i <= NF; i++) s = 60 * s + $i; print s }')
        user=$(sed -n 's/.*User time (seconds): //p' "$out.time")
        steps=$(sed -n 's/.*finished: t = [^,]*, \([0-9]*\) steps.*/\1/p' "$out.log" | head -n 1)
        echo "$name round $round: wall $wall s, user $user s, $steps steps, load $load"
        echo "$name $wall" >>"$WORK/walls.txt.$$"
    done
    round=$((round + 1))
done

echo "median wall time per variant (ratio to the first):"
first=""
for variant in "$@"; do
    name=${variant%%=*}
    median=$(awk -v n="$name" '$1 == n { print $2 }' "$WORK/walls.txt.$$" | sort -g |
        awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }')
    [ -z "$first" ] && first=$median
    echo "$name: $median s ($(awk -v a="$median" -v b="$first" 'BEGIN { printf "%.3f", a / b }'))"
done
rm -f "$WORK/walls.txt.$$"
