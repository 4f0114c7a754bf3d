#!/usr/bin/env bash
# Fuzz the case-file reader and the message decoder with libFuzzer (docs/fuzzing.md).
#
#   scripts/fuzz.sh [--target case_file|messages|all] [--runs N] [--seed S] [--time SECONDS]
#
# Builds build/fuzz (cmake --preset fuzz: clang-14, ASan + UBSan) if needed, seeds a working
# corpus in build/fuzz/corpus/TARGET (case_file: cases/*.toml, tests/data/cases/*.toml;
# messages: one encoded message of every body type, fuzz_message_seeds; both: the kept
# inputs in tests/fuzz/regressions/TARGET/) and runs the fuzzer for a fixed budget: --runs
# inputs (default 100000) with --seed (default 1), one process, so a run is repeatable; or
# for --time seconds instead. Exit 0: no crash, no hang (an input over 10 s), no sanitizer
# report, no leak. Otherwise the input is in build/fuzz/artifacts/TARGET/ (crash-*,
# timeout-*, leak-*, oom-*): reproduce with build/fuzz/tests/fuzz/fuzz_TARGET FILE, fix, and
# keep it in tests/fuzz/regressions/TARGET/ (the unit tests of the normal build read it).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

target=all runs=100000 seed=1 seconds=""
while [ $# -gt 0 ]; do
  case "$1" in
    --target) target="$2"; shift 2 ;;
    --runs) runs="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --time) seconds="$2"; shift 2 ;;
    -h|--help) sed -n '2,15p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "fuzz.sh: unknown option $1 (see scripts/fuzz.sh --help)" >&2; exit 2 ;;
  esac
done
case "$target" in
  case_file|messages) targets=("$target") ;;
  all) targets=(case_file messages) ;;
  *) echo "fuzz.sh: --target must be case_file, messages or all, not '$target'" >&2; exit 2 ;;
esac

"$ROOT/scripts/install_deps.sh"
BUILD="$ROOT/build/fuzz"
if [ ! -f "$BUILD/build.ninja" ]; then
  cmake --preset fuzz >/dev/null || { echo "fuzz.sh: error: CMake configure failed (preset fuzz)" >&2; exit 1; }
fi
cmake --build "$BUILD" -j "$(nproc 2>/dev/null || echo 2)" \
  --target fuzz_case_file fuzz_messages fuzz_message_seeds >/dev/null \
  || { echo "fuzz.sh: error: build failed (build/fuzz)" >&2; exit 1; }

budget=(-runs="$runs")
[ -n "$seconds" ] && budget=(-max_total_time="$seconds")
status=0
for t in "${targets[@]}"; do
  corpus="$BUILD/corpus/$t"
  artifacts="$BUILD/artifacts/$t"
  rm -rf "$corpus" "$artifacts"
  mkdir -p "$corpus" "$artifacts"
  if [ "$t" = case_file ]; then
    cp cases/*.toml tests/data/cases/*.toml "$corpus/"
  else
    "$BUILD/tests/fuzz/fuzz_message_seeds" "$corpus"
  fi
  cp tests/fuzz/regressions/"$t"/* "$corpus/" 2>/dev/null || true
  echo "fuzz.sh: fuzz_$t: ${budget[*]} -seed=$seed, $(ls "$corpus" | wc -l) seeds" >&2
  # ASan's leak check at exit stays on (a leak is reported as a failure too).
  if ! "$BUILD/tests/fuzz/fuzz_$t" "${budget[@]}" -seed="$seed" -timeout=10 -rss_limit_mb=2048 \
      -max_len=16384 -print_final_stats=1 -artifact_prefix="$artifacts/" "$corpus" \
      >"$BUILD/fuzz_$t.log" 2>&1; then
    echo "fuzz.sh: FAILED: fuzz_$t found an input that crashes, hangs or trips a sanitizer:" >&2
    grep -E "==[0-9]+==ERROR|SUMMARY|Test unit written|ALARM|deadly|Live Heap" "$BUILD/fuzz_$t.log" | head -20 >&2 || true
    ls "$artifacts" >&2
    status=1
    continue
  fi
  grep -E "^Done|stat::number_of_executed_units|stat::peak_rss_mb" "$BUILD/fuzz_$t.log" >&2 || true
  echo "fuzz.sh: fuzz_$t: no crash, no hang, no sanitizer report" >&2
done
exit $status
