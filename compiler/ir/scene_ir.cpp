// scene_ir.cpp: boxes and the stable text dump of the scene IR.
#include "compiler/ir/scene_ir.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace csgc::ir {

bool Box::bounded() const {
  for (int i = 0; i < 3; ++i)
    if (!std::isfinite(lo[i]) || !std::isfinite(hi[i]))
      return empty();
  return true;
}

void Box::include(const Box &other) {
  if (other.empty())
    return;
  for (int i = 0; i < 3; ++i) {
    lo[i] = std::min(lo[i], other.lo[i]);
    hi[i] = std::max(hi[i], other.hi[i]);
  }
}

void Box::intersect(const Box &other) {
  for (int i = 0; i < 3; ++i) {
    lo[i] = std::max(lo[i], other.lo[i]);
    hi[i] = std::min(hi[i], other.hi[i]);
  }
}

namespace {

// Shortest text that reads back to the same double: IR dumps stay stable
// across runs and readable ("0.5", not "0.50000000000000000001").
std::string num(Real v) {
  if (std::isinf(v))
    return v > 0 ? "inf" : "-inf";
  double d = static_cast<double>(v);
  if (d == 0)
    d = 0; // print -0 as 0
  return fmt::format("{}", d);
}

std::string vec(const Vec3 &v) { return fmt::format("[{}, {}, {}]", num(v[0]), num(v[1]), num(v[2])); }

std::string box(const Box &b) {
  if (b.empty())
    return "empty";
  return fmt::format("{}..{}", vec(b.lo), vec(b.hi));
}

const char *kindName(NodeKind k) {
  switch (k) {
  case NodeKind::Leaf: return "leaf";
  case NodeKind::Union: return "union";
  case NodeKind::Intersection: return "intersection";
  case NodeKind::Difference: return "difference";
  case NodeKind::Empty: return "empty";
  }
  return "?";
}

std::string part(const Part &p) {
  switch (p.kind) {
  case PartKind::HalfSpace: return fmt::format("halfspace n={} s={}", vec(p.a), num(p.s));
  case PartKind::Sphere: return fmt::format("sphere c={} r={}", vec(p.a), num(p.s));
  case PartKind::Cone: return fmt::format("cone apex={} axis={} cos={}", vec(p.a), vec(p.b), num(p.s));
  case PartKind::InfiniteCylinder:
    return fmt::format("infinite_cylinder p={} axis={} r={}", vec(p.a), vec(p.b), num(p.s));
  }
  return "?";
}

} // namespace

std::string dump(const Scene &scene) {
  std::string out;
  out += fmt::format("scene {} leaves={} nodes={} parts={} max_spans={} extent={}\n", scene.name,
                     scene.leaves.size(), scene.nodes.size(), scene.partLeaf.size(), scene.maxSpans,
                     num(scene.extent));
  out += fmt::format("bounds {}\n", box(scene.bounds));
  for (const Leaf &leaf : scene.leaves) {
    out += fmt::format("leaf {} {} @{}:{} bounds {}", leaf.id, leaf.kindName, leaf.range.line,
                       leaf.range.col, box(leaf.bounds));
    if (leaf.hasColor)
      out += fmt::format(" color [{}, {}, {}, {}]", leaf.color.r, leaf.color.g, leaf.color.b, leaf.color.a);
    out += "\n";
    if (leaf.mapped) {
      out += "  leaf_from_world";
      for (const auto &row : leaf.leafFromWorld)
        out += fmt::format(" [{}, {}, {}, {}]", num(row[0]), num(row[1]), num(row[2]), num(row[3]));
      out += "\n";
    }
    for (size_t i = 0; i < leaf.parts.size(); ++i)
      out += fmt::format("  part {} {}\n", leaf.firstPart + static_cast<int>(i), part(leaf.parts[i]));
  }
  for (size_t i = 0; i < scene.nodes.size(); ++i) {
    const Node &n = scene.nodes[i];
    out += fmt::format("node {} {}", i, kindName(n.kind));
    if (n.kind == NodeKind::Leaf)
      out += fmt::format(" leaf={}", n.leaf);
    if (!n.children.empty()) {
      out += " children=[";
      for (size_t c = 0; c < n.children.size(); ++c)
        out += fmt::format("{}{}", c ? ", " : "", n.children[c]);
      out += "]";
    }
    out += fmt::format(" max_spans={} bounds {}\n", n.maxSpans, box(n.bounds));
    if (n.bvhFramed()) {
      out += "  bvh frame";
      for (const Vec3 &row : n.bvhFrame->rows)
        out += " " + vec(row);
      out += "\n";
    }
    for (size_t b = 0; b < n.bvh.size(); ++b) {
      const BvhNode &bn = n.bvh[b];
      out += fmt::format("  bvh {} {}", b, box(bn.box));
      if (n.bvhFramed())
        out += fmt::format(" frame {}", box(n.bvhFrame->nodeBoxes[b]));
      if (bn.count > 0) {
        out += " items=[";
        for (int k = 0; k < bn.count; ++k)
          out += fmt::format("{}{}", k ? ", " : "", n.bvhItems[bn.first + k]);
        out += "]\n";
      } else {
        out += fmt::format(" left={} right={}\n", bn.left, bn.right);
      }
    }
    // The wide hierarchy the backends walk: children that are wide nodes by
    // index, union children as "node N".
    for (size_t w = 0; w < n.wideBvh.size(); ++w) {
      const WideBvhNode &wn = n.wideBvh[w];
      out += fmt::format("  wide {} {}", w, box(wn.box));
      if (n.bvhFramed())
        out += fmt::format(" frame {}", box(n.bvhFrame->wideBoxes[w]));
      out += " [";
      for (int c = 0; c < wn.count; ++c) {
        const int child = wn.child[c];
        out += c ? ", " : "";
        out += child < 0 ? fmt::format("node {}", n.bvhItems[-child - 1]) : fmt::format("{}", child);
      }
      out += "]\n";
    }
  }
  out += fmt::format("root {}\n", scene.root);
  return out;
}

} // namespace csgc::ir
