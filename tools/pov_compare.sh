#!/usr/bin/env bash
# Trace time of csgc render against POV-Ray 3.7 on OpenSCAD examples: same scene
# (converted through the scene IR by csg2pov.py), camera, size, 1 spp, one
# directional light with shadows, same thread count; best of N runs each. Both
# trace times leave out the set-up (POV-Ray's parse, csgc's -O3 compile:
# render --optimized).
# Usage: tools/pov_compare.sh [CSGC] [RUNS]   (default build/csgc, 3)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
csgc=${1:-$here/build/csgc}
runs=${2:-3}
size=1024x768
work=$(mktemp -d /tmp/pov_compare.XXXXXX)
trap 'rm -rf "$work"' EXIT
ex=/usr/share/openscad/examples

best() { sort -g | head -1; }

printf '%-12s %7s %16s %14s %9s\n' scene threads povray_trace_s csgc_trace_s speedup
for name in CSG example001 example024; do
  scad=$(ls $ex/*/$name.scad | head -1)
  openscad -o "$work/$name.csg" "$scad" >/dev/null 2>&1
  "$csgc" dump --ir "$work/$name.csg" >"$work/$name.ir"
  cam=$(/usr/bin/python3 "$here/tools/csg2pov.py" "$work/$name.ir" -o "$work/$name.pov" --size $size)
  for t in 1 2; do
    pov=$(for r in $(seq "$runs"); do
      povray -D -A +W${size%x*} +H${size#*x} +WT$t +I"$work/$name.pov" +O"$work/$name.png" 2>&1 |
        sed -n 's/.*Trace Time:.*(\([0-9.]*\) seconds).*/\1/p'
    done | best)
    ours=$(for r in $(seq "$runs"); do
      # shellcheck disable=SC2086
      "$csgc" render "$work/$name.csg" -o "$work/$name.csgc.png" --size $size $cam \
        --threads $t --spp 1 --optimized --stats --quiet | sed -n 's/^trace_seconds: //p'
    done | best)
    speed=$(awk -v a="$pov" -v b="$ours" 'BEGIN { printf "%.2f", a / b }')
    printf '%-12s %7s %16s %14s %9s\n' "$name" "$t" "$pov" "$ours" "${speed}x"
  done
done
