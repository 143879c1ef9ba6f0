// bvh.h: the ray-box interval a BVH traversal orders and prunes by.
//
// Same rules as kernels.h (header-only, no allocation, IEEE semantics). It
// extends lineMissesBox: besides deciding a miss it reports a conservative
// [tNear, tFar] over the whole line (t in R), widened by pbrt's 2 gamma(3)
// so that rounding never puts a point of the box outside it.
#pragma once

#include "runtime/kernels/kernels_isa.h"
#include "runtime/kernels/kernels.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

namespace csgc::kernels::inline CSGC_KERNELS_ISA {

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
  // widen(): every box is taken as [lo - pad, hi + pad] per axis.
  bool padded = false;
  T pad[3] = {0, 0, 0};

  LineBoxes() = default; // to be assigned
  LineBoxes(const T o_[3], const T d_[3], const T inv_[3]) : o(o_), d(d_), inv(inv_) {
    general = false;
    for (int k = 0; k < 3; ++k) {
      general = general || d[k] == 0 || !(std::fabs(inv[k]) < std::numeric_limits<T>::infinity());
      bool pos = d[k] > 0;
      nearPlane[k] = pos ? k : 3 + k;
      farPlane[k] = pos ? 3 + k : k;
    }
  }

  // Boxes widened by p[k] on both sides of axis k from now on (a BVH in a
  // frame: the bound on the line's rounding there).
  void widen(const T p[3]) {
    padded = true;
    for (int k = 0; k < 3; ++k)
      pad[k] = p[k];
  }

  // detail::slabs for this line (not general). The ends per axis are the
  // same two products whichever plane is near: with a finite reciprocal of
  // either sign, min and max of the two pick the near and the far one (equal
  // values; only the sign of a zero end may differ, which no comparison sees).
  [[gnu::always_inline]] void slabs(const T bounds[6], T &tNear, T &tFar) const {
    const T inf = std::numeric_limits<T>::infinity();
    tNear = -inf;
    tFar = inf;
    for (int k = 0; k < 3; ++k) { // finite reciprocals: no 0 * inf, so no NaN
      T nearSide = bounds[nearPlane[k]], farSide = bounds[farPlane[k]];
      if (padded) {
        nearSide = nearPlane[k] < 3 ? nearSide - pad[k] : nearSide + pad[k];
        farSide = farPlane[k] < 3 ? farSide - pad[k] : farSide + pad[k];
      }
      tNear = detail::maxOf(tNear, (nearSide - o[k]) * inv[k]);
      tFar = detail::minOf(tFar, (farSide - o[k]) * inv[k]);
    }
  }

  // bounds widened (for lineBoxInterval and lineMissesBox, general lines).
  [[gnu::always_inline]] const T *widened(const T bounds[6], T out[6]) const {
    if (!padded)
      return bounds;
    for (int k = 0; k < 3; ++k) {
      out[k] = bounds[k] - pad[k];
      out[3 + k] = bounds[3 + k] + pad[k];
    }
    return out;
  }

  // Exactly lineMissesBox(o, d, bounds, bounds + 3, inv).
  [[gnu::always_inline]] bool misses(const T bounds[6]) const {
    if (general) {
      T w[6];
      const T *b = widened(bounds, w);
      return lineMissesBox(o, d, b, b + 3, inv);
    }
    T tNear, tFar;
    slabs(bounds, tNear, tFar);
    return detail::slabsMiss(tNear, tFar);
  }

  [[gnu::always_inline]] bool interval(const T bounds[6], T &tNear, T &tFar) const {
    if (general) {
      T w[6];
      const T *b = widened(bounds, w);
      return lineBoxInterval(o, d, b, b + 3, tNear, tFar, inv);
    }
    slabs(bounds, tNear, tFar);
    return detail::widenSlabs(tNear, tFar);
  }
};

// The boxes of a wide BVH node's children side by side (structure of
// arrays), so that one line is tested against all of them at once:
// child j's box is lo[k][j], hi[k][j] per axis k.
template <class T, int W> struct WideBoxes {
  T lo[3][W], hi[3][W];
};

// LineBoxes::interval of `line` for each box of b: the bit j of the result
// is set when the line meets box j (j < count) within the window
// [wlo, whi] (tFar >= wlo, tNear <= whi), with tNear[j], tFar[j] its
// interval; exactly interval(box j) for each j, in a form compilers
// vectorize.
template <class T, int W, class Boxes>
[[gnu::always_inline]] inline unsigned wideIntervals(const Boxes &line, const WideBoxes<T, W> &b, int count, T wlo,
                                                     T whi, T tNear[W], T tFar[W]) {
  unsigned mask = 0;
  const T inf = std::numeric_limits<T>::infinity();
  // Lines with a zero or overflowing reciprocal, and long double (the
  // reference interpreter: no 16-byte vectors of it), box by box.
  auto boxByBox = [&] {
    for (int j = 0; j < W; ++j) {
      tNear[j] = inf;
      tFar[j] = -inf;
      const T box[6] = {b.lo[0][j], b.lo[1][j], b.lo[2][j], b.hi[0][j], b.hi[1][j], b.hi[2][j]};
      const bool hit = j < count && line.interval(box, tNear[j], tFar[j]);
      mask |= unsigned(hit && tFar[j] >= wlo && tNear[j] <= whi) << j;
    }
    return mask;
  };
  if constexpr (!std::is_same_v<T, float> && !std::is_same_v<T, double>) {
    return boxByBox();
  } else {
    if (line.general)
      return boxByBox();
    // L lanes at a time in one 16-byte vector (GCC's and clang's vector
    // extension; every x86-64 and AArch64 host has them in registers): the
    // same operations lane by lane, so the same values as interval().
    using Int = std::conditional_t<sizeof(T) == 4, int32_t, int64_t>;
    constexpr int L = 16 / int(sizeof(T));
    static_assert(W % L == 0, "a wide node is whole 16-byte vectors");
    typedef T V __attribute__((vector_size(16)));
    typedef Int I __attribute__((vector_size(16)));
    const T u = std::numeric_limits<T>::epsilon() / 2;
    const T slack = 2 * (3 * u / (1 - 3 * u));
    for (int c = 0; c < W; c += L) {
      V tn = V{} - inf, tf = V{} + inf;
      for (int k = 0; k < 3; ++k) {
        V lo, hi;
        std::memcpy(&lo, b.lo[k] + c, sizeof lo);
        std::memcpy(&hi, b.hi[k] + c, sizeof hi);
        const bool pos = line.nearPlane[k] < 3;
        V nearSide = pos ? lo : hi, farSide = pos ? hi : lo;
        if (line.padded) { // the near side moved out by pad (down when it is lo)
          const T padNear = pos ? -line.pad[k] : line.pad[k];
          nearSide = nearSide + padNear;
          farSide = farSide - padNear;
        }
        const V t0 = (nearSide - line.o[k]) * line.inv[k], t1 = (farSide - line.o[k]) * line.inv[k];
        tn = tn > t0 ? tn : t0; // detail::maxOf
        tf = tf < t1 ? tf : t1; // detail::minOf
      }
      // detail::widenSlabs, lane by lane (|x| as maxOf(x, -x): no NaN here):
      // the ends moved out by slack m where m is finite, by +0 where it is not
      // (which can change only the sign of a zero end, never a comparison).
      const V an = tn > -tn ? tn : -tn, af = tf > -tf ? tf : -tf;
      const V m = an > af ? an : af;
      const V w = V(I(slack * m) & I(m < inf));
      tn = tn - w;
      tf = tf + w;
      // Lanes past count hold the empty box (lo = +inf, hi = -inf): tn = +inf
      // and tf = -inf there, a miss.
      const I hit = (tn <= tf) & (tf >= wlo) & (tn <= whi);
      std::memcpy(tNear + c, &tn, sizeof tn);
      std::memcpy(tFar + c, &tf, sizeof tf);
      for (int j = 0; j < L; ++j)
        mask |= unsigned(hit[j] & 1) << (c + j);
    }
    return mask;
  }
}

// A wide node's step: the children in `mask` (met at tNear) pushed as
// entries {child, tNear}, farthest first, so that the nearest is popped
// next.
template <class Entry, class T, int W>
[[gnu::always_inline]] inline void pushNearestLast(Entry *stack, int32_t &top, const int32_t child[W],
                                                   unsigned mask, const T tNear[W]) {
  const int32_t base = top;
  for (int j = 0; j < W; ++j) {
    if (!(mask >> j & 1))
      continue;
    // Insertion into stack[base, top), kept in decreasing tNear.
    int32_t at = top++;
    while (at > base && stack[at - 1].tNear < tNear[j]) {
      stack[at] = stack[at - 1];
      --at;
    }
    stack[at] = {child[j], tNear[j]};
  }
}

// The line o + t d in a BVH's frame y = R x (the same t): o' = R o,
// d' = R d, inv = 1 / d', and per axis the widening of the frame's boxes
// that bounds the mapping's rounding wherever the line is in the union's
// world box (centre c, |half extents|_1 h1): 8 u (|R| |o| + tm |R| |d|),
// twice gamma(3) for the dot products plus u for R's own rounding to T,
// with |t| <= tm = (|o - c|_1 + h1) / |d|_inf there; all space (inf) where
// that is not finite (a zero direction).
template <class T>
inline void mapLineToFrame(const T r[3][3], const T abs[3][3], const T c[3], T h1, const T o[3], const T d[3],
                           T fo[3], T fd[3], T inv[3], T pad[3]) {
  const T u = std::numeric_limits<T>::epsilon() / 2;
  const T tm = (std::fabs(o[0] - c[0]) + std::fabs(o[1] - c[1]) + std::fabs(o[2] - c[2]) + h1) /
               detail::maxOf(detail::maxOf(std::fabs(d[0]), std::fabs(d[1])), std::fabs(d[2]));
  for (int k = 0; k < 3; ++k) {
    fo[k] = r[k][0] * o[0] + r[k][1] * o[1] + r[k][2] * o[2];
    fd[k] = r[k][0] * d[0] + r[k][1] * d[1] + r[k][2] * d[2];
    inv[k] = T(1) / fd[k];
    const T ao = abs[k][0] * std::fabs(o[0]) + abs[k][1] * std::fabs(o[1]) + abs[k][2] * std::fabs(o[2]);
    const T ad = abs[k][0] * std::fabs(d[0]) + abs[k][1] * std::fabs(d[1]) + abs[k][2] * std::fabs(d[2]);
    pad[k] = 8 * u * (ao + tm * ad);
    if (!(pad[k] < std::numeric_limits<T>::infinity()))
      pad[k] = std::numeric_limits<T>::infinity();
  }
}

} // namespace csgc::kernels
