// interpreter.cpp: the node-array walk over span lists.
#include "compiler/interp/interpreter.h"

#include "runtime/kernels/bvh.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace csgc {

namespace {

using kernels::Span;

using ir::roundDown;
using ir::roundUp;

// Scratch space reused by every call on this thread: calls on different
// threads never share it, and one call never nests another.
template <class T> struct Scratch {
  std::vector<Span<T>> spans;
  std::vector<int32_t> counts;
};
template <class T> Scratch<T> &scratch() {
  static thread_local Scratch<T> s;
  return s;
}

// BVH traversal state, also per thread; a BVH union evaluated inside another
// one's child uses the part above where its caller stopped.
template <class T> struct BvhScratch {
  struct Entry {
    int node;
    T tNear;
  };
  std::vector<Entry> aside; // boxes past the first crossing found so far
  std::vector<int> hits;
  std::vector<Span<T>> acc[2];
};
template <class T> BvhScratch<T> &bvhScratch() {
  static thread_local BvhScratch<T> s;
  return s;
}

// A direction in no axis plane and no common diagonal plane, for inside():
// a point on a face must not see the face edge-on.
template <class T> const T *insideDirection() {
  static const T d[3] = {T(0.5773502691896257L) + T(0.0123L), T(0.5773502691896257L) - T(0.0311L),
                         T(0.5773502691896257L) + T(0.0188L)};
  return d;
}

} // namespace

template <class T> Interpreter<T>::Interpreter(const ir::Scene &scene) {
  extent_ = static_cast<T>(scene.extent);
  partLeaf_ = scene.partLeaf;
  parts_.resize(scene.partLeaf.size());
  for (const ir::Leaf &leaf : scene.leaves) {
    LeafT lt{};
    lt.firstPart = leaf.firstPart;
    lt.partCount = static_cast<int>(leaf.parts.size());
    lt.mapped = leaf.mapped;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j)
        lt.m[i][j] = static_cast<T>(leaf.leafFromWorld[i][j]);
    for (size_t i = 0; i < leaf.parts.size(); ++i) {
      const ir::Part &p = leaf.parts[i];
      PartT &pt = parts_.at(leaf.firstPart + i);
      pt.kind = p.kind;
      for (int k = 0; k < 3; ++k) {
        pt.a[k] = static_cast<T>(p.a[k]);
        pt.b[k] = static_cast<T>(p.b[k]);
      }
      pt.s = static_cast<T>(p.s);
      pt.sinA = p.kind == ir::PartKind::Cone ? static_cast<T>(kernels::coneSin(p.s)) : T(0);
      pt.pairNext = false;
      if (i + 1 < leaf.parts.size())
        pt.pairNext = ir::oppositePlanes(p, leaf.parts[i + 1]);
    }
    leaves_.push_back(lt);
  }

  nodes_.reserve(scene.nodes.size());
  nodeCap_.reserve(scene.nodes.size());
  int offset = 0;
  for (const ir::Node &node : scene.nodes) {
    NodeT nt{};
    nt.kind = node.kind;
    nt.leaf = node.leaf;
    nt.childBegin = static_cast<int>(children_.size());
    children_.insert(children_.end(), node.children.begin(), node.children.end());
    nt.childEnd = static_cast<int>(children_.size());
    ir::roundOutward(node.bounds, nt.box);
    // The kernels want room for na + nb spans, whatever the IR's tighter
    // static bound says, so capacities are recomputed from the children.
    int cap = 0;
    switch (node.kind) {
    case ir::NodeKind::Leaf: cap = 1; break;
    case ir::NodeKind::Empty: cap = 0; break;
    default:
      for (int c : node.children)
        cap += nodeCap_.at(c);
      break;
    }
    nt.offset = offset;
    offset += cap;
    foldCap_ = std::max(foldCap_, cap);
    nodeCap_.push_back(cap);
    nodes_.push_back(nt);
  }
  foldOffset_ = offset;
  scratchSize_ = offset + 2 * foldCap_;
  root_ = scene.root;

  // BVH unions. A child is evaluated on demand with the nodes of its subtree
  // that no deeper BVH union owns, so each node needs one parent (lowering
  // builds a tree); where it has more, every union keeps the plain fold.
  const int count = static_cast<int>(scene.nodes.size());
  std::vector<int> parent(count, -1);
  bool tree = true;
  for (int i = 0; i < count; ++i)
    for (int c : scene.nodes[i].children) {
      tree = tree && parent[c] < 0;
      parent[c] = i;
    }
  deferred_.assign(count, 0);
  for (int i = 0; tree && i < count; ++i) {
    const ir::Node &node = scene.nodes[i];
    if (node.bvh.empty() || node.kind != ir::NodeKind::Union)
      continue;
    const int base = static_cast<int>(bvh_.size());
    const int itemBase = static_cast<int>(items_.size());
    for (size_t k = 0; k < node.bvhItems.size(); ++k) {
      ItemT item{};
      item.node = node.bvhItems[k];
      const NodeT &child = nodes_[item.node];
      item.spherePart = -1;
      if (child.kind == ir::NodeKind::Leaf) {
        const LeafT &leaf = leaves_[child.leaf];
        if (!leaf.mapped && leaf.partCount == 1 && parts_[leaf.firstPart].kind == ir::PartKind::Sphere) {
          const PartT &p = parts_[leaf.firstPart];
          item.spherePart = leaf.firstPart;
          item.sphere[0] = p.a[0], item.sphere[1] = p.a[1], item.sphere[2] = p.a[2], item.sphere[3] = p.s;
        }
      }
      items_.push_back(item);
    }
    if (node.bvhFramed()) {
      FrameT f;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) {
          f.r[r][c] = static_cast<T>(node.bvhFrame->rows[r][c]);
          f.abs[r][c] = std::fabs(f.r[r][c]);
        }
      ir::Real h1 = 0;
      for (int k = 0; k < 3; ++k) {
        const ir::Real c = (node.bounds.lo[k] + node.bounds.hi[k]) / 2;
        f.c[k] = static_cast<T>(c);
        // c's rounding to T moves the centre: grow h1 by it.
        h1 += (node.bounds.hi[k] - node.bounds.lo[k]) / 2 + std::fabs(c - static_cast<ir::Real>(f.c[k]));
      }
      f.h1 = roundUp<T>(h1);
      nodes_[i].frame = static_cast<int>(frames_.size());
      frames_.push_back(f);
    }
    // The wide nodes, each child's box as the interpreter rounds boxes
    // (the world box of a child that is an item: its node's box).
    auto itemBox = [&](int k, T box[6]) {
      if (!node.bvhFramed()) {
        std::copy(nodes_[node.bvhItems[k]].box, nodes_[node.bvhItems[k]].box + 6, box);
        return;
      }
      ir::roundOutward(node.bvhFrame->itemBoxes[k], box);
    };
    for (size_t j = 0; j < node.wideBvh.size(); ++j) {
      const ir::WideBvhNode &w = node.wideBvh[j];
      BvhNodeT bt{};
      bt.count = w.count;
      for (int c = 0; c < ir::kWideBvhArity; ++c) {
        T box[6] = {kInf, kInf, kInf, -kInf, -kInf, -kInf}; // unused: empty
        if (c < w.count && w.child[c] < 0)
          itemBox(-w.child[c] - 1, box);
        else if (c < w.count)
          ir::roundOutward(node.bvhFramed() ? node.bvhFrame->wideBoxes[w.child[c]] : node.wideBvh[w.child[c]].box, box);
        for (int k = 0; k < 3; ++k) {
          bt.boxes.lo[k][c] = box[k];
          bt.boxes.hi[k][c] = box[3 + k];
        }
        bt.child[c] = c >= w.count ? 0 : w.child[c] < 0 ? w.child[c] - itemBase : w.child[c] + base;
      }
      bvh_.push_back(bt);
    }
    ir::roundOutward(node.bvhFramed() ? node.bvhFrame->wideBoxes[0] : node.wideBvh[0].box, nodes_[i].bvhBox);
    nodes_[i].bvhRoot = base;
    nodes_[i].bvhDepth = node.wideBvhDepth;
    windowed_ = windowed_ || i != scene.root; // the root's own BVH prunes by itself
    for (int c : node.children)
      deferred_[c] = 1;
  }
  // The spine: through first children of differences and intersections
  // down to a leaf, whose span holds every crossing of the root.
  for (int j = scene.root; tree && j >= 0;) {
    const ir::Node &n = scene.nodes[j];
    if (n.kind == ir::NodeKind::Leaf) {
      spineLeaf_ = j == scene.root ? -1 : n.leaf;
      break;
    }
    if ((n.kind != ir::NodeKind::Difference && n.kind != ir::NodeKind::Intersection) || n.children.empty())
      break;
    j = n.children[0];
  }
  // owner[j]: the nearest deferred strict ancestor of j (-1: none). The
  // nodes a deferred c evaluates before itself are those it owns; the top
  // level evaluates the rest. Parents come after children, so walk down.
  std::vector<int> owner(count, -1);
  for (int j = count - 1; j >= 0; --j)
    if (parent[j] >= 0)
      owner[j] = deferred_[parent[j]] ? parent[j] : owner[parent[j]];
  ownedBegin_.assign(count + 2, 0);
  for (int j = 0; j < count; ++j)
    if (!deferred_[j])
      ++ownedBegin_[owner[j] + 2];
  for (int k = 1; k < count + 2; ++k)
    ownedBegin_[k] += ownedBegin_[k - 1];
  owned_.resize(ownedBegin_[count + 1]);
  std::vector<int> fill(ownedBegin_.begin(), ownedBegin_.end() - 1);
  for (int j = 0; j < count; ++j)
    if (!deferred_[j])
      owned_[fill[owner[j] + 1]++] = j;
}

template <class T>
bool Interpreter<T>::leafSpan(const LeafT &leaf, const T o[3], const T d[3], Span<T> &s) const {
  T lo[3], ld[3];
  const T *po = o, *pd = d;
  if (leaf.mapped) { // into the leaf's frame; t stays the world parameter
    for (int i = 0; i < 3; ++i) {
      lo[i] = leaf.m[i][0] * o[0] + leaf.m[i][1] * o[1] + leaf.m[i][2] * o[2] + leaf.m[i][3];
      ld[i] = leaf.m[i][0] * d[0] + leaf.m[i][1] * d[1] + leaf.m[i][2] * d[2];
    }
    po = lo;
    pd = ld;
  }
  kernels::convexBegin(s);
  for (int i = 0; i < leaf.partCount; ++i) {
    const int index = leaf.firstPart + i;
    const PartT &p = parts_[index];
    T t0, t1;
    if (p.pairNext) { // a slab: the dot products once, as halfSpaceInterval forms them
      const T nd = p.a[0] * pd[0] + p.a[1] * pd[1] + p.a[2] * pd[2];
      const T no = p.a[0] * po[0] + p.a[1] * po[1] + p.a[2] * po[2];
      if (!kernels::halfSpaceFrom(nd, p.s - no, t0, t1))
        return false;
      kernels::convexAdd(s, t0, t1, 2 * index);
      if (!kernels::halfSpaceFrom(-nd, parts_[index + 1].s + no, t0, t1))
        return false;
      kernels::convexAdd(s, t0, t1, 2 * (index + 1));
      ++i;
      continue;
    }
    bool ok = false;
    switch (p.kind) {
    case ir::PartKind::HalfSpace:
      ok = kernels::halfSpaceInterval(po, pd, p.a[0], p.a[1], p.a[2], p.s, t0, t1);
      break;
    case ir::PartKind::Sphere:
      ok = kernels::sphereInterval(po, pd, p.a[0], p.a[1], p.a[2], p.s, t0, t1);
      break;
    case ir::PartKind::Cone:
      ok = kernels::coneInterval(po, pd, p.a[0], p.a[1], p.a[2], p.b[0], p.b[1], p.b[2], p.s, p.sinA, t0,
                                   t1);
      break;
    case ir::PartKind::InfiniteCylinder:
      ok = kernels::cylinderInterval(po, pd, p.a[0], p.a[1], p.a[2], p.b[0], p.b[1], p.b[2], p.s, t0,
                                     t1);
      break;
    }
    if (!ok)
      return false;
    kernels::convexAdd(s, t0, t1, 2 * index);
  }
  return kernels::convexEnd(s, extent_);
}

template <class T>
int32_t Interpreter<T>::evaluate(const T o[3], const T d[3], Span<T> *buf, int32_t *counts,
                                 bool firstOnly, T tmin, T wlo, T whi) const {
  const T inv[3] = {T(1) / d[0], T(1) / d[1], T(1) / d[2]};
  const kernels::LineBoxes<T> boxes(o, d, inv);
  const Line line{o, d, inv, &boxes, buf, counts, firstOnly, tmin, wlo, whi};
  for (int k = ownedBegin_[0]; k < ownedBegin_[1]; ++k)
    evalNode(owned_[k], line);
  return root_ < 0 ? 0 : counts[root_];
}

template <class T> void Interpreter<T>::evalSubtree(int c, const Line &line) const {
  for (int k = ownedBegin_[c + 1]; k < ownedBegin_[c + 2]; ++k)
    evalNode(owned_[k], line);
  evalNode(c, line);
}

template <class T> void Interpreter<T>::evalNode(int i, const Line &line) const {
  const T *o = line.o, *d = line.d;
  Span<T> *buf = line.buf;
  int32_t *counts = line.counts;
  Span<T> *fold[2] = {buf + foldOffset_, buf + foldOffset_ + foldCap_};
  // Folds children [begin, end) with op into the fold buffers; returns the
  // result's location (a child's own slot when there is only one child).
  auto foldChildren = [&](int begin, int end, auto op, const Span<T> *&result) -> int32_t {
    const Span<T> *cur = buf + nodes_[children_[begin]].offset;
    int32_t n = counts[children_[begin]];
    int which = 0;
    for (int k = begin + 1; k < end; ++k) {
      int c = children_[k];
      Span<T> *dst = fold[which];
      which ^= 1;
      n = op(cur, n, buf + nodes_[c].offset, counts[c], dst, extent_);
      cur = dst;
    }
    result = cur;
    return n;
  };

  const NodeT &node = nodes_[i];
  Span<T> *out = buf + node.offset;
  counts[i] = 0;
  if (node.kind == ir::NodeKind::Empty || line.boxes->misses(node.box))
    return;
  const Span<T> *res = nullptr;
  int32_t n = 0;
  switch (node.kind) {
  case ir::NodeKind::Leaf:
    if (leafSpan(leaves_[node.leaf], o, d, out[0]))
      counts[i] = 1;
    return;
  case ir::NodeKind::Union:
    if (node.childBegin == node.childEnd)
      return;
    if (node.bvhRoot >= 0) {
      counts[i] = evalBvhUnion(i, line, out);
      return;
    }
    n = foldChildren(node.childBegin, node.childEnd, kernels::spanUnion<T>, res);
    break;
  case ir::NodeKind::Intersection: {
    bool anyEmpty = node.childBegin == node.childEnd;
    for (int k = node.childBegin; k < node.childEnd; ++k)
      anyEmpty = anyEmpty || counts[children_[k]] == 0;
    if (anyEmpty)
      return;
    n = foldChildren(node.childBegin, node.childEnd, kernels::spanIntersection<T>, res);
    break;
  }
  case ir::NodeKind::Difference: {
    if (node.childBegin == node.childEnd)
      return;
    int first = children_[node.childBegin];
    if (node.childBegin + 1 == node.childEnd) {
      res = buf + nodes_[first].offset;
      n = counts[first];
      break;
    }
    const Span<T> *rest = nullptr;
    int32_t nr = foldChildren(node.childBegin + 1, node.childEnd, kernels::spanUnion<T>, rest);
    counts[i] = kernels::spanDifference(buf + nodes_[first].offset, counts[first], rest, nr, out,
                                        extent_);
    return;
  }
  case ir::NodeKind::Empty: return;
  }
  std::copy(res, res + n, out);
  counts[i] = n;
}

template <class T>
int32_t Interpreter<T>::evalBvhUnion(int i, const Line &line, Span<T> *out) const {
  BvhScratch<T> &bs = bvhScratch<T>();
  const T inf = std::numeric_limits<T>::infinity();
  // Only the root's first crossing matters: children are merged as they come
  // and a box entered after that crossing (plus twice the tolerance, so the
  // gap to it could not be closed) cannot change it. A child's spans lie in
  // its box, so they start no earlier than the box's tNear.
  const bool prune = line.firstOnly && i == root_;
  const size_t hitBase = bs.hits.size();
  Span<T> *acc = nullptr, *tmp = nullptr;
  int32_t accN = 0;
  T best = inf;
  if (prune) {
    bs.acc[0].resize(nodeCap_[i]);
    bs.acc[1].resize(nodeCap_[i]);
    acc = bs.acc[0].data();
    tmp = bs.acc[1].data();
  }
  auto pruned = [&](T tNear) { return kernels::pastCrossing(best, tNear, extent_); };

  // Item k of the BVH's leaves: its child's spans, merged (or kept for the
  // merge at the end).
  // Prune mode: spans merged into the accumulator as they come.
  auto merge = [&](const Span<T> *spans, int32_t n) {
    accN = kernels::spanUnion<T>(acc, accN, spans, n, tmp, extent_);
    std::swap(acc, tmp);
    int32_t tag, entering;
    best = kernels::firstCrossing<T>(acc, accN, line.tmin, extent_, &tag, &entering);
  };
  auto visitItem = [&](int k) {
    const ItemT &item = items_[k];
    const int c = item.node;
    if (prune && item.spherePart >= 0) { // leafSpan of a one-sphere leaf, from the record
      Span<T> s;
      T t0, t1;
      kernels::convexBegin(s);
      if (kernels::sphereInterval(line.o, line.d, item.sphere[0], item.sphere[1], item.sphere[2], item.sphere[3],
                                  t0, t1)) {
        kernels::convexAdd(s, t0, t1, 2 * item.spherePart);
        if (kernels::convexEnd(s, extent_))
          merge(&s, 1);
      }
      return;
    }
    if (prune && nodes_[c].kind == ir::NodeKind::Leaf) { // its box was tested above
      Span<T> s;
      if (leafSpan(leaves_[nodes_[c].leaf], line.o, line.d, s))
        merge(&s, 1);
      return;
    }
    evalSubtree(c, line);
    const int32_t nc = line.counts[c];
    if (nc == 0)
      return;
    if (prune)
      merge(line.buf + nodes_[c].offset, nc);
    else
      bs.hits.push_back(c);
  };

  // A BVH in a frame: the line mapped into it and every box widened by the
  // bound on the mapping's rounding (kernels::mapLineToFrame, which the JIT's
  // tables use too; codegen.cpp's frameLine emits the same bound).
  const NodeT &self = nodes_[i];
  const bool framed = self.frame >= 0;
  T fo[3], fd[3], finv[3], pad[3] = {0, 0, 0};
  kernels::LineBoxes<T> frameBoxes; // set only when framed
  if (framed) {
    const FrameT &f = frames_[self.frame];
    kernels::mapLineToFrame(f.r, f.abs, f.c, f.h1, line.o, line.d, fo, fd, finv, pad);
    frameBoxes = kernels::LineBoxes<T>(fo, fd, finv);
    frameBoxes.widen(pad);
  }
  const kernels::LineBoxes<T> &boxes = framed ? frameBoxes : *line.boxes;
  // The traversal stack: depth-first, so it never holds more than
  // arity - 1 entries per level plus one (and one entry put aside taken back).
  using Entry = typename BvhScratch<T>::Entry;
  constexpr int W = ir::kWideBvhArity;
  constexpr int kLocalStack = 96;
  const int stackCap = (W - 1) * nodes_[i].bvhDepth + 2;
  Entry local[kLocalStack];
  std::vector<Entry> deep;
  Entry *stack = local;
  if (stackCap > kLocalStack) {
    deep.resize(static_cast<size_t>(stackCap));
    stack = deep.data();
  }
  int32_t top = 0;
  {
    T tNear, tFar;
    if (boxes.interval(self.bvhBox, tNear, tFar) && tFar >= line.wlo && tNear <= line.whi)
      stack[top++] = {nodes_[i].bvhRoot, tNear};
  }
  // The first crossing moves later when a child extends the span that holds
  // tmin, so a box put aside is not dropped: it is looked at again once the
  // stack is empty, until every box put aside starts past the crossing.
  const size_t asideBase = bs.aside.size();
  for (;;) {
    if (top == 0) {
      // Take back the nearest entry put aside that is no longer past the crossing.
      size_t pick = bs.aside.size();
      for (size_t k = asideBase; k < bs.aside.size(); ++k)
        if (!pruned(bs.aside[k].tNear) && (pick == bs.aside.size() || bs.aside[k].tNear < bs.aside[pick].tNear))
          pick = k;
      if (pick == bs.aside.size())
        break;
      stack[top++] = bs.aside[pick];
      bs.aside[pick] = bs.aside.back();
      bs.aside.pop_back();
    }
    auto [b, near] = stack[--top];
    if (prune && pruned(near)) { // a node or an item past the crossing
      bs.aside.push_back({b, near});
      continue;
    }
    if (b < 0) { // an item (-(k + 1)) whose box the line meets
      visitItem(-b - 1);
      continue;
    }
    // The children whose boxes the line meets within the window, nearest
    // popped first.
    const BvhNodeT &bn = bvh_[b];
    T tn[W], tf[W];
    const unsigned mask = kernels::wideIntervals<T, W>(boxes, bn.boxes, bn.count, line.wlo, line.whi, tn, tf);
    kernels::pushNearestLast<Entry, T, W>(stack, top, bn.child, mask, tn);
  }
  bs.aside.resize(asideBase);
  if (prune) {
    std::copy(acc, acc + accN, out);
    return accN;
  }
  // Gather the hit children's spans, sort them by start, and merge them in one
  // regularizing pass (a union with nothing is the identity of push()).
  int32_t n = 0;
  Span<T> *gather = line.buf + foldOffset_;
  for (size_t h = hitBase; h < bs.hits.size(); ++h) {
    const int c = bs.hits[h];
    const Span<T> *sp = line.buf + nodes_[c].offset;
    std::copy(sp, sp + line.counts[c], gather + n);
    n += line.counts[c];
  }
  bs.hits.resize(hitBase);
  std::sort(gather, gather + n, [](const Span<T> &a, const Span<T> &b) {
    return a.t0 < b.t0 || (a.t0 == b.t0 && a.tag0 < b.tag0);
  });
  return kernels::spanUnion<T>(gather, n, nullptr, 0, out, extent_);
}

template <class T>
void Interpreter<T>::normalAt(int32_t tag, const T o[3], const T d[3], T t, T n[3]) const {
  const int index = tag >> 1;
  const PartT &p = parts_[index];
  const LeafT &leaf = leaves_[partLeaf_[index]];
  T x[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
  if (leaf.mapped) {
    T y[3];
    for (int i = 0; i < 3; ++i)
      y[i] = leaf.m[i][0] * x[0] + leaf.m[i][1] * x[1] + leaf.m[i][2] * x[2] + leaf.m[i][3];
    std::copy(y, y + 3, x);
  }
  T m[3] = {0, 0, 1};
  switch (p.kind) {
  case ir::PartKind::HalfSpace: kernels::halfSpaceNormal(p.a[0], p.a[1], p.a[2], m); break;
  case ir::PartKind::Sphere: kernels::sphereNormal(x, p.a[0], p.a[1], p.a[2], m); break;
  case ir::PartKind::Cone:
    kernels::coneNormal(x, p.a[0], p.a[1], p.a[2], p.b[0], p.b[1], p.b[2], p.s, p.sinA, m);
    break;
  case ir::PartKind::InfiniteCylinder:
    kernels::cylinderNormal(x, p.a[0], p.a[1], p.a[2], p.b[0], p.b[1], p.b[2], m);
    break;
  }
  if (leaf.mapped) { // normals map back by the transposed linear part
    T w[3];
    for (int j = 0; j < 3; ++j)
      w[j] = leaf.m[0][j] * m[0] + leaf.m[1][j] * m[1] + leaf.m[2][j] * m[2];
    T len = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    for (int j = 0; j < 3; ++j)
      m[j] = w[j] / len;
  }
  const T sign = (tag & 1) ? T(-1) : T(1);
  for (int j = 0; j < 3; ++j)
    n[j] = sign * m[j];
}

template <class T>
T Interpreter<T>::firstCrossing(const T o[3], const T d[3], T tmin, int32_t &tag, int32_t &entering) const {
  Scratch<T> &s = scratch<T>();
  s.spans.resize(scratchSize_);
  s.counts.resize(nodes_.size());
  tag = -1;
  entering = 0;
  auto pass = [&](T wlo, T whi) {
    int32_t n = evaluate(o, d, s.spans.data(), s.counts.data(), true, tmin, wlo, whi);
    if (n == 0) {
      tag = -1;
      return kInf;
    }
    return kernels::firstCrossing(s.spans.data() + nodes_[root_].offset, n, tmin, extent_, &tag, &entering);
  };
  // Spans wholly before tmin - 2 tol cannot hold or merge into the first
  // crossing (firstCrossing looks from tmin - tol).
  T wlo = tmin - 2 * kernels::tolerance(tmin, extent_);
  if (!windowed_)
    return pass(wlo, kInf);
  // The root's crossings lie in the span of its spine leaf (a difference
  // lies in its first child, an intersection in each child), so nothing
  // outside that span matters.
  T near = -kInf, far = kInf;
  if (spineLeaf_ >= 0) {
    Span<T> hull;
    if (!leafSpan(leaves_[spineLeaf_], o, d, hull))
      return kInf;
    near = hull.t0 - 2 * kernels::tolerance(hull.t0, extent_);
    far = hull.t1 + 2 * kernels::tolerance(hull.t1, extent_);
  } else {
    const T inv[3] = {T(1) / d[0], T(1) / d[1], T(1) / d[2]};
    const kernels::LineBoxes<T> boxes(o, d, inv);
    if (!boxes.interval(nodes_[root_].box, near, far))
      return kInf;
  }
  if (far < wlo)
    return kInf;
  wlo = std::max(wlo, near);
  const T whiAll = spineLeaf_ >= 0 ? far : kInf;
  // First a window of 1/64 of the scene's extent past where the crossing
  // may begin: a crossing found there, clear of its end by twice the
  // tolerance, is the answer. (A sponge's first crossing is mostly near its
  // hull's, and a pass costs only the children it meets; measured on
  // OpenSCAD's sponge, windows of 1/16 to 1/128 did about as well, one of
  // 1/8 was slower, and a second, wider window did not pay.)
  const T whi = std::max(near, tmin) + extent_ / 64;
  if (whi < far) {
    T t = pass(wlo, whi);
    if (t < whi - 2 * kernels::tolerance(whi, extent_))
      return t;
  }
  return pass(wlo, whiAll);
}

template <class T> T Interpreter<T>::phi(const T o[3], const T d[3], T tmin) const {
  int32_t tag, entering;
  return firstCrossing(o, d, tmin, tag, entering);
}

template <class T> RayHit<T> Interpreter<T>::hit(const T o[3], const T d[3], T tmin) const {
  RayHit<T> h{std::numeric_limits<T>::infinity(), {0, 0, 0}, -1, false};
  int32_t tag, entering;
  T t = firstCrossing(o, d, tmin, tag, entering);
  if (tag < 0)
    return h;
  h.t = t;
  h.leaf = partLeaf_[tag >> 1];
  h.entering = entering != 0;
  normalAt(tag, o, d, t, h.normal);
  return h;
}

template <class T>
void Interpreter<T>::crossings(const T o[3], const T d[3], T tmin,
                               std::vector<RayHit<T>> &out) const {
  out.clear();
  Scratch<T> &s = scratch<T>();
  s.spans.resize(scratchSize_);
  s.counts.resize(nodes_.size());
  int32_t n = evaluate(o, d, s.spans.data(), s.counts.data());
  if (n == 0)
    return;
  const Span<T> *sp = s.spans.data() + nodes_[root_].offset;
  kernels::forEachCrossing<T>(sp, n, tmin, extent_, [&](T t, int32_t tag, int32_t entering) {
    RayHit<T> h;
    h.t = std::max(t, tmin);
    h.leaf = partLeaf_[tag >> 1];
    h.entering = entering != 0;
    normalAt(tag, o, d, h.t, h.normal);
    out.push_back(h);
  });
}

template <class T>
std::vector<kernels::Span<T>> Interpreter<T>::spans(const T o[3], const T d[3]) const {
  Scratch<T> &s = scratch<T>();
  s.spans.resize(scratchSize_);
  s.counts.resize(nodes_.size());
  int32_t n = evaluate(o, d, s.spans.data(), s.counts.data());
  if (n == 0)
    return {};
  const Span<T> *sp = s.spans.data() + nodes_[root_].offset;
  return std::vector<Span<T>>(sp, sp + n);
}

template <class T> bool Interpreter<T>::inside(const T p[3], std::vector<int> *leaves) const {
  const T *d = insideDirection<T>();
  const T tol = kernels::tolerance(T(0), extent_);
  auto holds = [&](const Span<T> &s) { return s.t0 <= tol && s.t1 >= -tol; };
  if (leaves) {
    leaves->clear();
    for (size_t i = 0; i < leaves_.size(); ++i) {
      Span<T> s;
      if (leafSpan(leaves_[i], p, d, s) && holds(s))
        leaves->push_back(static_cast<int>(i));
    }
  }
  for (const Span<T> &s : spans(p, d))
    if (holds(s))
      return true;
  return false;
}

template class Interpreter<float>;
template class Interpreter<double>;
template class Interpreter<long double>;

} // namespace csgc
