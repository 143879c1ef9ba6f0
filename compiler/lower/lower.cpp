// lower.cpp: checked solids -> scene IR.
#include "compiler/lower/lower.h"

#include "compiler/ir/affine.h"
#include "compiler/ir/bvh.h"
#include "compiler/lower/facets.h"

#include <algorithm>
#include <cmath>

namespace csgc {
namespace {

using check::Solid;
using check::SolidKind;
using ir::Affine;
using ir::Box;
using ir::Part;
using ir::PartKind;
using ir::Real;
using ir::Vec3;

Part halfSpace(const Vec3 &outwardNormal, Real offset) {
  return Part{PartKind::HalfSpace, outwardNormal, {0, 0, 1}, offset};
}

// The box of an object-frame box [lo, hi] under an affine map (its 8 corners).
Box mapBox(const Affine &m, const Vec3 &lo, const Vec3 &hi) {
  Box out;
  for (int c = 0; c < 8; ++c) {
    Vec3 p{(c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1], (c & 4) ? hi[2] : lo[2]};
    Vec3 q = ir::applyPoint(m, p);
    Box one{q, q};
    out.include(one);
  }
  return out;
}

// The half-space box of {n.x <= s}: bounded on one side where n is an axis.
Box halfSpaceBox(const Vec3 &n, Real s) {
  Box b = Box::everything();
  for (int axis = 0; axis < 3; ++axis) {
    int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
    if (n[o1] != 0 || n[o2] != 0 || n[axis] == 0)
      continue;
    if (n[axis] > 0)
      b.hi[axis] = s / n[axis];
    else
      b.lo[axis] = s / n[axis];
  }
  return b;
}

class Lowering {
public:
  // consume: the tree is the caller's to give up (lowerScene's rvalue
  // form), and each subtree is freed once lowered.
  Lowering(ir::Scene &scene, const LowerOptions &options, bool consume)
      : scene_(scene), options_(options), consume_(consume) {}

  // Lowers the implicit union of `solids` under worldFromObject; returns the
  // node index, or -1 for the empty solid.
  int lowerUnion(const std::vector<check::SolidPtr> &solids, const Affine &m) {
    std::vector<int> kids;
    for (const auto &s : solids) {
      int k = lower(*s, m);
      lowered(s);
      if (k < 0)
        continue;
      // flatten nested unions: one merge instead of two
      if (scene_.nodes[k].kind == ir::NodeKind::Union)
        kids.insert(kids.end(), scene_.nodes[k].children.begin(), scene_.nodes[k].children.end());
      else
        kids.push_back(k);
    }
    if (kids.empty())
      return -1;
    if (kids.size() == 1)
      return kids[0];
    ir::Node n;
    n.kind = ir::NodeKind::Union;
    n.children = kids;
    for (int k : kids) {
      n.bounds.include(scene_.nodes[k].bounds);
      n.maxSpans += scene_.nodes[k].maxSpans;
    }
    return add(std::move(n));
  }

  int lower(const Solid &s, const Affine &m) {
    switch (s.kind) {
    case SolidKind::Union:
      return lowerUnion(s.children, m);
    case SolidKind::Transform:
      return lowerUnion(s.children, ir::compose(m, s.matrix));
    case SolidKind::Intersection: {
      std::vector<int> kids;
      for (const auto &c : s.children) {
        int k = lower(*c, m);
        lowered(c);
        if (k < 0)
          return -1; // an intersection with an empty child is empty
        kids.push_back(k);
      }
      if (kids.empty())
        return -1;
      if (kids.size() == 1)
        return kids[0];
      ir::Node n;
      n.kind = ir::NodeKind::Intersection;
      n.children = kids;
      n.bounds = Box::everything();
      for (int k : kids) {
        n.bounds.intersect(scene_.nodes[k].bounds);
        n.maxSpans += scene_.nodes[k].maxSpans;
      }
      n.maxSpans -= static_cast<int>(kids.size()) - 1;
      n.maxSpans = std::max(n.maxSpans, 1);
      if (n.bounds.empty())
        return -1; // boxes that do not meet: provably empty
      return add(std::move(n));
    }
    case SolidKind::Difference: {
      if (s.children.empty())
        return -1;
      int first = lower(*s.children[0], m);
      lowered(s.children[0]);
      if (first < 0)
        return -1;
      std::vector<int> kids{first};
      for (size_t i = 1; i < s.children.size(); ++i) {
        int k = lower(*s.children[i], m);
        lowered(s.children[i]);
        if (k >= 0)
          kids.push_back(k);
      }
      if (kids.size() == 1)
        return first;
      if (static_cast<int>(kids.size()) - 1 >= ir::kBvhMinChildren)
        kids = {first, groupSubtracted(kids)};
      ir::Node n;
      n.kind = ir::NodeKind::Difference;
      n.children = kids;
      n.bounds = scene_.nodes[first].bounds;
      for (int k : kids)
        n.maxSpans += scene_.nodes[k].maxSpans;
      return add(std::move(n));
    }
    default:
      if (options_.openscadFacets && facets::isFaceted(s.kind))
        return lowerFaceted(s, m);
      return lowerLeaf(s, m);
    }
  }

private:
  // A subtree just lowered: freed when the tree is ours to consume, so that
  // the IR's allocations that follow reuse its memory (a large scene's
  // solids are much of the front end's peak) instead of touching fresh pages.
  // (The const_cast is sound: lowerScene(CheckedScene &&) owns the tree.)
  void lowered(const check::SolidPtr &s) {
    if (consume_)
      const_cast<check::SolidPtr &>(s).reset();
  }

  // Many subtracted children (a sponge: a cube minus a union of bars) become
  // one flattened union node, so that it gets a BVH like any large union.
  int groupSubtracted(const std::vector<int> &kids) {
    ir::Node u;
    u.kind = ir::NodeKind::Union;
    for (size_t i = 1; i < kids.size(); ++i) {
      const ir::Node &k = scene_.nodes[kids[i]];
      if (k.kind == ir::NodeKind::Union)
        u.children.insert(u.children.end(), k.children.begin(), k.children.end());
      else
        u.children.push_back(kids[i]);
      u.bounds.include(k.bounds);
      u.maxSpans += k.maxSpans;
    }
    return add(std::move(u));
  }

  // The sphere or cylinder as OpenSCAD's polytope: a polyhedron leaf that
  // keeps the solid's name, place in the source and colour.
  int lowerFaceted(const Solid &s, const Affine &m) {
    facets::Polytope poly = facets::tessellate(s);
    Solid faceted;
    faceted.kind = SolidKind::Polyhedron;
    faceted.range = s.range;
    faceted.nodeName = s.nodeName;
    faceted.hasColor = s.hasColor;
    faceted.color = s.color;
    faceted.points = std::move(poly.points);
    faceted.faces = std::move(poly.faces);
    int node = lowerLeaf(faceted, m);
    scene_.leaves.back().kindName = s.kind == SolidKind::Sphere ? "sphere" : "cylinder";
    return node;
  }

  int add(ir::Node n) {
    scene_.nodes.push_back(std::move(n));
    return static_cast<int>(scene_.nodes.size()) - 1;
  }

  int lowerLeaf(const Solid &s, const Affine &m) {
    ir::Leaf leaf;
    leaf.id = static_cast<int>(scene_.leaves.size());
    leaf.kindName = s.nodeName;
    leaf.range = s.range;
    leaf.hasColor = s.hasColor;
    leaf.color = ir::Rgba{s.color.r, s.color.g, s.color.b, s.color.a};

    // Step 1: the leaf's parts and box in its object frame.
    std::vector<Part> parts;
    Vec3 lo{0, 0, 0}, hi{0, 0, 0};
    bool bounded = true;
    switch (s.kind) {
    case SolidKind::Cube: {
      for (int i = 0; i < 3; ++i) {
        lo[i] = s.center ? -s.size[i] / 2 : 0;
        hi[i] = lo[i] + s.size[i];
        Vec3 n{0, 0, 0};
        n[i] = 1;
        parts.push_back(halfSpace(n, hi[i]));
        n[i] = -1;
        parts.push_back(halfSpace(n, -lo[i]));
      }
      leaf.kindName = "cube";
      break;
    }
    case SolidKind::Sphere:
      parts.push_back(Part{PartKind::Sphere, {0, 0, 0}, {0, 0, 1}, s.r});
      lo = {-s.r, -s.r, -s.r};
      hi = {s.r, s.r, s.r};
      leaf.kindName = "sphere";
      break;
    case SolidKind::Cylinder: {
      Real z0 = s.center ? -s.h / 2 : 0, z1 = z0 + s.h;
      if (s.r1 == s.r2) {
        parts.push_back(Part{PartKind::InfiniteCylinder, {0, 0, 0}, {0, 0, 1}, s.r1});
      } else {
        // The cone through both rims: apex where the radius reaches 0, axis
        // toward the wider end, cos of the half-angle from the slant.
        Real dr = s.r2 - s.r1;
        Real zApex = z0 - s.r1 * s.h / dr;
        Vec3 axis{0, 0, dr > 0 ? Real(1) : Real(-1)};
        Real cosA = s.h / std::sqrt(s.h * s.h + dr * dr);
        parts.push_back(Part{PartKind::Cone, {0, 0, zApex}, axis, cosA});
      }
      parts.push_back(halfSpace({0, 0, -1}, -z0));
      parts.push_back(halfSpace({0, 0, 1}, z1));
      Real rmax = std::max(s.r1, s.r2);
      lo = {-rmax, -rmax, z0};
      hi = {rmax, rmax, z1};
      leaf.kindName = "cylinder";
      break;
    }
    case SolidKind::Polyhedron: {
      lo = s.points.empty() ? Vec3{0, 0, 0} : s.points[0];
      hi = lo;
      for (const Vec3 &p : s.points)
        for (int i = 0; i < 3; ++i) {
          lo[i] = std::min(lo[i], p[i]);
          hi[i] = std::max(hi[i], p[i]);
        }
      for (const auto &face : s.faces) {
        // Newell's normal and the face centroid: robust for slightly
        // non-planar faces the checker accepted within its tolerance.
        Vec3 n{0, 0, 0}, c{0, 0, 0};
        for (size_t i = 0; i < face.size(); ++i) {
          const Vec3 &a = s.points[face[i]];
          const Vec3 &b = s.points[face[(i + 1) % face.size()]];
          n[0] += (a[1] - b[1]) * (a[2] + b[2]);
          n[1] += (a[2] - b[2]) * (a[0] + b[0]);
          n[2] += (a[0] - b[0]) * (a[1] + b[1]);
          for (int k = 0; k < 3; ++k)
            c[k] += a[k] / face.size();
        }
        if (ir::length(n) == 0)
          continue;
        n = ir::normalized(n);
        parts.push_back(halfSpace(n, ir::dot(n, c)));
      }
      leaf.kindName = "polyhedron";
      break;
    }
    case SolidKind::Plane: {
      Vec3 out = ir::scaled(ir::normalized(s.normal), -1); // the solid is on the normal's side
      parts.push_back(halfSpace(out, ir::dot(out, s.point)));
      bounded = false;
      leaf.kindName = "plane";
      break;
    }
    case SolidKind::Cone:
      parts.push_back(Part{PartKind::Cone, s.point, ir::normalized(s.normal),
                           std::cos(s.angleDeg * 3.14159265358979323846264338327950288L / 180)});
      bounded = false;
      leaf.kindName = "cone";
      break;
    case SolidKind::InfiniteCylinder:
      parts.push_back(Part{PartKind::InfiniteCylinder, s.point, ir::normalized(s.normal), s.r});
      bounded = false;
      leaf.kindName = "infinite_cylinder";
      break;
    default:
      break;
    }

    // Step 2: fold the transform into the parameters where exact, else keep
    // the inverse map (half-spaces always fold: an affine image of a
    // half-space is a half-space).
    Real scale = ir::similarityScale(m);
    bool curved = std::any_of(parts.begin(), parts.end(),
                              [](const Part &p) { return p.kind != PartKind::HalfSpace; });
    if (curved && scale == 0) {
      leaf.mapped = true;
      leaf.leafFromWorld = ir::inverse(m);
    } else {
      Affine inv = ir::inverse(m);
      for (Part &p : parts) {
        if (p.kind == PartKind::HalfSpace) {
          // n' is proportional to A^-T n; a point on the plane maps through m.
          Vec3 n = ir::normalized(ir::applyTransposed(inv, p.a));
          Vec3 onPlane = ir::applyPoint(m, ir::scaled(p.a, p.s));
          p.a = n;
          p.s = ir::dot(n, onPlane);
        } else {
          p.a = ir::applyPoint(m, p.a);
          p.b = ir::normalized(ir::applyVector(m, p.b));
          if (p.kind != PartKind::Cone)
            p.s *= scale;
        }
      }
    }

    // Step 3: the world box.
    if (bounded) {
      if (s.kind == SolidKind::Sphere && !leaf.mapped) {
        const Part &p = parts[0];
        leaf.bounds = Box{{p.a[0] - p.s, p.a[1] - p.s, p.a[2] - p.s}, {p.a[0] + p.s, p.a[1] + p.s, p.a[2] + p.s}};
      } else {
        leaf.bounds = mapBox(m, lo, hi);
      }
    } else {
      leaf.unbounded = true;
      leaf.bounds = Box::everything();
      const Part &p = parts[0];
      if (!leaf.mapped && p.kind == PartKind::HalfSpace)
        leaf.bounds = halfSpaceBox(p.a, p.s);
      if (!leaf.mapped && p.kind == PartKind::InfiniteCylinder)
        for (int i = 0; i < 3; ++i)
          if (p.b[i] == 0) {
            leaf.bounds.lo[i] = p.a[i] - p.s;
            leaf.bounds.hi[i] = p.a[i] + p.s;
          }
      leaf.anchor = ir::applyPoint(m, s.point);
    }

    leaf.firstPart = static_cast<int>(scene_.partLeaf.size());
    for (size_t i = 0; i < parts.size(); ++i)
      scene_.partLeaf.push_back(leaf.id);
    leaf.parts = std::move(parts);

    ir::Node n;
    n.kind = ir::NodeKind::Leaf;
    n.leaf = leaf.id;
    n.bounds = leaf.bounds;
    n.maxSpans = 1;
    scene_.leaves.push_back(std::move(leaf));
    return add(std::move(n));
  }

  ir::Scene &scene_;
  const LowerOptions &options_;
  bool consume_;
};

// The size tolerances and error figures are relative to: the diagonal of the
// box holding every bounded leaf and every unbounded leaf's anchor.
Real sceneExtent(const ir::Scene &scene) {
  Box finite;
  for (const ir::Leaf &leaf : scene.leaves) {
    if (leaf.unbounded)
      finite.include(Box{leaf.anchor, leaf.anchor});
    else
      finite.include(leaf.bounds);
  }
  if (finite.empty())
    return 1;
  Vec3 diag{finite.hi[0] - finite.lo[0], finite.hi[1] - finite.lo[1], finite.hi[2] - finite.lo[2]};
  Real e = ir::length(diag);
  return e > 0 && std::isfinite(e) ? e : 1;
}

// Drops the nodes that flattening left unreachable (inner unions whose
// children moved up) and renumbers the rest in their order, so children still
// come first and the root is last. Returns the root's new index.
int compact(ir::Scene &scene, int root) {
  std::vector<char> live(scene.nodes.size(), 0);
  live[root] = 1;
  for (int i = root; i >= 0; --i)
    if (live[i])
      for (int c : scene.nodes[i].children)
        live[c] = 1;
  std::vector<int> renumber(scene.nodes.size(), -1);
  std::vector<ir::Node> kept;
  kept.reserve(static_cast<size_t>(std::count(live.begin(), live.end(), 1)));
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    if (!live[i])
      continue;
    renumber[i] = static_cast<int>(kept.size());
    kept.push_back(std::move(scene.nodes[i]));
    for (int &c : kept.back().children)
      c = renumber[c];
  }
  scene.nodes = std::move(kept);
  return renumber[root];
}

// At most how many nodes lowering makes from the tree, and its leaves, so
// that the scene's arrays are sized once (a large scene would otherwise copy
// them many times as they grow), and no larger than that (a translated
// sphere is two solids but one node): a leaf makes one node, a union or
// transform one when it has two children or more or its one child is a
// union or transform (whose children it takes up), an intersection one, a
// difference two (its subtracted children grouped).
void countNodes(const check::Solid &s, size_t &nodes, size_t &leaves) {
  auto isUnion = [](const check::Solid &c) { return c.kind == SolidKind::Union || c.kind == SolidKind::Transform; };
  switch (s.kind) {
  case SolidKind::Union:
  case SolidKind::Transform:
    nodes += s.children.size() >= 2 || (s.children.size() == 1 && isUnion(*s.children[0]));
    break;
  case SolidKind::Intersection:
    ++nodes;
    break;
  case SolidKind::Difference:
    nodes += 2;
    break;
  default:
    ++nodes, ++leaves;
  }
  for (const auto &c : s.children)
    countNodes(*c, nodes, leaves);
}

ir::Scene lowerTree(const check::CheckedScene &checked, const LowerOptions &options, bool consume) {
  ir::Scene scene;
  scene.name = checked.source ? checked.source->name() : "<scene>";
  if (checked.root) {
    size_t nodes = 0, leaves = 0;
    countNodes(*checked.root, nodes, leaves);
    scene.nodes.reserve(nodes + 1);
    scene.leaves.reserve(leaves);
  }
  Lowering lowering(scene, options, consume);
  int root = checked.root ? lowering.lowerUnion(checked.root->children, ir::identityAffine()) : -1;
  if (root < 0) {
    ir::Node empty;
    empty.kind = ir::NodeKind::Empty;
    scene.nodes.push_back(empty);
    root = static_cast<int>(scene.nodes.size()) - 1;
  } else {
    root = compact(scene, root);
  }
  ir::buildBvhs(scene);
  scene.root = root;
  scene.bounds = scene.nodes[root].bounds;
  scene.maxSpans = scene.nodes[root].maxSpans;
  scene.extent = sceneExtent(scene);
  return scene;
}

} // namespace

ir::Scene lowerScene(const check::CheckedScene &checked, const LowerOptions &options) {
  return lowerTree(checked, options, false);
}

ir::Scene lowerScene(check::CheckedScene &&checked, const LowerOptions &options) {
  check::CheckedScene owned = std::move(checked); // freed as it is lowered, and the rest on return
  return lowerTree(owned, options, true);
}

} // namespace csgc
