#!/usr/bin/env bash
# scale_ab.sh BUILD_A BUILD_B [THREADS] [RUNS]: the scale benchmark's
# camera rays (tools/gen_spheres.py's N spheres, N = 1 .. 1e5) through two
# builds' JITs, for comparing them on a noisy machine: per N and build the
# best of RUNS (default 3) processes, each the best of 3 rounds, of the
# JIT's packets and one-ray phi (f32, csgc_scale_bench_jit --jit; a build
# from before --rounds ignores it and times once), with how many packet
# answers differ from the
# interpreter's and the JIT's compile time, then Embree 3's best 16-ray
# packets and single rays on the same rays, from BUILD_B's runs (its
# csgc_scale_bench_jit links Embree: --embree, in the same process).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
a=$1 b=$2 threads=${3:-2} runs=${4:-3}
work=$(mktemp -d /tmp/scale_ab.XXXXXX)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$here/tools/gen_spheres.py" --all "$work"
field() { grep -o " $1=[^ ]*" | cut -d= -f2; }
most() { awk -v a="$1" -v b="$2" 'BEGIN { print (a + 0 > b + 0) ? a : b }'; }
for n in 1 10 100 1000 10000 100000; do
  e16=0 e1=0
  for build in "$a" "$b"; do
    packets=0 one=0 differ=- compile=-
    extra=()
    [ "$build" = "$b" ] && extra=(--embree)
    for ((r = 0; r < runs; ++r)); do
      line=" $("$build/bench/csgc_scale_bench_jit" "$work/spheres_$n.csg" --jit "${extra[@]}" --threads "$threads" \
        --rounds 3 2>/dev/null)"
      packets=$(most "$(field jit_packet_mrays_s <<<"$line")" "$packets")
      one=$(most "$(field jit_mrays_s <<<"$line")" "$one")
      differ=$(field jit_packet_differ <<<"$line") compile=$(field jit_compile_s <<<"$line")
      if [ "$build" = "$b" ]; then
        e16=$(most "$(field embree16_mrays_s <<<"$line")" "$e16")
        e1=$(most "$(field embree_mrays_s <<<"$line")" "$e1")
      fi
    done
    echo "N=$n build=$build packets_mrays_s=$packets one_ray_mrays_s=$one packet_differ=$differ compile_s=$compile"
  done
  echo "N=$n embree16_mrays_s=$e16 embree1_mrays_s=$e1"
done
