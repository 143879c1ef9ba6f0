#!/usr/bin/env bash
# packet_ab.sh CSGC_A CSGC_B SCENE.csg [TAN_HALF_FOV]: the f32 packet entry
# points of one scene as two csgc binaries compile them, timed in one
# process (bench/ab/packet_ab.c), for comparing code generators on a noisy
# machine. Prints camera and random-ray Mrays/s of A and B and B/A.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
a=$1 b=$2 scene=$3 fov=${4:-0.5}
work=$(mktemp -d /tmp/packet_ab.XXXXXX)
trap 'rm -rf "$work"' EXIT
"$a" compile "$scene" -o "$work/a.o" --prefix a --precision f32 --cpu native
"$b" compile "$scene" -o "$work/b.o" --header "$work/b.h" --prefix b --precision f32 --cpu native
extent=$(sed -n 's/^#define B_EXTENT //p' "$work/b.h")
echo "double EXTENT = $extent;" > "$work/extent.c"
cc -O2 "$here/bench/ab/packet_ab.c" "$work/extent.c" "$work/a.o" "$work/b.o" -o "$work/ab" -lm
echo "$(basename "$scene" .csg): $("$work/ab" "$fov")"
