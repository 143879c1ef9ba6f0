// engine_booleans.cpp: union, intersection and difference by hand, including
// the three cases where the seed's min/max composition rules are wrong.
#include "engine_expect.h"

using namespace csgc;
using namespace csgc::test;

namespace {
const ir::Real kInf = std::numeric_limits<ir::Real>::infinity();
}

TEST_CASE("engine: union of overlapping spheres", "[engine]") {
  SceneBuilder b;
  int a = b.sphere({0, 0, 0}, 1);
  int c = b.sphere({1.5, 0, 0}, 1);
  b.unite({a, c});
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    // Entered from outside: min of the children's first hits.
    expectHit<T>(s, {-3, 0, 0}, {1, 0, 0}, 2, {-1, 0, 0}, 0);
    expectCrossings<T>(s, {-3, 0, 0}, {1, 0, 0}, {2, 5.5}, true);
    // Seed rule wrong #1: from inside A the ray runs into B, which overlaps
    // A, and leaves at B's far side (2.5), not at A's exit (1).
    expectHit<T>(s, {0, 0, 0}, {1, 0, 0}, 2.5, {1, 0, 0}, 1);
    expectCrossings<T>(s, {0, 0, 0}, {1, 0, 0}, {2.5}, false);
    // The other way round: out of B through A.
    expectHit<T>(s, {1.5, 0, 0}, {-1, 0, 0}, 2.5, {-1, 0, 0}, 0);
  });
}

TEST_CASE("engine: union of disjoint boxes", "[engine]") {
  SceneBuilder b;
  int a = b.box({0, 0, 0}, {1, 1, 1});
  int c = b.box({2, 0, 0}, {3, 1, 1});
  b.unite({a, c});
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectCrossings<T>(s, {-1, 0.5, 0.5}, {1, 0, 0}, {1, 2, 3, 4}, true);
    expectHit<T>(s, {1.5, 0.5, 0.5}, {1, 0, 0}, 0.5, {-1, 0, 0}, 1); // from the gap
    expectHit<T>(s, {0.5, 0.5, 0.5}, {1, 0, 0}, 0.5, {1, 0, 0}, 0);  // exit of the first
  });
}

TEST_CASE("engine: intersection", "[engine]") {
  SceneBuilder b;
  // A convex intersection: sphere r = 2 cut by z <= 1 (a capped ball).
  int ball = b.sphere({0, 0, 0}, 2);
  int cut = b.halfSpace({0, 0, 1}, 1);
  int capped = b.intersect({ball, cut});
  // Seed rule wrong #2: (A u C) n B with A, C disjoint along the ray; from
  // the gap between A and C, inside B, the first crossing is entering C (3),
  // while max of the children's first crossings gives B's exit (3.5).
  int a = b.box({10, 0, 0}, {11, 1, 1});
  int c = b.box({13, 0, 0}, {14, 1, 1});
  int ac = b.unite({a, c});
  int bb = b.box({10.5, 0, 0}, {13.5, 1, 1});
  int inter = b.intersect({ac, bb});
  b.unite({capped, inter});
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {0, 0, 5}, {0, 0, -1}, 4, {0, 0, 1}, 1); // the flat cap
    expectHit<T>(s, {-5, 0, 0}, {1, 0, 0}, 3, {-1, 0, 0}, 0); // the round side
    expectCrossings<T>(s, {0, 0, -5}, {0, 0, 1}, {3, 6}, true);
    expectHit<T>(s, {0, 0, 1.5}, {1, 0, 0}, kInf, {0, 0, 0}, -1); // above the cut
    expectHit<T>(s, {12, 0.5, 0.5}, {1, 0, 0}, 1, {-1, 0, 0}, 3);
    expectCrossings<T>(s, {9, 0.5, 0.5}, {1, 0, 0}, {1.5, 2, 4, 4.5}, true);
  });
}

TEST_CASE("engine: difference", "[engine]") {
  SceneBuilder b;
  // A slab x in [0, 4] minus a ball at x = 2, r = 1: [0, 1] and [3, 4] on the axis.
  int slab = b.box({0, -2, -2}, {4, 2, 2});
  int ball = b.sphere({2, 0, 0}, 1);
  b.subtract({slab, ball});
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectCrossings<T>(s, {-1, 0, 0}, {1, 0, 0}, {1, 2, 4, 5}, true);
    expectHit<T>(s, {-1, 0, 0}, {1, 0, 0}, 1, {-1, 0, 0}, 0);
    // Ends taken from the subtracted ball face into the hole (flipped normal).
    expectHit<T>(s, {0.5, 0, 0}, {1, 0, 0}, 0.5, {1, 0, 0}, 1);
    // Seed rule wrong #3: from inside the hole (outside A - B, inside both A
    // and B) the first crossing is the hole's far wall at x = 3, entering,
    // where max(phi_A, -phi_B)-style rules give A's exit or B's entry.
    expectHit<T>(s, {1.5, 0, 0}, {1, 0, 0}, 1.5, {-1, 0, 0}, 1);
    expectCrossings<T>(s, {1.5, 0, 0}, {1, 0, 0}, {1.5, 2.5}, true);
    // Off the axis the hole is smaller: at y = 0.6 the ball spans x in [1.2, 2.8].
    expectCrossings<T>(s, {-1, 0.6, 0}, {1, 0, 0}, {1, 2.2, 3.8, 5}, true);
    expectHit<T>(s, {-1, 3, 0}, {1, 0, 0}, kInf, {0, 0, 0}, -1);
  });
}

TEST_CASE("engine: empty scenes and empty nodes", "[engine]") {
  SceneBuilder b;
  int e = b.empty();
  int s1 = b.sphere({0, 0, 0}, 1);
  int u = b.unite({e, s1});
  int inter = b.intersect({u, e});
  b.unite({inter});
  ir::Scene scene = b.finish();
  forEachEngine(scene, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {-3, 0, 0}, {1, 0, 0}, kInf, {0, 0, 0}, -1); // intersection with empty
  });
  SceneBuilder b2;
  int e2 = b2.empty();
  int s2 = b2.sphere({0, 0, 0}, 1);
  b2.unite({e2, s2});
  ir::Scene scene2 = b2.finish();
  forEachEngine(scene2, [&](const std::string &, const csgc_scene &s, auto zero) {
    using T = decltype(zero);
    expectHit<T>(s, {-3, 0, 0}, {1, 0, 0}, 2, {-1, 0, 0}, 0);
  });
}
