#!/usr/bin/env bash
# fsi - one entry point: installs what is missing, builds incrementally, then acts.
#
#   ./fsi run CASE.toml [--output DIR] [--set key=value]... [--force] [--quiet]
#   ./fsi test [--preset release|asan|release-3d] [--slow] [--no-3d] [-- extra ctest args]
#   ./fsi build [--preset release|debug|asan|release-3d]
#   ./fsi plot OUTPUT_DIR            (PNG figures of a finished run)
#   ./fsi conform --solid PATH --case CASE [...]   (conformance kit, conformance/README.md)
#   ./fsi keys DIR [--force]         (CURVE keys for runs over tcp://, docs/coupling.md §5)
#   ./fsi fuzz [--target case_file|messages|all] [--runs N] [--seed S] [--time SECONDS]
#                                    (libFuzzer on the case-file reader and the message decoder, docs/fuzzing.md)
#   ./fsi setup                      (install the Debian packages only)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"

usage() { sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; }

setup() { "$ROOT/scripts/install_deps.sh"; }

build() {
  local preset="$1"
  setup
  if [ ! -f "build/$preset/build.ninja" ]; then
    cmake --preset "$preset" >/dev/null || { echo "fsi: error: CMake configure failed (preset $preset)" >&2; exit 1; }
  fi
  local jobs; jobs="$(nproc 2>/dev/null || echo 2)"
  cmake --build --preset "$preset" -j "$jobs" || { echo "fsi: error: build failed (preset $preset)" >&2; exit 1; }
}

cmd="${1:-}"; [ $# -gt 0 ] && shift
case "$cmd" in
  setup) setup ;;
  build)
    preset=release
    while [ $# -gt 0 ]; do case "$1" in --preset) preset="$2"; shift 2 ;; *) echo "fsi build: unknown option $1" >&2; exit 2 ;; esac; done
    build "$preset" ;;
  test)
    # The default set (preset release, CI) is the 2D suite and then the 3D build's unit tests
    # and 3D verification (preset release-3d, labels unit and dim3); --no-3d leaves the 3D part
    # out, --preset release-3d runs it alone.
    preset=release; slow=0; with_3d=1; extra=()
    while [ $# -gt 0 ]; do
      case "$1" in
        --preset) preset="$2"; shift 2 ;;
        --slow) slow=1; shift ;;
        --no-3d) with_3d=0; shift ;;
        --) shift; extra=("$@"); break ;;
        *) echo "fsi test: unknown option $1" >&2; exit 2 ;;
      esac
    done
    build "$preset"
    jobs="$(nproc 2>/dev/null || echo 2)"
    status=0
    if [ "$slow" = 1 ]; then
      ctest --test-dir "build/$preset" --output-on-failure -L slow "${extra[@]}" || status=$?
    elif [ "$preset" = asan ]; then
      ctest --test-dir "build/$preset" --output-on-failure -j "$jobs" -L unit "${extra[@]}" || status=$?
    elif [ "$preset" = release-3d ]; then
      ctest --test-dir "build/$preset" --output-on-failure -j "$jobs" -L 'unit|dim3' "${extra[@]}" || status=$?
    else
      ctest --test-dir "build/$preset" --output-on-failure -j "$jobs" -LE slow "${extra[@]}" || status=$?
    fi
    if [ "$preset" = release ] && [ "$slow" = 0 ] && [ "$with_3d" = 1 ]; then
      echo "fsi test: the 3D build (preset release-3d): unit tests and 3D verification"
      build release-3d
      ctest --test-dir build/release-3d --output-on-failure -j "$jobs" -L 'unit|dim3' "${extra[@]}" || status=1
    fi
    exit "$status" ;;
  run)
    [ $# -ge 1 ] || { echo "fsi run: missing case file (e.g. ./fsi run cases/dam_break_tall.toml)" >&2; exit 2; }
    build release
    exec /usr/bin/python3 "$ROOT/scripts/run_case.py" --build-dir "$ROOT/build/release" "$@" ;;
  conform)
    [ $# -ge 1 ] || { echo "fsi conform: missing --solid PATH --case CASE (see conformance/README.md)" >&2; exit 2; }
    build release
    exec "$ROOT/build/release/conformance/fsi_conform" "$@" ;;
  keys)
    [ $# -ge 1 ] || { echo "fsi keys: missing the key directory (e.g. ./fsi keys keys/)" >&2; exit 2; }
    build release
    exec "$ROOT/build/release/coupler/fsi_keys" "$@" ;;
  fuzz) exec "$ROOT/scripts/fuzz.sh" "$@" ;;
  plot)
    setup
    exec /usr/bin/python3 "$ROOT/scripts/plot_run.py" "$@" ;;
  ""|-h|--help|help) usage ;;
  *) echo "fsi: unknown command '$cmd'" >&2; usage >&2; exit 2 ;;
esac
