#!/usr/bin/env python3
"""scale_agrees.py SCALE_BENCH_JIT GEN_SPHERES [--embree]: the scale benchmark's
engines agree on its rays.

A check of the benchmark, not a timing: on N random spheres (N = 1, 100,
3000, the last past the table threshold), a small camera, two rounds, the
JIT's one-ray and packet answers (blocks and rows) must be the
interpreter's bit for bit, and with --embree (Embree linked in) Embree's
three ways must agree with it on hit or miss and t; the rays must both hit
and miss, and every figure must be there. The same again with the three
scenes in one process (tools/scale_table.sh's way: one line per scene,
their rounds together)."""
import os
import subprocess
import sys
import tempfile


def fields(line):
    return dict(kv.split("=", 1) for kv in line.split() if "=" in kv)


def check(f, n, embree, where, failures):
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


def main():
    bench, gen = sys.argv[1], sys.argv[2]
    embree = "--embree" in sys.argv[3:]
    options = ["--jit", "--size", "64", "--threads", "2", "--rounds", "2"] + (["--embree"] if embree else [])
    sizes = (1, 100, 3000)
    failures = []
    with tempfile.TemporaryDirectory() as work:
        scenes = {}
        for n in sizes:
            scenes[n] = os.path.join(work, f"spheres_{n}.csg")
            subprocess.run([sys.executable, gen, str(n), "-o", scenes[n]], check=True)
        hits = {}  # by N, of the runs of one scene
        for n in sizes:
            run = subprocess.run([bench, scenes[n]] + options, capture_output=True, text=True, timeout=600)
            where = f"N={n}"
            if run.returncode != 0:
                failures.append(f"{where}: exit {run.returncode}: {run.stderr.strip()}")
                continue
            check(fields(run.stdout), n, embree, where, failures)
            hits[n] = fields(run.stdout).get("hits")
            print(run.stdout.strip())
        run = subprocess.run([bench] + [scenes[n] for n in sizes] + options, capture_output=True, text=True,
                             timeout=600)
        if run.returncode != 0:
            failures.append(f"one process: exit {run.returncode}: {run.stderr.strip()}")
        else:
            lines = run.stdout.strip().splitlines()
            if [fields(line).get("file") for line in lines] != [scenes[n] for n in sizes]:
                failures.append(f"one process: {len(lines)} lines, not one per scene in order")
            else:
                for n, line in zip(sizes, lines):
                    check(fields(line), n, embree, f"one process, N={n}", failures)
                    if fields(line).get("hits") != hits.get(n):  # the same rays, the same answers
                        failures.append(f"one process, N={n}: hits={fields(line).get('hits')}, alone {hits.get(n)}")
            print(run.stdout.strip())
    for failure in failures:
        print("FAIL:", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
