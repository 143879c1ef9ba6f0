// engine_props.cpp: seeded property tests on random hand-built scenes, on
// every backend in both precisions, against the long double reference.
#include "engine_random.h"

#include <algorithm>
#include <cstdio>
#include <map>

using namespace csgc;
using namespace csgc::test;

namespace {

using LD = long double;
constexpr int kScenes = 24;
constexpr int kRays = 150;

// The stated error bound of a crossing: K epsilon(T) max(|t|, extent, |o|)
// with K = 64 (measured errors are far smaller; see the figures test).
template <class T> LD bound(T t, T extent) {
  return 64 * static_cast<LD>(std::numeric_limits<T>::epsilon()) *
         std::max<LD>({std::fabs(static_cast<LD>(t)), static_cast<LD>(extent), LD(10)});
}

template <class T> Answer<LD> reference(const Interpreter<LD> &ref, const RandomRay<T> &r, T tmin = 0) {
  LD o[3], d[3];
  for (int k = 0; k < 3; ++k) {
    o[k] = r.o[k];
    d[k] = r.d[k];
  }
  return askReference(ref, o, d, static_cast<LD>(tmin));
}

// Each scene's engines, compiled once and shared by the test cases below:
// LLVM compiling the JIT's entry points at -O3 is most of their time.
const Engines &enginesOf(const ir::Scene &scene) {
  static std::map<std::string, Engines> compiled;
  const std::string key = ir::dump(scene);
  auto it = compiled.find(key);
  if (it == compiled.end())
    it = compiled.emplace(key, makeEngines(scene)).first;
  return it->second;
}

} // namespace

TEST_CASE("properties: engines agree with the reference on well-conditioned rays", "[engine][props]") {
  for (uint32_t seed = 1; seed <= kScenes; ++seed) {
    ir::Scene scene = randomScene(seed);
    Interpreter<LD> ref(scene);
    INFO("seed " << seed);
    forEachEngine(enginesOf(scene), [&](const std::string &, const csgc_scene &s, auto zero) {
      using T = decltype(zero);
      const T extent = static_cast<T>(s.extent);
      std::mt19937 rng(1000 + seed);
      int compared = 0, bad = 0;
      for (int i = 0; i < kRays; ++i) {
        RandomRay<T> r = randomRay<T>(rng);
        Answer<T> a = query<T>(s, r.o, r.d, T(0), i);
        Answer<LD> want = reference(ref, r);
        LD dl[3] = {r.d[0], r.d[1], r.d[2]};
        if (!wellConditioned(a, r.d, extent) || !wellConditioned(want, dl, LD(extent)))
          continue;
        ++compared;
        bool ok = a.crossings.size() == want.crossings.size();
        for (size_t k = 0; ok && k < a.crossings.size(); ++k)
          ok = std::fabs(a.crossings[k].t - want.crossings[k].t) <= bound(a.crossings[k].t, extent) &&
               a.crossings[k].leaf == want.crossings[k].leaf &&
               a.crossings[k].entering == want.crossings[k].entering;
        bad += !ok;
      }
      CHECK(bad == 0);
      CHECK(compared >= kRays / 2); // the filter must not make the test vacuous
    });
  }
}

TEST_CASE("properties: every crossing lies on the surface of its leaf", "[engine][props]") {
  for (uint32_t seed = 1; seed <= kScenes; ++seed) {
    ir::Scene scene = randomScene(seed);
    // One scene per leaf, rooted at that leaf's node.
    std::vector<std::unique_ptr<Interpreter<LD>>> alone(scene.leaves.size());
    for (size_t n = 0; n < scene.nodes.size(); ++n)
      if (scene.nodes[n].kind == ir::NodeKind::Leaf) {
        ir::Scene one = scene;
        one.root = static_cast<int>(n);
        alone[scene.nodes[n].leaf] = std::make_unique<Interpreter<LD>>(one);
      }
    INFO("seed " << seed);
    forEachEngine(enginesOf(scene), [&](const std::string &, const csgc_scene &s, auto zero) {
      using T = decltype(zero);
      const T extent = static_cast<T>(s.extent);
      std::mt19937 rng(2000 + seed);
      int bad = 0;
      for (int i = 0; i < kRays; ++i) {
        RandomRay<T> r = randomRay<T>(rng);
        Answer<T> a = query<T>(s, r.o, r.d, T(0), i);
        if (!wellConditioned(a, r.d, extent))
          continue;
        for (const Crossing<T> &c : a.crossings) {
          REQUIRE(c.leaf >= 0);
          REQUIRE(c.leaf < static_cast<int>(alone.size()));
          std::vector<kernels::Span<LD>> sp = alone[c.leaf]->spans(
              std::array<LD, 3>{LD(r.o[0]), LD(r.o[1]), LD(r.o[2])}.data(),
              std::array<LD, 3>{LD(r.d[0]), LD(r.d[1]), LD(r.d[2])}.data());
          bool onIt = false;
          for (const auto &x : sp)
            onIt = onIt || std::fabs(x.t0 - c.t) <= bound(c.t, extent) || std::fabs(x.t1 - c.t) <= bound(c.t, extent);
          bad += !onIt;
        }
      }
      CHECK(bad == 0);
    });
  }
}

TEST_CASE("properties: translation invariance and commutativity", "[engine][props]") {
  const Vec3 shift{0.5, -0.25, 1};
  for (uint32_t seed = 1; seed <= kScenes; ++seed) {
    ir::Scene base = randomScene(seed);
    ir::Scene moved = randomScene(seed, {shift, false});
    ir::Scene swapped = randomScene(seed, {{0, 0, 0}, true});
    INFO("seed " << seed);
    const Engines &b0s = enginesOf(base);
    Engines b1s = makeEngines(moved), b2s = makeEngines(swapped);
    for (size_t e = 0; e < b0s.size(); ++e) {
      const std::unique_ptr<Backend> &b0 = b0s[e].second, &b1 = b1s[e].second, &b2 = b2s[e].second;
      INFO("backend " << b0s[e].first);
      std::mt19937 rng(3000 + seed);
      const double extent = base.extent;
      int bad = 0, notCommuting = 0;
      for (int i = 0; i < kRays; ++i) {
        RandomRay<double> r = randomRay<double>(rng);
        Answer<double> a = query<double>(b0->table(), r.o, r.d);
        double om[3] = {r.o[0] + 0.5, r.o[1] - 0.25, r.o[2] + 1};
        Answer<double> m = query<double>(b1->table(), om, r.d);
        Answer<double> w = query<double>(b2->table(), r.o, r.d);
        // Swapping children changes no t value at all (max/min and merges
        // are symmetric).
        notCommuting += a.t != w.t;
        if (!wellConditioned(a, r.d, extent) || !wellConditioned(m, r.d, extent))
          continue;
        bad += std::isinf(a.t) != std::isinf(m.t) ||
               (!std::isinf(a.t) && std::fabs(a.t - m.t) > static_cast<double>(bound(a.t, extent)));
      }
      CHECK(bad == 0);
      CHECK(notCommuting == 0);
    }
  }
}

TEST_CASE("properties: phi along the ray drops by the distance travelled", "[engine][props]") {
  int tried = 0;
  for (uint32_t seed = 1; seed <= kScenes; ++seed) {
    ir::Scene scene = randomScene(seed);
    INFO("seed " << seed);
    forEachEngine(enginesOf(scene), [&](const std::string &, const csgc_scene &s, auto zero) {
      using T = decltype(zero);
      const T extent = static_cast<T>(s.extent);
      std::mt19937 rng(4000 + seed);
      int bad = 0;
      for (int i = 0; i < kRays; ++i) {
        RandomRay<T> r = randomRay<T>(rng);
        Answer<T> a = query<T>(s, r.o, r.d);
        if (std::isinf(a.t) || !wellConditioned(a, r.d, extent))
          continue;
        ++tried;
        // phi(p + s v) = phi(p) - s for 0 <= s < phi(p).
        const T step = a.t / 2;
        T p[3] = {r.o[0] + step * r.d[0], r.o[1] + step * r.d[1], r.o[2] + step * r.d[2]};
        Answer<T> b = query<T>(s, p, r.d);
        const bool off = std::fabs(b.t - (a.t - step)) > static_cast<T>(bound(a.t, extent));
        if (off && bad == 0) {
          INFO("ray " << i << " phi " << a.t << " from the midpoint " << b.t << " crossings " << a.crossings.size()
                      << " / " << b.crossings.size());
          CHECK_FALSE(off);
        }
        bad += off;
      }
      CHECK(bad == 0);
    });
  }
  CHECK(tried > kScenes * kRays / 4);
}

TEST_CASE("properties: near-tangent and random rays never give NaN or unsorted output", "[engine][props]") {
  for (uint32_t seed = 1; seed <= kScenes; ++seed) {
    ir::Scene scene = randomScene(seed);
    forEachEngine(enginesOf(scene), [&](const std::string &, const csgc_scene &s, auto zero) {
      using T = decltype(zero);
      std::mt19937 rng(5000 + seed);
      for (int i = 0; i < 40; ++i) {
        RandomRay<T> r = randomRay<T>(rng);
        Answer<T> a = query<T>(s, r.o, r.d, T(0), i);
        // Re-shoot from each crossing, the way a renderer's secondary rays do.
        for (const Crossing<T> &c : a.crossings) {
          T p[3] = {r.o[0] + c.t * r.d[0], r.o[1] + c.t * r.d[1], r.o[2] + c.t * r.d[2]};
          query<T>(s, p, r.d, T(0), i + 1);
          T tangent[3] = {c.normal[1] - c.normal[2], c.normal[2] - c.normal[0], c.normal[0] - c.normal[1]};
          if (tangent[0] != 0 || tangent[1] != 0 || tangent[2] != 0)
            query<T>(s, p, tangent, T(0), i + 2);
        }
      }
    });
  }
}

// Run with `csgc_tests "[.figures]"`: the f64 (and f32) error against the
// long double reference on random scenes, relative to the extent.
TEST_CASE("figures: error against the reference", "[.figures]") {
  std::vector<double> e64, e32;
  int rays = 0, kept = 0;
  for (uint32_t seed = 1; seed <= 200; ++seed) {
    ir::Scene scene = randomScene(seed);
    Interpreter<LD> ref(scene);
    Interpreter<double> f64(scene);
    Interpreter<float> f32(scene);
    const LD extent = scene.extent;
    std::mt19937 rng(9000 + seed);
    for (int i = 0; i < 500; ++i, ++rays) {
      RandomRay<float> r = randomRay<float>(rng); // float inputs: exact in all three
      double od[3] = {r.o[0], r.o[1], r.o[2]}, dd[3] = {r.d[0], r.d[1], r.d[2]};
      Answer<LD> want = reference(ref, r);
      LD dl[3] = {r.d[0], r.d[1], r.d[2]};
      if (std::isinf(want.t) || !wellConditioned(want, dl, extent))
        continue;
      RayHit<double> h64 = f64.hit(od, dd, 0);
      RayHit<float> h32 = f32.hit(r.o, r.d, 0);
      if (h64.leaf != want.leaf || h32.leaf != want.leaf)
        continue;
      ++kept;
      e64.push_back(static_cast<double>(std::fabs(h64.t - want.t) / extent));
      e32.push_back(static_cast<double>(std::fabs(h32.t - want.t) / extent));
    }
  }
  REQUIRE(!e64.empty());
  auto report = [](const char *what, std::vector<double> &e) {
    std::sort(e.begin(), e.end());
    std::printf("%s error / extent: median %.3g, p99 %.3g, max %.3g (%zu rays)\n", what, e[e.size() / 2],
                e[e.size() * 99 / 100], e.back(), e.size());
  };
  std::printf("random scenes: 200, rays %d, well-conditioned hits compared %d\n", rays, kept);
  report("f64", e64);
  report("f32", e32);
}
