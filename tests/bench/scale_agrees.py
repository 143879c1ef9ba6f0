#!/usr/bin/env python3
"""scale_agrees.py SCALE_BENCH_JIT GEN_SPHERES [--embree]: the scale benchmark's
engines agree on its rays.

A check of the benchmark, not a timing: on N random spheres (N = 1, 100,
3000, the last past the table threshold), a small camera, two rounds, the
JIT's one-ray and packet answers (blocks and rows) must be the
interpreter's bit for bit, and with --embree (Embree linked in) Embree's
three ways must agree with it on hit or miss and t; the rays must both hit
and miss, and every figure must be there."""
import os
import subprocess
import sys
import tempfile


def fields(line):
    return dict(kv.split("=", 1) for kv in line.split() if "=" in kv)


def main():
    bench, gen = sys.argv[1], sys.argv[2]
    embree = "--embree" in sys.argv[3:]
    failures = []
    with tempfile.TemporaryDirectory() as work:
        for n in (1, 100, 3000):
            scene = os.path.join(work, f"spheres_{n}.csg")
            subprocess.run([sys.executable, gen, str(n), "-o", scene], check=True)
            args = [bench, scene, "--jit", "--size", "64", "--threads", "2", "--rounds", "2"]
            if embree:
                args.append("--embree")
            run = subprocess.run(args, capture_output=True, text=True, timeout=600)
            f = fields(run.stdout)
            where = f"N={n}"
            if run.returncode != 0:
                failures.append(f"{where}: exit {run.returncode}: {run.stderr.strip()}")
                continue
            want = {"rounds": "2", "jit_differ": "0", "jit_packet_differ": "0", "jit_packet_row_differ": "0"}
            if embree:
                want.update({"disagree": "0", "embree16_disagree": "0", "embree16_row_disagree": "0"})
            for key, value in want.items():
                if f.get(key) != value:
                    failures.append(f"{where}: {key}={f.get(key)} (want {value})")
            rates = ["mrays_s", "jit_mrays_s", "jit_packet_mrays_s", "jit_packet_row_mrays_s"]
            if embree:
                rates += ["embree_mrays_s", "embree16_mrays_s", "embree16_row_mrays_s", "embree_best_mrays_s"]
            for key in rates + ["jit_compile_s", "jit_tiered_compile_s"]:
                try:
                    ok = float(f[key]) > 0
                except (KeyError, ValueError):
                    ok = False
                if not ok:
                    failures.append(f"{where}: no figure {key} ({f.get(key)})")
            hits = int(f.get("hits", "-1"))
            if not 0 < hits < 64 * 64:
                failures.append(f"{where}: hits={hits}: the camera should see spheres and background")
            if f.get("leaves") != str(n):
                failures.append(f"{where}: leaves={f.get('leaves')}")
            print(run.stdout.strip())
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
