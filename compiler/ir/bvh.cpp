// bvh.cpp: the binned surface-area-heuristic builder (Wald 2007, "On fast
// construction of SAH-based bounding volume hierarchies").
#include "compiler/ir/bvh.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace csgc::ir {
namespace {

constexpr int kBins = 16;
// Cost of one box test relative to one child evaluation: a split pays when
// its expected child work beats evaluating every item in a leaf.
constexpr double kTraversalCost = 0.5;

// A box in double for the builder's sums: the SAH only compares areas, so
// rounding does not matter there; the nodes' own boxes are exact unions of
// the items' boxes (in Real), computed bottom-up.
struct FastBox {
  double lo[3] = {INFINITY, INFINITY, INFINITY};
  double hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  void include(const FastBox &o) {
    for (int i = 0; i < 3; ++i) {
      lo[i] = std::min(lo[i], o.lo[i]);
      hi[i] = std::max(hi[i], o.hi[i]);
    }
  }
  double area() const {
    if (lo[0] > hi[0] || lo[1] > hi[1] || lo[2] > hi[2])
      return 0;
    double dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
    return 2 * (dx * dy + dy * dz + dz * dx);
  }
};

class Builder {
public:
  Builder(const std::vector<Box> &boxes, std::vector<BvhNode> &bvh, std::vector<int> &items)
      : boxes_(boxes), bvh_(bvh), items_(items) {
    fast_.reserve(boxes.size());
    centroids_.reserve(boxes.size());
    for (const Box &b : boxes) {
      FastBox f;
      for (int i = 0; i < 3; ++i) // the centroid
        f.lo[i] = f.hi[i] = static_cast<double>((b.lo[i] + b.hi[i]) / 2);
      centroids_.push_back(f);
      for (int i = 0; i < 3; ++i) {
        f.lo[i] = static_cast<double>(b.lo[i]);
        f.hi[i] = static_cast<double>(b.hi[i]);
      }
      fast_.push_back(f);
    }
  }

  // Fills node `index` from items_[first, first + count).
  void build(int index, int first, int count) {
    FastBox box, centroidBox;
    for (int i = first; i < first + count; ++i) {
      box.include(fast_[items_[i]]);
      centroidBox.include(centroids_[items_[i]]);
    }
    int mid = count <= kBvhLeafItems ? -1 : split(first, count, box, centroidBox);
    if (mid < 0) {
      Box exact;
      for (int i = first; i < first + count; ++i)
        exact.include(boxes_[items_[i]]);
      bvh_[index].box = exact;
      bvh_[index].first = first;
      bvh_[index].count = count;
      return;
    }
    int left = static_cast<int>(bvh_.size());
    bvh_.emplace_back();
    bvh_.emplace_back();
    bvh_[index].left = left;
    bvh_[index].right = left + 1;
    build(left, first, mid - first);
    build(left + 1, mid, first + count - mid);
    Box exact = bvh_[left].box;
    exact.include(bvh_[left + 1].box);
    bvh_[index].box = exact;
  }

private:
  // Partitions items_[first, first + count) by the best binned SAH plane;
  // returns the first index of the right side, or -1 to make a leaf. Items
  // with coincident centroids fall back to a median split so every leaf
  // stays small.
  int split(int first, int count, const FastBox &box, const FastBox &centroidBox) {
    int axis = 0;
    double ext[3];
    for (int k = 0; k < 3; ++k)
      ext[k] = centroidBox.hi[k] - centroidBox.lo[k];
    for (int k = 1; k < 3; ++k)
      if (ext[k] > ext[axis])
        axis = k;
    int *begin = items_.data() + first, *end = begin + count;
    if (!(ext[axis] > 0)) {
      int *mid = begin + count / 2;
      return static_cast<int>(mid - items_.data());
    }
    const double lo = centroidBox.lo[axis];
    const double scale = kBins / ext[axis];
    auto binOf = [&](int item) {
      int b = static_cast<int>((centroids_[item].lo[axis] - lo) * scale);
      return std::clamp(b, 0, kBins - 1);
    };
    std::array<FastBox, kBins> binBox;
    std::array<int, kBins> binCount{};
    for (int *p = begin; p != end; ++p) {
      int b = binOf(*p);
      binBox[b].include(fast_[*p]);
      ++binCount[b];
    }
    // Sweep from the right for suffix areas, then from the left for costs.
    std::array<double, kBins> rightArea{};
    std::array<int, kBins> rightCount{};
    FastBox acc;
    int n = 0;
    for (int b = kBins - 1; b > 0; --b) {
      acc.include(binBox[b]);
      n += binCount[b];
      rightArea[b] = acc.area();
      rightCount[b] = n;
    }
    double best = static_cast<double>(count); // the leaf's cost
    int bestBin = -1;
    acc = FastBox{};
    n = 0;
    const double parentArea = box.area();
    for (int b = 1; b < kBins; ++b) {
      acc.include(binBox[b - 1]);
      n += binCount[b - 1];
      if (n == 0 || rightCount[b] == 0)
        continue;
      double cost = kTraversalCost + (acc.area() * n + rightArea[b] * rightCount[b]) / parentArea;
      if (cost < best) {
        best = cost;
        bestBin = b;
      }
    }
    if (bestBin < 0) {
      if (count <= kBvhMaxLeafItems && parentArea > 0)
        return -1;
      bestBin = kBins / 2; // too many items for one leaf: split anyway
      int left = 0;
      for (int b = 0; b < bestBin; ++b)
        left += binCount[b];
      if (left == 0 || left == count)
        return static_cast<int>(begin + count / 2 - items_.data());
    }
    int *mid = std::partition(begin, end, [&](int item) { return binOf(item) < bestBin; });
    return static_cast<int>(mid - items_.data());
  }

  const std::vector<Box> &boxes_;
  std::vector<BvhNode> &bvh_;
  std::vector<int> &items_;
  std::vector<FastBox> fast_, centroids_; // the items' boxes and centroids in double
};

} // namespace

void buildBvh(const std::vector<Box> &boxes, std::vector<BvhNode> &bvh, std::vector<int> &items) {
  bvh.clear();
  items.resize(boxes.size());
  for (size_t i = 0; i < boxes.size(); ++i)
    items[i] = static_cast<int>(i);
  if (boxes.empty())
    return;
  bvh.reserve(2 * boxes.size() / kBvhLeafItems + 2);
  bvh.emplace_back();
  Builder(boxes, bvh, items).build(0, 0, static_cast<int>(boxes.size()));
}

namespace {

Real area(const Box &b) {
  const Real dx = b.hi[0] - b.lo[0], dy = b.hi[1] - b.lo[1], dz = b.hi[2] - b.lo[2];
  return 2 * (dx * dy + dy * dz + dz * dx);
}

class Collapser {
public:
  Collapser(const std::vector<BvhNode> &bvh, const std::vector<Box> &nodeBoxes, std::vector<WideBvhNode> &wide)
      : bvh_(bvh), boxes_(nodeBoxes), wide_(wide) {}

  // Fills wide node w from binary node b; returns its levels.
  int fromNode(int w, int b) {
    const BvhNode &n = bvh_[b];
    if (n.count > 0)
      return fromItems(w, n.first, n.count);
    // A child slot: an item (-k - 1) or a binary node (>= 0) still closed.
    std::vector<int> slots{n.left, n.right};
    for (;;) {
      int pick = -1;
      for (size_t i = 0; i < slots.size(); ++i) {
        if (slots[i] < 0)
          continue;
        const BvhNode &c = bvh_[slots[i]];
        const size_t grown = slots.size() - 1 + (c.count > 0 ? size_t(c.count) : 2);
        if (grown <= size_t(kWideBvhArity) && (pick < 0 || area(boxes_[slots[i]]) > area(boxes_[slots[pick]])))
          pick = static_cast<int>(i);
      }
      if (pick < 0)
        break;
      const BvhNode &c = bvh_[slots[pick]];
      slots.erase(slots.begin() + pick);
      if (c.count > 0) {
        for (int k = c.first; k < c.first + c.count; ++k)
          slots.push_back(-k - 1);
      } else {
        slots.push_back(c.left);
        slots.push_back(c.right);
      }
    }
    int levels = 1;
    wide_[w].count = static_cast<int>(slots.size());
    for (size_t i = 0; i < slots.size(); ++i) {
      if (slots[i] < 0) {
        wide_[w].child[i] = slots[i];
        continue;
      }
      const int c = static_cast<int>(wide_.size());
      wide_.emplace_back();
      wide_[w].child[i] = c;
      levels = std::max(levels, 1 + fromNode(c, slots[i]));
    }
    return levels;
  }

  // Fills wide node w with items [first, first + count), in nodes of them
  // when there are more than one node holds.
  int fromItems(int w, int first, int count) {
    if (count <= kWideBvhArity) {
      wide_[w].count = count;
      for (int i = 0; i < count; ++i)
        wide_[w].child[i] = -(first + i) - 1;
      return 1;
    }
    const int per = (count + kWideBvhArity - 1) / kWideBvhArity;
    int levels = 1, i = 0;
    for (int k = first; k < first + count; k += per, ++i) {
      const int c = static_cast<int>(wide_.size());
      wide_.emplace_back();
      wide_[w].child[i] = c;
      levels = std::max(levels, 1 + fromItems(c, k, std::min(per, first + count - k)));
    }
    wide_[w].count = i;
    return levels;
  }

private:
  const std::vector<BvhNode> &bvh_;
  const std::vector<Box> &boxes_;
  std::vector<WideBvhNode> &wide_;
};

} // namespace

std::vector<Box> wideBoxes(const std::vector<WideBvhNode> &wide, const std::vector<Box> &itemBoxes) {
  std::vector<Box> out(wide.size());
  for (size_t w = wide.size(); w-- > 0;) // children follow their parents
    for (int i = 0; i < wide[w].count; ++i) {
      const int c = wide[w].child[i];
      out[w].include(c < 0 ? itemBoxes[-c - 1] : out[c]);
    }
  return out;
}

int collapseBvh(const std::vector<BvhNode> &bvh, const std::vector<Box> &nodeBoxes, const std::vector<Box> &itemBoxes,
                std::vector<WideBvhNode> &wide) {
  wide.clear();
  if (bvh.empty())
    return 0;
  wide.reserve(bvh.size());
  wide.emplace_back();
  const int levels = Collapser(bvh, nodeBoxes, wide).fromNode(0, 0);
  const std::vector<Box> boxes = wideBoxes(wide, itemBoxes);
  for (size_t w = 0; w < wide.size(); ++w)
    wide[w].box = boxes[w];
  return levels;
}

namespace {

using Frame = std::array<Vec3, 3>;

Real dot3(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec3 unit(const Vec3 &v) {
  const Real len = std::sqrt(dot3(v, v));
  return {v[0] / len, v[1] / len, v[2] / len};
}

// Slack for the long double arithmetic of frame boxes, relative to the size
// of what is bounded: far above its rounding, far below any tolerance.
constexpr Real kFramePad = 1e-15L;

// Normals this close (in cosine, or per component) count as orthogonal or as
// a frame's axis: exported models round their rotations (OpenSCAD writes
// 6 digits, so a turned cube's faces are orthogonal to ~1e-6 only). Only the
// tightness of the boxes depends on it: frameBoxOf's bounds hold for any
// normal it matches.
constexpr Real kNear = 1e-4L;

// A frame from a child that is a turned box: three mutually orthogonal
// half-space normals of an unmapped leaf, made orthonormal. false when the
// child has none, or when they are the axes (the world boxes are as tight).
bool frameOf(const Scene &scene, const Node &child, Frame &f) {
  if (child.kind != NodeKind::Leaf)
    return false;
  const Leaf &leaf = scene.leaves[child.leaf];
  if (leaf.mapped)
    return false;
  std::vector<Vec3> normals;
  for (const Part &p : leaf.parts)
    if (p.kind == PartKind::HalfSpace)
      normals.push_back(p.a);
  const size_t n = normals.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      if (std::fabs(dot3(normals[i], normals[j])) > kNear)
        continue;
      for (size_t k = j + 1; k < n; ++k) {
        if (std::fabs(dot3(normals[i], normals[k])) > kNear ||
            std::fabs(dot3(normals[j], normals[k])) > kNear)
          continue;
        f[0] = unit(normals[i]);
        const Real c = dot3(normals[j], f[0]);
        f[1] = unit({normals[j][0] - c * f[0][0], normals[j][1] - c * f[0][1], normals[j][2] - c * f[0][2]});
        f[2] = {f[0][1] * f[1][2] - f[0][2] * f[1][1], f[0][2] * f[1][0] - f[0][0] * f[1][2],
                f[0][0] * f[1][1] - f[0][1] * f[1][0]};
        bool axes = true;
        for (const Vec3 &row : f)
          axes = axes && std::max({std::fabs(row[0]), std::fabs(row[1]), std::fabs(row[2])}) > 1 - kNear;
        return !axes;
      }
    }
  return false;
}

// The largest |coordinate| of a bounded box.
Real magnitude(const Box &b) {
  Real m = 0;
  for (int k = 0; k < 3; ++k)
    m = std::max({m, std::fabs(b.lo[k]), std::fabs(b.hi[k])});
  return m;
}

// A bounded world box seen in frame coordinates: its eight corners mapped.
Box frameBoxOfBox(const Frame &f, const Box &b) {
  Box out;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p{(c & 1) ? b.hi[0] : b.lo[0], (c & 2) ? b.hi[1] : b.lo[1], (c & 4) ? b.hi[2] : b.lo[2]};
    for (int k = 0; k < 3; ++k) {
      const Real y = dot3(f[k], p);
      out.lo[k] = std::min(out.lo[k], y);
      out.hi[k] = std::max(out.hi[k], y);
    }
  }
  const Real pad = kFramePad * magnitude(b);
  for (int k = 0; k < 3; ++k) {
    out.lo[k] -= pad;
    out.hi[k] += pad;
  }
  return out;
}

// A conservative box of the child in frame coordinates: its world box's
// corners, tightened for an unmapped leaf by its parts. A sphere bounds each
// frame axis by centre +- radius; a half-space a.x <= s whose normal is
// within kNear of +-row k bounds y_k = row_k.x by s + |a -+ row_k|_1 M, with
// M the largest |coordinate| of the leaf's world box.
Box frameBoxOf(const Scene &scene, const Node &child, const Frame &f) {
  Box out = frameBoxOfBox(f, child.bounds);
  if (child.kind != NodeKind::Leaf || scene.leaves[child.leaf].mapped)
    return out;
  const Real m = magnitude(child.bounds);
  for (const Part &p : scene.leaves[child.leaf].parts) {
    if (p.kind == PartKind::Sphere) {
      for (int k = 0; k < 3; ++k) {
        const Real c = dot3(f[k], p.a), pad = kFramePad * (std::fabs(c) + p.s);
        out.lo[k] = std::max(out.lo[k], c - p.s - pad);
        out.hi[k] = std::min(out.hi[k], c + p.s + pad);
      }
      continue;
    }
    if (p.kind != PartKind::HalfSpace)
      continue;
    for (int k = 0; k < 3; ++k)
      for (int sign = -1; sign <= 1; sign += 2) {
        Real off = 0, worst = 0;
        for (int i = 0; i < 3; ++i) {
          const Real delta = std::fabs(p.a[i] - sign * f[k][i]);
          off += delta;
          worst = std::max(worst, delta);
        }
        if (worst > kNear)
          continue;
        const Real bound = p.s + off * m, pad = kFramePad * (std::fabs(p.s) + m);
        if (sign > 0)
          out.hi[k] = std::min(out.hi[k], bound + pad);
        else
          out.lo[k] = std::max(out.lo[k], -bound - pad);
      }
  }
  return out;
}

// Children a frame is looked for in (buildBvhs).
constexpr int kFrameTries = 4;

// A frame pays when the children's frame boxes have well under the surface
// area (the chance a line meets them) of their world boxes.
constexpr Real kFrameAreaRatio = 0.7L;

} // namespace

void buildBvhs(Scene &scene, int minChildren) {
  std::vector<Box> boxes, frameBoxes;
  for (Node &node : scene.nodes) {
    node.bvh.clear();
    node.bvhItems.clear();
    node.wideBvh.clear();
    node.wideBvhDepth = 0;
    node.bvhFrame.reset();
    if (node.kind != NodeKind::Union || static_cast<int>(node.children.size()) < minChildren)
      continue;
    boxes.clear();
    bool bounded = true;
    for (int c : node.children) {
      const Box &b = scene.nodes[c].bounds;
      bounded = bounded && !b.empty() && b.bounded();
      boxes.push_back(b);
    }
    if (!bounded)
      continue;
    // The frame comes from the first few children that are polytopes (in a
    // sponge every bar gives the same one): a union of many axis-aligned
    // boxes must not try every child.
    Frame frame;
    bool framed = false;
    int tries = 0;
    for (int c : node.children) {
      const Node &child = scene.nodes[c];
      if (child.kind != NodeKind::Leaf || scene.leaves[child.leaf].parts.size() < 3)
        continue;
      if (tries++ == kFrameTries)
        break;
      if (frameOf(scene, child, frame)) {
        framed = true;
        break;
      }
    }
    if (framed) {
      frameBoxes.clear();
      Real worldArea = 0, frameArea = 0;
      for (size_t i = 0; i < node.children.size(); ++i) {
        frameBoxes.push_back(frameBoxOf(scene, scene.nodes[node.children[i]], frame));
        worldArea += area(boxes[i]);
        frameArea += area(frameBoxes.back());
      }
      framed = frameArea < kFrameAreaRatio * worldArea;
    }
    std::vector<int> order;
    buildBvh(framed ? frameBoxes : boxes, node.bvh, order);
    node.bvhItems.reserve(order.size());
    std::vector<Box> itemBoxes, nodeBoxes;
    for (int i : order) {
      node.bvhItems.push_back(node.children[i]);
      itemBoxes.push_back(boxes[i]);
    }
    for (const BvhNode &b : node.bvh)
      nodeBoxes.push_back(b.box); // the builder's: frame boxes when framed
    node.wideBvhDepth = collapseBvh(node.bvh, nodeBoxes, itemBoxes, node.wideBvh);
    if (!framed)
      continue;
    auto f = std::make_shared<BvhFrame>();
    f->rows = frame;
    f->nodeBoxes.resize(node.bvh.size());
    for (int i : order)
      f->itemBoxes.push_back(frameBoxes[i]);
    // The builder's boxes are the frame boxes; the world boxes of the same
    // tree, bottom-up (children follow their parents in the array).
    for (int b = static_cast<int>(node.bvh.size()) - 1; b >= 0; --b) {
      BvhNode &bn = node.bvh[b];
      f->nodeBoxes[b] = bn.box;
      Box world;
      if (bn.count > 0) {
        for (int k = bn.first; k < bn.first + bn.count; ++k)
          world.include(boxes[order[k]]);
      } else {
        world = node.bvh[bn.left].box;
        world.include(node.bvh[bn.right].box);
      }
      bn.box = world;
    }
    f->wideBoxes = wideBoxes(node.wideBvh, f->itemBoxes);
    node.bvhFrame = std::move(f);
  }
}

} // namespace csgc::ir
