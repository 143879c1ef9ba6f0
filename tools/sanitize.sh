#!/usr/bin/env bash
# sanitize.sh [CTEST ARGS...]: the whole ctest suite built with AddressSanitizer
# and UndefinedBehaviorSanitizer (-DCSGC_SANITIZE=ON) in build-asan; any
# sanitizer report fails the test it happens in. Extra arguments go to ctest
# (e.g. -E 'openscad/' to leave out the OpenSCAD conformance tests).
# CSGC_ASAN_TARGETS: the ninja targets to build (default: all; "csgc
# csgc_tests csgc_scale_bench_jit" is enough for every test but the OpenSCAD
# ones; bench/scale_agrees runs the last).
set -euo pipefail
cd "$(dirname "$0")/.."
build="${CSGC_ASAN_BUILD:-build-asan}"

# -O1 -g1 (line tables: the reports' stack traces keep file and line) instead
# of RelWithDebInfo's -O2 -g: the instrumented build compiles in about half
# the time, the point of a build that only runs the tests.
if [ ! -f "$build/build.ninja" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCSGC_SANITIZE=ON \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" >&2
fi
# OpenSCAD's exports (minutes of CGAL rendering, none of it csgc's code) are
# cached per build folder and redone only when older than their .scad: start
# from build/'s cache when there is one.
cache=tests/openscad/exports
if [ -d "build/$cache" ] && [ ! -d "$build/$cache" ]; then
  mkdir -p "$build/$(dirname "$cache")"
  cp -a "build/$cache" "$build/$cache"
fi
# shellcheck disable=SC2086 # (a list of targets)
ninja -C "$build" ${CSGC_ASAN_TARGETS:-} >&2

# Leaks count as failures; UBSan stops at the first report (the build passes
# -fno-sanitize-recover) and says where.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
start=$SECONDS
status=0
ctest --test-dir "$build" --output-on-failure -j2 --timeout 900 "$@" || status=$?
echo "sanitize: ctest under ASan + UBSan took $((SECONDS - start)) s" >&2
exit $status
