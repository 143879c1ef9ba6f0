#!/usr/bin/env bash
# scale_table.sh [BUILD] [THREADS] [OUT.png]: the figures of issue 7.
# 1. N random spheres (tools/gen_spheres.py), N = 1 .. 1e5: csgc's compile
#    time (source -> IR with BVHs -> interpreter ready) and peak memory
#    (csgc_scale_bench, no LLVM linked in: the best of 3 processes), then
#    the primary-ray rates of every engine at every N in one process, in
#    the same minutes (csgc_scale_bench_jit with the six files --jit
#    --embree --rounds 5, every way of tracing of every N once per round,
#    so that the growth with N is not the host's drift: 512x512
#    camera rays framing [-1,1]^3, each way of tracing once per round, its
#    best round): the interpreter's and the JIT's phi (the JIT's compile
#    time too, -O3 and tiered; "refused" where the JIT does not take the
#    scene) against Embree 3 on the same rays, one ray at a time; then
#    packets as csgc's renderer traces them (blocks of pixels: 4 x 2 for 8
#    lanes, 4 x 4 for 16): the JIT's phi_packet against Embree's rtcIntersect16 on 4 x 4
#    blocks and Embree's best of its three ways (the benchmark also prints
#    both over runs of a row, as *_row_*). A Markdown table, the growth of
#    the ray cost from N = 100 to 1e5, and a plot of the curves
#    (tools/plot_scale.py).
# 2. OpenSCAD's Menger sponge (example024, level 3) and the next level
#    (-D n=4): leaves, front-end time and `csgc render --optimized --stats`
#    trace time (of the -O3 code, its compile left out) at
#    1024x768, 1 sample, on 1 and THREADS threads (best of 3).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
threads=${2:-2}
plot=${3:-}
work=$(mktemp -d /tmp/scale_table.XXXXXX)
trap 'rm -rf "$work"' EXIT
py=/usr/bin/python3
"$py" "$here/tools/gen_spheres.py" --all "$work"

field() { sed -n "s/.* $1=\\([^ ]*\\).*/\\1/p"; }
echo "| N | compile s | max RSS MiB | csgc Mrays/s (interpreter) | JIT compile s (-O3) | tiered | JIT Mrays/s | Embree Mrays/s | best csgc/Embree | hit/miss or t disagreements (Embree) | JIT t differing | JIT packets Mrays/s | Embree 16-ray packets Mrays/s | Embree's best Mrays/s | JIT packets/Embree's best | JIT packet t differing |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
: >"$work/curve.txt"
sizes=(1 10 100 1000 10000 100000)
# Every engine's rays at every N in one process, the same minutes: one line per N.
files=()
for n in "${sizes[@]}"; do files+=("$work/spheres_$n.csg"); done
"$build/bench/csgc_scale_bench_jit" "${files[@]}" --jit --embree --threads "$threads" --rounds 5 >"$work/rates.txt" \
  2>"$work/rates.err" || { cat "$work/rates.err" >&2; exit 1; }
for n in "${sizes[@]}"; do
  best=""
  for run in 1 2 3; do # compile time and memory: the interpreter's process
    line=$("$build/bench/csgc_scale_bench" "$work/spheres_$n.csg" --threads "$threads" --rounds 1)
    if [ -z "$best" ] || awk -v a="$(field compile_s <<<" $line")" -v b="$(field compile_s <<<" $best")" 'BEGIN { exit !(a < b) }'; then
      best=$line
    fi
  done
  c=$(field compile_s <<<" $best"); m=$(field rss_mib <<<" $best")
  all=" $(grep "file=$work/spheres_$n.csg " "$work/rates.txt")"
  get() { local v; v=$(field "$1" <<<"$all"); echo "${v:--}"; }
  r=$(get mrays_s) e=$(get embree_mrays_s) d=$(get disagree)
  if grep -q ' jit=refused' <<<"$all"; then
    jc=refused jt=- jr=- jd=-
  else
    jc=$(get jit_compile_s) jt=$(get jit_tiered_compile_s) jr=$(get jit_mrays_s) jd=$(get jit_differ)
  fi
  pr=$(get jit_packet_mrays_s) pd=$(get jit_packet_differ) er=$(get embree16_mrays_s) eb=$(get embree_best_mrays_s)
  ratio() { awk -v a="$1" -v b="$2" 'BEGIN { if (a == "-" || b == "-") print "-"; else printf "%.2f", a / b }'; }
  top=$(awk -v a="$r" -v b="$jr" 'BEGIN { print (b != "-" && b + 0 > a + 0) ? b : a }')
  echo "| $n | $c | $m | $r | $jc | $jt | $jr | $e | $(ratio "$top" "$e") | $d | $jd | $pr | $er | $eb | $(ratio "$pr" "$eb") | $pd |"
  echo "$n $c $r $e $jr $pr $er" >>"$work/curve.txt"
done
echo
# The ray cost at 1e5 against 100, from the one process's rates.
growth() { awk -v k="$1" '$1 == 100 { a = $k } $1 == 100000 { b = $k } END { if (a > 0 && b > 0) printf "%.2f", a / b; else print "-" }' "$work/curve.txt"; }
echo "ray cost at N = 1e5 / N = 100 (one process): JIT packets $(growth 6)x, JIT one ray $(growth 5)x, interpreter $(growth 3)x, Embree's 16-ray packets $(growth 7)x"
echo
echo "malloc: $(field malloc <<<" $best")"
if [ -n "$plot" ]; then
  "$py" "$here/tools/plot_scale.py" "$work/curve.txt" "$plot"
fi

echo
echo '| sponge | leaves | csgc check, s (whole process) | trace s, 1 thread | trace s, '"$threads"' threads |'
echo "|---|---|---|---|---|"
for level in 3 4; do
  scad=/usr/share/openscad/examples/Old/example024.scad
  openscad -D "n=$level" -o "$work/sponge$level.csg" "$scad" >/dev/null 2>&1
  leaves=$("$build/csgc" dump --ir "$work/sponge$level.csg" | grep -c '^leaf ' || true)
  front=$( { /usr/bin/time -f %e "$build/csgc" check "$work/sponge$level.csg" >/dev/null; } 2>&1 | tail -1)
  row="| level $level | $leaves | $front"
  for t in 1 "$threads"; do
    s=$(for run in 1 2 3; do
      "$build/csgc" render "$work/sponge$level.csg" -o "$work/s.png" --size 1024x768 --spp 1 --threads "$t" --optimized \
        --stats --quiet 2>/dev/null | sed -n 's/^trace_seconds: //p'
    done | sort -g | head -1)
    row="$row | $s"
  done
  echo "$row |"
done
