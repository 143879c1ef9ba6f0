// scene_builder.h: build ir::Scene by hand, so engine tests need no parser.
//
// Leaves come from canonical parts the way lowering makes them; booleans take
// node indices; finish() fills what lowering would (bounds, maxSpans,
// partLeaf, extent). Transforms are either folded into half-space parameters
// in extended precision (as lowering folds them) or kept as a mapped leaf.
#pragma once

#include "compiler/ir/affine.h"
#include "compiler/ir/scene_ir.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace csgc::test {

using ir::Affine;
using ir::Box;
using ir::Real;
using ir::Vec3;

inline Affine translation(Real x, Real y, Real z) {
  return Affine{{{1, 0, 0, x}, {0, 1, 0, y}, {0, 0, 1, z}}};
}
inline Affine scaling(Real x, Real y, Real z) {
  return Affine{{{x, 0, 0, 0}, {0, y, 0, 0}, {0, 0, z, 0}}};
}
inline Affine rotationZ(Real degrees) {
  Real a = degrees * 3.14159265358979323846264338327950288L / 180;
  Real c = std::cos(a), s = std::sin(a);
  return Affine{{{c, -s, 0, 0}, {s, c, 0, 0}, {0, 0, 1, 0}}};
}

inline Affine rotationX(Real degrees) {
  Real a = degrees * 3.14159265358979323846264338327950288L / 180;
  Real c = std::cos(a), s = std::sin(a);
  return Affine{{{1, 0, 0, 0}, {0, c, -s, 0}, {0, s, c, 0}}};
}

class SceneBuilder {
public:
  // --- leaves (each returns its node index) ----------------------------------
  int leaf(std::string kind, std::vector<ir::Part> parts, Box bounds) {
    ir::Leaf l;
    l.id = static_cast<int>(scene_.leaves.size());
    l.kindName = std::move(kind);
    l.parts = std::move(parts);
    l.bounds = bounds;
    scene_.leaves.push_back(std::move(l));
    ir::Node n;
    n.kind = ir::NodeKind::Leaf;
    n.leaf = scene_.leaves.back().id;
    return addNode(std::move(n));
  }
  // {x : n.x <= s}, n normalized here.
  int halfSpace(Vec3 n, Real s) { return leaf("plane", {halfSpacePart(n, s)}, Box::everything()); }
  int box(Vec3 lo, Vec3 hi) {
    std::vector<ir::Part> p;
    for (int k = 0; k < 3; ++k) {
      Vec3 e{0, 0, 0};
      e[k] = 1;
      p.push_back(halfSpacePart(e, hi[k]));
      e[k] = -1;
      p.push_back(halfSpacePart(e, -lo[k]));
    }
    return leaf("cube", p, Box{lo, hi});
  }
  int sphere(Vec3 c, Real r) {
    ir::Part p{ir::PartKind::Sphere, c, {0, 0, 1}, r};
    return leaf("sphere", {p}, Box{{c[0] - r, c[1] - r, c[2] - r}, {c[0] + r, c[1] + r, c[2] + r}});
  }
  int infiniteCylinder(Vec3 p, Vec3 axis, Real r) {
    ir::Part c{ir::PartKind::InfiniteCylinder, p, ir::normalized(axis), r};
    return leaf("infinite_cylinder", {c}, Box::everything());
  }
  // Axis along z from base.z to base.z + h.
  int cylinder(Vec3 base, Real h, Real r) {
    ir::Part c{ir::PartKind::InfiniteCylinder, base, {0, 0, 1}, r};
    return leaf("cylinder", {c, halfSpacePart({0, 0, 1}, base[2] + h), halfSpacePart({0, 0, -1}, -base[2])},
                Box{{base[0] - r, base[1] - r, base[2]}, {base[0] + r, base[1] + r, base[2] + h}});
  }
  // One nappe with the given half-angle (degrees), unbounded.
  int cone(Vec3 apex, Vec3 axis, Real degrees) {
    return leaf("cone", {conePart(apex, axis, degrees)}, Box::everything());
  }
  // z-axis frustum from radius r1 at base.z to r2 < r1 at base.z + h.
  int frustum(Vec3 base, Real h, Real r1, Real r2) {
    Real apexZ = base[2] + h * r1 / (r1 - r2);
    Real degrees = std::atan(r1 / (apexZ - base[2])) * 180 / 3.14159265358979323846264338327950288L;
    ir::Part c = conePart({base[0], base[1], apexZ}, {0, 0, -1}, degrees);
    return leaf("cylinder", {c, halfSpacePart({0, 0, 1}, base[2] + h), halfSpacePart({0, 0, -1}, -base[2])},
                Box{{base[0] - r1, base[1] - r1, base[2]}, {base[0] + r1, base[1] + r1, base[2] + h}});
  }

  // --- transforms of a leaf already made --------------------------------------
  // Keeps worldFromLeaf as the leaf's frame (a backend maps rays into it).
  int mapped(int node, const Affine &worldFromLeaf) {
    ir::Leaf &l = leafOf(node);
    l.mapped = true;
    l.leafFromWorld = ir::inverse(worldFromLeaf);
    l.bounds = transformedBox(l.bounds, worldFromLeaf);
    scene_.nodes[node].bounds = l.bounds;
    return node;
  }
  // Folds worldFromLeaf into the leaf's parts in extended precision, as
  // lowering does: any affine map for half-spaces; for curved parts (whose
  // points and axes it moves) only rigid motions.
  int folded(int node, const Affine &worldFromLeaf) {
    ir::Leaf &l = leafOf(node);
    Affine inv = ir::inverse(worldFromLeaf);
    for (ir::Part &p : l.parts) {
      if (p.kind != ir::PartKind::HalfSpace) {
        p.a = ir::applyPoint(worldFromLeaf, p.a);
        p.b = ir::normalized(ir::applyVector(worldFromLeaf, p.b));
        continue;
      }
      // n.x <= s with x = inv(y): (inv^T n).y <= s - n.inv_t
      Vec3 n = ir::applyTransposed(inv, p.a);
      Real s = p.s - (p.a[0] * inv[0][3] + p.a[1] * inv[1][3] + p.a[2] * inv[2][3]);
      Real len = ir::length(n);
      p.a = ir::scaled(n, 1 / len);
      p.s = s / len;
    }
    l.bounds = transformedBox(l.bounds, worldFromLeaf);
    scene_.nodes[node].bounds = l.bounds;
    return node;
  }

  // --- booleans ------------------------------------------------------------------
  int unite(std::vector<int> kids) { return op(ir::NodeKind::Union, std::move(kids)); }
  int intersect(std::vector<int> kids) { return op(ir::NodeKind::Intersection, std::move(kids)); }
  int subtract(std::vector<int> kids) { return op(ir::NodeKind::Difference, std::move(kids)); }
  int empty() { return addNode(ir::Node{}); }

  // The scene with `root` as its root (the last node made when omitted).
  ir::Scene finish(int root = -1, std::string name = "test") {
    ir::Scene s = scene_;
    s.name = std::move(name);
    s.root = root < 0 ? static_cast<int>(s.nodes.size()) - 1 : root;
    s.partLeaf.clear();
    for (ir::Leaf &l : s.leaves) {
      l.firstPart = static_cast<int>(s.partLeaf.size());
      for (size_t i = 0; i < l.parts.size(); ++i)
        s.partLeaf.push_back(l.id);
    }
    s.bounds = s.root >= 0 ? s.nodes[s.root].bounds : Box{};
    s.maxSpans = s.root >= 0 ? s.nodes[s.root].maxSpans : 0;
    Box finite;
    for (const ir::Leaf &l : s.leaves)
      if (l.bounds.bounded())
        finite.include(l.bounds);
    s.extent = 1;
    if (!finite.empty()) {
      Real e = ir::length({finite.hi[0] - finite.lo[0], finite.hi[1] - finite.lo[1], finite.hi[2] - finite.lo[2]});
      if (e > 0 && std::isfinite(e))
        s.extent = e;
    }
    return s;
  }

  static ir::Part halfSpacePart(Vec3 n, Real s) {
    Real len = ir::length(n);
    return ir::Part{ir::PartKind::HalfSpace, ir::scaled(n, 1 / len), {0, 0, 1}, s / len};
  }
  static ir::Part conePart(Vec3 apex, Vec3 axis, Real degrees) {
    Real c = std::cos(degrees * 3.14159265358979323846264338327950288L / 180);
    return ir::Part{ir::PartKind::Cone, apex, ir::normalized(axis), c};
  }

private:
  int addNode(ir::Node n) {
    if (n.kind == ir::NodeKind::Leaf) {
      n.bounds = scene_.leaves[n.leaf].bounds;
      n.maxSpans = 1;
    }
    scene_.nodes.push_back(std::move(n));
    return static_cast<int>(scene_.nodes.size()) - 1;
  }
  int op(ir::NodeKind kind, std::vector<int> kids) {
    ir::Node n;
    n.kind = kind;
    n.children = std::move(kids);
    int sum = 0;
    for (int c : n.children)
      sum += scene_.nodes[c].maxSpans;
    switch (kind) {
    case ir::NodeKind::Union:
      for (int c : n.children)
        n.bounds.include(scene_.nodes[c].bounds);
      n.maxSpans = sum;
      break;
    case ir::NodeKind::Intersection:
      n.bounds = Box::everything();
      for (int c : n.children)
        n.bounds.intersect(scene_.nodes[c].bounds);
      n.maxSpans = std::max(1, sum - static_cast<int>(n.children.size()) + 1);
      break;
    default:
      n.bounds = scene_.nodes[n.children.at(0)].bounds;
      n.maxSpans = sum;
      break;
    }
    return addNode(std::move(n));
  }
  ir::Leaf &leafOf(int node) { return scene_.leaves.at(scene_.nodes.at(node).leaf); }
  static Box transformedBox(const Box &b, const Affine &m) {
    if (!b.bounded())
      return b.empty() ? b : Box::everything();
    Box out;
    for (int corner = 0; corner < 8; ++corner) {
      Vec3 p{(corner & 1) ? b.hi[0] : b.lo[0], (corner & 2) ? b.hi[1] : b.lo[1], (corner & 4) ? b.hi[2] : b.lo[2]};
      Vec3 q = ir::applyPoint(m, p);
      out.include(Box{q, q});
    }
    // Widen by a few ulps of extended precision so the box stays conservative.
    for (int k = 0; k < 3; ++k) {
      Real pad = 1e-15L * (std::fabs(out.lo[k]) + std::fabs(out.hi[k]) + 1);
      out.lo[k] -= pad;
      out.hi[k] += pad;
    }
    return out;
  }

  ir::Scene scene_;
};

} // namespace csgc::test
