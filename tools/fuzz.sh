#!/usr/bin/env bash
# fuzz.sh [SECONDS]: builds the libFuzzer targets of tests/fuzz in build-fuzz
# (clang, ASan + UBSan) and runs each for a bounded time; fails on any crash,
# hang (-timeout), leak, out-of-memory (-rss_limit_mb) or sanitizer report.
#   SECONDS  total fuzzing time, split over the targets (default 60)
# First every saved finding (tests/fuzz/crashes/<target>/*) is replayed, so a
# fixed bug stays fixed. New inputs go to build-fuzz/work/, crashers to
# build-fuzz/artifacts/ (copy one to tests/fuzz/crashes/<target>/ once fixed).
set -euo pipefail
cd "$(dirname "$0")/.."
total="${1:-60}"
build="${CSGC_FUZZ_BUILD:-build-fuzz}"

# A clang whose libFuzzer runtime is installed: clang-14 (Debian 12's), else 19.
cxx=""
for v in 14 19; do
  if command -v "clang++-$v" >/dev/null &&
     ls /usr/lib/llvm-$v/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
    cxx="clang++-$v"
    break
  fi
done
if [ -z "$cxx" ]; then
  echo "fuzz: installing clang-14 and its libFuzzer runtime" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang-14 libclang-rt-14-dev >&2
  cxx=clang++-14
fi

if [ ! -f "$build/build.ninja" ]; then
  cmake -S tests/fuzz -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo >&2
fi
ninja -C "$build" >&2
tests/fuzz/make_corpus.sh "$build/corpus"

# target, its seed corpus, its share of the time (percent), extra flags
targets=(
  "compile compile 45 -dict=tests/fuzz/csg.dict"
  "interp compile 35 -dict=tests/fuzz/csg.dict"
  "query_line query 20"
)
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
status=0
for entry in "${targets[@]}"; do
  read -r name seeds share flags <<<"$entry"
  bin="$build/fuzz_$name"
  saved="tests/fuzz/crashes/$name"
  if compgen -G "$saved/*" >/dev/null; then
    if ! "$bin" -runs=1 "$saved"/* >"$build/replay_$name.log" 2>&1; then
      echo "fuzz: $name: a saved finding fails again (see $build/replay_$name.log)" >&2
      tail -30 "$build/replay_$name.log" >&2
      status=1
      continue
    fi
  fi
  secs=$((total * share / 100))
  [ "$secs" -ge 1 ] || secs=1
  mkdir -p "$build/work/$name" "$build/artifacts"
  # shellcheck disable=SC2086 # flags is a list
  if "$bin" -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=4096 \
       -print_final_stats=1 -artifact_prefix="$build/artifacts/$name-" $flags \
       "$build/work/$name" "$build/corpus/$seeds" >"$build/fuzz_$name.log" 2>&1; then
    echo "fuzz: $name: $(grep -E '^stat::number_of_executed_units' "$build/fuzz_$name.log" | awk '{print $2}') runs in ${secs}s, no findings" >&2
  else
    echo "fuzz: $name: FINDING (see $build/fuzz_$name.log, input in $build/artifacts/)" >&2
    grep -E -A25 'ERROR:|runtime error|Test unit written' "$build/fuzz_$name.log" | head -60 >&2
    status=1
  fi
done
exit $status
