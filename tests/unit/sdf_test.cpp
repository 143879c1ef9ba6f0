// sdf_test.cpp: point distances (kernels, the IR walk, the JIT) and the
// sphere tracer.
#include "scene_builder.h"

#include "compiler/interp/interpreter.h"
#include "compiler/interp/sdf.h"
#include "compiler/jit/sdf.h"
#include "runtime/kernels/sdf.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>

using csgc::SdfEvaluator;
using csgc::test::SceneBuilder;

namespace {
constexpr double kPi = 3.14159265358979323846;

// Union of (box ∩ sphere) − cylinder, a cone cut by a plane, a mapped
// (non-uniformly scaled) sphere, and an empty group: every node kind.
csgc::ir::Scene mixedScene() {
  SceneBuilder b;
  int box = b.box({-1, -1, -1}, {1, 1, 1});
  int ball = b.sphere({0, 0, 0}, 1.3L);
  int bore = b.cylinder({0, 0, -2}, 4, 0.5L);
  int part = b.subtract({b.intersect({box, ball}), bore});
  int cone = b.cone({3, 0, 1}, {0, 0, -1}, 25);
  int floor = b.halfSpace({0, 0, -1}, 1); // z >= -1
  int tip = b.intersect({cone, floor});
  int egg = b.mapped(b.sphere({0, 0, 0}, 1), csgc::ir::compose(csgc::test::translation(0, 3, 0),
                                                               csgc::test::scaling(0.5L, 1.5L, 1)));
  int nothing = b.empty();
  b.unite({part, tip, egg, nothing});
  return b.finish();
}
} // namespace

TEST_CASE("sdf kernels: exact distances of the parts", "[sdf]") {
  using namespace csgc::kernels;
  const double p[3] = {3, 4, 0};
  CHECK(sphereDistance(p, 0.0, 0.0, 0.0, 2.0) == 3.0);
  CHECK(halfSpaceDistance(p, 0.0, 1.0, 0.0, 1.0) == 3.0);   // y <= 1
  CHECK(halfSpaceDistance(p, 1.0, 0.0, 0.0, 5.0) == -2.0);  // x <= 5: inside by 2
  CHECK(cylinderDistance(p, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 1.0) == 4.0);
  CHECK(cylinderDistance(p, 0.0, 0.0, 7.0, 1.0, 0.0, 0.0, 5.0) == Approx(std::sqrt(16.0 + 49.0) - 5));

  // A 30 degree cone opening up the z axis.
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  const double onAxis[3] = {0, 0, 2};     // inside: h sinA from the wall
  const double behind[3] = {0, 0.2, -3};  // behind the apex: distance to it
  const double beside[3] = {2, 0, 0};     // in the apex plane: rho cosA
  CHECK(coneDistance(onAxis, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, c, s) == Approx(-2 * s));
  CHECK(coneDistance(behind, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, c, s) == Approx(std::sqrt(9.04)));
  CHECK(coneDistance(beside, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, c, s) == Approx(2 * c));

  CHECK(sdfUnion(1.0, -2.0) == -2.0);
  CHECK(sdfIntersection(1.0, -2.0) == 1.0);
  CHECK(sdfDifference(-1.0, -0.5) == 0.5);
}

TEST_CASE("sdf evaluator: exactness and the bound", "[sdf]") {
  SceneBuilder one;
  one.sphere({1, 2, 3}, 2);
  SdfEvaluator<double> sphere(one.finish());
  CHECK(sphere.exact());
  const double p[3] = {1, 2, 8};
  CHECK(sphere.distance(p) == 3.0);

  SceneBuilder cube;
  cube.box({0, 0, 0}, {1, 1, 1});
  SdfEvaluator<double> box(cube.finish());
  CHECK_FALSE(box.exact());
  const double centre[3] = {0.5, 0.5, 0.5}, corner[3] = {2, 2, 2};
  CHECK(box.distance(centre) == -0.5);                      // exact inside
  CHECK(box.distance(corner) == 1.0);                       // a bound outside ...
  CHECK(box.distance(corner) <= std::sqrt(3.0) + 1e-15);    // ... below the true sqrt(3)

  SceneBuilder e;
  SdfEvaluator<double> empty(e.finish(e.unite({})));
  CHECK(empty.distance(p) == std::numeric_limits<double>::infinity());
}

TEST_CASE("sdf evaluator: sign agrees with inside and |f| never exceeds the distance", "[sdf]") {
  csgc::ir::Scene scene = mixedScene();
  SdfEvaluator<double> f(scene);
  csgc::Interpreter<double> interp(scene);
  CHECK_FALSE(f.exact());
  // The surface of the mapped ellipsoid (semi-axes 0.5, 1.5, 1 about (0,3,0)),
  // sampled densely: no sample may lie closer to p than |f(p)| when p is near it.
  std::vector<std::array<double, 3>> surface;
  for (int i = 0; i <= 200; ++i)
    for (int j = 0; j < 400; ++j) {
      double th = kPi * i / 200, ph = 2 * kPi * j / 400;
      surface.push_back({0.5 * std::sin(th) * std::cos(ph), 3 + 1.5 * std::sin(th) * std::sin(ph), std::cos(th)});
    }
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3, 5);
  int checked = 0;
  for (int k = 0; k < 400; ++k) {
    double p[3] = {u(rng), u(rng), u(rng)};
    double d = f.distance(p);
    REQUIRE_FALSE(std::isnan(d));
    bool in = interp.inside(p);
    if (std::fabs(d) > 1e-9)
      CHECK((d < 0) == in);
    if (std::fabs(p[0]) < 1.5 && std::fabs(p[1] - 3) < 2.5 && std::fabs(p[2]) < 2 && std::fabs(p[2]) > 0) {
      // Near the ellipsoid only; elsewhere other leaves bound f anyway.
      double nearest = 1e300;
      for (auto &s : surface)
        nearest = std::min(nearest, std::hypot(p[0] - s[0], p[1] - s[1], p[2] - s[2]));
      CHECK(std::fabs(d) <= nearest + 2e-2); // samples about 0.024 apart
      ++checked;
    }
  }
  CHECK(checked > 10);
}

TEST_CASE("sdf jit: equals the evaluator bit for bit without FMA", "[sdf][jit]") {
  csgc::ir::Scene scene = mixedScene();
  SdfEvaluator<double> f64(scene);
  SdfEvaluator<float> f32(scene);
  std::string error;
  auto jit = csgc::jit::compileSdf(scene, csgc::jit::JitOptions{}, &error);
  INFO(error);
  REQUIRE(jit);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-4, 6);
  for (int k = 0; k < 2000; ++k) {
    double p[3] = {u(rng), u(rng), u(rng)};
    float q[3] = {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])};
    double a = f64.distance(p), b = jit->distance(p);
    float c = f32.distance(q), d = jit->distance(q);
    INFO("p = " << p[0] << " " << p[1] << " " << p[2]);
    CHECK(std::memcmp(&a, &b, sizeof a) == 0);
    CHECK(std::memcmp(&c, &d, sizeof c) == 0);
  }
  csgc::jit::JitOptions fma;
  fma.fma = true;
  auto jitFma = csgc::jit::compileSdf(scene, fma, &error);
  REQUIRE(jitFma);
  const double p[3] = {0.3, 0.2, 1.7};
  CHECK(jitFma->distance(p) == Approx(f64.distance(p)).epsilon(1e-12));
  CHECK(csgc::jit::emitSdfLlvmIr(scene, csgc::jit::JitOptions{}, &error).find("csgc_sdf_f64") != std::string::npos);
}

TEST_CASE("sphere tracing: hits, exits, misses and the iteration cap", "[sdf]") {
  SceneBuilder b;
  b.sphere({0, 0, 0}, 1);
  SdfEvaluator<double> f(b.finish());
  auto dist = [&](const double p[3]) { return f.distance(p); };
  csgc::SphereTraceOptions opt;
  opt.threshold = 1e-9;
  csgc::SphereTraceStats stats;
  const double o[3] = {0, 0, -5}, d[3] = {0, 0, 1};
  CHECK(csgc::sphereTrace(dist, o, d, 0.0, opt, &stats) == Approx(4).margin(1e-9));
  const double in[3] = {0, 0, 0};
  CHECK(csgc::sphereTrace(dist, in, d, 0.0, opt) == Approx(1).margin(1e-9)); // exit from inside
  const double d2[3] = {0, 0, 2};                                              // t in units of |d|
  CHECK(csgc::sphereTrace(dist, o, d2, 0.0, opt) == Approx(2).margin(1e-9));
  const double away[3] = {0, 0, -1};
  opt.tFar = 100;
  CHECK(csgc::sphereTrace(dist, o, away, 0.0, opt) == std::numeric_limits<double>::infinity());
  // A ray that grazes the sphere crawls: the cap turns it into a miss.
  const double graze[3] = {1 + 1e-6, 0, -5};
  opt.maxSteps = 50;
  csgc::SphereTraceStats capped;
  CHECK(csgc::sphereTrace(dist, graze, d, 0.0, opt, &capped) == std::numeric_limits<double>::infinity());
  CHECK(capped.capped == 1);
  CHECK(stats.steps > 1);
}
