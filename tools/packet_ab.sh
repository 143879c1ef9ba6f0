#!/usr/bin/env bash
# packet_ab.sh [--scalar | --f64] CSGC_A CSGC_B SCENE.csg [TAN_HALF_FOV [scale]]:
# the f32 packet entry points of one scene as two csgc binaries compile them,
# timed in one process (bench/ab/packet_ab.c), for comparing code generators
# on a noisy machine. Prints camera and random-ray Mrays/s of A and B and B/A.
# --f64: the f64 packet entry points. --scalar: the scalar phi_f64 instead
# (bench/ab/phi_ab.c), with the count of rays whose t differs between the
# two. `scale`: the camera of the scale benchmark (bench/scale_bench.cpp:
# from (0, 0, 5) along -z), for tools/gen_spheres.py's scenes.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
driver=packet_ab precision=f32 define=
if [ "${1:-}" = --scalar ]; then
  driver=phi_ab precision=f64
  shift
elif [ "${1:-}" = --f64 ]; then
  precision=f64 define=-DF64
  shift
fi
a=$1 b=$2 scene=$3 fov=${4:-0.5} camera=${5:-}
work=$(mktemp -d /tmp/packet_ab.XXXXXX)
trap 'rm -rf "$work"' EXIT
"$a" compile "$scene" -o "$work/a.o" --prefix a --precision $precision --cpu native
"$b" compile "$scene" -o "$work/b.o" --header "$work/b.h" --prefix b --precision $precision --cpu native
extent=$(sed -n 's/^#define B_EXTENT //p' "$work/b.h")
width=$(sed -n "s/^#define B_PACKET_WIDTH_${precision^^} //p" "$work/b.h")
echo "double EXTENT = $extent;" > "$work/extent.c"
cc -O2 -DW="$width" $define "$here/bench/ab/$driver.c" "$work/extent.c" "$work/a.o" "$work/b.o" -o "$work/ab" -lm
echo "$(basename "$scene" .csg): $("$work/ab" "$fov" $camera)"
