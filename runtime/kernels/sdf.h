// sdf.h: point distances of the canonical parts and their min/max
// composition (the signed distance functions sphere tracing marches on).
//
// Same rules as kernels.h: header-only templates over T, no allocation, no
// exceptions, no I/O, IEEE semantics. Sign convention: negative inside,
// positive outside, zero on the surface.
//
// What is exact and what is a bound (|f| <= true distance to the surface,
// with the right sign, so a sphere tracer that steps by |f| never crosses a
// surface):
// - each part's function below is the exact signed distance to that part;
// - a leaf is the max of its parts: exact inside, a bound outside (near a
//   box's corner the true distance is larger);
// - union min, intersection max, difference max(a, -b) keep bounds bounds;
// - a leaf kept in its own frame (a non-uniform scale) is evaluated there and
//   divided by the largest stretch of leafFromWorld, which keeps a bound.
#pragma once

#include "runtime/kernels/kernels_isa.h"

#include <cmath>

namespace csgc::kernels::inline CSGC_KERNELS_ISA {

namespace sdfdetail {
template <class T> inline T maxOf(T a, T b) { return a > b ? a : b; }
template <class T> inline T minOf(T a, T b) { return a < b ? a : b; }
} // namespace sdfdetail

// {x : n.x <= s} with n a unit vector.
template <class T> T halfSpaceDistance(const T p[3], T nx, T ny, T nz, T s) {
  return nx * p[0] + ny * p[1] + nz * p[2] - s;
}

// The ball of radius r about c.
template <class T> T sphereDistance(const T p[3], T cx, T cy, T cz, T r) {
  T f0 = p[0] - cx, f1 = p[1] - cy, f2 = p[2] - cz;
  return std::sqrt(f0 * f0 + f1 * f1 + f2 * f2) - r;
}

// All points within r of the line through q along the unit axis u; the
// perpendicular part is formed directly (not |f|^2 - (f.u)^2, which cancels).
template <class T>
T cylinderDistance(const T p[3], T qx, T qy, T qz, T ux, T uy, T uz, T r) {
  T f0 = p[0] - qx, f1 = p[1] - qy, f2 = p[2] - qz;
  T h = f0 * ux + f1 * uy + f2 * uz;
  T g0 = f0 - h * ux, g1 = f1 - h * uy, g2 = f2 - h * uz;
  return std::sqrt(g0 * g0 + g1 * g1 + g2 * g2) - r;
}

// One nappe: apex a, unit axis u, half-angle A with cosA, sinA given. In the
// meridian plane (rho, h) the solid is the wedge between the axis and the
// generator (sinA, cosA). Points whose projection onto the generator falls
// behind the apex are nearest to the apex; all others are nearest to the
// generator line (inside too, since A < 90 degrees puts the far generator
// farther away).
template <class T>
T coneDistance(const T p[3], T ax, T ay, T az, T ux, T uy, T uz, T cosA, T sinA) {
  T f0 = p[0] - ax, f1 = p[1] - ay, f2 = p[2] - az;
  T h = f0 * ux + f1 * uy + f2 * uz;
  T g0 = f0 - h * ux, g1 = f1 - h * uy, g2 = f2 - h * uz;
  T rho = std::sqrt(g0 * g0 + g1 * g1 + g2 * g2);
  T along = rho * sinA + h * cosA;
  if (along < 0)
    return std::sqrt(f0 * f0 + f1 * f1 + f2 * f2);
  return rho * cosA - h * sinA;
}

// --- composition ----------------------------------------------------------------
template <class T> T sdfUnion(T a, T b) { return sdfdetail::minOf(a, b); }
template <class T> T sdfIntersection(T a, T b) { return sdfdetail::maxOf(a, b); }
template <class T> T sdfDifference(T a, T b) { return sdfdetail::maxOf(a, -b); }

} // namespace csgc::kernels
