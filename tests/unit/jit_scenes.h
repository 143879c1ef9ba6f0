// jit_scenes.h: hand-built scenes and random rays shared by the JIT tests.
#pragma once

#include "compiler/ir/bvh.h"
#include "scene_builder.h"

#include <cmath>
#include <random>
#include <vector>

namespace csgc::test {

// A matrix with its entries rounded to 6 digits, as OpenSCAD exports them.
inline Affine roundedAsOpenScad(Affine m) {
  for (auto &row : m)
    for (ir::Real &v : row)
      v = std::round(v * 1e6L) / 1e6L;
  return m;
}

// A turned box minus 72 turned bars (a small Menger-like sponge whose BVH is
// built in the bars' frame); returns the difference node.
inline int turnedSponge(SceneBuilder &b) {
  const Affine turn = roundedAsOpenScad(ir::compose(rotationZ(25), Affine{{{1, 0, 0, 0}, {0, 0.6, -0.8, 0}, {0, 0.8, 0.6, 0}}}));
  std::vector<int> bars;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 3; ++j)
      for (int axis = 0; axis < 3; ++axis) {
        ir::Vec3 lo{-1.3, -1.3, -1.3}, hi{1.3, 1.3, 1.3};
        const ir::Real c1 = -0.875 + 0.25 * i, c2 = -0.6 + 0.6 * j, h = 0.05 + 0.01 * ((i + j) % 3);
        lo[(axis + 1) % 3] = c1 - h, hi[(axis + 1) % 3] = c1 + h;
        lo[(axis + 2) % 3] = c2 - h, hi[(axis + 2) % 3] = c2 + h;
        bars.push_back(b.folded(b.box(lo, hi), turn));
      }
  return b.subtract({b.folded(b.box({-1, -1, -1}, {1, 1, 1}), turn), b.unite(bars)});
}

// Every kind of part, mapped and folded leaves, and all three booleans nested.
inline std::vector<ir::Scene> jitTestScenes() {
  std::vector<ir::Scene> scenes;
  {
    SceneBuilder b;
    int box = b.box({-1, -1, -1}, {1, 1, 1});
    int ball = b.sphere({0, 0, 0}, 1.3);
    int hole = b.cylinder({0, 0, -2}, 4, 0.5);
    int rounded = b.intersect({box, ball});
    b.subtract({rounded, hole});
    scenes.push_back(b.finish(-1, "rounded box with a hole"));
  }
  {
    SceneBuilder b;
    int ellipsoid = b.mapped(b.sphere({0, 0, 0}, 1), scaling(2, 0.5, 1));
    int tilted = b.folded(b.box({0, 0, 0}, {1, 1, 1}), rotationZ(30));
    int cone = b.cone({0, 0, 3}, {0, 0, -1}, 20);
    int floor = b.halfSpace({0, 0, -1}, 0.5); // z >= -0.5
    int conePiece = b.intersect({cone, floor, b.box({-3, -3, -1}, {3, 3, 4})});
    int frustum = b.frustum({3, 0, 0}, 1, 1, 0.4);
    int shifted = b.mapped(b.cylinder({0, 0, 0}, 1, 0.3), translation(-3, 0.5, 0.25));
    b.unite({ellipsoid, tilted, conePiece, frustum, shifted});
    scenes.push_back(b.finish(-1, "mixed union"));
  }
  {
    SceneBuilder b;
    int slab = b.box({-2, -2, -0.5}, {2, 2, 0.5});
    std::vector<int> cutters;
    for (int i = 0; i < 4; ++i)
      cutters.push_back(b.sphere({-1.5 + i, 0, 0.5}, 0.45));
    int pipe = b.infiniteCylinder({0, 1, 0}, {1, 0, 0}, 0.3);
    cutters.push_back(pipe);
    int cut = b.subtract([&] {
      std::vector<int> k{slab};
      k.insert(k.end(), cutters.begin(), cutters.end());
      return k;
    }());
    int post = b.mapped(b.box({-0.2, -0.2, 0}, {0.2, 0.2, 2}), rotationZ(45));
    b.unite({cut, post});
    scenes.push_back(b.finish(-1, "slab with bites"));
  }
  {
    // A union large enough for a BVH (unrolled in the JIT), with touching
    // spheres that merge across children, a difference child and a nested
    // union with a BVH of its own.
    SceneBuilder b;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> pos(-1.5, 1.5), rad(0.1, 0.4);
    std::vector<int> kids;
    for (int i = 0; i < 12; ++i) {
      ir::Vec3 c{pos(rng), pos(rng), pos(rng)};
      ir::Real r = rad(rng);
      kids.push_back(i % 3 ? b.sphere(c, r) : b.box({c[0] - r, c[1] - r, c[2] - r}, {c[0] + r, c[1] + r, c[2] + r}));
    }
    for (int i = 0; i < 4; ++i)
      kids.push_back(b.sphere({-1 + 0.4 * i, 1.2, -1.2}, 0.2));
    kids.push_back(b.subtract({b.box({1, 1, 1}, {1.6, 1.6, 1.6}), b.sphere({1.3, 1.3, 1.3}, 0.35)}));
    std::vector<int> inner;
    for (int i = 0; i < 8; ++i)
      inner.push_back(b.sphere({0.25 * i - 1, -1.2, 0.3}, 0.15));
    kids.push_back(b.intersect({b.unite(inner), b.box({-1.2, -1.3, 0.2}, {1.2, -1.1, 0.5})}));
    b.unite(kids);
    ir::Scene bvh = b.finish(-1, "union through a BVH");
    ir::buildBvhs(bvh);
    scenes.push_back(std::move(bvh));
  }
  {
    // A turned sponge: a box minus bars and a ball, all turned the same way
    // (rotations rounded to 6 digits, as OpenSCAD exports them), so the
    // bars' union gets its BVH in their frame (ir::Node::bvhFramed()).
    SceneBuilder b;
    const Affine turn = roundedAsOpenScad(ir::compose(rotationZ(40), Affine{{{1, 0, 0, 0}, {0, 0.8, -0.6, 0}, {0, 0.6, 0.8, 0}}}));
    std::vector<int> bars;
    for (int i = 0; i < 5; ++i)
      for (int axis = 0; axis < 3; ++axis) {
        ir::Vec3 lo{-1.3, -1.3, -1.3}, hi{1.3, 1.3, 1.3};
        const ir::Real c1 = -0.8 + 0.4 * i, c2 = 0.7 - 0.35 * i, h = 0.08 + 0.02 * (i % 3);
        lo[(axis + 1) % 3] = c1 - h, hi[(axis + 1) % 3] = c1 + h;
        lo[(axis + 2) % 3] = c2 - h, hi[(axis + 2) % 3] = c2 + h;
        bars.push_back(b.folded(b.box(lo, hi), turn));
      }
    bars.push_back(b.sphere(ir::applyPoint(turn, {0.9, 0.9, 0.9}), 0.5));
    int body = b.folded(b.box({-1, -1, -1}, {1, 1, 1}), turn);
    b.subtract({body, b.unite(bars)});
    ir::Scene turned = b.finish(-1, "turned sponge (BVH in a frame)");
    ir::buildBvhs(turned);
    scenes.push_back(std::move(turned));
  }
  {
    // The scene a union emitted as tables (compiler/jit/tables.h), pruned
    // for phi and hit: balls that overlap, touch and nest.
    SceneBuilder b;
    std::mt19937 rng(9);
    std::uniform_real_distribution<double> pos(-1.4, 1.4), rad(0.05, 0.3);
    std::vector<int> balls;
    for (int i = 0; i < 150; ++i)
      balls.push_back(b.sphere({pos(rng), pos(rng), pos(rng)}, rad(rng)));
    for (int i = 0; i < 6; ++i) // touching in a row, and one inside another
      balls.push_back(b.sphere({-1 + 0.4 * i, 0.2, 1.5}, 0.2));
    balls.push_back(b.sphere({0, 0, 0}, 0.5));
    balls.push_back(b.sphere({0.1, 0, 0}, 0.2));
    b.unite(balls);
    ir::Scene table = b.finish(-1, "150 balls (a table union at the root)");
    ir::buildBvhs(table);
    scenes.push_back(std::move(table));
  }
  {
    // Tables below the root, walked in windows: turned bars subtracted from
    // a turned box (a BVH in their frame), and boxes cut by a ball.
    SceneBuilder b;
    const int sponge = turnedSponge(b);
    std::vector<int> boxes;
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> pos(-1.6, 1.6), half(0.05, 0.25);
    for (int i = 0; i < 80; ++i) {
      ir::Vec3 c{pos(rng), pos(rng), pos(rng)};
      ir::Real h = half(rng);
      boxes.push_back(b.box({c[0] - h, c[1] - h, c[2] - h}, {c[0] + h, c[1] + h, c[2] + 2 * h}));
    }
    int cut = b.intersect({b.unite(boxes), b.sphere({0.3, 0, 0}, 1.7)});
    b.unite({sponge, cut});
    ir::Scene tables = b.finish(-1, "tables below the root (a turned sponge, boxes in a ball)");
    ir::buildBvhs(tables);
    scenes.push_back(std::move(tables));
  }
  {
    // Unions of 8 to 63 plain children: tables in the scalar entry points,
    // walked unrolled by the packets.
    SceneBuilder b;
    std::mt19937 rng(12);
    std::uniform_real_distribution<double> pos(-1.3, 1.3), rad(0.1, 0.45);
    std::vector<int> balls, boxes;
    for (int i = 0; i < 40; ++i)
      balls.push_back(b.sphere({pos(rng), pos(rng), pos(rng)}, rad(rng)));
    for (int i = 0; i < 12; ++i) {
      ir::Vec3 c{pos(rng), pos(rng), pos(rng)};
      ir::Real h = rad(rng) / 2;
      boxes.push_back(b.box({c[0] - h, c[1] - h, c[2] - h}, {c[0] + h, c[1] + h, c[2] + h}));
    }
    b.unite({b.unite(balls), b.intersect({b.unite(boxes), b.sphere({0, 0, 0}, 1.4)})});
    ir::Scene mid = b.finish(-1, "40 balls and 12 boxes (scalar tables, unrolled packets)");
    ir::buildBvhs(mid);
    scenes.push_back(std::move(mid));
  }
  {
    // The turned sponge alone: the root is the difference, so phi and hit
    // look for crossings only within the span of its first child (the turned
    // box, its spine leaf), far tighter than the root's world box.
    SceneBuilder b;
    turnedSponge(b);
    ir::Scene sponge = b.finish(-1, "a turned sponge at the root (windows in its box's span)");
    ir::buildBvhs(sponge);
    scenes.push_back(std::move(sponge));
  }
  {
    // A mixed table at the root: turned cylinders and frusta (a cone's
    // nappe between two planes) that overlap, nest, and meet end to end,
    // among balls, boxes, and leaves in frames of their own.
    SceneBuilder b;
    std::mt19937 rng(21);
    std::uniform_real_distribution<double> pos(-1.2, 1.2), rad(0.05, 0.25), turn(0, 180);
    std::vector<int> rods;
    auto turned = [&](int leaf, ir::Vec3 at) {
      const Affine m = ir::compose(translation(at[0], at[1], at[2]),
                                   ir::compose(rotationZ(turn(rng)), rotationX(turn(rng))));
      return b.folded(leaf, roundedAsOpenScad(m));
    };
    for (int i = 0; i < 120; ++i) {
      const double r = rad(rng), h = 2 * r + rad(rng) * 4;
      const ir::Vec3 at{pos(rng), pos(rng), pos(rng)};
      rods.push_back(turned(i % 2 ? b.frustum({0, 0, -h / 2}, h, r, r / 2) : b.cylinder({0, 0, -h / 2}, h, r), at));
    }
    for (int i = 0; i < 4; ++i) // end to end along z, and one inside another
      rods.push_back(b.cylinder({1.5, 0, -1 + 0.5 * i}, 0.5, 0.2));
    rods.push_back(b.cylinder({-1.5, 0, -0.5}, 1, 0.3));
    rods.push_back(b.frustum({-1.5, 0, -0.25}, 0.5, 0.2, 0.1));
    for (int i = 0; i < 30; ++i) { // and balls and turned boxes: a mixed table
      const double r = rad(rng);
      const ir::Vec3 at{pos(rng), pos(rng), pos(rng)};
      rods.push_back(i % 2 ? b.sphere(at, r) : turned(b.box({-r, -r, -r / 2}, {r, r, r / 2}), at));
    }
    for (int i = 0; i < 12; ++i) { // and leaves with their transforms kept: ellipsoids, an elliptic rod
      const double r = rad(rng);
      const Affine m = ir::compose(translation(pos(rng), pos(rng), pos(rng)),
                                   ir::compose(rotationZ(turn(rng)), scaling(1, 0.4 + 0.1 * (i % 5), 1.6)));
      rods.push_back(b.mapped(i % 3 ? b.sphere({0, 0, 0}, r) : b.cylinder({0, 0, -r}, 2 * r, r / 2), m));
    }
    b.unite(rods);
    ir::Scene table = b.finish(-1, "126 cylinders and frusta, 15 balls, 15 boxes, 12 mapped (a mixed table at the root)");
    ir::buildBvhs(table);
    scenes.push_back(std::move(table));
  }
  {
    // A table of rounds below the root, walked in windows: a plate with
    // 100 holes, upright and slanted (cylinders and frusta only).
    SceneBuilder b;
    std::vector<int> holes;
    for (int i = 0; i < 100; ++i) {
      const double x = -0.9 + 0.2 * (i % 10), y = -0.9 + 0.2 * (i / 10), r = 0.04 + 0.005 * (i % 7);
      const int hole = i % 3 ? b.cylinder({0, 0, -0.5}, 1, r) : b.frustum({0, 0, -0.5}, 1, 2 * r, r);
      holes.push_back(b.folded(hole, roundedAsOpenScad(ir::compose(translation(x, y, 0), rotationX(10 * (i % 4))))));
    }
    b.subtract({b.box({-1, -1, -0.2}, {1, 1, 0.2}), b.unite(holes)});
    ir::Scene plate = b.finish(-1, "a plate with 100 holes (a table of rounds below the root)");
    ir::buildBvhs(plate);
    scenes.push_back(std::move(plate));
  }
  return scenes;
}

struct TestRay {
  double o[3], d[3];
};

// Rays from a box around the scene towards points near its middle, so most
// of them meet something; directions are not unit length (t is in |d|).
inline std::vector<TestRay> randomRays(int count, unsigned seed, double reach = 6) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<TestRay> rays;
  for (int i = 0; i < count; ++i) {
    TestRay r;
    double target[3];
    for (int k = 0; k < 3; ++k) {
      r.o[k] = reach * u(rng);
      target[k] = 1.5 * u(rng);
    }
    double scale = 0.5 + 1.5 * (u(rng) + 1) / 2;
    for (int k = 0; k < 3; ++k)
      r.d[k] = (target[k] - r.o[k]) * scale / 6;
    rays.push_back(r);
  }
  return rays;
}

} // namespace csgc::test
