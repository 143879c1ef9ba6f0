// sdf.cpp: the IR walk of the point-distance function.
#include "compiler/interp/sdf.h"

#include "runtime/kernels/kernels.h"
#include "runtime/kernels/sdf.h"

#include <algorithm>

namespace csgc {

ir::Real largestStretch(const ir::Affine &m) {
  // Power iteration on A^T A (3x3, symmetric, positive definite) converges
  // from below to the largest eigenvalue; the Frobenius norm bounds it from
  // above. Taking the iterate with a relative margin and capping by the
  // Frobenius norm gives a value at or above the true stretch.
  ir::Real g[3][3];
  ir::Real frob = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      ir::Real v = 0;
      for (int k = 0; k < 3; ++k)
        v += m[k][i] * m[k][j];
      g[i][j] = v;
      frob += m[i][j] * m[i][j];
    }
  ir::Real x[3] = {0.57735L, 0.57735L + 1e-3L, 0.57735L - 2e-3L};
  ir::Real lambda = 0;
  for (int it = 0; it < 200; ++it) {
    ir::Real y[3];
    for (int i = 0; i < 3; ++i)
      y[i] = g[i][0] * x[0] + g[i][1] * x[1] + g[i][2] * x[2];
    ir::Real n = std::sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
    if (!(n > 0))
      break;
    lambda = n / std::sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    for (int i = 0; i < 3; ++i)
      x[i] = y[i] / n;
  }
  ir::Real stretch = std::sqrt(lambda) * (1 + 1e-9L);
  ir::Real upper = std::sqrt(frob);
  return std::min(stretch, upper) > 0 ? std::min(stretch, upper) : upper;
}

template <class T> SdfEvaluator<T>::SdfEvaluator(const ir::Scene &scene) {
  parts_.resize(scene.partLeaf.size());
  for (const ir::Leaf &leaf : scene.leaves) {
    LeafT lt{};
    lt.firstPart = leaf.firstPart;
    lt.partCount = static_cast<int>(leaf.parts.size());
    lt.mapped = leaf.mapped;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j)
        lt.m[i][j] = static_cast<T>(leaf.leafFromWorld[i][j]);
    lt.invStretch = leaf.mapped ? static_cast<T>(1 / largestStretch(leaf.leafFromWorld)) : T(1);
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
    }
    leaves_.push_back(lt);
  }
  for (const ir::Node &n : scene.nodes) {
    NodeT nt{n.kind, n.leaf, static_cast<int>(children_.size()), 0};
    children_.insert(children_.end(), n.children.begin(), n.children.end());
    nt.childEnd = static_cast<int>(children_.size());
    nodes_.push_back(nt);
  }
  root_ = scene.root;

  // Exact only when the whole scene is one part in the world frame; booleans
  // with a single child pass that through unchanged.
  int r = root_;
  while (r >= 0 && scene.nodes[r].kind != ir::NodeKind::Leaf && scene.nodes[r].kind != ir::NodeKind::Empty &&
         scene.nodes[r].children.size() == 1)
    r = scene.nodes[r].children[0];
  if (r >= 0 && scene.nodes[r].kind == ir::NodeKind::Leaf) {
    const ir::Leaf &l = scene.leaves[scene.nodes[r].leaf];
    exact_ = !l.mapped && l.parts.size() == 1;
  }
}

template <class T> T SdfEvaluator<T>::leaf(const LeafT &l, const T p[3]) const {
  T q[3];
  const T *x = p;
  if (l.mapped) {
    for (int i = 0; i < 3; ++i)
      q[i] = l.m[i][0] * p[0] + l.m[i][1] * p[1] + l.m[i][2] * p[2] + l.m[i][3];
    x = q;
  }
  T f = -std::numeric_limits<T>::infinity();
  for (int i = 0; i < l.partCount; ++i) {
    const PartT &pt = parts_[l.firstPart + i];
    T g = 0;
    switch (pt.kind) {
    case ir::PartKind::HalfSpace: g = kernels::halfSpaceDistance(x, pt.a[0], pt.a[1], pt.a[2], pt.s); break;
    case ir::PartKind::Sphere: g = kernels::sphereDistance(x, pt.a[0], pt.a[1], pt.a[2], pt.s); break;
    case ir::PartKind::Cone:
      g = kernels::coneDistance(x, pt.a[0], pt.a[1], pt.a[2], pt.b[0], pt.b[1], pt.b[2], pt.s, pt.sinA);
      break;
    case ir::PartKind::InfiniteCylinder:
      g = kernels::cylinderDistance(x, pt.a[0], pt.a[1], pt.a[2], pt.b[0], pt.b[1], pt.b[2], pt.s);
      break;
    }
    f = kernels::sdfIntersection(f, g);
  }
  return l.mapped ? f * l.invStretch : f;
}

template <class T> T SdfEvaluator<T>::node(int index, const T p[3]) const {
  const T inf = std::numeric_limits<T>::infinity();
  const NodeT &n = nodes_[index];
  switch (n.kind) {
  case ir::NodeKind::Empty: return inf;
  case ir::NodeKind::Leaf: return leaf(leaves_[n.leaf], p);
  case ir::NodeKind::Union: {
    T f = inf;
    for (int k = n.childBegin; k < n.childEnd; ++k)
      f = kernels::sdfUnion(f, node(children_[k], p));
    return f;
  }
  case ir::NodeKind::Intersection: {
    if (n.childBegin == n.childEnd)
      return inf;
    T f = -inf;
    for (int k = n.childBegin; k < n.childEnd; ++k)
      f = kernels::sdfIntersection(f, node(children_[k], p));
    return f;
  }
  case ir::NodeKind::Difference: {
    if (n.childBegin == n.childEnd)
      return inf;
    T f = node(children_[n.childBegin], p);
    for (int k = n.childBegin + 1; k < n.childEnd; ++k)
      f = kernels::sdfDifference(f, node(children_[k], p));
    return f;
  }
  }
  return inf;
}

template <class T> T SdfEvaluator<T>::distance(const T p[3]) const {
  return root_ < 0 ? std::numeric_limits<T>::infinity() : node(root_, p);
}

template class SdfEvaluator<float>;
template class SdfEvaluator<double>;
template class SdfEvaluator<long double>;

} // namespace csgc
