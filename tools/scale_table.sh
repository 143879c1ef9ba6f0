#!/usr/bin/env bash
# scale_table.sh [BUILD] [THREADS] [OUT.png]: the figures of issue 7.
# 1. N random spheres (tools/gen_spheres.py), N = 1 .. 1e5: csgc's compile
#    time (source -> IR with BVHs -> interpreter ready), peak memory and
#    primary-ray rate against Embree 3 on the same rays (csgc_scale_bench
#    --embree: 512x512 camera rays framing [-1,1]^3), the interpreter's and,
#    from csgc_scale_bench_jit --jit, the JIT's phi (its compile time too;
#    "refused" where the JIT does not take the scene), best of 3 runs each;
#    then packets as csgc's renderer traces them (blocks of pixels: 4 x 2
#    for 8 lanes, 4 x 4 for 16): the JIT's phi_packet against Embree's
#    rtcIntersect16 on 4 x 4 blocks (the benchmarks also print both over
#    runs of a row, as *_row_*; not in the table). A
#    Markdown table, and a plot of the curves (tools/plot_scale.py).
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
echo "| N | compile s | max RSS MiB | csgc Mrays/s (interpreter) | JIT compile s | JIT Mrays/s | Embree Mrays/s | best csgc/Embree | hit/miss or t disagreements (Embree) | JIT t differing | JIT packets Mrays/s | Embree 16-ray packets Mrays/s | packets JIT/Embree | JIT packet t differing |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
: >"$work/curve.txt"
for n in 1 10 100 1000 10000 100000; do
  best="" bestJit="" bestPacket="" bestE16=""
  for run in 1 2 3; do
    line=$("$build/bench/csgc_scale_bench" "$work/spheres_$n.csg" --embree --threads "$threads")
    line="$line $("$build/bench/csgc_scale_bench_jit" "$work/spheres_$n.csg" --jit --threads "$threads" 2>/dev/null |
      grep -o 'jit[_=][^ ]*' | tr '\n' ' ')"
    rate=$(field mrays_s <<<" $line")
    if [ -z "$best" ] || awk -v a="$rate" -v b="$(field mrays_s <<<" $best")" 'BEGIN { exit !(a > b) }'; then
      best=$line
    fi
    jr=$(field jit_mrays_s <<<" $line")
    if [ -n "$jr" ] && { [ -z "$bestJit" ] || awk -v a="$jr" -v b="$(field jit_mrays_s <<<" $bestJit")" 'BEGIN { exit !(a > b) }'; }; then
      bestJit=$line
    fi
    pr=$(field jit_packet_mrays_s <<<" $line")
    if [ -n "$pr" ] && { [ -z "$bestPacket" ] || awk -v a="$pr" -v b="$(field jit_packet_mrays_s <<<" $bestPacket")" 'BEGIN { exit !(a > b) }'; }; then
      bestPacket=$line
    fi
    er=$(field embree16_mrays_s <<<" $line")
    if [ -n "$er" ] && { [ -z "$bestE16" ] || awk -v a="$er" -v b="$(field embree16_mrays_s <<<" $bestE16")" 'BEGIN { exit !(a > b) }'; }; then
      bestE16=$line
    fi
  done
  pr=$(field jit_packet_mrays_s <<<" $bestPacket"); pd=$(field jit_packet_differ <<<" $bestPacket")
  er=$(field embree16_mrays_s <<<" $bestE16")
  pr=${pr:--} pd=${pd:--} er=${er:--}
  pe=$(awk -v a="$pr" -v b="$er" 'BEGIN { if (a == "-" || b == "-") print "-"; else printf "%.2f", a / b }')
  c=$(field compile_s <<<" $best"); m=$(field rss_mib <<<" $best"); r=$(field mrays_s <<<" $best")
  e=$(field embree_mrays_s <<<" $best"); d=$(field disagree <<<" $best")
  if [ -n "$bestJit" ]; then
    jc=$(field jit_compile_s <<<" $bestJit"); jr=$(field jit_mrays_s <<<" $bestJit"); jd=$(field jit_differ <<<" $bestJit")
  else
    jc=refused jr=- jd=-
  fi
  top=$(awk -v a="$r" -v b="$jr" 'BEGIN { print (b != "-" && b + 0 > a + 0) ? b : a }')
  echo "| $n | $c | $m | $r | $jc | $jr | $e | $(awk -v a="$top" -v b="$e" 'BEGIN { printf "%.2f", a / b }') | $d | $jd | $pr | $er | $pe | $pd |"
  echo "$n $c $r $e $jr $pr $er" >>"$work/curve.txt"
done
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
