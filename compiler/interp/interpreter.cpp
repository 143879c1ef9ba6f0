// interpreter.cpp: the node-array walk over span lists.
#include "compiler/interp/interpreter.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace csgc {

namespace {

using kernels::Span;

// Boxes are rounded outwards when narrowed to T, so a conservative box in
// extended precision stays conservative.
template <class T> T roundDown(ir::Real v) {
  T x = static_cast<T>(v);
  if (static_cast<ir::Real>(x) > v)
    x = std::nextafter(x, -std::numeric_limits<T>::infinity());
  return x;
}
template <class T> T roundUp(ir::Real v) {
  T x = static_cast<T>(v);
  if (static_cast<ir::Real>(x) < v)
    x = std::nextafter(x, std::numeric_limits<T>::infinity());
  return x;
}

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
    for (int k = 0; k < 3; ++k) {
      nt.lo[k] = roundDown<T>(node.bounds.lo[k]);
      nt.hi[k] = roundUp<T>(node.bounds.hi[k]);
    }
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
    bool ok = false;
    switch (p.kind) {
    case ir::PartKind::HalfSpace:
      ok = kernels::halfSpaceInterval(po, pd, p.a[0], p.a[1], p.a[2], p.s, t0, t1);
      break;
    case ir::PartKind::Sphere:
      ok = kernels::sphereInterval(po, pd, p.a[0], p.a[1], p.a[2], p.s, t0, t1);
      break;
    case ir::PartKind::Cone:
      ok = kernels::coneInterval(po, pd, p.a[0], p.a[1], p.a[2], p.b[0], p.b[1], p.b[2], p.s, t0, t1);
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
int32_t Interpreter<T>::evaluate(const T o[3], const T d[3], Span<T> *buf, int32_t *counts) const {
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

  for (size_t i = 0; i < nodes_.size(); ++i) {
    const NodeT &node = nodes_[i];
    Span<T> *out = buf + node.offset;
    counts[i] = 0;
    if (node.kind == ir::NodeKind::Empty || kernels::lineMissesBox(o, d, node.lo, node.hi))
      continue;
    const Span<T> *res = nullptr;
    int32_t n = 0;
    switch (node.kind) {
    case ir::NodeKind::Leaf:
      if (leafSpan(leaves_[node.leaf], o, d, out[0]))
        counts[i] = 1;
      continue;
    case ir::NodeKind::Union:
      if (node.childBegin == node.childEnd)
        continue;
      n = foldChildren(node.childBegin, node.childEnd, kernels::spanUnion<T>, res);
      break;
    case ir::NodeKind::Intersection: {
      bool anyEmpty = node.childBegin == node.childEnd;
      for (int k = node.childBegin; k < node.childEnd; ++k)
        anyEmpty = anyEmpty || counts[children_[k]] == 0;
      if (anyEmpty)
        continue;
      n = foldChildren(node.childBegin, node.childEnd, kernels::spanIntersection<T>, res);
      break;
    }
    case ir::NodeKind::Difference: {
      if (node.childBegin == node.childEnd)
        continue;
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
      continue;
    }
    case ir::NodeKind::Empty: continue;
    }
    std::copy(res, res + n, out);
    counts[i] = n;
  }
  return root_ < 0 ? 0 : counts[root_];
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
    kernels::coneNormal(x, p.a[0], p.a[1], p.a[2], p.b[0], p.b[1], p.b[2], p.s, m);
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

template <class T> T Interpreter<T>::phi(const T o[3], const T d[3], T tmin) const {
  Scratch<T> &s = scratch<T>();
  s.spans.resize(scratchSize_);
  s.counts.resize(nodes_.size());
  int32_t n = evaluate(o, d, s.spans.data(), s.counts.data());
  if (n == 0)
    return std::numeric_limits<T>::infinity();
  int32_t tag, entering;
  return kernels::firstCrossing(s.spans.data() + nodes_[root_].offset, n, tmin, extent_, &tag,
                                &entering);
}

template <class T> RayHit<T> Interpreter<T>::hit(const T o[3], const T d[3], T tmin) const {
  RayHit<T> h{std::numeric_limits<T>::infinity(), {0, 0, 0}, -1, false};
  Scratch<T> &s = scratch<T>();
  s.spans.resize(scratchSize_);
  s.counts.resize(nodes_.size());
  int32_t n = evaluate(o, d, s.spans.data(), s.counts.data());
  if (n == 0)
    return h;
  int32_t tag, entering;
  T t = kernels::firstCrossing(s.spans.data() + nodes_[root_].offset, n, tmin, extent_, &tag,
                               &entering);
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
  const T inf = std::numeric_limits<T>::infinity();
  const T limit = tmin - kernels::tolerance(tmin, extent_);
  auto add = [&](T t, int32_t tag, bool entering) {
    if (!(t >= limit) || !(std::fabs(t) < inf) || tag < 0)
      return;
    RayHit<T> h;
    h.t = std::max(t, tmin);
    h.leaf = partLeaf_[tag >> 1];
    h.entering = entering;
    normalAt(tag, o, d, h.t, h.normal);
    out.push_back(h);
  };
  for (int32_t i = 0; i < n; ++i) {
    add(sp[i].t0, sp[i].tag0, true);
    add(sp[i].t1, sp[i].tag1, false);
  }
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
