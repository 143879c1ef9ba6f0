// engine_primitives.cpp: hand-computed answers for every primitive, convex
// leaf and mapped leaf, on every backend in both precisions.
#include "engine_expect.h"

using namespace csgc;
using namespace csgc::test;

namespace {
const ir::Real kInf = std::numeric_limits<ir::Real>::infinity();
const ir::Real kR2 = std::sqrt(ir::Real(0.5)); // 1/sqrt(2)
} // namespace

TEST_CASE("engine: sphere", "[engine]") {
  SceneBuilder b;
  b.sphere({0, 0, 0}, 2);
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {-5, 0, 0}, {1, 0, 0}, 3, {-1, 0, 0}, 0);
    expectHit<T>(s, {0, 0, 0}, {1, 0, 0}, 2, {1, 0, 0}, 0);      // from inside: the exit
    expectHit<T>(s, {-5, 0, 0}, {2, 0, 0}, 1.5, {-1, 0, 0}, 0);  // t in units of |d|
    expectHit<T>(s, {-5, 3, 0}, {1, 0, 0}, kInf, {0, 0, 0}, -1); // miss
    expectHit<T>(s, {5, 0, 0}, {1, 0, 0}, kInf, {0, 0, 0}, -1);  // sphere behind
    // 3-4-5 chord: from (0, -5, 1.2) the line x = 0, z = 1.2 meets r = 2 at y = +-1.6.
    expectHit<T>(s, {0, -5, 1.2}, {0, 1, 0}, 3.4, {0, -0.8, 0.6}, 0);
    expectCrossings<T>(s, {-5, 0, 0}, {1, 0, 0}, {3, 7}, true);
    expectCrossings<T>(s, {-5, 0, 0}, {1, 0, 0}, {7}, false, 4); // tmin inside
  });
}

TEST_CASE("engine: half-space", "[engine]") {
  SceneBuilder b;
  b.halfSpace({0, 0, 1}, 1); // z <= 1
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {0, 0, 5}, {0, 0, -1}, 4, {0, 0, 1}, 0);
    expectHit<T>(s, {0, 0, -3}, {0, 0, 1}, 4, {0, 0, 1}, 0); // inside: exits through the plane
    expectHit<T>(s, {0, 0, 5}, {0, 0, 1}, kInf, {0, 0, 0}, -1);
    expectHit<T>(s, {0, 0, 2}, {1, 0, 0}, kInf, {0, 0, 0}, -1); // parallel outside
    expectHit<T>(s, {0, 0, 0}, {1, 0, 0}, kInf, {0, 0, 0}, -1); // parallel inside: no crossing
    expectHit<T>(s, {0, 0, 3}, {0, 3, -4}, 0.5, {0, 0, 1}, 0);  // oblique, non-unit
    expectCrossings<T>(s, {0, 0, 0}, {1, 0, 0}, {}, true);
  });
}

TEST_CASE("engine: infinite cylinder", "[engine]") {
  SceneBuilder b;
  b.infiniteCylinder({0, 0, 0}, {0, 0, 1}, 1);
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {-3, 0, 5}, {1, 0, 0}, 2, {-1, 0, 0}, 0);
    expectHit<T>(s, {0, 0, 5}, {0, 1, 0}, 1, {0, 1, 0}, 0);
    expectHit<T>(s, {-3, 0, 0}, {3, 0, 4}, ir::Real(2) / 3, {-1, 0, 0}, 0); // slanted: radial part only
    expectHit<T>(s, {0.5, 0, 0}, {0, 0, 1}, kInf, {0, 0, 0}, -1); // along the axis, inside
    expectHit<T>(s, {2, 0, 0}, {0, 0, 1}, kInf, {0, 0, 0}, -1);   // along the axis, outside
    expectCrossings<T>(s, {-3, 0, 5}, {1, 0, 0}, {2, 4}, true);
  });
}

TEST_CASE("engine: cone", "[engine]") {
  SceneBuilder b;
  b.cone({0, 0, 0}, {0, 0, 1}, 45); // z >= sqrt(x^2 + y^2)
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {-5, 0, 3}, {1, 0, 0}, 2, {-kR2, 0, -kR2}, 0);
    expectCrossings<T>(s, {-5, 0, 3}, {1, 0, 0}, {2, 8}, true);
    expectHit<T>(s, {-5, 0, -3}, {1, 0, 0}, kInf, {0, 0, 0}, -1); // the mirror nappe only
    // Along the axis from below: the solid begins at the apex (one crossing).
    expectCrossings<T>(s, {0, 0, -2}, {0, 0, 1}, {2}, true);
    // From inside, down and out: one root on each nappe (c2 > 0), the result is a ray.
    expectHit<T>(s, {0, 0, 1}, {1, 0, -3}, 0.25, {kR2, 0, -kR2}, 0);
    expectCrossings<T>(s, {0, 0, 1}, {1, 0, -3}, {0.25}, false);
    // Parallel to a generator (c2 = 0): enters once, never leaves.
    expectCrossings<T>(s, {-1, 0, 0}, {1, 0, 1}, {0.5}, true);
  });
}

TEST_CASE("engine: cube as six half-spaces", "[engine]") {
  SceneBuilder b;
  b.box({0, 0, 0}, {1, 1, 1});
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {-1, 0.5, 0.5}, {1, 0, 0}, 1, {-1, 0, 0}, 0);
    expectHit<T>(s, {0.5, 0.5, 0.5}, {0, 0, 1}, 0.5, {0, 0, 1}, 0);
    expectHit<T>(s, {0.5, 0.5, 3}, {0, 0, -1}, 2, {0, 0, 1}, 0);
    expectCrossings<T>(s, {-1, 0.5, 0.5}, {1, 0, 0}, {1, 2}, true);
    // In a face plane and along an edge: inside the closed solid there.
    expectCrossings<T>(s, {-1, 0.5, 1}, {1, 0, 0}, {1, 2}, true);
    expectCrossings<T>(s, {-1, 0, 0}, {1, 0, 0}, {1, 2}, true);
    expectHit<T>(s, {-1, 1.5, 0.5}, {1, 0, 0}, kInf, {0, 0, 0}, -1);
  });
}

TEST_CASE("engine: capped cylinder and frustum", "[engine]") {
  SceneBuilder b;
  int cyl = b.cylinder({0, 0, 0}, 2, 1);
  int fru = b.frustum({10, 0, 0}, 1, 2, 1); // apex at z = 2, 45 degrees
  b.unite({cyl, fru});
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {0, 0, -1}, {0, 0, 1}, 1, {0, 0, -1}, 0);
    expectCrossings<T>(s, {0, 0, -1}, {0, 0, 1}, {1, 3}, true);
    expectHit<T>(s, {-3, 0, 1}, {1, 0, 0}, 2, {-1, 0, 0}, 0);
    expectHit<T>(s, {-3, 0, 2.5}, {1, 0, 0}, kInf, {0, 0, 0}, -1);
    // Frustum side at z = 0.5 has radius 1.5; its outward normal leans up.
    expectHit<T>(s, {5, 0, 0.5}, {1, 0, 0}, 3.5, {-kR2, 0, kR2}, 1);
    expectCrossings<T>(s, {5, 0, 0.5}, {1, 0, 0}, {3.5, 6.5}, true);
    expectHit<T>(s, {10, 0, 5}, {0, 0, -1}, 4, {0, 0, 1}, 1); // top cap
    expectHit<T>(s, {10, 0, -5}, {0, 0, 1}, 5, {0, 0, -1}, 1); // bottom cap
  });
}

TEST_CASE("engine: mapped leaf (ellipsoid)", "[engine]") {
  SceneBuilder b;
  // sphere r = 1 under scale(2, 1, 1), then translate(0, 0, 10)
  int e = b.sphere({0, 0, 0}, 1);
  b.mapped(e, ir::compose(translation(0, 0, 10), scaling(2, 1, 1)));
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {-5, 0, 10}, {1, 0, 0}, 3, {-1, 0, 0}, 0);
    expectHit<T>(s, {-5, 0, 10}, {4, 0, 0}, 0.75, {-1, 0, 0}, 0); // world t, not leaf t
    expectHit<T>(s, {0, 0, 0}, {0, 0, 1}, 9, {0, 0, -1}, 0);
    // x^2/4 + y^2 = 1 at y = 0.5: x = -sqrt(3); normal along (x/4, y, 0).
    const ir::Real x = -std::sqrt(ir::Real(3));
    expectHit<T>(s, {-5, 0.5, 10}, {1, 0, 0}, 5 + x, unit({x / 4, 0.5, 0}), 0);
    expectCrossings<T>(s, {-5, 0, 10}, {1, 0, 0}, {3, 7}, true);
  });
}
