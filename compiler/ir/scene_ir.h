// scene_ir.h: the flat scene IR every backend consumes.
//
// Lowering (compiler/lower) builds it from the checked tree of solids. It is
// the single description of a scene that the interpreter, the LLVM code
// generator, the renderer's framing and the benchmarks all read.
//
// - Leaves are convex: each is one source solid (cube, sphere, ...) given as
//   the intersection of its canonical parts (half-spaces, sphere, cone,
//   infinite cylinder), so it meets a ray in one interval
//   [max of entries, min of exits].
// - A leaf's parts live in the leaf's frame. Transforms that are exact to fold
//   (rigid motions, uniform scale, and any affine map of a half-space) are
//   folded into the parameters and the leaf's frame is the world; otherwise
//   the leaf keeps `leafFromWorld` and a backend maps the ray into the leaf's
//   frame (o' = A o + b, d' = A d) while keeping the world parameter t.
// - Nodes are stored children first: every child index is smaller than its
//   parent's, and the root is the last node.
#pragma once

#include "compiler/source/source.h"

#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace csgc::ir {

using Real = long double; // parameters are folded in extended precision
using Vec3 = std::array<Real, 3>;
// Row-major 3x4 affine map: y = M[:, 0..2] x + M[:, 3].
using Affine = std::array<std::array<Real, 4>, 3>;

constexpr Real kInf = std::numeric_limits<Real>::infinity();

// A box bound narrowed to T outward (one rounding, then a step out when it
// went the wrong way), so a conservative box stays conservative in T.
template <class T> T roundDown(Real v) {
  T x = static_cast<T>(v);
  if (static_cast<Real>(x) > v)
    x = std::nextafter(x, -std::numeric_limits<T>::infinity());
  return x;
}
template <class T> T roundUp(Real v) {
  T x = static_cast<T>(v);
  if (static_cast<Real>(x) < v)
    x = std::nextafter(x, std::numeric_limits<T>::infinity());
  return x;
}

struct Box {
  Vec3 lo{kInf, kInf, kInf};  // empty by default
  Vec3 hi{-kInf, -kInf, -kInf};

  static Box everything() { return Box{{-kInf, -kInf, -kInf}, {kInf, kInf, kInf}}; }
  bool empty() const { return lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2]; }
  bool bounded() const;
  void include(const Box &other);   // grow to hold other
  void intersect(const Box &other); // shrink to the common part
};

// A box in T as backends store it: lo, then hi, each rounded outward.
template <class T> void roundOutward(const Box &b, T box[6]) {
  for (int k = 0; k < 3; ++k) {
    box[k] = roundDown<T>(b.lo[k]);
    box[3 + k] = roundUp<T>(b.hi[k]);
  }
}

enum class PartKind {
  HalfSpace,        // {x : a.x <= s}; a is the outward unit normal
  Sphere,           // centre a, radius s
  Cone,             // one nappe: apex a, unit axis b, s = cos(half-angle) in (0, 1):
                    //   {x : (x - a).b >= s |x - a|}
  InfiniteCylinder, // point a on the axis, unit axis b, radius s
};

struct Part {
  PartKind kind = PartKind::HalfSpace;
  Vec3 a{0, 0, 0};
  Vec3 b{0, 0, 1};
  Real s = 0;
};

// Whether p and q are half-spaces with exactly opposite normals (the two
// sides of a slab: a backend forms their dot products once).
inline bool oppositePlanes(const Part &p, const Part &q) {
  return p.kind == PartKind::HalfSpace && q.kind == PartKind::HalfSpace && q.a[0] == -p.a[0] &&
         q.a[1] == -p.a[1] && q.a[2] == -p.a[2];
}

struct Rgba {
  float r = 0, g = 0, b = 0, a = 1;
};

struct Leaf {
  int id = 0;           // index in Scene::leaves, in source order
  std::string kindName; // "cube", "sphere", "cylinder", "polyhedron", "plane", "cone", "infinite_cylinder"
  SourceRange range;    // the node in the source
  std::vector<Part> parts; // intersected; in the leaf's frame
  int firstPart = 0;       // global index of parts[0] (see Scene::partLeaf)

  bool mapped = false;  // false: the leaf's frame is the world
  Affine leafFromWorld{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};

  Box bounds;           // conservative world-space box
  bool unbounded = false; // plane, cone, infinite cylinder: `anchor` is a point on it
  Vec3 anchor{0, 0, 0};   // world-space point the renderer frames unbounded leaves by
  bool hasColor = false;
  Rgba color;
};

enum class NodeKind {
  Leaf,         // leaf index in `leaf`
  Union,        // of all children
  Intersection, // of all children
  Difference,   // children[0] minus the union of the others
  Empty,        // the empty solid (an empty group, union, ...)
};

// One node of a union's bounding-volume hierarchy (compiler/ir/bvh.h): an
// inner node has two sub-nodes; a leaf (count > 0) holds the union children
// Node::bvhItems[first, first + count).
struct BvhNode {
  Box box; // world space
  int left = -1, right = -1; // indices in Node::bvh
  int first = 0, count = 0;
};

// The same hierarchy with up to kWideBvhArity children per node
// (Node::wideBvh, collapsed from Node::bvh): what the interpreter and the
// JIT's tables walk, testing a node's children's boxes side by side. A child
// c >= 0 is the node wideBvh[c]; c < 0 is the item Node::bvhItems[-c - 1].
constexpr int kWideBvhArity = 4;
struct WideBvhNode {
  Box box; // world space: the union of its children's boxes
  int count = 0; // children used, in [1, kWideBvhArity]
  std::array<int, kWideBvhArity> child{};
};

// The frame a union's BVH is built in (Node::bvhFrame): y = R x.
struct BvhFrame {
  std::array<Vec3, 3> rows;   // R's rows, orthonormal
  std::vector<Box> nodeBoxes; // the BVH nodes' boxes in the frame (by Node::bvh)
  std::vector<Box> itemBoxes; // the children's boxes in the frame (by Node::bvhItems)
  std::vector<Box> wideBoxes; // the wide nodes' boxes in the frame (by Node::wideBvh)
};

struct Node {
  NodeKind kind = NodeKind::Empty;
  int leaf = -1;
  std::vector<int> children;
  Box bounds;       // conservative world-space box of the node's solid
  int maxSpans = 0; // static bound on the spans any line can produce here
  // Unions with many children: a BVH over the children's boxes (root at
  // bvh[0]; empty when none) and the children in BVH-leaf order.
  std::vector<BvhNode> bvh;
  std::vector<int> bvhItems;
  // The BVH collapsed to wide nodes (root at wideBvh[0]) and its levels.
  std::vector<WideBvhNode> wideBvh;
  int wideBvhDepth = 0;
  // A union whose children are boxes turned the same way (a rotated sponge)
  // has its BVH built in their frame, where their boxes are far tighter
  // than world boxes of turned bars; null for other unions.
  std::shared_ptr<const BvhFrame> bvhFrame;
  bool bvhFramed() const { return bvhFrame != nullptr; }
};

struct Scene {
  std::string name; // the source's display name
  std::vector<Leaf> leaves;
  std::vector<Node> nodes; // children first; root last
  int root = -1;
  std::vector<int> partLeaf; // global part index -> leaf id
  Box bounds;        // the root's box
  Real extent = 1;   // the scene's size: diagonal of its finite part (>0)
  int maxSpans = 0;  // the root's maxSpans
  int maxCrossings() const { return 2 * maxSpans; }
  int partCount() const { return static_cast<int>(partLeaf.size()); }
};

// A stable, readable text form (`csgc dump --ir`), compared by tests.
std::string dump(const Scene &scene);

} // namespace csgc::ir
