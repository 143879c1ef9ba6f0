// primitives.h: ray intervals and normals of the canonical parts, and the
// convex-leaf accumulation (definitions of the declarations in kernels.h).
//
// Every interval function writes t0 = +inf, t1 = -inf when the line misses,
// besides returning false, so a caller may feed the result to convexAdd
// without branching: the leaf then becomes empty by itself.
#pragma once

#include "runtime/kernels/kernels_isa.h"

#include <cmath>
#include <cstdint>
#include <limits>

namespace csgc::kernels::inline CSGC_KERNELS_ISA {

namespace detail {

// Plain comparisons instead of std::fmax / std::fmin: they inline to one
// instruction in g++ (which otherwise calls libm to honour NaN rules) and no
// NaN reaches them for valid rays.
template <class T> inline T maxOf(T a, T b) { return a > b ? a : b; }
template <class T> inline T minOf(T a, T b) { return a < b ? a : b; }
template <class T> inline T absOf(T a) { return std::fabs(a); }
template <class T> inline T inf() { return std::numeric_limits<T>::infinity(); }

template <class T> inline T dot3(const T a[3], const T b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

template <class T> inline void setMiss(T &t0, T &t1) {
  t0 = inf<T>();
  t1 = -inf<T>();
}

// Roots of a t^2 + 2 b t + c with q = -(b + sign(b) sqrt(a disc)): the two
// roots are c / q and q / a (no cancellation). disc >= 0 is the caller's
// geometric discriminant, so that b^2 - a c is never formed.
template <class T> inline void stableRoots(T a, T b, T c, T sqrtTerm, T &t0, T &t1) {
  T q = -(b + std::copysign(sqrtTerm, b));
  if (q == 0) { // b == 0 and a tangent: a double root at 0
    t0 = 0;
    t1 = 0;
    return;
  }
  T r0 = c / q, r1 = q / a;
  t0 = minOf(r0, r1);
  t1 = maxOf(r0, r1);
}

template <class T> inline void normalize3(T v[3], T fx, T fy, T fz) {
  T len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (len > 0 && len < inf<T>()) {
    v[0] /= len;
    v[1] /= len;
    v[2] /= len;
  } else { // a degenerate point (centre, axis, apex): any unit vector is a normal there
    v[0] = fx;
    v[1] = fy;
    v[2] = fz;
  }
}

} // namespace detail

template <class T> T tolerance(T t, T extent) {
  return T(kToleranceUlps) * std::numeric_limits<T>::epsilon() *
         detail::maxOf(detail::absOf(t), extent);
}

// --- primitives ---------------------------------------------------------------

// The interval of {n.x <= s} from nd = n.d and dist = s - n.o (what
// halfSpaceInterval computes first; a backend that meets a pair of opposite
// planes, a box's slab, forms the dot products once: for -n they are
// exactly -nd and s' + n.o).
template <class T> inline bool halfSpaceFrom(T nd, T dist, T &t0, T &t1) {
  if (nd == 0) { // +0 and -0 alike: the line is parallel to the plane
    if (dist >= 0) {
      t0 = -detail::inf<T>();
      t1 = detail::inf<T>();
      return true;
    }
    detail::setMiss(t0, t1);
    return false;
  }
  T q = dist / nd;
  bool up = nd > 0; // moving towards the outside: the solid lies before q
  t0 = up ? -detail::inf<T>() : q;
  t1 = up ? q : detail::inf<T>();
  // q overflowing to the far infinity (|nd| tiny) leaves nothing of the line.
  if (!(t0 < t1)) {
    detail::setMiss(t0, t1);
    return false;
  }
  return true;
}

template <class T>
bool halfSpaceInterval(const T o[3], const T d[3], T nx, T ny, T nz, T s, T &t0, T &t1) {
  T nd = nx * d[0] + ny * d[1] + nz * d[2];
  T dist = s - (nx * o[0] + ny * o[1] + nz * o[2]);
  return halfSpaceFrom(nd, dist, t0, t1);
}

template <class T>
bool sphereInterval(const T o[3], const T d[3], T cx, T cy, T cz, T r, T &t0, T &t1) {
  T f[3] = {o[0] - cx, o[1] - cy, o[2] - cz};
  T dd = detail::dot3(d, d);
  T b = detail::dot3(f, d);
  // The part of f perpendicular to the line: its length is the line's
  // distance from the centre, exact to a few ulps even far from the sphere.
  T k = b / dd;
  T g[3] = {f[0] - k * d[0], f[1] - k * d[1], f[2] - k * d[2]};
  T disc = r * r - detail::dot3(g, g);
  if (!(disc >= 0)) {
    detail::setMiss(t0, t1);
    return false;
  }
  T c = detail::dot3(f, f) - r * r;
  detail::stableRoots(dd, b, c, std::sqrt(dd * disc), t0, t1);
  return true;
}

template <class T>
bool cylinderInterval(const T o[3], const T d[3], T px, T py, T pz, T ux, T uy, T uz, T r,
                      T &t0, T &t1) {
  const T u[3] = {ux, uy, uz};
  T f[3] = {o[0] - px, o[1] - py, o[2] - pz};
  // Work in the plane orthogonal to the axis; a = |d_perp|^2 directly, since
  // 1 - (d.u)^2 cancels to 0 for rays close to the axis direction.
  T du = detail::dot3(d, u), fu = detail::dot3(f, u);
  T dp[3] = {d[0] - du * ux, d[1] - du * uy, d[2] - du * uz};
  T fp[3] = {f[0] - fu * ux, f[1] - fu * uy, f[2] - fu * uz};
  T a = detail::dot3(dp, dp);
  T c = detail::dot3(fp, fp) - r * r;
  if (a == 0) { // parallel to the axis: the whole line or nothing
    if (c <= 0) {
      t0 = -detail::inf<T>();
      t1 = detail::inf<T>();
      return true;
    }
    detail::setMiss(t0, t1);
    return false;
  }
  T b = detail::dot3(fp, dp);
  T k = b / a;
  T g[3] = {fp[0] - k * dp[0], fp[1] - k * dp[1], fp[2] - k * dp[2]};
  T disc = r * r - detail::dot3(g, g);
  if (!(disc >= 0)) {
    detail::setMiss(t0, t1);
    return false;
  }
  detail::stableRoots(a, b, c, std::sqrt(a * disc), t0, t1);
  return true;
}

// Eberly, "Intersection of a Line and a Cone": Q(t) = c2 t^2 + 2 c1 t + c0 >= 0
// is the double cone, the height H(t) = (x(t) - apex).u >= 0 picks the nappe.
// Rather than branching over the twelve sign cases of c2, c1, c0, the set
// {Q >= 0} (at most two pieces) is intersected with {H >= 0} (a half-line),
// and of the pieces that remain the longer is kept: the single nappe is
// convex, so at most one piece is real and the other can only be a sliver
// left by rounding next to the apex. The nappe is thus chosen by the height,
// never by the sign of a tiny c2.
template <class R> R coneSin(R cosA) {
  // (1 - c)(1 + c) rather than 1 - c^2: the subtraction is exact near c = 1.
  return std::sqrt((1 - cosA) * (1 + cosA));
}

template <class T>
bool coneInterval(const T o[3], const T d[3], T ax, T ay, T az, T ux, T uy, T uz, T cosA, T sinA,
                  T &t0, T &t1) {
  const T u[3] = {ux, uy, uz};
  const T inf = detail::inf<T>();
  // Wald's trick (Ray Tracing Gems II ch. 34): restart the line at its point
  // closest to the apex, so the coefficients below, which cancel down to
  // the squared distance from the surface, are not formed from the far
  // origin's large terms; tc is added back to every root.
  T del[3] = {o[0] - ax, o[1] - ay, o[2] - az};
  const T tc = -detail::dot3(del, d) / detail::dot3(d, d);
  for (int k = 0; k < 3; ++k)
    del[k] += tc * d[k];
  // Eberly's coefficients, c2 = (u.d)^2 - cos^2 |d|^2 and so on, written
  // through the parts of d and del perpendicular to the axis and with sin^2
  // from the caller's sinA: any sin^2 formed from cosA in T is 0 once a thin
  // cone's cos rounds to 1 (0.01 degrees in float), and loses log2(1 / sin^2)
  // bits before that, as 1 - (d.u)^2 does for cylinders.
  T hD = detail::dot3(u, del), hV = detail::dot3(u, d);
  T dp[3] = {d[0] - hV * ux, d[1] - hV * uy, d[2] - hV * uz};
  T ep[3] = {del[0] - hD * ux, del[1] - hD * uy, del[2] - hD * uz};
  T h2 = cosA * cosA, s2 = sinA * sinA;
  T dd = detail::dot3(dp, dp), ee = detail::dot3(ep, ep);
  T c2 = hV * hV * s2 - h2 * dd;
  T c1 = hV * hD * s2 - h2 * detail::dot3(dp, ep);
  T c0 = hD * hD * s2 - h2 * ee;
  // A coefficient no larger than the rounding error of its own terms is
  // zero: c2 at rounding level means parallel to a generator (its far root,
  // some 1/epsilon away, is noise), and c1, c0 at rounding level mean a line
  // on the surface, which is in the closed solid.
  const T eps8 = 8 * std::numeric_limits<T>::epsilon();
  if (detail::absOf(c2) <= eps8 * (hV * hV * s2 + h2 * dd)) {
    c2 = 0;
    if (detail::absOf(c1) <= eps8 * (detail::absOf(hV * hD) * s2 + h2 * std::sqrt(dd * ee))) {
      c1 = 0;
      if (detail::absOf(c0) <= eps8 * (hD * hD * s2 + h2 * ee))
        c0 = 0;
    }
  }

  // {H >= 0}: a half-line beginning or ending where the line crosses the
  // plane of the apex.
  T hLo = -inf, hHi = inf;
  if (hV == 0) {
    if (hD < 0) {
      detail::setMiss(t0, t1);
      return false;
    }
  } else {
    T ta = -hD / hV;
    if (hV > 0)
      hLo = ta;
    else
      hHi = ta;
  }

  // {Q >= 0} as up to two pieces [aLo, aHi], [bLo, bHi] (empty: lo > hi).
  T aLo = inf, aHi = -inf, bLo = inf, bHi = -inf;
  if (c2 == 0) { // parallel to a generator: linear
    if (c1 == 0) {
      if (c0 >= 0) {
        aLo = -inf;
        aHi = inf;
      }
    } else {
      T root = -c0 / (2 * c1);
      aLo = c1 > 0 ? root : -inf;
      aHi = c1 > 0 ? inf : root;
    }
  } else {
    // Kahan's discriminant: the FMA recovers the rounding error of c0 c2.
    T w = c0 * c2;
    T e = std::fma(-c0, c2, w);
    T disc = std::fma(c1, c1, -w) + e;
    if (c2 < 0) {
      if (disc >= 0)
        detail::stableRoots(c2, c1, c0, std::sqrt(disc), aLo, aHi);
    } else if (disc <= 0) { // inside the double cone everywhere (through the apex)
      aLo = -inf;
      aHi = inf;
    } else {
      T r0, r1;
      detail::stableRoots(c2, c1, c0, std::sqrt(disc), r0, r1);
      aLo = -inf;
      aHi = r0;
      bLo = r1;
      bHi = inf;
    }
  }

  aLo = detail::maxOf(aLo, hLo);
  aHi = detail::minOf(aHi, hHi);
  bLo = detail::maxOf(bLo, hLo);
  bHi = detail::minOf(bHi, hHi);
  bool aOk = aLo <= aHi, bOk = bLo <= bHi;
  // Both non-empty only through rounding at the apex: keep the longer one.
  bool pickB = bOk && (!aOk || (bHi - bLo) > (aHi - aLo));
  if (!aOk && !bOk) {
    detail::setMiss(t0, t1);
    return false;
  }
  t0 = (pickB ? bLo : aLo) + tc;
  t1 = (pickB ? bHi : aHi) + tc;
  return true;
}

// --- normals ------------------------------------------------------------------

template <class T> void halfSpaceNormal(T nx, T ny, T nz, T n[3]) {
  n[0] = nx;
  n[1] = ny;
  n[2] = nz;
}

template <class T> void sphereNormal(const T x[3], T cx, T cy, T cz, T n[3]) {
  n[0] = x[0] - cx;
  n[1] = x[1] - cy;
  n[2] = x[2] - cz;
  detail::normalize3(n, T(0), T(0), T(1));
}

template <class T>
void cylinderNormal(const T x[3], T px, T py, T pz, T ux, T uy, T uz, T n[3]) {
  T v[3] = {x[0] - px, x[1] - py, x[2] - pz};
  T vu = v[0] * ux + v[1] * uy + v[2] * uz;
  n[0] = v[0] - vu * ux;
  n[1] = v[1] - vu * uy;
  n[2] = v[2] - vu * uz;
  // On the axis itself: some unit vector perpendicular to u.
  bool zMain = detail::absOf(uz) > detail::absOf(ux);
  T fx = zMain ? T(0) : -uy, fy = zMain ? -uz : ux, fz = zMain ? uy : T(0);
  T fl = std::sqrt(fx * fx + fy * fy + fz * fz);
  detail::normalize3(n, fx / fl, fy / fl, fz / fl);
}

// The gradient of F(x) = cosA |x - a| - (x - a).u, which is <= 0 inside:
// cosA w / |w| - u for w = x - a. With h = w.u and r = w - h u (|r| = rho),
// |w| times it is cosA r + (cosA h - |w|) u, and for h >= 0 the axial term
// cancels (to 0 in float at 0.01 degrees), so it is formed as
// -(sin^2 h^2 + rho^2) / (cosA h + |w|); behind the apex it does not cancel.
template <class T>
void coneNormal(const T x[3], T ax, T ay, T az, T ux, T uy, T uz, T cosA, T sinA, T n[3]) {
  T w[3] = {x[0] - ax, x[1] - ay, x[2] - az};
  T len = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  if (!(len > 0)) { // the apex: the axis pointing away is a normal of the tip
    n[0] = -ux;
    n[1] = -uy;
    n[2] = -uz;
    return;
  }
  T h = w[0] * ux + w[1] * uy + w[2] * uz;
  T r[3] = {w[0] - h * ux, w[1] - h * uy, w[2] - h * uz};
  T rho2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
  T axial = h >= 0 ? -(sinA * sinA * h * h + rho2) / (cosA * h + len) : cosA * h - len;
  n[0] = cosA * r[0] + axial * ux;
  n[1] = cosA * r[1] + axial * uy;
  n[2] = cosA * r[2] + axial * uz;
  detail::normalize3(n, -ux, -uy, -uz);
}

// --- convex leaves --------------------------------------------------------------

template <class T> void convexBegin(Span<T> &s) {
  s.t0 = -detail::inf<T>();
  s.t1 = detail::inf<T>();
  s.tag0 = -1;
  s.tag1 = -1;
}

template <class T> void convexAdd(Span<T> &s, T t0, T t1, int32_t tag) {
  bool enter = t0 > s.t0, exit = t1 < s.t1;
  s.t0 = enter ? t0 : s.t0;
  s.tag0 = enter ? tag : s.tag0;
  s.t1 = exit ? t1 : s.t1;
  s.tag1 = exit ? tag : s.tag1;
}

namespace detail {
// A span too short to be solid (its length within the tolerance); spans with
// an infinite end are never short.
template <class T> inline bool spanShort(T t0, T t1, T extent) {
  if (!(t0 < t1))
    return true;
  T m = maxOf(absOf(t0), absOf(t1));
  if (!(m < inf<T>()))
    return false;
  return t1 - t0 <= tolerance(m, extent);
}
} // namespace detail

template <class T> bool convexEnd(const Span<T> &s, T extent) {
  return !detail::spanShort(s.t0, s.t1, extent);
}

} // namespace csgc::kernels
