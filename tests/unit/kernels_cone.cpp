// kernels_cone.cpp: the cone kernels at half-angles whose cos rounds to 1 in
// float (0.01 degrees): the opening must come from the sin passed in.
#include "runtime/kernels/kernels.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace csgc::kernels;

namespace {
constexpr long double kPi = 3.14159265358979323846264338327950288L;
}

TEMPLATE_TEST_CASE("kernels: a 0.01 degree cone keeps its opening", "[kernels]", float, double, long double) {
  using T = TestType;
  const long double a = 0.01L * kPi / 180, c = std::cos(a);
  const T cosA = static_cast<T>(c), sinA = static_cast<T>(coneSin(c));
  CHECK(static_cast<long double>(sinA) == Approx(static_cast<double>(std::sin(a))).epsilon(1e-6));
  // Across the cone at height 1 from the axis: leaves at tan(a).
  const T o[3] = {0, 0, 1}, d[3] = {1, 0, 0};
  T t0 = 0, t1 = 0;
  REQUIRE(coneInterval(o, d, T(0), T(0), T(0), T(0), T(0), T(1), cosA, sinA, t0, t1));
  CHECK(static_cast<double>(t1) == Approx(static_cast<double>(std::tan(a))).epsilon(1e-4));
  CHECK(static_cast<double>(t0) == Approx(static_cast<double>(-std::tan(a))).epsilon(1e-4));
  // A line half a radius off the axis: inside only if the cone has opened
  // (with sin^2 formed from cosA = 1.0f the float cone was a ray and missed it).
  const T beside[3] = {0, T(0.5) * static_cast<T>(std::tan(a)), 1};
  REQUIRE(coneInterval(beside, d, T(0), T(0), T(0), T(0), T(0), T(1), cosA, sinA, t0, t1));
  CHECK(t0 < 0);
  CHECK(t1 > 0);
  const T below[3] = {0, 0, -1};
  CHECK_FALSE(coneInterval(below, d, T(0), T(0), T(0), T(0), T(0), T(1), cosA, sinA, t0, t1));
  // The normal at the surface point (tan a, 0, 1) is (cos a, 0, -sin a).
  const T x[3] = {static_cast<T>(std::tan(a)), 0, 1};
  T n[3];
  coneNormal(x, T(0), T(0), T(0), T(0), T(0), T(1), cosA, sinA, n);
  CHECK(static_cast<double>(n[0]) == Approx(1).epsilon(1e-6));
  CHECK(static_cast<double>(n[1]) == 0);
  CHECK(static_cast<double>(n[2]) == Approx(static_cast<double>(-std::sin(a))).epsilon(1e-3));
}

TEST_CASE("kernels: cone normal behind the apex and on the axis", "[kernels]") {
  const double s = 0.5, c = std::sqrt(0.75); // 30 degrees
  double n[3];
  const double behind[3] = {0, 0, -2};
  coneNormal(behind, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, c, s, n); // gradient of c|w| - w.u: -u
  CHECK(n[2] == Approx(-1));
  const double side[3] = {3, 0, -4}; // w / |w| c - u, |w| = 5
  coneNormal(side, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, c, s, n);
  const double g[3] = {0.6 * c, 0, -0.8 * c - 1}, gl = std::sqrt(g[0] * g[0] + g[2] * g[2]);
  CHECK(n[0] == Approx(g[0] / gl));
  CHECK(n[2] == Approx(g[2] / gl));
  const double onAxis[3] = {0, 0, 2}; // strictly inside: still a unit vector
  coneNormal(onAxis, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, c, s, n);
  CHECK(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] == Approx(1));
}
