// minmax_phi.cpp: phi of three of the repository's examples written by hand
// in the seed's min/max forms, for rays that start outside every leaf
// (where those forms are exact): each leaf's interval once, by the shared
// kernels (runtime/kernels: the numerics policy's intervals), then a
// minimum (union.csg), [max of entries, min of exits] (intersection.csg),
// or the cube's entry moved past the spans that hold it (difference.csg);
// no box tests, no span lists, no tolerances. tools/minmax_ab.sh times them
// against the JIT's phi_f64 in one process: how far the generated code is
// from the least code that answers those rays with the same kernels. Not a
// product path: the answers are wrong for rays from inside a leaf.
#include "runtime/kernels/kernels.h"
#include "runtime/kernels/primitives.h"
#include "runtime/kernels/spans.h"

#include <cmath>

using namespace csgc::kernels;

namespace {

constexpr double kInf = INFINITY;

// A box's interval by its slabs (inv = 1 / d), empty as (+inf, -inf).
void box(const double o[3], const double d[3], const double inv[3], const double lo[3], const double hi[3],
         double &t0, double &t1) {
  if (!detail::slabs(o, d, lo, hi, inv, t0, t1) || !(t0 < t1))
    t0 = kInf, t1 = -kInf;
}

} // namespace

// examples/union.csg: two spheres and a cube; from outside, the first entry.
extern "C" double minmax_union_phi_f64(const double o[3], const double d[3], double) {
  const double inv[3] = {1 / d[0], 1 / d[1], 1 / d[2]};
  double a0, a1, b0, b1, c0, c1;
  sphereInterval(o, d, 0.0, 0.0, 0.0, 1.0, a0, a1);
  sphereInterval(o, d, 1.2, 0.0, 0.0, 1.0, b0, b1);
  const double lo[3] = {0.1, -0.5, 0.5}, hi[3] = {1.1, 0.5, 1.5};
  box(o, d, inv, lo, hi, c0, c1);
  double t = kInf;
  t = a0 < a1 && a0 >= 0 && a0 < t ? a0 : t;
  t = b0 < b1 && b0 >= 0 && b0 < t ? b0 : t;
  t = c0 < c1 && c0 >= 0 && c0 < t ? c0 : t;
  return t;
}

// examples/intersection.csg: two spheres and a cube, one convex interval
// [max of entries, min of exits].
extern "C" double minmax_intersection_phi_f64(const double o[3], const double d[3], double) {
  const double inv[3] = {1 / d[0], 1 / d[1], 1 / d[2]};
  double a0, a1, b0, b1, c0, c1;
  sphereInterval(o, d, -0.5, 0.0, 0.0, 1.2, a0, a1);
  sphereInterval(o, d, 0.5, 0.0, 0.0, 1.2, b0, b1);
  const double lo[3] = {-1.5, -1.5, -0.6}, hi[3] = {1.5, 1.5, 0.6};
  box(o, d, inv, lo, hi, c0, c1);
  const double t0 = detail::maxOf(detail::maxOf(a0, b0), c0), t1 = detail::minOf(detail::minOf(a1, b1), c1);
  return t0 < t1 && t0 >= 0 ? t0 : kInf;
}

// examples/difference.csg: a cube minus a ball and a bore (an infinite
// cylinder cut by two planes): the cube's entry, moved past the ball's and
// the bore's spans that hold it (each convex: met at most once).
extern "C" double minmax_difference_phi_f64(const double o[3], const double d[3], double) {
  const double inv[3] = {1 / d[0], 1 / d[1], 1 / d[2]};
  double b0, b1, s0, s1, y0, y1, z0, z1;
  const double lo[3] = {-1, -1, -1}, hi[3] = {1, 1, 1};
  box(o, d, inv, lo, hi, b0, b1);
  sphereInterval(o, d, 0.0, 0.0, 0.0, 1.3, s0, s1);
  cylinderInterval(o, d, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.4, y0, y1);
  const double zlo[3] = {-kInf, -kInf, -1.5}, zhi[3] = {kInf, kInf, 1.5};
  box(o, d, inv, zlo, zhi, z0, z1);
  y0 = detail::maxOf(y0, z0), y1 = detail::minOf(y1, z1);
  double t = b0 < b1 ? b0 : kInf;
  for (int pass = 0; pass < 2; ++pass) {
    t = s0 < s1 && s0 <= t && t < s1 ? s1 : t;
    t = y0 < y1 && y0 <= t && t < y1 ? y1 : t;
  }
  return t < b1 && t >= 0 ? t : kInf;
}
