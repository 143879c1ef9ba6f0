// sdf.h: the scene's point-distance function by walking the IR, and the
// sphere tracer that marches on it (the baseline `csgc bench` compares the
// exact ray functions with).
//
// The distance is the min/max composition of runtime/kernels/sdf.h: exact for
// a single sphere, half-space, infinite cylinder or cone leaf, otherwise a
// bound (|f| <= the true distance to the surface, with the right sign).
#pragma once

#include "compiler/ir/scene_ir.h"

#include <cmath>
#include <limits>
#include <vector>

namespace csgc {

template <class T> class SdfEvaluator {
public:
  explicit SdfEvaluator(const ir::Scene &scene);
  // Negative inside, positive outside; +inf for the empty solid.
  T distance(const T p[3]) const;
  // Whether distance() is provably the exact signed distance (one leaf of one
  // unmapped part); otherwise it is a bound.
  bool exact() const { return exact_; }

private:
  struct PartT {
    ir::PartKind kind;
    T a[3], b[3], s, sinA;
  };
  struct LeafT {
    int firstPart, partCount;
    bool mapped;
    T m[3][4];   // leafFromWorld
    T invStretch; // 1 / the largest singular value of m's linear part
  };
  struct NodeT {
    ir::NodeKind kind;
    int leaf;
    int childBegin, childEnd;
  };
  T node(int index, const T p[3]) const;
  T leaf(const LeafT &l, const T p[3]) const;

  std::vector<PartT> parts_;
  std::vector<LeafT> leaves_;
  std::vector<NodeT> nodes_;
  std::vector<int> children_;
  int root_ = -1;
  bool exact_ = false;
};

extern template class SdfEvaluator<float>;
extern template class SdfEvaluator<double>;
extern template class SdfEvaluator<long double>;

// The largest singular value of an affine map's linear part (how much it can
// stretch a distance), rounded up a little so that dividing by it keeps a bound.
ir::Real largestStretch(const ir::Affine &m);

// --- sphere tracing -------------------------------------------------------------
// Hart's sphere tracing on a distance bound f: from t = tmin step by |f(o + t d)|
// until |f| < threshold (a hit at t), t > tFar, or the iteration cap (a miss).
// Thresholds are absolute here; `csgc bench` passes epsilon * extent. Rays that
// start inside (f < 0) march the same way to the exit.
struct SphereTraceOptions {
  double threshold = 1e-6; // absolute stopping distance
  double tFar = 1e30;      // give up beyond this t (a miss)
  int maxSteps = 2048;     // iteration cap (a miss when reached)
};

struct SphereTraceStats {
  long long steps = 0;    // distance evaluations
  long long capped = 0;   // rays that hit the iteration cap
};

template <class T, class Dist>
T sphereTrace(const Dist &dist, const T o[3], const T d[3], T tmin, const SphereTraceOptions &opt,
              SphereTraceStats *stats = nullptr) {
  const T inf = std::numeric_limits<T>::infinity();
  const T len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  const T eps = static_cast<T>(opt.threshold);
  const T far = static_cast<T>(opt.tFar);
  T t = tmin;
  for (int i = 0; i < opt.maxSteps; ++i) {
    T p[3] = {o[0] + t * d[0], o[1] + t * d[1], o[2] + t * d[2]};
    T f = std::fabs(dist(p));
    if (stats)
      ++stats->steps;
    if (f < eps)
      return t;
    if (!(f < inf)) // the empty solid, or no bound at all
      return inf;
    t += f / len; // t is in units of |d|
    if (t > far)
      return inf;
  }
  if (stats)
    ++stats->capped;
  return inf;
}

} // namespace csgc
