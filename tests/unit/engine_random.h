// engine_random.h: seeded random scenes and rays for the property tests.
#pragma once

#include "engine_expect.h"

#include <random>

namespace csgc::test {

struct RandomSceneOptions {
  Vec3 shift{0, 0, 0};  // added to every leaf (translation invariance)
  bool swapped = false; // children of unions and intersections reversed
};

// 3 to 7 leaves of every kind (spheres, boxes, rotated boxes, capped
// cylinders, frustums, mapped ellipsoids) in [-3, 3]^3, joined by a random
// tree of unions, intersections and differences. The same seed draws the
// same scene whatever the options.
inline ir::Scene randomScene(uint32_t seed, const RandomSceneOptions &opt = {}) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-3, 3), size(0.5, 2.5), angle(0, 360);
  std::uniform_int_distribution<int> kindOf(0, 5), countOf(3, 7);
  SceneBuilder b;
  const Vec3 &v = opt.shift;
  auto p3 = [&]() { return Vec3{pos(rng), pos(rng), pos(rng)}; };
  std::vector<int> pool;
  const int count = countOf(rng);
  for (int i = 0; i < count; ++i) {
    Vec3 c = p3();
    Vec3 cs{c[0] + v[0], c[1] + v[1], c[2] + v[2]};
    switch (kindOf(rng)) {
    case 0: pool.push_back(b.sphere(cs, size(rng))); break;
    case 1: {
      Real sx = size(rng), sy = size(rng), sz = size(rng);
      pool.push_back(b.box(cs, {cs[0] + sx, cs[1] + sy, cs[2] + sz}));
      break;
    }
    case 2: {
      Real s = size(rng), a = angle(rng);
      int n = b.box({-s / 2, -s / 2, -s / 2}, {s / 2, s / 2, s / 2});
      pool.push_back(b.folded(n, ir::compose(translation(cs[0], cs[1], cs[2]), rotationZ(a))));
      break;
    }
    case 3: {
      Real h = size(rng), r = size(rng) / 2;
      pool.push_back(b.cylinder(cs, h, r));
      break;
    }
    case 4: {
      Real h = size(rng), r1 = size(rng) / 2;
      pool.push_back(b.frustum(cs, h, r1, r1 * 0.4));
      break;
    }
    default: {
      Real sx = size(rng) / 2, sy = size(rng) / 2, sz = size(rng) / 2, a = angle(rng);
      int n = b.sphere({0, 0, 0}, 1);
      pool.push_back(b.mapped(n, ir::compose(translation(cs[0], cs[1], cs[2]),
                                             ir::compose(rotationZ(a), scaling(sx, sy, sz)))));
      break;
    }
    }
  }
  std::uniform_int_distribution<int> opOf(0, 5);
  while (pool.size() > 1) {
    std::uniform_int_distribution<size_t> pick(0, pool.size() - 1);
    size_t i = pick(rng);
    int x = pool[i];
    pool.erase(pool.begin() + static_cast<long>(i));
    std::uniform_int_distribution<size_t> pick2(0, pool.size() - 1);
    size_t j = pick2(rng);
    int y = pool[j];
    pool.erase(pool.begin() + static_cast<long>(j));
    int op = opOf(rng); // unions are the most common, as in real models
    std::vector<int> kids = opt.swapped && op != 5 ? std::vector<int>{y, x} : std::vector<int>{x, y};
    pool.push_back(op <= 2 ? b.unite(kids) : op <= 3 ? b.intersect(kids) : op == 4 ? b.unite(kids) : b.subtract(kids));
  }
  return b.finish(pool[0], "random" + std::to_string(seed));
}

// A unit-direction ray from a sphere of radius 10 towards a point in [-3, 3]^3.
template <class T> struct RandomRay {
  T o[3], d[3];
};
template <class T> RandomRay<T> randomRay(std::mt19937 &rng) {
  std::normal_distribution<double> g(0, 1);
  std::uniform_real_distribution<double> u(-3, 3);
  Real w[3] = {g(rng), g(rng), g(rng)};
  Real wl = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  Real target[3] = {u(rng), u(rng), u(rng)};
  RandomRay<T> r;
  Real dir[3];
  for (int k = 0; k < 3; ++k) {
    r.o[k] = static_cast<T>(10 * w[k] / wl);
    dir[k] = target[k] - static_cast<Real>(r.o[k]);
  }
  Real dl = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
  for (int k = 0; k < 3; ++k)
    r.d[k] = static_cast<T>(dir[k] / dl);
  return r;
}

// Whether a ray's answer is well-conditioned: every crossing meets its
// surface at more than a grazing angle, and crossings (and the origin) are
// apart by more than 1e-3 of the extent. Near-tangent rays are kept out of
// error figures (NUMERICS.md, "Measuring error") and only checked for
// no NaN and sorted output.
template <class T> bool wellConditioned(const Answer<T> &a, const T d[3], T extent) {
  T prev = 0;
  for (const Crossing<T> &c : a.crossings) {
    T nd = c.normal[0] * d[0] + c.normal[1] * d[1] + c.normal[2] * d[2];
    if (std::fabs(nd) < T(0.05) || c.t - prev < T(1e-3) * extent)
      return false;
    prev = c.t;
  }
  return true;
}

} // namespace csgc::test
