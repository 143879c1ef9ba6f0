// kernels.h: the numerics every backend shares.
//
// Header-only templates over the scalar type T (float, double, long double).
// The interpreter instantiates them directly; the JIT compiles the same source
// to LLVM bitcode (runtime/kernels/bitcode.cpp, built with clang) and calls
// them with the scene's parameters as constants, so after inlining the code
// is specialized to the scene and its numerics are the interpreter's exactly.
//
// Rules for code in this folder: no allocation, no exceptions, no I/O, no
// globals; only <cmath>, <cstdint>, <limits>; IEEE semantics (no fast-math):
// slabs and half-spaces rely on +-inf; NaN must never escape for finite
// origins and nonzero finite directions (NUMERICS.md).
//
// Conventions:
// - a ray is o + t d with any nonzero finite d (t is kept in units of |d|);
// - an interval is closed, [t0, t1], with t0 = -inf / t1 = +inf where the line
//   stays inside; an empty result is reported by returning false, and then
//   t0 = +inf, t1 = -inf, so convexAdd empties the leaf without a branch;
// - a Span carries, per end, a tag = 2 * (global part index) + flipped, where
//   flipped = 1 when the end's outward normal is the negated normal of that
//   part (ends that come from a subtracted child); tag -1 for an infinite end.
#pragma once

#include "runtime/kernels/kernels_isa.h"

#include <cstdint>

namespace csgc::kernels::inline CSGC_KERNELS_ISA {

template <class T> struct Span {
  T t0, t1;            // t0 <= t1
  int32_t tag0, tag1;  // which part made each end (see above)
};

// The regularization tolerance at parameter t (NUMERICS.md, "Policy"):
// kToleranceUlps * epsilon(T) * max(|t|, extent). Gaps and spans no longer
// than this are closed or dropped after every boolean; a crossing that lies
// within it below tmin is reported as tmin.
constexpr int kToleranceUlps = 16;
template <class T> T tolerance(T t, T extent);

// --- one primitive: the interval in which the line lies inside it ----------
// {x : n.x <= s}, n the outward unit normal.
template <class T>
bool halfSpaceInterval(const T o[3], const T d[3], T nx, T ny, T nz, T s, T &t0, T &t1);
// The ball of radius r about c (geometric discriminant, stable roots).
template <class T>
bool sphereInterval(const T o[3], const T d[3], T cx, T cy, T cz, T r, T &t0, T &t1);
// One nappe: apex a, unit axis u, cosA = cos(half-angle) in (0, 1] and
// sinA = sin(half-angle), both rounded to T from coneSin's extended
// precision: a thin cone's cos rounds to 1 in float, its sin does not.
template <class T>
bool coneInterval(const T o[3], const T d[3], T ax, T ay, T az, T ux, T uy, T uz, T cosA, T sinA,
                  T &t0, T &t1);
// sin(half-angle) from the scene's cos, to be called in the scene's
// precision (long double) before rounding to T.
template <class R> R coneSin(R cosA);
// All points within r of the line through p along the unit axis u.
template <class T>
bool cylinderInterval(const T o[3], const T d[3], T px, T py, T pz, T ux, T uy, T uz, T r,
                      T &t0, T &t1);

// --- outward unit normals at a point x on (or next to) the part's surface -
template <class T> void halfSpaceNormal(T nx, T ny, T nz, T n[3]);
template <class T> void sphereNormal(const T x[3], T cx, T cy, T cz, T n[3]);
template <class T>
void coneNormal(const T x[3], T ax, T ay, T az, T ux, T uy, T uz, T cosA, T sinA, T n[3]);
template <class T>
void cylinderNormal(const T x[3], T px, T py, T pz, T ux, T uy, T uz, T n[3]);

// --- a convex leaf: the intersection of its parts' intervals ---------------
// convexBegin sets s to the whole line; convexAdd intersects one part's
// interval into it (keeping the tags of the ends that win); convexEnd reports
// whether a span of positive length (above the tolerance) remains.
template <class T> void convexBegin(Span<T> &s);
template <class T> void convexAdd(Span<T> &s, T t0, T t1, int32_t tag);
template <class T> bool convexEnd(const Span<T> &s, T extent);

// --- booleans on sorted, disjoint span lists --------------------------------
// out must hold na + nb spans. Results are regularized (tolerance above).
// Difference flips the tags of the ends it takes from b.
template <class T>
int32_t spanUnion(const Span<T> *a, int32_t na, const Span<T> *b, int32_t nb, Span<T> *out,
                  T extent);
template <class T>
int32_t spanIntersection(const Span<T> *a, int32_t na, const Span<T> *b, int32_t nb,
                         Span<T> *out, T extent);
template <class T>
int32_t spanDifference(const Span<T> *a, int32_t na, const Span<T> *b, int32_t nb,
                       Span<T> *out, T extent);

// --- answers ----------------------------------------------------------------
// The smallest crossing t >= tmin (a crossing within the tolerance below tmin
// counts and is reported as tmin), its tag and whether the ray enters there;
// +inf and tag -1 when there is none.
template <class T>
T firstCrossing(const Span<T> *s, int32_t n, T tmin, T extent, int32_t *tag,
                int32_t *entering);
// Whether spans that all begin at or after tNear (a box's entry) leave a
// union's first crossing `best` as it is, however they merge: they begin
// more than twice the tolerance after it, a gap no regularization closes.
// Never while no crossing is found (best = +inf). Where only the first
// crossing is asked for, the BVH walks skip such boxes.
template <class T> bool pastCrossing(T best, T tNear, T extent);

// Whether the whole line o + t d (t in R) misses the box [lo, hi] (which may
// have infinite sides), by IEEE-robust slabs (Williams et al.). A box the line
// misses holds no part of the node's solid.
// With inv (inv[k] = 1 / d[k], computed once per ray) the slab ends are
// products, not quotients: three roundings each instead of two, which the
// same 2 gamma(3) slack covers.
template <class T>
bool lineMissesBox(const T o[3], const T d[3], const T lo[3], const T hi[3], const T *inv = nullptr);

} // namespace csgc::kernels

#include "runtime/kernels/primitives.h"
#include "runtime/kernels/spans.h"
