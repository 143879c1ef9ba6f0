#!/usr/bin/env bash
# minmax_ab.sh [CSGC] [RUNS]: the JIT's scalar phi_f64 (A) against
# bench/ab/minmax_phi.cpp's hand-written min/max phi (B) of
# examples/union.csg, intersection.csg and difference.csg, in one process on
# bench/ab/phi_ab.c's rays, RUNS times (default 3); then csgc_jit_bench's
# JIT / interpreter ratio of each scene. On the random rays (which start
# outside every leaf, as minmax_phi.cpp assumes; checked once here: the two
# agree on every hit and miss, and their t are at most an ulp apart, its
# cube being slabs, the JIT's six half-spaces) B / A is
# what that least code gains over the generated code with the same kernels,
# and B / A times the JIT / interpreter ratio what it reaches against the
# interpreter.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
csgc=${1:-$here/build/csgc} runs=${2:-3}
bench=$(dirname "$csgc")/bench/csgc_jit_bench
work=$(mktemp -d /tmp/minmax_ab.XXXXXX)
trap 'rm -rf "$work"' EXIT
clang++ -std=c++20 -O3 -march=native -ffp-contract=off -I"$here" -c "$here/bench/ab/minmax_phi.cpp" -o "$work/minmax.o"
for s in union intersection difference; do
  "$csgc" compile "$here/examples/$s.csg" -o "$work/a.o" --header "$work/a.h" --prefix a --precision f64 --cpu native
  objcopy --redefine-sym "minmax_${s}_phi_f64=b_phi_f64" "$work/minmax.o" "$work/b.o"
  echo "double EXTENT = $(sed -n 's/^#define A_EXTENT //p' "$work/a.h");" > "$work/extent.c"
  cc -O2 "$here/bench/ab/phi_ab.c" "$work/extent.c" "$work/a.o" "$work/b.o" -o "$work/ab" -lm
  for ((r = 0; r < runs; ++r)); do echo "$s: $("$work/ab")"; done
  [ -x "$bench" ] && echo "$s: $("$bench" "$here/examples/$s.csg" 2>&1 | grep '^phi f64: jit')"
done
