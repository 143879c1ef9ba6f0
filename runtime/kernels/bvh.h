// bvh.h: the ray-box interval a BVH traversal orders and prunes by.
//
// Same rules as kernels.h (header-only, no allocation, IEEE semantics). It
// extends lineMissesBox: besides deciding a miss it reports a conservative
// [tNear, tFar] over the whole line (t in R), widened by pbrt's 2 gamma(3)
// so that rounding never puts a point of the box outside it.
#pragma once

#include "runtime/kernels/kernels.h"

#include <cmath>
#include <limits>

namespace csgc::kernels {

// false when the line o + t d misses [lo, hi]; else the line is in the box
// only for t in [tNear, tFar] (the slabs of kernels::detail::slabs, with or
// without the reciprocals inv, widened by 2 gamma(3); tNear/tFar may be
// -inf/+inf).
namespace detail {

// lineBoxInterval's widening of the slab interval [tNear, tFar].
template <class T> [[gnu::always_inline]] inline bool widenSlabs(T &tNear, T &tFar) {
  const T u = std::numeric_limits<T>::epsilon() / 2;
  const T slack = 2 * (3 * u / (1 - 3 * u));
  T m = maxOf(absOf(tNear), absOf(tFar));
  if (!(m < inf<T>())) // an unbounded slab: keep the ends as they are
    return tNear <= tFar;
  tNear -= slack * m;
  tFar += slack * m;
  return tNear <= tFar;
}

} // namespace detail

template <class T>
[[gnu::always_inline]] inline bool lineBoxInterval(const T o[3], const T d[3], const T lo[3], const T hi[3],
                                                   T &tNear, T &tFar, const T *inv = nullptr) {
  if (!detail::slabs(o, d, lo, hi, inv, tNear, tFar))
    return false;
  return detail::widenSlabs(tNear, tFar);
}

// lineBoxInterval for one line against many boxes (a BVH traversal): the
// per-line choices are made once. Boxes are given as bounds[6] = {lo, hi}.
// Returns exactly what lineBoxInterval(o, d, lo, hi, tNear, tFar, inv)
// returns: where every reciprocal is finite (no direction component zero or
// subnormal) the slab ends are the same products, taken from the plane each
// axis enters by, and need no NaN check; else it calls it.
template <class T> struct LineBoxes {
  const T *o, *d, *inv;
  int nearPlane[3], farPlane[3]; // indices into bounds[6]
  bool general; // some d[k] == 0 or 1 / d[k] overflows: lineBoxInterval decides

  LineBoxes(const T o_[3], const T d_[3], const T inv_[3]) : o(o_), d(d_), inv(inv_) {
    general = false;
    for (int k = 0; k < 3; ++k) {
      general = general || d[k] == 0 || !(std::fabs(inv[k]) < std::numeric_limits<T>::infinity());
      bool pos = d[k] > 0;
      nearPlane[k] = pos ? k : 3 + k;
      farPlane[k] = pos ? 3 + k : k;
    }
  }

  // detail::slabs for this line (not general).
  [[gnu::always_inline]] void slabs(const T bounds[6], T &tNear, T &tFar) const {
    const T inf = std::numeric_limits<T>::infinity();
    tNear = -inf;
    tFar = inf;
    for (int k = 0; k < 3; ++k) { // finite reciprocals: no 0 * inf, so no NaN
      tNear = detail::maxOf(tNear, (bounds[nearPlane[k]] - o[k]) * inv[k]);
      tFar = detail::minOf(tFar, (bounds[farPlane[k]] - o[k]) * inv[k]);
    }
  }

  // Exactly lineMissesBox(o, d, bounds, bounds + 3, inv).
  [[gnu::always_inline]] bool misses(const T bounds[6]) const {
    if (general)
      return lineMissesBox(o, d, bounds, bounds + 3, inv);
    T tNear, tFar;
    slabs(bounds, tNear, tFar);
    return detail::slabsMiss(tNear, tFar);
  }

  [[gnu::always_inline]] bool interval(const T bounds[6], T &tNear, T &tFar) const {
    if (general)
      return lineBoxInterval(o, d, bounds, bounds + 3, tNear, tFar, inv);
    slabs(bounds, tNear, tFar);
    return detail::widenSlabs(tNear, tFar);
  }
};

} // namespace csgc::kernels
