#!/usr/bin/env python3
"""plot_scale.py CURVE.txt OUT.png: tools/scale_table.sh's growth curves.

CURVE.txt has one `N compile_s csgc_mrays embree_mrays jit_mrays
jit_packet_mrays embree16_mrays` line per scene size ("-" where a figure is
missing: the JIT refused the scene). Left: primary-ray rate against N for
csgc's interpreter and JIT (one ray at a time and in packets) and Embree 3
(the same two ways); right: csgc's compile time against N (log-log)."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    rows = [[float(v) if v != "-" else None for v in line.split()] for line in open(sys.argv[1]) if line.strip()]
    n = [r[0] for r in rows]
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4))
    a.loglog(n, [r[2] for r in rows], "o-", label="csgc (exact CSG, interpreter)")
    jit = [(r[0], r[4]) for r in rows if len(r) > 4 and r[4] is not None]
    if jit:
        a.loglog([p[0] for p in jit], [p[1] for p in jit], "^-", label="csgc (exact CSG, JIT: tables from 8 children)")
    a.loglog(n, [r[3] for r in rows], "s--", label="Embree 3 (spheres only)")
    for col, style, label in ((5, "v-", "csgc JIT, packets (blocks of pixels)"), (6, "D--", "Embree 3, rtcIntersect16 (4 x 4 pixels)")):
        pts = [(r[0], r[col]) for r in rows if len(r) > col and r[col] is not None]
        if pts:
            a.loglog([p[0] for p in pts], [p[1] for p in pts], style, label=label)
    a.set_xlabel("spheres N")
    a.set_ylabel("primary rays / s (millions)")
    a.legend()
    a.grid(True, which="both", alpha=0.3)
    b.loglog(n, [max(r[1], 1e-4) for r in rows], "o-")
    b.set_xlabel("spheres N")
    b.set_ylabel("compile time, s (source to first ray)")
    b.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(sys.argv[2], dpi=100)


if __name__ == "__main__":
    main()
