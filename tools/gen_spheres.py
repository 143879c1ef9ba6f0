#!/usr/bin/env python3
"""gen_spheres.py: N random spheres (or turned cubes, or rods) in [-1,1]^3 as a .csg scene.

usage: tools/gen_spheres.py N [--seed S] [--cubes | --rods | --mixed] [-o FILE]
       tools/gen_spheres.py --all DIR   (N = 1, 10, 100, 1e3, 1e4, 1e5 into DIR/spheres_N.csg)

Radii shrink as N^(-1/3) so the cloud keeps about the same density of
surface whatever N is (the scale benchmark's rays see a similar picture);
centres are uniform, so spheres overlap freely. --cubes: cubes of that
half-size instead, each turned by its own angles (a union of polyhedra,
which the JIT walks as a table of half-spaces). --rods: turned cylinders
of that radius and two to four times as long, every other one a frustum
narrowing to half its base radius (OpenSCAD's cylinder() both ways).
--mixed: spheres, turned cubes and rods in turn (the JIT's mixed table).
"""
import argparse
import os
import random


def scene(n, seed, cubes=False, rods=False, mixed=False):
    rng = random.Random(seed)
    base = 0.6 / n ** (1.0 / 3.0)
    kind = "turned cubes" if cubes else "rods" if rods else "spheres, cubes and rods" if mixed else "spheres"
    lines = [f"// {n} random {kind} in [-1,1]^3 (tools/gen_spheres.py, seed {seed})", "union() {"]
    for _ in range(n):
        r = base * rng.uniform(0.5, 1.0)
        x, y, z = (rng.uniform(-1 + r, 1 - r) for _ in range(3))
        if mixed:
            cubes, rods = len(lines) % 3 == 1, len(lines) % 3 == 2
        if rods:
            a, b = rng.uniform(0, 180), rng.uniform(0, 180)
            h = 2 * r * rng.uniform(1, 2)
            r2 = r if len(lines) % 2 == 0 else r / 2
            lines.append(f"  translate([{x:.6f}, {y:.6f}, {z:.6f}]) rotate([{a:.3f}, {b:.3f}, 0]) "
                         f"cylinder(h = {h:.6f}, r1 = {r:.6f}, r2 = {r2:.6f}, center = true);")
        elif cubes:
            a, b = rng.uniform(0, 90), rng.uniform(0, 90)
            lines.append(f"  translate([{x:.6f}, {y:.6f}, {z:.6f}]) rotate([{a:.3f}, {b:.3f}, 0]) "
                         f"cube({2 * r:.6f}, center = true);")
        else:
            lines.append(f"  translate([{x:.6f}, {y:.6f}, {z:.6f}]) sphere(r = {r:.6f});")
    lines.append("}")
    return "\n".join(lines) + "\n"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("n", nargs="?", type=float)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--cubes", action="store_true", help="turned cubes instead of spheres")
    p.add_argument("--rods", action="store_true", help="turned cylinders and frusta instead of spheres")
    p.add_argument("--mixed", action="store_true", help="spheres, turned cubes and rods in turn")
    p.add_argument("-o", "--output")
    p.add_argument("--all", metavar="DIR")
    a = p.parse_args()
    if a.all:
        os.makedirs(a.all, exist_ok=True)
        for n in (1, 10, 100, 1000, 10000, 100000):
            with open(os.path.join(a.all, f"spheres_{n}.csg"), "w") as f:
                f.write(scene(n, a.seed, a.cubes, a.rods, a.mixed))
        return
    if a.n is None:
        p.error("give N or --all DIR")
    text = scene(int(a.n), a.seed, a.cubes, a.rods, a.mixed)
    if a.output:
        with open(a.output, "w") as f:
            f.write(text)
    else:
        print(text, end="")


if __name__ == "__main__":
    main()
