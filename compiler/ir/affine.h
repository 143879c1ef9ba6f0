// affine.h: 3x4 affine maps in extended precision (lowering folds transforms
// with these, so the folded parameters carry no more rounding than needed).
#pragma once

#include "compiler/ir/scene_ir.h"

#include <cmath>

namespace csgc::ir {

inline Affine identityAffine() { return Affine{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}}; }

// (a * b)(x) = a(b(x))
inline Affine compose(const Affine &a, const Affine &b) {
  Affine r{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) {
      Real v = j == 3 ? a[i][3] : 0;
      for (int k = 0; k < 3; ++k)
        v += a[i][k] * b[k][j];
      r[i][j] = v;
    }
  }
  return r;
}

inline Vec3 applyPoint(const Affine &m, const Vec3 &p) {
  Vec3 r;
  for (int i = 0; i < 3; ++i)
    r[i] = m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3];
  return r;
}

inline Vec3 applyVector(const Affine &m, const Vec3 &v) {
  Vec3 r;
  for (int i = 0; i < 3; ++i)
    r[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
  return r;
}

// The transposed linear part applied to v (maps normals back: n = A^T n').
inline Vec3 applyTransposed(const Affine &m, const Vec3 &v) {
  Vec3 r;
  for (int j = 0; j < 3; ++j)
    r[j] = m[0][j] * v[0] + m[1][j] * v[1] + m[2][j] * v[2];
  return r;
}

inline Real determinant(const Affine &m) {
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
         m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}

// The inverse map; the caller guarantees a nonsingular linear part (the
// checker rejects singular transforms).
inline Affine inverse(const Affine &m) {
  Real det = determinant(m);
  Affine r{};
  r[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) / det;
  r[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) / det;
  r[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) / det;
  r[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) / det;
  r[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) / det;
  r[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) / det;
  r[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) / det;
  r[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) / det;
  r[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) / det;
  for (int i = 0; i < 3; ++i)
    r[i][3] = -(r[i][0] * m[0][3] + r[i][1] * m[1][3] + r[i][2] * m[2][3]);
  return r;
}

inline Real dot(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Real length(const Vec3 &a) { return std::sqrt(dot(a, a)); }
inline Vec3 scaled(const Vec3 &a, Real s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline Vec3 normalized(const Vec3 &a) { return scaled(a, 1 / length(a)); }
inline Vec3 cross(const Vec3 &a, const Vec3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// When the linear part is s times an orthogonal matrix (a rigid motion, a
// mirror, a uniform scale, or a product of them), returns s; otherwise 0.
// Such maps are folded exactly into sphere, cone and cylinder parameters.
inline Real similarityScale(const Affine &m) {
  Real g[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      g[i][j] = m[0][i] * m[0][j] + m[1][i] * m[1][j] + m[2][i] * m[2][j];
  Real s2 = (g[0][0] + g[1][1] + g[2][2]) / 3;
  const Real tol = 1e-15L * s2;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::fabs(g[i][j] - (i == j ? s2 : 0)) > tol)
        return 0;
  return std::sqrt(s2);
}

} // namespace csgc::ir
