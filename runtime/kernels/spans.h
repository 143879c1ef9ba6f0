// spans.h: booleans on span lists, the first crossing and the box cull
// (definitions of the declarations in kernels.h).
//
// Every boolean writes its result through `push`, which regularizes as it
// goes: a span within the tolerance of zero length is dropped, and a span
// that begins within the tolerance of the previous one's end is merged into
// it. So outputs are sorted, disjoint, and separated by gaps above the
// tolerance, whatever rounding did to the inputs.
#pragma once

#include "runtime/kernels/kernels_isa.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace csgc::kernels::inline CSGC_KERNELS_ISA {

namespace detail {

// Whether b (a start) lies at or before a (an end), or within the tolerance
// after it: the gap between them is not solid-free space.
template <class T> inline bool gapClosed(T a, T b, T extent) {
  if (b <= a)
    return true;
  T m = maxOf(absOf(a), absOf(b));
  return m < inf<T>() && b - a <= tolerance(m, extent);
}

// (plane - o) / d as (plane - o) * (1 / d): a subnormal d has an infinite
// reciprocal, and 0 * inf (the origin on the plane) is the quotient's 0.
template <class T> inline T slabEnd(T offset, T inv) {
  T t = offset * inv;
  return t == t ? t : T(0);
}

// Ends taken from a subtracted child face the other way.
inline int32_t flipTag(int32_t tag) { return tag < 0 ? tag : (tag ^ 1); }

// `ties`: where t1 equals the end it joins, the lower tag ends the span
// (the union's rule, which makes its tags independent of the order its
// operands come in; the other booleans keep the first).
template <class T>
inline int32_t push(Span<T> *out, int32_t n, T t0, int32_t tag0, T t1, int32_t tag1, T extent,
                    bool ties = false) {
  if (spanShort(t0, t1, extent))
    return n;
  if (n > 0 && gapClosed(out[n - 1].t1, t0, extent)) {
    if (t1 > out[n - 1].t1) {
      out[n - 1].t1 = t1;
      out[n - 1].tag1 = tag1;
    } else if (ties && t1 == out[n - 1].t1 && tag1 < out[n - 1].tag1) {
      out[n - 1].tag1 = tag1;
    }
    return n;
  }
  out[n].t0 = t0;
  out[n].tag0 = tag0;
  out[n].t1 = t1;
  out[n].tag1 = tag1;
  return n + 1;
}

} // namespace detail

template <class T>
int32_t spanUnion(const Span<T> *a, int32_t na, const Span<T> *b, int32_t nb, Span<T> *out,
                  T extent) {
  int32_t i = 0, j = 0, n = 0;
  // Merge by start, and by the lower tag at equal starts; push() joins
  // whatever overlaps or nearly touches, ending a span at the latest end
  // with the lower tag at equal ends. So a span's start is its earliest one
  // with the lowest tag, its end the latest with the lowest tag, whatever
  // the order of the operands and of the unions that made them: the walks
  // that merge children nearest first give the fold's tags.
  while (i < na || j < nb) {
    bool takeA = j >= nb || (i < na && (a[i].t0 < b[j].t0 || (a[i].t0 == b[j].t0 && a[i].tag0 <= b[j].tag0)));
    const Span<T> &s = takeA ? a[i++] : b[j++];
    n = detail::push(out, n, s.t0, s.tag0, s.t1, s.tag1, extent, true);
  }
  return n;
}

template <class T>
int32_t spanIntersection(const Span<T> *a, int32_t na, const Span<T> *b, int32_t nb,
                         Span<T> *out, T extent) {
  int32_t i = 0, j = 0, n = 0;
  while (i < na && j < nb) {
    bool aStarts = a[i].t0 >= b[j].t0; // the later start bounds the overlap
    T t0 = aStarts ? a[i].t0 : b[j].t0;
    int32_t tag0 = aStarts ? a[i].tag0 : b[j].tag0;
    bool aEnds = a[i].t1 <= b[j].t1;
    T t1 = aEnds ? a[i].t1 : b[j].t1;
    int32_t tag1 = aEnds ? a[i].tag1 : b[j].tag1;
    if (t0 < t1)
      n = detail::push(out, n, t0, tag0, t1, tag1, extent);
    // The span that ends first can meet nothing further in the other list.
    if (aEnds)
      ++i;
    else
      ++j;
  }
  return n;
}

template <class T>
int32_t spanDifference(const Span<T> *a, int32_t na, const Span<T> *b, int32_t nb,
                       Span<T> *out, T extent) {
  int32_t j = 0, n = 0;
  for (int32_t i = 0; i < na; ++i) {
    T t0 = a[i].t0, t1 = a[i].t1;
    int32_t tag0 = a[i].tag0, tag1 = a[i].tag1;
    // b spans wholly before this a span are before every later one too.
    while (j < nb && b[j].t1 < t0)
      ++j;
    bool left = true; // whether [t0, t1] still has something to keep
    for (int32_t k = j; k < nb && b[k].t0 <= t1; ++k) {
      if (b[k].t0 > t0)
        n = detail::push(out, n, t0, tag0, b[k].t0, detail::flipTag(b[k].tag0), extent);
      if (b[k].t1 >= t1) {
        left = false;
        break;
      }
      if (b[k].t1 > t0) {
        t0 = b[k].t1;
        tag0 = detail::flipTag(b[k].tag1);
      }
    }
    if (left)
      n = detail::push(out, n, t0, tag0, t1, tag1, extent);
  }
  return n;
}

template <class T>
T firstCrossing(const Span<T> *s, int32_t n, T tmin, T extent, int32_t *tag,
                int32_t *entering) {
  const T inf = detail::inf<T>();
  T limit = tmin - tolerance(tmin, extent);
  for (int32_t i = 0; i < n; ++i) {
    if (s[i].t0 >= limit && s[i].t0 > -inf) {
      *tag = s[i].tag0;
      *entering = 1;
      return detail::maxOf(s[i].t0, tmin);
    }
    if (s[i].t1 >= limit && s[i].t1 < inf) {
      *tag = s[i].tag1;
      *entering = 0;
      return detail::maxOf(s[i].t1, tmin);
    }
    if (s[i].t1 >= limit) // an end at +inf: nothing further
      break;
  }
  *tag = -1;
  *entering = 0;
  return inf;
}

template <class T> inline bool pastCrossing(T best, T tNear, T extent) {
  if (!(best < detail::inf<T>()) || !(tNear > best))
    return false;
  T m = detail::maxOf(detail::absOf(best), detail::absOf(tNear));
  return tNear - best > 2 * tolerance(m, extent);
}

// The crossings of a span list at or after tmin, in ascending order, as
// add(t, tag, entering): the span ends at or above tmin - tol with a part
// (tag >= 0), infinite ends left out. The caller reports an end below tmin as
// tmin (the rule of firstCrossing).
template <class T, class Add> void forEachCrossing(const Span<T> *s, int32_t n, T tmin, T extent, Add &&add) {
  const T inf = detail::inf<T>();
  const T limit = tmin - tolerance(tmin, extent);
  auto end = [&](T t, int32_t tag, int32_t entering) {
    if (t >= limit && std::fabs(t) < inf && tag >= 0)
      add(t, tag, entering);
  };
  for (int32_t i = 0; i < n; ++i) {
    end(s[i].t0, s[i].tag0, 1);
    end(s[i].t1, s[i].tag1, 0);
  }
}

namespace detail {

// The slabs of [lo, hi] over the whole line o + t d (t in R): false when a
// slab the line is parallel to excludes it, else the intersection of the
// slab intervals, unwidened, in [tNear, tFar] (possibly empty or infinite).
// A zero direction component (+0 or -0) is decided by the origin alone, so
// 0 * inf never arises there. With inv (inv[k] = 1 / d[k], once per ray) the
// ends are products, three roundings each instead of the quotients' two; a
// subnormal component's reciprocal overflows, and slabEnd reads the 0 * inf
// of an origin on that plane as the quotient's 0.
template <class T>
inline bool slabs(const T o[3], const T d[3], const T lo[3], const T hi[3], const T *inv, T &tNear, T &tFar) {
  tNear = -inf<T>();
  tFar = inf<T>();
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) {
      if (o[k] < lo[k] || o[k] > hi[k])
        return false;
      continue;
    }
    T ta = inv ? slabEnd(lo[k] - o[k], inv[k]) : (lo[k] - o[k]) / d[k];
    T tb = inv ? slabEnd(hi[k] - o[k], inv[k]) : (hi[k] - o[k]) / d[k];
    bool pos = d[k] > 0;
    T near = pos ? ta : tb, far = pos ? tb : ta;
    tNear = maxOf(tNear, near);
    tFar = minOf(tFar, far);
  }
  return true;
}

} // namespace detail

// Slabs over the whole line (t in R), by detail::slabs. The final test
// allows pbrt's 2 gamma(3) of relative slack, so rounding never culls a box
// the line really meets.
namespace detail {

// lineMissesBox's decision from the slab interval [tNear, tFar].
template <class T> inline bool slabsMiss(T tNear, T tFar) {
  if (tNear <= tFar)
    return false;
  const T u = std::numeric_limits<T>::epsilon() / 2;
  const T gamma3 = 3 * u / (1 - 3 * u);
  T m = maxOf(absOf(tNear), absOf(tFar));
  // An infinite end here means an empty or unreachable slab: a true miss.
  return !(m < inf<T>()) || tNear - tFar > 2 * gamma3 * m;
}

} // namespace detail

template <class T>
bool lineMissesBox(const T o[3], const T d[3], const T lo[3], const T hi[3], const T *inv) {
  T tNear, tFar;
  if (!detail::slabs(o, d, lo, hi, inv, tNear, tFar))
    return true;
  return detail::slabsMiss(tNear, tFar);
}

} // namespace csgc::kernels
