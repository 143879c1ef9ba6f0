#!/usr/bin/python3
"""Convert csgc's flat scene IR (`csgc dump --ir FILE`) to POV-Ray 3.7 SDL.

Reading the IR rather than the .csg keeps this converter free of any parsing of
the language: the IR already is intersections of convex parts and a node tree.
Usage:
  csgc dump --ir x.csg | csg2pov.py - -o x.pov --size 1024x768 [--eye x,y,z
      --look-at x,y,z --fov DEG]
It prints the matching csgc camera flags on stdout, so both renderers see the
same view (the camera is framed from the scene bounds when not given).
"""
import argparse
import math
import re
import sys

NUM = r'[-+0-9.eEinfa]+'


def vec(text):
    return [float(x) for x in text.strip('[] ').split(',')]


def parse_ir(lines):
    scene = {'leaves': {}, 'nodes': {}, 'root': None, 'bounds': None, 'extent': 1.0}
    leaf = None
    for line in lines:
        s = line.rstrip('\n')
        t = s.strip()
        if t.startswith('scene '):
            m = re.search(r'extent=(\S+)', t)
            if m:
                scene['extent'] = float(m.group(1))
        elif t.startswith('bounds '):
            m = re.match(r'bounds (\[[^\]]*\])\.\.(\[[^\]]*\])', t)
            scene['bounds'] = (vec(m.group(1)), vec(m.group(2)))
        elif t.startswith('leaf_from_world'):
            rows = re.findall(r'\[([^\]]*)\]', t)
            leaf['map'] = [vec(r) for r in rows]
        elif t.startswith('leaf '):
            m = re.match(r'leaf (\d+) ', t)
            leaf = {'id': int(m.group(1)), 'parts': [], 'map': None, 'color': None, 'bounds': None}
            b = re.search(r' bounds (\[[^\]]*\])\.\.(\[[^\]]*\])', t)
            if b:
                leaf['bounds'] = (vec(b.group(1)), vec(b.group(2)))
            c = re.search(r' color (\[[^\]]*\])', t)
            if c:
                leaf['color'] = vec(c.group(1))
            scene['leaves'][leaf['id']] = leaf
        elif t.startswith('part '):
            fields = dict(re.findall(r'(\w+)=(\[[^\]]*\]|\S+)', t))
            kind = t.split()[2]
            leaf['parts'].append((kind, fields))
        elif t.startswith('node '):
            m = re.match(r'node (\d+) (\w+)', t)
            node = {'kind': m.group(2), 'leaf': None, 'children': []}
            lm = re.search(r' leaf=(\d+)', t)
            if lm:
                node['leaf'] = int(lm.group(1))
            cm = re.search(r'children=\[([^\]]*)\]', t)
            if cm and cm.group(1).strip():
                node['children'] = [int(x) for x in cm.group(1).split(',')]
            scene['nodes'][int(m.group(1))] = node
        elif t.startswith('root '):
            scene['root'] = int(t.split()[1])
    return scene


def fmt(v):
    return '<%s>' % ', '.join(repr(float(x)) for x in v)


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def add(a, b):
    return [a[i] + b[i] for i in range(3)]


def scale(k, a):
    return [k * x for x in a]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def normalize(a):
    n = math.sqrt(dot(a, a))
    return [x / n for x in a]


def invert_affine(m):
    """World-from-leaf (what POV's matrix wants) from the 3x4 leaf-from-world."""
    a = [row[:3] for row in m]
    b = [row[3] for row in m]
    det = (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
           - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
           + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))
    inv = [[0.0] * 3 for _ in range(3)]
    for i in range(3):
        for j in range(3):
            r = [k for k in range(3) if k != j]
            c = [k for k in range(3) if k != i]
            minor = a[r[0]][c[0]] * a[r[1]][c[1]] - a[r[0]][c[1]] * a[r[1]][c[0]]
            inv[i][j] = (-1) ** (i + j) * minor / det
    t = [-sum(inv[i][k] * b[k] for k in range(3)) for i in range(3)]
    return inv, t


def pov_matrix(m):
    w, t = invert_affine(m)
    # POV multiplies row vectors: x' = sum_i x_i * M[i][j] + t_j, so it takes W transposed.
    vals = [w[j][i] for i in range(3) for j in range(3)] + t
    return 'matrix <%s>' % ', '.join(repr(v) for v in vals)


def part_sdl(kind, f, reach):
    if kind == 'halfspace':
        n, s = vec(f['n']), float(f['s'])
        ln = math.sqrt(dot(n, n))
        return 'plane { %s, %r }' % (fmt(scale(1 / ln, n)), s / ln)
    if kind == 'sphere':
        return 'sphere { %s, %r }' % (fmt(vec(f['c'])), float(f['r']))
    if kind == 'infinite_cylinder':
        p, a, r = vec(f['p']), normalize(vec(f['axis'])), float(f['r'])
        length = reach + math.sqrt(dot(p, p))
        return 'cylinder { %s, %s, %r }' % (fmt(sub(p, scale(length, a))), fmt(add(p, scale(length, a))), r)
    if kind == 'cone':
        apex, a, c = vec(f['apex']), normalize(vec(f['axis'])), float(f['cos'])
        length = reach + math.sqrt(dot(apex, apex))
        tan = math.sqrt(max(0.0, 1 - c * c)) / c
        return 'cone { %s, 0, %s, %r }' % (fmt(apex), fmt(add(apex, scale(length, a))), length * tan)
    raise SystemExit('csg2pov: unknown part kind %s' % kind)


def leaf_sdl(leaf, reach):
    # The leaf's parts live in the leaf frame; a long cylinder or cone must reach
    # past the leaf's caps there, so scale the world reach by the map's size.
    k = 1.0
    if leaf['map']:
        k = max(1.0, math.sqrt(sum(x * x for row in leaf['map'] for x in row[:3])))
    parts = [part_sdl(kind, f, 2 * reach * k) for kind, f in leaf['parts']]
    col = leaf['color'][:3] if leaf['color'] else [0.85, 0.7, 0.3]
    mods = ['pigment { rgb %s }' % fmt(col)]
    if leaf['map']:
        mods.append(pov_matrix(leaf['map']))
    if leaf['bounds'] and len(parts) > 1:
        # Planes have no finite box, so POV cannot bound an intersection of them
        # itself; the leaf's world box (after the matrix, so in world space) is
        # what a POV user would get from a `box` primitive.
        lo, hi = leaf['bounds']
        mods.append('bounded_by { box { %s, %s } }' % (fmt(lo), fmt(hi)))
    if len(parts) == 1:
        body = parts[0][:-1].rstrip()
        return '%s %s }' % (body, ' '.join(mods))
    return 'intersection {\n  %s\n  %s\n}' % ('\n  '.join(parts), '\n  '.join(mods))


def node_sdl(scene, i, reach):
    """SDL of node i, or None when it is empty (POV has no empty solid)."""
    node = scene['nodes'][i]
    kind = node['kind']
    if kind == 'leaf':
        return leaf_sdl(scene['leaves'][node['leaf']], reach)
    if kind == 'empty':
        return None
    kids = [node_sdl(scene, c, reach) for c in node['children']]
    if kind == 'union':
        kids = [k for k in kids if k is not None]
    elif kind == 'intersection':
        if any(k is None for k in kids):
            return None
    elif kind == 'difference':
        if not kids or kids[0] is None:
            return None
        kids = [kids[0]] + [k for k in kids[1:] if k is not None]
    if not kids:
        return None
    if len(kids) == 1:
        return kids[0]
    return '%s {\n%s\n}' % (kind, '\n'.join(kids))


def parse3(text):
    v = [float(x) for x in text.split(',')]
    if len(v) != 3:
        raise SystemExit('csg2pov: expected x,y,z, got %s' % text)
    return v


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('ir', help='output of `csgc dump --ir`, or - for stdin')
    ap.add_argument('-o', '--output', required=True)
    ap.add_argument('--size', default='1024x768')
    ap.add_argument('--eye')
    ap.add_argument('--look-at')
    ap.add_argument('--fov', type=float, default=40.0, help='vertical, degrees')
    args = ap.parse_args()
    src = sys.stdin if args.ir == '-' else open(args.ir)
    scene = parse_ir(src)
    w, h = (int(x) for x in args.size.split('x'))
    aspect = w / h
    lo, hi = scene['bounds']
    centre = [(lo[i] + hi[i]) / 2 for i in range(3)]
    radius = max(1e-9, 0.5 * math.sqrt(dot(sub(hi, lo), sub(hi, lo))))
    look = parse3(args.look_at) if args.look_at else centre
    if args.eye:
        eye = parse3(args.eye)
    else:
        dist = 1.05 * radius / math.sin(math.radians(args.fov) / 2)
        eye = add(look, scale(dist, normalize([1, -1.3, 0.9])))
    up = [0.0, 0.0, 1.0]
    # The key light of csgc's renderer: fixed in the camera's frame, directional.
    fwd = normalize(sub(look, eye))
    right = normalize(cross(fwd, up))
    cup = cross(right, fwd)
    key = normalize(add(add(scale(-0.45, right), scale(0.75, cup)), scale(-0.5, fwd)))
    hfov = 2 * math.degrees(math.atan(math.tan(math.radians(args.fov) / 2) * aspect))
    reach = scene['extent'] + radius + math.sqrt(dot(centre, centre))
    out = []
    out.append('#version 3.7;')
    out.append('global_settings { assumed_gamma 1.0 max_trace_level 5 }')
    out.append('background { rgb <0.7, 0.77, 0.86> }')
    out.append('#default { finish { ambient 0.15 diffuse 0.75 specular 0.2 } }')
    # A negated right vector turns POV's left-handed camera into our right-handed one.
    out.append('camera { perspective location %s sky z up z right -x*%r angle %r look_at %s }'
               % (fmt(eye), aspect, hfov, fmt(look)))
    out.append('light_source { %s rgb 1 parallel point_at %s }'
               % (fmt(add(look, scale(4 * radius + 1, key))), fmt(look)))
    if scene['root'] is not None:
        body = node_sdl(scene, scene['root'], reach)
        if body is not None:
            out.append(body)
    with open(args.output, 'w') as f:
        f.write('\n'.join(out) + '\n')
    print('--eye=%s --look-at=%s --fov=%r' % (','.join(repr(x) for x in eye),
                                              ','.join(repr(x) for x in look), args.fov))


if __name__ == '__main__':
    main()
