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
template <class T>
bool lineBoxInterval(const T o[3], const T d[3], const T lo[3], const T hi[3], T &tNear, T &tFar,
                     const T *inv = nullptr) {
  const T inf = std::numeric_limits<T>::infinity();
  if (!detail::slabs(o, d, lo, hi, inv, tNear, tFar))
    return false;
  const T u = std::numeric_limits<T>::epsilon() / 2;
  const T slack = 2 * (3 * u / (1 - 3 * u));
  T m = std::fabs(tNear) > std::fabs(tFar) ? std::fabs(tNear) : std::fabs(tFar);
  if (!(m < inf)) { // an unbounded slab: keep the ends as they are
    if (!(tNear <= tFar))
      return false;
    return true;
  }
  tNear -= slack * m;
  tFar += slack * m;
  return tNear <= tFar;
}

} // namespace csgc::kernels
