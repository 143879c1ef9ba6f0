#!/usr/bin/env bash
# jit_table.sh [BUILD] [RAYS]: the JIT figures of issue 3 as a Markdown table,
# one row per scene: the repository's examples and OpenSCAD's pure-3D
# examples (exported by the OpenSCAD conformance fixture into
# BUILD/tests/openscad/exports, or now with openscad when that is missing).
# Single thread, best of 5 runs per rate (bench/jit/jit_bench.cpp).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
rays=${2:-262144}
bench=$build/bench/csgc_jit_bench
work=$(mktemp -d /tmp/jit_table.XXXXXX)
trap 'rm -rf "$work"' EXIT

scenes=("$here"/examples/*.csg)
exports=$build/tests/openscad/exports
for stl in "$exports"/*.fn24.stl; do
  [ -e "$stl" ] || break
  scenes+=("${stl%.fn24.stl}.csg")
done
if [ ${#scenes[@]} -eq "$(ls "$here"/examples/*.csg | wc -l)" ] && command -v openscad >/dev/null; then
  for scad in /usr/share/openscad/examples/*/*.scad; do
    out="$work/$(basename "$(dirname "$scad")")-$(basename "${scad%.scad}").csg"
    openscad -o "$out" "$scad" >/dev/null 2>&1 || continue
    "$build/csgc" check "$out" >/dev/null 2>&1 && scenes+=("$out")
  done
fi

echo "| scene | leaves | latency ms, O3 (median) | latency ms, tiered (O0 first) | packet compile ms | phi f64 jit Mrays/s | tier-0 (O0) | interp Mrays/s | jit/interp | phi f32 scalar | packet | packet/scalar | camera rays: f32 scalar | packet | packet/scalar | packets in blocks | blocks/scalar |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for s in "${scenes[@]}"; do
  "$build/csgc" check "$s" >/dev/null 2>&1 || continue
  out=$("$bench" "$s" "$rays" 2>&1) || { echo "| $(basename "$s" .csg) | failed | | | | | | | | | | | | | | | |"; continue; }
  leaves=$(sed -n 's/.*: \([0-9]*\) leaves.*/\1/p' <<<"$out")
  lat=$(sed -n 's/.*(jit, O[0-3]): median \([0-9.]*\) ms.*/\1/p' <<<"$out")
  tier=$(sed -n 's/.*tiered: O0 first): median \([0-9.]*\) ms.*/\1/p' <<<"$out")
  t0=$(sed -n 's/^phi f64, tier 0 (O0): \([0-9.]*\) Mrays.*/\1/p' <<<"$out")
  pk=$(sed -n 's/.*first call: \([0-9.]*\) ms.*/\1/p' <<<"$out")
  read -r j i ji < <(sed -n 's/^phi f64: jit \([0-9.]*\) Mrays\/s, interpreter \([0-9.]*\) Mrays\/s (x\([0-9.]*\)).*/\1 \2 \3/p' <<<"$out")
  read -r fs fp fr < <(sed -n 's/^phi f32: jit scalar \([0-9.]*\) Mrays\/s, jit packet(W=[0-9]*) \([0-9.]*\) Mrays\/s (x\([0-9.]*\)).*/\1 \2 \3/p' <<<"$out")
  read -r cs cp cr < <(sed -n 's/^phi f32, camera rays: jit scalar \([0-9.]*\) Mrays\/s, jit packet(W=[0-9]*) \([0-9.]*\) Mrays\/s (x\([0-9.]*\)).*/\1 \2 \3/p' <<<"$out")
  # (the camera's rays as the renderer packs them: a block of pixels per packet)
  read -r bp br < <(sed -n 's/^phi f32, camera rays in [0-9]*x[0-9]* blocks: jit packet(W=[0-9]*) \([0-9.]*\) Mrays\/s (x\([0-9.]*\) of scalar).*/\1 \2/p' <<<"$out")
  echo "| $(basename "$s" .csg) | $leaves | $lat | $tier | $pk | $j | $t0 | $i | $ji | $fs | $fp | $fr | $cs | $cp | $cr | $bp | $br |"
done
