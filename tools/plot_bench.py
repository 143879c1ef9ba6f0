#!/usr/bin/python3
"""plot_bench.py BENCH.json OUT.png: rays/s against error, log-log.

Reads the JSON that `csgc bench --json` writes and draws, for every method,
one curve through its (err_p99, rays_per_s) points over the scenes
(sorted by error), plus the
sphere-tracing thresholds of each scene joined as a dashed curve (the
speed/accuracy trade-off it offers). Errors of exactly 0 are drawn at 1e-18,
the floor of the axis.
"""
import itertools
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FLOOR = 1e-18


def main(argv):
    if len(argv) != 3:
        sys.stderr.write("usage: plot_bench.py BENCH.json OUT.png\n")
        return 2
    with open(argv[1]) as f:
        data = json.load(f)
    scenes = data.get("scenes", [])
    methods = []
    for s in scenes:
        for m in s["methods"]:
            if m["name"] not in methods:
                methods.append(m["name"])

    fig, ax = plt.subplots(figsize=(9, 6))
    colors = plt.get_cmap("tab20")
    markers = itertools.cycle("os^vD<>ph*")
    for name in methods:
        xs, ys = [], []
        for s in scenes:
            for m in s["methods"]:
                if m["name"] == name and m.get("rays_per_s"):
                    xs.append(max(m.get("err_p99") or 0.0, FLOOR))
                    ys.append(m["rays_per_s"])
        if xs:
            pts = sorted(zip(xs, ys))  # a curve over the scenes, by error
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=next(markers), linestyle="-",
                    linewidth=0.8, color=colors(methods.index(name) % 20), label=name)
    for s in scenes:
        trace = [m for m in s["methods"] if m["name"].startswith("sphere-trace") and m.get("rays_per_s")]
        if len(trace) > 1:
            ax.plot([max(m.get("err_p99") or 0.0, FLOOR) for m in trace], [m["rays_per_s"] for m in trace],
                    linestyle="--", color="grey", linewidth=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("p99 of |t - t_ref| / extent (well-conditioned rays)")
    ax.set_ylabel("rays/s (all threads)")
    ax.set_title("csgc bench: speed against error")
    ax.grid(True, which="both", linewidth=0.3)
    ax.legend(fontsize="small", loc="best")
    fig.tight_layout()
    fig.savefig(argv[2], dpi=120)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
