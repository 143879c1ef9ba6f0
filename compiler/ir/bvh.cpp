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
    int mid = count <= kBvhMaxLeafItems ? -1 : split(first, count, box, centroidBox);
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
      if (count <= 4 * kBvhMaxLeafItems && parentArea > 0)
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
  bvh.reserve(2 * boxes.size() / kBvhMaxLeafItems + 2);
  bvh.emplace_back();
  Builder(boxes, bvh, items).build(0, 0, static_cast<int>(boxes.size()));
}

void buildBvhs(Scene &scene, int minChildren) {
  std::vector<Box> boxes;
  for (Node &node : scene.nodes) {
    node.bvh.clear();
    node.bvhItems.clear();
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
    std::vector<int> order;
    buildBvh(boxes, node.bvh, order);
    node.bvhItems.reserve(order.size());
    for (int i : order)
      node.bvhItems.push_back(node.children[i]);
  }
}

} // namespace csgc::ir
