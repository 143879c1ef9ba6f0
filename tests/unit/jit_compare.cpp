// jit_compare.cpp: the JIT against the reference interpreter on random rays.
//
// Both run the same kernels in the same order, so with FMA off the f64 JIT
// must match the f64 interpreter to a few ulps (in practice bit for bit);
// f32 and the FMA mode are held to the engine tolerance instead.
#include "compiler/interp/interp_backend.h"
#include "compiler/jit/jit.h"
#include "compiler/jit/tables.h"
#include "compiler/pipeline/pipeline.h"
#include "jit_scenes.h"
#include "runtime/kernels/kernels.h"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <chrono>
#include <cstring>
#include <filesystem>

#include <cmath>
#include <iomanip>
#include <random>
#include <sstream>
#include <limits>
#include <thread>

using namespace csgc;
using namespace csgc::test;

namespace {

template <class T> bool withinUlps(T a, T b, int ulps) {
  if (std::isinf(a) || std::isinf(b))
    return a == b;
  T scale = std::max({std::fabs(a), std::fabs(b), std::numeric_limits<T>::min()});
  return std::fabs(a - b) <= ulps * std::numeric_limits<T>::epsilon() * scale;
}

template <class T> struct Api;
template <> struct Api<double> {
  using Hit = csgc_hit_f64;
  using Cross = csgc_crossing_f64;
  static double phi(const csgc_scene &s, const double *o, const double *d, double tmin) {
    return s.phi_f64(s.self, o, d, tmin);
  }
  static int32_t hit(const csgc_scene &s, const double *o, const double *d, double tmin, Hit *h) {
    return s.hit_f64(s.self, o, d, tmin, h);
  }
  static int32_t cross(const csgc_scene &s, const double *o, const double *d, double tmin, Cross *c, int32_t n) {
    return s.crossings_f64(s.self, o, d, tmin, c, n);
  }
};
template <> struct Api<float> {
  using Hit = csgc_hit_f32;
  using Cross = csgc_crossing_f32;
  static float phi(const csgc_scene &s, const float *o, const float *d, float tmin) {
    return s.phi_f32(s.self, o, d, tmin);
  }
  static int32_t hit(const csgc_scene &s, const float *o, const float *d, float tmin, Hit *h) {
    return s.hit_f32(s.self, o, d, tmin, h);
  }
  static int32_t cross(const csgc_scene &s, const float *o, const float *d, float tmin, Cross *c, int32_t n) {
    return s.crossings_f32(s.self, o, d, tmin, c, n);
  }
};

// Packets like a camera's or a light's: lines from near one point towards
// near another, `lanes` of them per packet, a zero direction component in
// one lane now and then; `inside` starts some packets within `spread` of
// the middle, among the children.
std::vector<TestRay> coherentPackets(int packets, int lanes, unsigned seed, double reach, double spread) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1, 1);
  std::vector<TestRay> rays;
  for (int p = 0; p < packets; ++p) {
    double o[3], aim[3];
    for (int k = 0; k < 3; ++k) {
      o[k] = p % 3 == 0 ? spread * unit(rng) : reach * unit(rng);
      aim[k] = spread * unit(rng) - o[k];
    }
    const double wobble = p % 2 ? 0.01 : 0.1;
    for (int l = 0; l < lanes; ++l) {
      TestRay r;
      for (int k = 0; k < 3; ++k) {
        r.o[k] = o[k] + 1e-3 * unit(rng);
        r.d[k] = aim[k] + wobble * unit(rng);
      }
      if (l == p % lanes && p % 4 == 1)
        r.d[p % 3] = 0;
      rays.push_back(r);
    }
  }
  return rays;
}

// Compares every scalar answer of two tables on the rays; `ulps` < 0 means
// "within the engine tolerance" rather than a number of ulps. Returns how
// many rays hit, so callers can check the rays were not all misses.
template <class T>
int compareTables(const csgc_scene &ref, const csgc_scene &jit, const std::vector<TestRay> &rays, int ulps) {
  using A = Api<T>;
  const T extent = static_cast<T>(ref.extent);
  auto same = [&](T a, T b) {
    if (ulps >= 0)
      return withinUlps(a, b, ulps);
    if (std::isinf(a) || std::isinf(b))
      return a == b;
    return std::fabs(a - b) <= 64 * kernels::tolerance(std::max(std::fabs(a), std::fabs(b)), extent);
  };
  int hits = 0;
  std::vector<typename A::Cross> cr(ref.max_crossings + 1), cj(jit.max_crossings + 1);
  for (size_t i = 0; i < rays.size(); ++i) {
    T o[3], d[3];
    for (int k = 0; k < 3; ++k) {
      o[k] = static_cast<T>(rays[i].o[k]);
      d[k] = static_cast<T>(rays[i].d[k]);
    }
    for (T tmin : {T(0), T(0.75)}) {
      INFO("ray " << i << " tmin " << tmin);
      T pr = A::phi(ref, o, d, tmin), pj = A::phi(jit, o, d, tmin);
      INFO(std::setprecision(17) << "phi interp " << pr << " jit " << pj);
      CHECK(same(pr, pj));
      typename A::Hit hr{}, hj{};
      int32_t gr = A::hit(ref, o, d, tmin, &hr), gj = A::hit(jit, o, d, tmin, &hj);
      CHECK(gr == gj);
      INFO(std::setprecision(17) << "interp t " << hr.t << " leaf " << hr.leaf << " n " << hr.normal[0] << " " << hr.normal[1] << " "
                       << hr.normal[2] << "; jit t " << hj.t << " leaf " << hj.leaf << " n " << hj.normal[0]
                       << " " << hj.normal[1] << " " << hj.normal[2]);
      if (gr && gj) {
        ++hits;
        CHECK(same(hr.t, hj.t));
        CHECK(hr.leaf == hj.leaf);
        for (int k = 0; k < 3; ++k)
          CHECK(std::fabs(hr.normal[k] - hj.normal[k]) <= (ulps >= 0 ? T(1e-12) : T(1e-3)));
      } else {
        CHECK(hj.leaf == -1);
      }
      int32_t nr = A::cross(ref, o, d, tmin, cr.data(), static_cast<int32_t>(cr.size()));
      int32_t nj = A::cross(jit, o, d, tmin, cj.data(), static_cast<int32_t>(cj.size()));
      REQUIRE(nr == nj);
      for (int32_t c = 0; c < nj; ++c) {
        INFO(std::setprecision(17) << "crossing " << c << " interp " << cr[c].t << " leaf " << cr[c].leaf << " jit " << cj[c].t << " leaf "
                         << cj[c].leaf);
        CHECK(same(cr[c].t, cj[c].t));
        CHECK(cr[c].leaf == cj[c].leaf);
        CHECK(cr[c].entering == cj[c].entering);
      }
    }
  }
  return hits;
}

// The JIT of each shared test scene with the default options, compiled
// once for the test cases below that take it as it is: LLVM's time at -O3
// is most of theirs. Entry points still compile on their first call.
const Backend &defaultJit(size_t i) {
  static const std::vector<ir::Scene> scenes = jitTestScenes();
  static std::vector<std::unique_ptr<Backend>> compiled(scenes.size());
  REQUIRE(i < scenes.size());
  if (!compiled[i]) {
    std::string error;
    compiled[i] = jit::compileScene(scenes[i], {}, &error);
    INFO(error);
    REQUIRE(compiled[i]);
  }
  return *compiled[i];
}

} // namespace

TEST_CASE("jit: f64 equals the interpreter to a few ulps on random rays", "[jit]") {
  std::vector<TestRay> rays = randomRays(300, 7);
  const std::vector<ir::Scene> scenes = jitTestScenes();
  for (size_t i = 0; i < scenes.size(); ++i) {
    const ir::Scene &scene = scenes[i];
    INFO("scene " << scene.name);
    const Backend *jit = &defaultJit(i);
    auto ref = makeInterpreterBackend(scene);
    int hits = compareTables<double>(ref->table(), jit->table(), rays, 4);
    CHECK(hits > 100); // the rays really exercise the scene
    CHECK(hits < 2 * static_cast<int>(rays.size()));
  }
}

TEST_CASE("jit: the shared scenes include a BVH built in its children's frame", "[jit]") {
  // (So the comparisons above and below walk frame boxes in both engines.)
  const ir::Scene scene = jitTestScenes()[4];
  int framed = 0;
  for (const ir::Node &n : scene.nodes)
    framed += n.bvhFramed();
  CHECK(framed == 1);
}

TEST_CASE("jit: f32 agrees with the interpreter", "[jit]") {
  std::vector<TestRay> rays = randomRays(200, 11);
  const std::vector<ir::Scene> scenes = jitTestScenes();
  for (size_t i = 0; i < scenes.size(); ++i) {
    const ir::Scene &scene = scenes[i];
    INFO("scene " << scene.name);
    const Backend *jit = &defaultJit(i);
    auto ref = makeInterpreterBackend(scene);
    CHECK(compareTables<float>(ref->table(), jit->table(), rays, 4) > 50);
  }
}

TEST_CASE("jit: FMA mode and lower optimization levels agree within the tolerance", "[jit]") {
  std::vector<TestRay> rays = randomRays(100, 13);
  const ir::Scene scene = jitTestScenes()[1];
  auto ref = makeInterpreterBackend(scene);
  for (auto [fma, level] : {std::pair{true, 3}, std::pair{false, 0}, std::pair{false, 1}}) {
    INFO("fma " << fma << " O" << level);
    jit::JitOptions opt;
    opt.fma = fma;
    opt.optLevel = level;
    std::string error;
    auto jit = jit::compileScene(scene, opt, &error);
    INFO(error);
    REQUIRE(jit);
    compareTables<double>(ref->table(), jit->table(), rays, fma ? -1 : 4);
    compareTables<float>(ref->table(), jit->table(), rays, -1);
  }
}

TEST_CASE("jit: tiered backends answer exactly as the optimized code, before and after the tier-up", "[jit]") {
  // -O0 and -O3 builds compute the same IEEE operations (no fast-math), so
  // the answers do not change when the optimized build takes over; nor
  // where tier-0 code calls csgc's own table walks (host_kernels.h) and the
  // optimized code its own copy (a union through a BVH, unrolled; tables at
  // the root; tables below it).
  std::vector<TestRay> rays = randomRays(200, 23);
  const size_t which = GENERATE(3, 5, 6, 8);
  INFO("scene " << which);
  const ir::Scene scene = jitTestScenes()[which];
  std::string error;
  auto full = jit::compileScene(scene, {}, &error);
  REQUIRE(full);
  jit::JitOptions opt;
  opt.tiered = true;
  auto tiered = jit::compileScene(scene, opt, &error);
  INFO(error);
  REQUIRE(tiered);
  const csgc_scene &a = full->table(), &b = tiered->table();
  int mismatches = 0, hits = 0;
  // Round after round: tier 0 first, then (past 100,000 calls of each entry)
  // while the optimized builds compile on their threads, and after.
  int rounds = 0, after = 0;
  auto start = std::chrono::steady_clock::now();
  while (after < 20 && std::chrono::steady_clock::now() - start < std::chrono::seconds(60)) {
    ++rounds;
    if (jit::tierUpsDone(*tiered) == 3) // phi's and hit's in f64, phi's in f32
      ++after;
    for (const TestRay &r : rays) {
      double t = a.phi_f64(a.self, r.o, r.d, 0), u = b.phi_f64(b.self, r.o, r.d, 0);
      mismatches += !(t == u || (std::isnan(t) && std::isnan(u)));
      const float of[3] = {float(r.o[0]), float(r.o[1]), float(r.o[2])};
      const float df[3] = {float(r.d[0]), float(r.d[1]), float(r.d[2])};
      mismatches += !(a.phi_f32(a.self, of, df, 0) == b.phi_f32(b.self, of, df, 0));
      hits += std::isfinite(t);
      csgc_hit_f64 ha{}, hb{};
      a.hit_f64(a.self, r.o, r.d, 0, &ha);
      b.hit_f64(b.self, r.o, r.d, 0, &hb);
      mismatches += !(ha.t == hb.t) || ha.leaf != hb.leaf || ha.normal[0] != hb.normal[0] ||
                    ha.normal[1] != hb.normal[1] || ha.normal[2] != hb.normal[2];
    }
  }
  CHECK(after == 20); // the optimized builds took over
  CHECK(rounds * rays.size() > 100000);
  CHECK(mismatches == 0);
  CHECK(hits > 100);
}

TEST_CASE("jit: tiered packets tier up at once when the rays still expected would outlast the optimized build", "[jit]") {
  // JitOptions::expectedPacketRays: with far more rays to come than the
  // optimized build is worth, the first timed call (one in 64 per thread)
  // starts it; with no more rays expected than the 128 calls below trace,
  // nothing starts in them (they take far less than the build).
  const ir::Scene scene = jitTestScenes()[0];
  std::string error;
  const int V = jit::packetWidths({}, &error).f32;
  REQUIRE(V > 0);
  std::vector<TestRay> rays = coherentPackets(1, V, 31, 4, 1);
  std::vector<float> rf(6 * V), out(V);
  for (int l = 0; l < V; ++l)
    for (int k = 0; k < 3; ++k) {
      rf[k * V + l] = static_cast<float>(rays[l].o[k]);
      rf[(3 + k) * V + l] = static_cast<float>(rays[l].d[k]);
    }
  for (const uint64_t expected : {uint64_t(1) << 50, uint64_t(128 * V)}) {
    INFO("expected rays " << expected);
    jit::JitOptions opt;
    opt.tiered = true;
    opt.expectedPacketRays = expected;
    auto tiered = jit::compileScene(scene, opt, &error);
    REQUIRE(tiered);
    const csgc_scene &t = tiered->table();
    REQUIRE(t.packet_width_f32 == V);
    for (int call = 0; call < 128; ++call)
      t.phi_packet_f32(t.self, rf.data(), 0, out.data());
    CHECK(jit::tierUpsStarted(*tiered) == (expected > uint64_t(128 * V) ? 1 : 0));
  }
}

TEST_CASE("jit: tiered packets answer exactly as the optimized ones, and tier up once they ran for longer than they took to compile", "[jit]") {
  // Tier-0 packets (-O0, calling csgc's own table walks) against optimized
  // ones, bit for bit, on scenes with a BVH union, tables at the root and
  // below it; on the first scene also while and after the packets tier up,
  // which they do once they ran for six times as long as their -O0 build
  // took (the optimized build's expected time), not before (a short render
  // never waits for an -O3 build it would not use).
  const size_t which = GENERATE(0, 3, 5, 6, 8);
  INFO("scene " << which);
  const ir::Scene scene = jitTestScenes()[which];
  std::string error;
  auto full = jit::compileScene(scene, {}, &error);
  REQUIRE(full);
  jit::JitOptions opt;
  opt.tiered = true;
  auto tiered = jit::compileScene(scene, opt, &error);
  INFO(error);
  REQUIRE(tiered);
  const csgc_scene &a = full->table(), &b = tiered->table();
  const int V = a.packet_width_f32, W = a.packet_width_f64;
  REQUIRE(b.packet_width_f32 == V);
  // (Random rays go lane by lane through a table at the root; coherent
  // packets walk it for all lanes.)
  std::vector<TestRay> rays = randomRays(16 * V, 29);
  for (const TestRay &r : coherentPackets(16, V, 31, 4, 1))
    rays.push_back(r);
  const size_t packets = rays.size() / V;
  std::vector<float> rf(6 * rays.size());
  std::vector<double> rd(6 * rays.size());
  for (size_t p = 0; p < packets; ++p)
    for (int l = 0; l < V; ++l)
      for (int k = 0; k < 3; ++k) {
        const TestRay &r = rays[p * V + l];
        rf[6 * V * p + k * V + l] = static_cast<float>(r.o[k]);
        rf[6 * V * p + (3 + k) * V + l] = static_cast<float>(r.d[k]);
        if (l < W) {
          rd[6 * W * p + k * W + l] = r.o[k];
          rd[6 * W * p + (3 + k) * W + l] = r.d[k];
        }
      }
  int mismatches = 0, hits = 0;
  std::chrono::steady_clock::duration inTiered{}; // time in the tiered backend's f32 packets
  auto round = [&](bool f64) {
    std::vector<float> ta(V), tb(V), ha(4 * V), hb(4 * V);
    std::vector<int32_t> la(V), lb(V);
    for (size_t p = 0; p < packets; ++p) {
      const float *r = &rf[6 * V * p];
      a.phi_packet_f32(a.self, r, 0, ta.data());
      a.hit_packet_f32(a.self, r, 0, ha.data(), la.data());
      const auto start = std::chrono::steady_clock::now();
      b.phi_packet_f32(b.self, r, 0, tb.data());
      b.hit_packet_f32(b.self, r, 0, hb.data(), lb.data());
      inTiered += std::chrono::steady_clock::now() - start;
      for (int l = 0; l < V; ++l)
        hits += std::isfinite(ta[l]);
      mismatches += std::memcmp(ta.data(), tb.data(), V * sizeof(float)) != 0 ||
                    std::memcmp(ha.data(), hb.data(), 4 * V * sizeof(float)) != 0 || la != lb;
      if (!f64)
        continue;
      std::vector<double> da(W), db(W), ea(4 * W), eb(4 * W);
      std::vector<int32_t> ka(W), kb(W);
      const double *q = &rd[6 * W * p];
      a.phi_packet_f64(a.self, q, 0, da.data());
      b.phi_packet_f64(b.self, q, 0, db.data());
      a.hit_packet_f64(a.self, q, 0, ea.data(), ka.data());
      b.hit_packet_f64(b.self, q, 0, eb.data(), kb.data());
      mismatches += da != db || std::memcmp(ea.data(), eb.data(), 4 * W * sizeof(double)) != 0 || ka != kb;
    }
  };
  // The first call builds the tier-0 packets: the time it takes is theirs.
  const auto compiling = std::chrono::steady_clock::now();
  std::vector<float> first(V);
  b.phi_packet_f32(b.self, rf.data(), 0, first.data());
  const auto compiled = std::chrono::steady_clock::now() - compiling;
  round(true);
  CHECK(mismatches == 0);
  CHECK(hits > static_cast<int>(rays.size()) / 8);
  if (which != 0)
    return;
  // In f32 only (the f64 packets keep their own time): no tier-up for the
  // first compile time (the start is due after six: calls are timed by
  // sampling, so allow for a slow sampled call), one by forty.
  while (inTiered < compiled)
    round(false);
  CHECK(jit::tierUpsStarted(*tiered) == 0);
  while (jit::tierUpsStarted(*tiered) == 0 && inTiered < 40 * compiled)
    round(false);
  INFO("tier-0 packets compiled in " << std::chrono::duration<double>(compiled).count() << " s, ran "
                                     << std::chrono::duration<double>(inTiered).count() << " s");
  CHECK(jit::tierUpsStarted(*tiered) == 1);
  const auto start = std::chrono::steady_clock::now();
  int after = 0;
  while (after < 20 && std::chrono::steady_clock::now() - start < std::chrono::seconds(120)) {
    after += jit::tierUpsDone(*tiered) == 1;
    round(false);
  }
  CHECK(after == 20); // the optimized packets took over
  CHECK(jit::tierUpsStarted(*tiered) == 1); // and nothing else tiered up
  CHECK(mismatches == 0);
  CHECK(jit::fallbacksUsed(*tiered) == 0);
}

namespace {

// Packets (box masks and vectorized leaves, then per-lane booleans) must give
// exactly the scalar entry points' answers, lane by lane.
// Packets of `rays` (V = the f32 width per packet, the f64 packets take the
// first W of each V) against the scalar entry points, lane by lane.
int checkPacketsAgainstScalar(const csgc_scene &s, const std::vector<TestRay> &rays) {
  const int W = s.packet_width_f64, V = s.packet_width_f32;
  const int packets = static_cast<int>(rays.size()) / V;
  std::vector<double> rd(6 * W), outd(4 * W), td(W);
  std::vector<float> rf(6 * V), outf(4 * V), tf(V);
  std::vector<int32_t> leafd(W), leaff(V);
  int hits = 0;
  for (int p = 0; p < packets; ++p) {
    for (int l = 0; l < V; ++l)
      for (int k = 0; k < 3; ++k) {
        const TestRay &r = rays[p * V + l];
        if (l < W) {
          rd[k * W + l] = r.o[k];
          rd[(3 + k) * W + l] = r.d[k];
        }
        rf[k * V + l] = static_cast<float>(r.o[k]);
        rf[(3 + k) * V + l] = static_cast<float>(r.d[k]);
      }
    s.phi_packet_f64(s.self, rd.data(), 0, td.data());
    s.hit_packet_f64(s.self, rd.data(), 0, outd.data(), leafd.data());
    s.phi_packet_f32(s.self, rf.data(), 0, tf.data());
    s.hit_packet_f32(s.self, rf.data(), 0, outf.data(), leaff.data());
    for (int l = 0; l < V; ++l) {
      INFO("packet " << p << " lane " << l);
      if (l < W) {
        double o[3] = {rd[l], rd[W + l], rd[2 * W + l]}, d[3] = {rd[3 * W + l], rd[4 * W + l], rd[5 * W + l]};
        csgc_hit_f64 h{};
        s.hit_f64(s.self, o, d, 0, &h);
        CHECK(td[l] == s.phi_f64(s.self, o, d, 0));
        CHECK(outd[l] == h.t);
        CHECK(leafd[l] == h.leaf);
        for (int k = 0; k < 3; ++k)
          CHECK(outd[(1 + k) * W + l] == h.normal[k]);
        hits += h.leaf >= 0;
      }
      float o[3] = {rf[l], rf[V + l], rf[2 * V + l]}, d[3] = {rf[3 * V + l], rf[4 * V + l], rf[5 * V + l]};
      csgc_hit_f32 h{};
      s.hit_f32(s.self, o, d, 0, &h);
      CHECK(tf[l] == s.phi_f32(s.self, o, d, 0));
      CHECK(outf[l] == h.t);
      CHECK(leaff[l] == h.leaf);
      for (int k = 0; k < 3; ++k)
        CHECK(outf[(1 + k) * V + l] == h.normal[k]);
    }
  }
  return hits;
}

int checkPacketsAgainstScalar(const csgc_scene &s, uint64_t seed, int packets) {
  return checkPacketsAgainstScalar(s, randomRays(s.packet_width_f32 * packets, static_cast<unsigned>(seed)));
}

} // namespace

TEST_CASE("jit: packets match the scalar entry points lane by lane", "[jit]") {
  std::string error;
  jit::PacketWidths w = jit::packetWidths({}, &error);
  const std::vector<ir::Scene> scenes = jitTestScenes();
  int hits = 0;
  for (size_t i = 0; i < scenes.size(); ++i) {
    INFO("scene " << i);
    const Backend &jit = defaultJit(i);
    const csgc_scene &s = jit.table();
    CHECK(s.packet_width_f64 == w.f64);
    CHECK(s.packet_width_f32 == w.f32);
    hits += checkPacketsAgainstScalar(s, 17 + i, 8);
    CHECK(jit::fallbacksUsed(jit) == 0); // the JIT's packets answered, not the interpreter's
  }
  CHECK(hits > 0);
}

TEST_CASE("jit: packets through a table union at the root walk it once for all lanes, with each lane's answer",
          "[jit]") {
  // Balls in a block (nesting, overlapping, apart), the same union of
  // turned boxes (a table in the boxes' frame), and of turned cylinders and
  // frusta among balls, ellipsoids, turned boxes and boxes (a mixed table):
  // each packet mixes lines that
  // meet many children, lines from inside them (crossings that move past
  // what was put aside), lines that miss, and lines with zero direction
  // components (left to the scalar walk).
  std::string error;
  for (int kind = 0; kind < 3; ++kind) {
    const bool framed = kind == 1, rounds = kind == 2;
    INFO((framed ? "turned boxes" : rounds ? "rods" : "balls"));
    SceneBuilder b;
    const Affine turn = roundedAsOpenScad(ir::compose(rotationZ(30), Affine{{{1, 0, 0, 0}, {0, 0.6, -0.8, 0}, {0, 0.8, 0.6, 0}}}));
    std::vector<int> kids;
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> pos(-1, 1), rad(0.05, 0.3);
    std::vector<std::pair<ir::Vec3, ir::Vec3>> mappedRods; // centre and axis
    for (int i = 0; i < 300; ++i) {
      const ir::Vec3 c{pos(rng), pos(rng), pos(rng)};
      const double r = rad(rng);
      const Affine at = ir::compose(translation(c[0], c[1], c[2]), ir::compose(rotationZ(97 * i), rotationX(31 * i)));
      if (rounds && i % 20 == 19)
        mappedRods.push_back({c, ir::normalized(ir::applyVector(ir::compose(at, scaling(1, 0.5, 1.5)), {0, 0, 1}))});
      kids.push_back(framed   ? b.folded(b.box({c[0] - r, c[1] - r, c[2] - r}, {c[0] + r, c[1] + 2 * r, c[2] + r}), turn)
                     : rounds ? (i % 10 == 9  ? b.mapped(i % 20 == 9 ? b.sphere({0, 0, 0}, r) : b.cylinder({0, 0, -r}, 2 * r, r / 2),
                                                      ir::compose(at, scaling(1, 0.5, 1.5)))
                                 : i % 5 == 4 ? b.sphere(c, r)
                                 : i % 5 == 3 ? b.folded(b.box({-r, -r, -r}, {r, r, r}), at)
                                 : i % 10 == 2 ? b.box({c[0] - r, c[1] - r, c[2] - r}, {c[0] + r, c[1] + r, c[2] + 2 * r})
                                 : i % 10 == 7 ? b.folded(b.box({-c[0] - r, c[1] - r, c[2] - r}, {-c[0] + r, c[1] + 2 * r, c[2] + r}),
                                                          scaling(-1, 1, 1)) // slabs from -x
                                 : b.folded(i % 2 ? b.frustum({0, 0, -r}, 2 * r, r, r / 3) : b.cylinder({0, 0, -r}, 2 * r, r), at))
                              : b.sphere(c, r));
    }
    kids.push_back(framed   ? b.folded(b.box({-0.4, -0.4, -0.4}, {0.4, 0.4, 0.4}), turn)
                   : rounds ? b.cylinder({0, 0, -0.4}, 0.8, 0.4)
                            : b.sphere({0, 0, 0}, 0.4));
    b.unite(kids);
    ir::Scene scene = b.finish(-1, "a table union at the root");
    ir::buildBvhs(scene);
    REQUIRE(jit::tableKind(scene, scene.root) ==
            (framed ? kernels::kTablePolys : rounds ? kernels::kTableMixed : kernels::kTableSpheres));
    int nodeFramed = 0;
    for (const ir::Node &n : scene.nodes)
      nodeFramed += n.bvhFramed();
    REQUIRE(nodeFramed == framed);
    if (kind == 0) {
      // The lanes left to the scalar walk call it (a kernel the source marks
      // noinline stays a function in the optimized code), instead of a copy
      // inlined at each call site.
      jit::JitOptions optimized;
      const std::string ir = jit::emitLlvmIr(scene, optimized, &error);
      INFO(error);
      auto defined = [&](const std::string &name) {
        std::istringstream lines(ir);
        for (std::string line; std::getline(lines, line);)
          if (line.rfind("define ", 0) == 0 && line.find(name) != std::string::npos)
            return true;
        return false;
      };
      CHECK(defined("14tableFirstLaneIfLi0"));
      CHECK(defined("14tableFirstLaneIdLi0"));
    }
    auto jit = jit::compileScene(scene, {}, &error);
    INFO(error);
    REQUIRE(jit);
    const csgc_scene &s = jit->table();
    // Packets as a camera's or a light's neighbouring rays make them (lines
    // close together: the packet walk; incoherent packets go lane by lane):
    // from outside the block or from inside it, where lines start in
    // children; a lane with a zero direction component now and then.
    const int V = s.packet_width_f32;
    std::uniform_real_distribution<double> unit(-1, 1);
    std::vector<TestRay> rays;
    for (int p = 0; p < 48; ++p) {
      double o[3], aim[3];
      for (int k = 0; k < 3; ++k) {
        o[k] = p % 3 == 0 ? 0.8 * unit(rng) : 3 * unit(rng);
        aim[k] = 0.7 * unit(rng) - o[k];
      }
      for (int l = 0; l < V; ++l) {
        TestRay r;
        for (int k = 0; k < 3; ++k) {
          r.o[k] = o[k] + 1e-3 * unit(rng);
          r.d[k] = aim[k] + 0.03 * unit(rng);
        }
        if (l == p % V && p % 4 == 1)
          r.d[p % 3] = 0;
        rays.push_back(r);
      }
    }
    // Packets along the mapped rods' axes, so that lanes enter and leave
    // them through their caps (each lane's own entry and exit parts).
    for (const auto &[c, axis] : mappedRods)
      for (int l = 0; l < V; ++l) {
        TestRay r;
        for (int k = 0; k < 3; ++k) {
          r.o[k] = c[k] + 2 * axis[k] + 2e-3 * unit(rng);
          r.d[k] = -axis[k] + 1e-3 * unit(rng);
        }
        rays.push_back(r);
      }
    // (Incoherent packets too.)
    for (const TestRay &r : randomRays(V * 8, 41 + kind, 3))
      rays.push_back(r);
    CHECK(checkPacketsAgainstScalar(s, rays) > 40);
    CHECK(jit::fallbacksUsed(*jit) == 0);
    // And the scalar entry points against the interpreter on the same rays.
    auto ref = makeInterpreterBackend(scene);
    CHECK(compareTables<double>(ref->table(), s, rays, 0) > 40);
  }
}

TEST_CASE("jit: table packets of half-spaces keep and drop short spans as the scalar walk does", "[jit]") {
  // 4 x 4 x 4 turned boxes apart (a table of half-spaces at the root, in
  // the boxes' frame), and packets that cut an edge of one of them, lane l
  // a chord of 4 l / lanes tolerances (of f32, then of f64): spans just too
  // short to count (convexEnd) and just long enough, in the packet walk
  // (kernels::packetPoly) as in the scalar one, bit for bit.
  SceneBuilder b;
  const Affine turn = roundedAsOpenScad(ir::compose(rotationZ(30), Affine{{{1, 0, 0, 0}, {0, 0.6, -0.8, 0}, {0, 0.8, 0.6, 0}}}));
  std::vector<int> boxes;
  for (int i = 0; i < 64; ++i) {
    const ir::Vec3 c{0.5 * (i % 4) - 0.75, 0.5 * (i / 4 % 4) - 0.75, 0.5 * (i / 16) - 0.75};
    boxes.push_back(b.folded(b.box({c[0] - 0.1, c[1] - 0.1, c[2] - 0.1}, {c[0] + 0.1, c[1] + 0.1, c[2] + 0.1}), turn));
  }
  b.unite(boxes);
  ir::Scene scene = b.finish(-1, "64 turned boxes apart");
  ir::buildBvhs(scene);
  REQUIRE(jit::tableKind(scene, scene.root) == kernels::kTablePolys);
  std::string error;
  auto jit = jit::compileScene(scene, {}, &error);
  INFO(error);
  REQUIRE(jit);
  const csgc_scene &s = jit->table();
  const int V = s.packet_width_f32;
  std::vector<TestRay> rays;
  for (const double eps : {double(std::numeric_limits<float>::epsilon()), std::numeric_limits<double>::epsilon()})
    for (int corner = 0; corner < 4; ++corner) {
      // The x, y corner (sx, sy) of the box at (-0.75, -0.75, z) (local
      // frame), cut by lines at 45 degrees to both faces.
      const double tol = kernels::kToleranceUlps * eps * std::max(1.0, double(scene.extent));
      const double sx = corner & 1 ? 1 : -1, sy = corner & 2 ? 1 : -1;
      const ir::Vec3 along{-sy / std::sqrt(2.0), sx / std::sqrt(2.0), 0};
      const int lanes = eps < 1e-10 ? s.packet_width_f64 : V; // (f64 packets take the first lanes)
      for (int l = 0; l < V; ++l) {
        const double depth = 2 * tol * (l % lanes) / lanes; // into the corner: a chord of twice that
        const ir::Vec3 start{-0.75 + 0.1 * sx - sx * depth / std::sqrt(2.0) - 0.05 * along[0],
                             -0.75 + 0.1 * sy - sy * depth / std::sqrt(2.0) - 0.05 * along[1], 0.03 * corner - 0.78};
        const ir::Vec3 o = ir::applyPoint(turn, start), d = ir::applyVector(turn, along);
        rays.push_back(TestRay{{double(o[0]), double(o[1]), double(o[2])}, {double(d[0]), double(d[1]), double(d[2])}});
      }
    }
  CHECK(checkPacketsAgainstScalar(s, rays) > 0);
  CHECK(jit::fallbacksUsed(*jit) == 0);
  // (The lines do meet the corners: some lanes find a crossing there.)
  int atCorner = 0;
  for (const TestRay &r : rays)
    atCorner += std::fabs(s.phi_f64(s.self, r.o, r.d, 0) - 0.05) < 1e-3;
  CHECK(atCorner > 0);
}

TEST_CASE("jit: packets compiled ahead on a background thread give the scalar answers", "[jit]") {
  const ir::Scene scene = jitTestScenes()[2];
  for (int ahead : {32, 64}) {
    INFO("packetsAhead " << ahead);
    jit::JitOptions opt;
    opt.packetsAhead = ahead;
    std::string error;
    auto jit = jit::compileScene(scene, opt, &error);
    REQUIRE(jit);
    CHECK(checkPacketsAgainstScalar(jit->table(), 5, 4) > 0);
  }
  // Destroyed while the background compile may still run: joins, no crash.
  jit::JitOptions opt;
  opt.packetsAhead = 32;
  std::string error;
  CHECK(jit::compileScene(scene, opt, &error) != nullptr);
}

TEST_CASE("jit: crossings respect a small capacity and report the full count", "[jit]") {
  const ir::Scene scene = jitTestScenes()[2];
  std::string error;
  auto jit = jit::compileScene(scene, {}, &error);
  REQUIRE(jit);
  const csgc_scene &s = jit->table();
  // Along x through the four bites at z = 0.4: many crossings.
  double o[3] = {-5, 0, 0.4}, d[3] = {1, 0, 0};
  std::vector<csgc_crossing_f64> all(s.max_crossings);
  int32_t n = s.crossings_f64(s.self, o, d, 0, all.data(), s.max_crossings);
  REQUIRE(n > 4);
  csgc_crossing_f64 two[3];
  two[2].t = -123;
  CHECK(s.crossings_f64(s.self, o, d, 0, two, 2) == n);
  CHECK(two[0].t == all[0].t);
  CHECK(two[1].t == all[1].t);
  CHECK(two[2].t == -123); // nothing written past the capacity
  CHECK(all[0].entering == 1);
  CHECK(all[1].entering == 0);
}

TEST_CASE("jit: a subnormal direction component on a box's plane still meets the box", "[jit]") {
  // 1 / d overflows to inf and (plane - o) is 0: the box tests read 0 * inf
  // as the quotient's 0 (kernels::detail::slabEnd); a NaN there would make
  // the answer depend on how each comparison treats it.
  SceneBuilder b;
  b.box({0, 0, 0}, {1, 1, 1});
  const ir::Scene scene = b.finish(-1, "unit cube");
  std::string error;
  auto jit = jit::compileScene(scene, {}, &error);
  REQUIRE(jit);
  auto interp = makeInterpreterBackend(scene);
  const csgc_scene &s = jit->table(), &r = interp->table();
  // On the plane z = 1, going down by a subnormal step: inside for x in [0, 1].
  // (z is the last axis the box tests fold, where a NaN would survive.)
  const double o[3] = {-1, 0.5, 1}, d[3] = {1, 0, -std::numeric_limits<double>::denorm_min()};
  const double want = r.phi_f64(r.self, o, d, 0);
  REQUIRE(want == 1);
  CHECK(s.phi_f64(s.self, o, d, 0) == want);
  const float of[3] = {-1, 0.5f, 1}, df[3] = {1, 0, -std::numeric_limits<float>::denorm_min()};
  const float wantF = r.phi_f32(r.self, of, df, 0);
  REQUIRE(wantF == 1);
  CHECK(s.phi_f32(s.self, of, df, 0) == wantF);
  // Every lane of a packet holds the same ray.
  const int W = s.packet_width_f64, V = s.packet_width_f32;
  std::vector<double> rd(6 * W), td(W);
  std::vector<float> rf(6 * V), tf(V);
  for (int k = 0; k < 3; ++k) {
    for (int l = 0; l < W; ++l) {
      rd[k * W + l] = o[k];
      rd[(3 + k) * W + l] = d[k];
    }
    for (int l = 0; l < V; ++l) {
      rf[k * V + l] = of[k];
      rf[(3 + k) * V + l] = df[k];
    }
  }
  s.phi_packet_f64(s.self, rd.data(), 0, td.data());
  s.phi_packet_f32(s.self, rf.data(), 0, tf.data());
  for (int l = 0; l < W; ++l)
    CHECK(td[l] == want);
  for (int l = 0; l < V; ++l)
    CHECK(tf[l] == wantF);
}

TEST_CASE("jit: large unions of plain leaves become tables, the rest stays unrolled", "[jit]") {
  // (So the shared comparisons above walk tables, at the root and below it.)
  const std::vector<ir::Scene> scenes = jitTestScenes();
  CHECK(jit::unrolledLeaves(scenes[3]) == scenes[3].leaves.size()); // 18 children: unrolled
  CHECK(jit::unrolledLeaves(scenes[5]) == 0);                        // every ball in the table
  // The turned box and the ball stay unrolled; the bars and the boxes are tables.
  CHECK(jit::unrolledLeaves(scenes[6]) == 2);
  // Tables of 8 to 63 children serve the scalar entry points only.
  CHECK(jit::tableKind(scenes[7], scenes[7].nodes[scenes[7].root].children[0]) == kernels::kTableSpheres);
  CHECK(jit::unrolledLeaves(scenes[7]) == scenes[7].leaves.size());
  int framed = 0;
  for (const ir::Node &n : scenes[6].nodes)
    framed += n.bvhFramed();
  CHECK(framed == 1);
  // The sponge alone: its root is the difference, whose first child (the
  // turned box) bounds where crossings are looked for.
  const ir::Node &root = scenes[8].nodes[scenes[8].root];
  CHECK(root.kind == ir::NodeKind::Difference);
  CHECK(scenes[8].nodes[root.children[0]].kind == ir::NodeKind::Leaf);
  CHECK(jit::tableKind(scenes[8], root.children[1]) == kernels::kTablePolys);
  // Cylinders and frusta with balls and boxes at the root, alone below it:
  // mixed tables.
  CHECK(jit::tableKind(scenes[9], scenes[9].root) == kernels::kTableMixed);
  CHECK(jit::unrolledLeaves(scenes[9]) == 0);
  const ir::Node &plate = scenes[10].nodes[scenes[10].root];
  CHECK(jit::tableKind(scenes[10], plate.children[1]) == kernels::kTableMixed);
  CHECK(jit::unrolledLeaves(scenes[10]) == 1);
}

TEST_CASE("jit: a table union of any size at the root, object files too; below it, one that needs too much stack is refused",
          "[jit]") {
  SceneBuilder b;
  std::vector<int> balls;
  for (int i = 0; i < 20000; ++i)
    balls.push_back(b.sphere({0.01 * (i % 100), 0.01 * (i / 100 % 100), 0.5 * (i / 10000)}, 0.004));
  b.unite(balls);
  ir::Scene scene = b.finish(-1, "20000 balls");
  ir::buildBvhs(scene);
  std::string error;
  // phi, hit and crossings need no buffer of the union's size
  // (kernels::tableFirst, kernels::tableCrossings).
  auto jit = jit::compileScene(scene, {}, &error);
  INFO(error);
  REQUIRE(jit);
  auto ref = makeInterpreterBackend(scene);
  const csgc_scene &j = jit->table(), &r = ref->table();
  const double o[3] = {0.01, 0.01, 5}, d[3] = {0, 0, -1}; // onto the ball at (0.01, 0.01, 0.5)
  CHECK(j.phi_f64(j.self, o, d, 0) == Approx(5 - 0.504).epsilon(1e-12));
  std::vector<TestRay> rays = randomRays(200, 31, 2);
  for (TestRay &ray : rays)
    for (double &v : ray.o)
      v = 0.5 + v / 3; // around the balls' block
  CHECK(compareTables<double>(r, j, rays, 0) > 50);
  CHECK(compareTables<float>(r, j, rays, 0) > 50);
  // A line along a row of 100 balls: 200 crossings, more than the kernel's
  // first buffers hold (it moves them to the heap).
  const double along[3] = {-1, 0.5, 0}, east[3] = {1, 0, 0};
  std::vector<csgc_crossing_f64> cj(j.max_crossings), cr(r.max_crossings);
  const int32_t n = j.crossings_f64(j.self, along, east, 0, cj.data(), j.max_crossings);
  REQUIRE(n == 200);
  REQUIRE(r.crossings_f64(r.self, along, east, 0, cr.data(), r.max_crossings) == n);
  for (int i = 0; i < n; ++i) {
    CHECK(cj[i].t == cr[i].t);
    CHECK(cj[i].leaf == cr[i].leaf);
    CHECK(cj[i].entering == cr[i].entering);
    CHECK(cj[i].normal[0] == cr[i].normal[0]);
  }
  // A buffer too small for them: the first ones, and the number there are.
  CHECK(j.crossings_f64(j.self, along, east, 0, cj.data(), 3) == n);
  CHECK(cj[2].t == cr[2].t);
  // Object files carry all the entry points of such a scene.
  jit::ObjectOptions opt;
  opt.objectPath = (std::filesystem::temp_directory_path() / "csgc_20000_balls.o").string();
  opt.headerPath = (std::filesystem::temp_directory_path() / "csgc_20000_balls.h").string();
  CHECK(jit::writeObject(scene, opt, &error));
  CHECK(error.empty());
  std::filesystem::remove(opt.objectPath);
  std::filesystem::remove(opt.headerPath);

  // Below the root the table's spans need buffers of its size: refused.
  SceneBuilder c;
  const int block = c.box({-0.1, -0.1, -0.1}, {1.1, 1.1, 0.6});
  std::vector<int> holes;
  for (int i = 0; i < 20000; ++i)
    holes.push_back(c.sphere({0.01 * (i % 100), 0.01 * (i / 100 % 100), 0.5 * (i / 10000)}, 0.004));
  c.subtract({block, c.unite(holes)});
  ir::Scene cut = c.finish(-1, "a box less 20000 balls");
  ir::buildBvhs(cut);
  error.clear();
  CHECK(jit::compileScene(cut, {}, &error) == nullptr);
  CHECK(error.find("KiB of stack") != std::string::npos);
}

TEST_CASE("jit: a table union's crossing that moves past boxes put aside", "[jit]") {
  // A chain of overlapping balls along x, entered in the middle: the first
  // crossing is the chain's far end, reached only by merging ball after ball,
  // many of them in boxes first put aside as past the crossing found so far.
  SceneBuilder b;
  std::vector<int> balls;
  for (int i = 0; i < 100; ++i)
    balls.push_back(b.sphere({0.05 * i, 0.01 * (i % 3), 0}, 0.06));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 60; ++i) // apart from the chain
    balls.push_back(b.sphere({2.5 + 2.5 * u(rng), 1 + 0.5 * std::fabs(u(rng)), u(rng)}, 0.1));
  b.unite(balls);
  ir::Scene scene = b.finish(-1, "chain of balls");
  ir::buildBvhs(scene);
  REQUIRE(jit::unrolledLeaves(scene) == 0);
  std::string error;
  auto jit = jit::compileScene(scene, {}, &error);
  REQUIRE(jit);
  auto ref = makeInterpreterBackend(scene);
  const csgc_scene &j = jit->table(), &r = ref->table();
  for (int start = 0; start < 100; start += 7) {
    INFO("inside ball " << start);
    const double o[3] = {0.05 * start, 0.01 * (start % 3), 0};
    const double fwd[3] = {1, 0, 0}, back[3] = {-1, 0, 0}, tilt[3] = {1, 0.002, 0.001};
    for (const double *d : {fwd, back, tilt}) {
      const double pj = j.phi_f64(j.self, o, d, 0), pr = r.phi_f64(r.self, o, d, 0);
      CHECK(pj == pr);
      const float of[3] = {float(o[0]), float(o[1]), float(o[2])}, df[3] = {float(d[0]), float(d[1]), float(d[2])};
      CHECK(j.phi_f32(j.self, of, df, 0) == r.phi_f32(r.self, of, df, 0));
      csgc_hit_f64 hj{}, hr{};
      CHECK(j.hit_f64(j.self, o, d, 0, &hj) == r.hit_f64(r.self, o, d, 0, &hr));
      CHECK(hj.leaf == hr.leaf);
    }
    CHECK(j.phi_f64(j.self, o, fwd, 0) > 4.95 - o[0]); // out through the last ball (x 4.95)
    CHECK(j.phi_f64(j.self, o, back, 0) == Approx(o[0] + 0.06).margin(0.01)); // through the first
  }
}

TEST_CASE("jit: the scalar walk of a root BVH union, nearest box first, keeps the crossing that moves past a skipped box",
          "[jit]") {
  // Along the x axis: A = [0, 1] (the ray starts inside it), P = [1.2, 2.5]
  // and B = [0.9, 1.3], B tall in y so that the BVH puts A and P (each with
  // small balls, in nodes of their own) under one node and B under another
  // with balls far up in y (a union of boxes and balls: unrolled, not a
  // table). The walk meets A's node first (crossing: A's end, x = 1), skips
  // P's as past it, then merges B, which carries the crossing to 1.3, past
  // P's start: P counts again and the crossing is P's end, 2.5.
  SceneBuilder b;
  std::vector<int> kids{b.box({0, -0.1, -0.1}, {1, 0.1, 0.1}), b.box({1.2, -0.1, -0.1}, {2.5, 0.1, 0.1}),
                        b.box({0.9, -0.1, -0.1}, {1.3, 6.1, 0.1})};
  for (double x : {0.2, 0.4, 1.8, 2.1}) // small balls: A's and P's neighbours in BVH nodes of their own
    kids.push_back(b.sphere({x, 0, 0}, 0.08));
  for (int i = 0; i < 6; ++i)
    kids.push_back(b.sphere({1, 5 + 0.5 * i, 0}, 0.1));
  b.unite(kids);
  ir::Scene scene = b.finish(-1, "a crossing carried past a skipped box");
  ir::buildBvhs(scene);
  REQUIRE(!scene.nodes[scene.root].bvh.empty());
  REQUIRE(jit::unrolledLeaves(scene) == kids.size());
  std::string error;
  auto jit = jit::compileScene(scene, {}, &error);
  REQUIRE(jit);
  auto ref = makeInterpreterBackend(scene);
  const csgc_scene &j = jit->table(), &r = ref->table();
  for (double x0 : {0.05, 0.5, 0.95}) {
    INFO("from x = " << x0);
    const double o[3] = {x0, 0, 0}, d[3] = {1, 0, 0};
    CHECK(j.phi_f64(j.self, o, d, 0) == r.phi_f64(r.self, o, d, 0));
    CHECK(j.phi_f64(j.self, o, d, 0) == Approx(2.5 - x0));
    csgc_hit_f64 hj{}, hr{};
    CHECK(j.hit_f64(j.self, o, d, 0, &hj) == r.hit_f64(r.self, o, d, 0, &hr));
    CHECK(hj.t == hr.t);
    CHECK(hj.leaf == 1); // P's end
    CHECK(hr.leaf == 1);
    const float of[3] = {float(x0), 0, 0}, df[3] = {1, 0, 0};
    CHECK(j.phi_f32(j.self, of, df, 0) == r.phi_f32(r.self, of, df, 0));
    CHECK(j.phi_f32(j.self, of, df, 0) == Approx(2.5 - x0));
  }
}

TEST_CASE("jit: a root hierarchy's packet walk computes its leaves for all lanes in vectors only", "[jit]") {
  // The walk's leaf items (24 boxes and balls along a line, as OpenSCAD's
  // Functions example has 82) are loops over the lanes that the vectorizer
  // turns into vector code, in both precisions. Unless told that the lanes'
  // accesses are apart (vectorizeLoop's parallel accesses), it adds a
  // run-time overlap test and a scalar copy of every such loop; unless told
  // not to unroll them, a loop of 4 lanes (doubles on AVX2) is unrolled
  // before it is vectorized, and its leaves stay scalar code four times.
  // Either shows as scalar square roots in the walk.
  SceneBuilder b;
  std::vector<int> kids;
  for (int i = 0; i < 24; ++i) {
    const ir::Vec3 c{-100 + 5.0 * i, -49 + 2.5 * i, 0};
    kids.push_back(i % 2 ? b.sphere(c, 1) : b.box({c[0] - 1, c[1] - 1, -1}, {c[0] + 1, c[1] + 1, 1}));
  }
  b.unite(kids);
  ir::Scene scene = b.finish(-1, "boxes and balls along a line");
  ir::buildBvhs(scene);
  std::string error;
  const std::string ir = jit::emitLlvmIr(scene, jit::JitOptions{}, &error);
  INFO(error);
  for (const std::string precision : {"f32", "f64"}) {
    INFO(precision);
    std::istringstream lines(ir);
    bool inWalk = false;
    int walks = 0, vectorRoots = 0, scalarRoots = 0;
    for (std::string line; std::getline(lines, line);) {
      if (line.rfind("define ", 0) == 0) {
        inWalk = line.find("_packet_walk_" + precision + "(") != std::string::npos;
        walks += inWalk;
      }
      if (!inWalk)
        continue;
      vectorRoots += line.find("@llvm.sqrt.v") != std::string::npos;
      scalarRoots += line.find("@llvm.sqrt." + precision + "(") != std::string::npos;
    }
    REQUIRE(walks == 1);
    CHECK(vectorRoots == 12);
    CHECK(scalarRoots == 0);
  }
}

TEST_CASE("jit: packets of a root BVH union walk its hierarchy for all lanes, with each lane's scalar answer",
          "[jit]") {
  // Root unions the scalar code walks (bvhWalk) and the packets now walk
  // too (packet_walk): children of every kind (leaves, differences,
  // intersections, a union with a BVH of its own, a table of eight balls
  // below the root), in world boxes and, turned alike, in their frame;
  // the scene where a crossing carried past a skipped box needs the lane
  // evaluated again; boxes whose faces lie in the same planes, where the
  // crossing's leaf is the union's tie rule's whatever the order the walk
  // merged them in; and a union of balls the scalar code walks as a table.
  std::string error;
  for (int framed = 0; framed < 5; ++framed) {
    SceneBuilder b;
    std::mt19937 rng(11 + framed);
    std::uniform_real_distribution<double> pos(-1.6, 1.6), rad(0.08, 0.35);
    const Affine turn = roundedAsOpenScad(ir::compose(rotationZ(35), Affine{{{1, 0, 0, 0}, {0, 0.6, -0.8, 0}, {0, 0.8, 0.6, 0}}}));
    std::vector<int> kids;
    std::string name;
    if (framed == 4) {
      name = "balls, a table union at the root (fewer children than its packets walk as tables)";
      for (int i = 0; i < 40; ++i)
        kids.push_back(b.sphere({pos(rng), pos(rng), pos(rng)}, rad(rng)));
    } else if (framed == 3) {
      name = "overlapping boxes with faces in common planes";
      for (int i = 0; i < 5; ++i)
        for (int j = 0; j < 4; ++j)
          kids.push_back(b.box({0.5 * i - 1.4, 0.5 * j - 1.2, j % 2 ? 0.0 : -0.5}, {0.5 * i - 0.6, 0.5 * j - 0.4, 1}));
      kids.push_back(b.sphere({0, 0, 1.5}, 0.3));
    } else if (framed == 2) {
      name = "a crossing carried past a skipped box";
      kids = {b.box({0, -0.1, -0.1}, {1, 0.1, 0.1}), b.box({1.2, -0.1, -0.1}, {2.5, 0.1, 0.1}),
              b.box({0.9, -0.1, -0.1}, {1.3, 6.1, 0.1})};
      for (double x : {0.2, 0.4, 1.8, 2.1})
        kids.push_back(b.sphere({x, 0, 0}, 0.08));
      for (int i = 0; i < 6; ++i)
        kids.push_back(b.sphere({1, 5 + 0.5 * i, 0}, 0.1));
    } else if (framed == 1) {
      name = "turned boxes, balls and a turned box less a ball";
      for (int i = 0; i < 20; ++i) {
        const ir::Vec3 c{pos(rng), pos(rng), pos(rng)};
        const double r = rad(rng);
        if (i % 8 == 3) {
          kids.push_back(b.sphere(ir::applyPoint(turn, c), r));
          continue;
        }
        int box = b.folded(b.box({c[0] - r, c[1] - 3 * r, c[2] - r}, {c[0] + r, c[1] + 3 * r, c[2] + r}), turn);
        kids.push_back(i == 7 ? b.subtract({box, b.sphere(ir::applyPoint(turn, c), 0.8 * r)}) : box);
      }
    } else {
      name = "children of every kind";
      for (int i = 0; i < 15; ++i) {
        const ir::Vec3 c{pos(rng), pos(rng), pos(rng)};
        const double r = rad(rng);
        const int box = b.box({c[0] - r, c[1] - r, c[2] - r}, {c[0] + r, c[1] + r, c[2] + r});
        switch (i % 5) {
        case 0: kids.push_back(box); break;
        case 1: kids.push_back(b.sphere(c, r)); break;
        case 2: kids.push_back(b.subtract({box, b.sphere({c[0] + r, c[1], c[2]}, 0.7 * r)})); break;
        case 3: kids.push_back(b.intersect({box, b.sphere(c, 1.3 * r)})); break;
        case 4: kids.push_back(b.mapped(b.cylinder({0, 0, -r}, 2 * r, 0.5 * r), translation(c[0], c[1], c[2]))); break;
        }
      }
      std::vector<int> balls, mixed;
      for (int i = 0; i < 8; ++i)
        balls.push_back(b.sphere({0.3 * i - 1, 1.4, 0.2 * i - 0.7}, 0.18));
      kids.push_back(b.unite(balls)); // a table
      for (int i = 0; i < 10; ++i)
        mixed.push_back(i % 2 ? b.sphere({-1.4, 0.25 * i - 1.2, 1.2}, 0.15)
                              : b.box({-1.55, 0.25 * i - 1.35, 1.05}, {-1.25, 0.25 * i - 1.05, 1.35}));
      kids.push_back(b.unite(mixed)); // a BVH of its own
    }
    b.unite(kids);
    ir::Scene scene = b.finish(-1, name);
    ir::buildBvhs(scene);
    INFO(scene.name);
    const ir::Node &root = scene.nodes[scene.root];
    REQUIRE(!root.wideBvh.empty());
    REQUIRE(root.bvhFramed() == (framed == 1));
    REQUIRE((jit::tableKind(scene, scene.root) >= 0) == (framed == 4));
    // The packets' code has the walk (and compiled: no fallback). The
    // optimized IR of the first scene (the others' IR as emitted: the
    // optimizer's time on them is spent once, below).
    jit::JitOptions emitted;
    emitted.optLevel = framed == 0 ? 3 : 0;
    const std::string ir = jit::emitLlvmIr(scene, emitted, &error);
    INFO(error);
    CHECK(ir.find("_packet_walk_f32") != std::string::npos);
    CHECK(ir.find("_packet_walk_f64") != std::string::npos);
    // The walks' items that are booleans are functions of their own.
    CHECK((ir.find("_eval_item_") != std::string::npos) == (framed <= 1));
    CHECK((ir.find("_packet_item_") != std::string::npos) == (framed <= 1));
    auto jit = jit::compileScene(scene, {}, &error);
    REQUIRE(jit);
    const csgc_scene &s = jit->table();
    const int V = s.packet_width_f32;
    std::vector<TestRay> rays;
    if (framed == 2) {
      // Lines along x from inside A (lanes near x = 0.05 .. 0.95): the walk
      // skips P's node, B carries the crossing past it, the lane goes again.
      std::mt19937 r2(3);
      std::uniform_real_distribution<double> u(-1, 1);
      for (int l = 0; l < 4 * V; ++l)
        rays.push_back({{0.5 + 0.45 * u(r2), 0.02 * u(r2), 0.02 * u(r2)}, {1, l % 3 ? 1e-3 * u(r2) : 0, 0}});
      for (const TestRay &r : coherentPackets(24, V, 7, 4, 1))
        rays.push_back(r);
    } else if (framed == 3) {
      // From above and below, onto the common top and bottom planes, and
      // from the sides through the common side planes.
      rays = coherentPackets(64, V, 9, 5, 1.0);
      std::mt19937 r3(4);
      std::uniform_real_distribution<double> u(-1, 1);
      for (int l = 0; l < 8 * V; ++l) {
        const double x = 1.2 * u(r3), y = 1.0 * u(r3), z = (l / V) % 2 ? 3.0 : -3.0;
        rays.push_back({{x, y, z}, {0.05 * u(r3), 0.05 * u(r3), -z}});
      }
    } else {
      rays = coherentPackets(64, V, 5 + framed, 5, 1.2);
      for (const TestRay &r : randomRays(V * 16, 43 + framed, 4))
        rays.push_back(r);
    }
    if (framed <= 1) { // the scalar walk through its outlined items: the interpreter's answers
      auto ref = makeInterpreterBackend(scene);
      CHECK(compareTables<double>(ref->table(), s, rays, 4) > 0);
      CHECK(compareTables<float>(ref->table(), s, rays, 4) > 0);
    }
    // (hits counts the f64 lanes: the first packet_width_f64 of each packet)
    const int hits = checkPacketsAgainstScalar(s, rays);
    CHECK(jit::fallbacksUsed(*jit) == 0);
    CHECK(hits >= (framed == 2 ? 4 * s.packet_width_f64 : static_cast<int>(rays.size()) / 8));
    if (framed == 3) // narrower packets: 8 floats / 4 doubles (AVX2), 4 / 2 (SSE2)
      for (const auto &[cpu, width] : {std::pair{"x86-64-v3", 8}, std::pair{"x86-64", 4}}) {
        INFO(cpu);
        jit::JitOptions narrow;
        narrow.cpu = cpu;
        auto other = jit::compileScene(scene, narrow, &error);
        REQUIRE(other);
        CHECK(other->table().packet_width_f32 == width);
        CHECK(checkPacketsAgainstScalar(other->table(), rays) > 0);
        CHECK(jit::fallbacksUsed(*other) == 0);
      }
    if (framed == 2) { // the answer is P's end, not B's
      const double o[3] = {0.5, 0, 0}, d[3] = {1, 0, 0};
      std::vector<double> packet(6 * s.packet_width_f64), t(s.packet_width_f64);
      for (int l = 0; l < s.packet_width_f64; ++l)
        for (int k = 0; k < 3; ++k)
          packet[k * s.packet_width_f64 + l] = o[k], packet[(3 + k) * s.packet_width_f64 + l] = d[k];
      s.phi_packet_f64(s.self, packet.data(), 0, t.data());
      CHECK(t[0] == Approx(2.0));
    }
  }
}

TEST_CASE("jit: a backend keeps the scene it shares and its tables past the compilation that made it", "[jit]") {
  // A union of 125 balls (a table, walked by the packets too) compiled from
  // source; the backend compiles its entry points on first use, from the
  // scene it shares with the compilation (no copy) and from tables of its
  // own, so it must answer after the compilation is gone, in both
  // precisions, as the interpreter did while it was there.
  std::string src = "union() {\n";
  for (int i = 0; i < 125; ++i)
    src += fmt::format("  translate([{}, {}, {}]) sphere(r = 0.3);\n", i % 5 - 2, i / 5 % 5 - 2, i / 25 - 2);
  src += "}\n";
  auto c = std::make_unique<Compilation>(std::make_shared<SourceBuffer>("balls.csg", src));
  compileSource(*c);
  REQUIRE(c->scene);
  REQUIRE(jit::tableKind(*c->scene, c->scene->root) == kernels::kTableSpheres);
  REQUIRE(c->scene->nodes[c->scene->root].children.size() >= jit::kPacketTableMinItems);
  std::string error;
  auto jit = jit::compileScene(std::shared_ptr<const ir::Scene>(c->scene), {}, &error);
  INFO(error);
  REQUIRE(jit);
  auto interp = makeInterpreterBackend(*c->scene);
  const std::vector<TestRay> rays = randomRays(300, 11);
  std::vector<double> want64;
  std::vector<float> want32;
  for (const TestRay &r : rays) {
    want64.push_back(interp->table().phi_f64(interp->table().self, r.o, r.d, 0));
    const float o[3] = {float(r.o[0]), float(r.o[1]), float(r.o[2])}, d[3] = {float(r.d[0]), float(r.d[1]), float(r.d[2])};
    want32.push_back(interp->table().phi_f32(interp->table().self, o, d, 0));
  }
  interp.reset();
  c.reset(); // the compilation, its AST, solids and the last other owner of the scene
  const csgc_scene &s = jit->table();
  int hits = 0;
  for (size_t i = 0; i < rays.size(); ++i) {
    const TestRay &r = rays[i];
    const float o[3] = {float(r.o[0]), float(r.o[1]), float(r.o[2])}, d[3] = {float(r.d[0]), float(r.d[1]), float(r.d[2])};
    CHECK(s.phi_f64(s.self, r.o, r.d, 0) == want64[i]);
    CHECK(s.phi_f32(s.self, o, d, 0) == want32[i]);
    hits += std::isfinite(want64[i]);
  }
  CHECK(hits > 30);
  // The packets (f32, their module compiled now): each lane as the scalar answer.
  const int W = s.packet_width_f32;
  REQUIRE(W > 0);
  std::vector<float> packet(6 * W), t(W);
  for (size_t first = 0; first + W <= rays.size(); first += W) {
    for (int l = 0; l < W; ++l)
      for (int k = 0; k < 3; ++k) {
        packet[k * W + l] = float(rays[first + l].o[k]);
        packet[(3 + k) * W + l] = float(rays[first + l].d[k]);
      }
    s.phi_packet_f32(s.self, packet.data(), 0, t.data());
    for (int l = 0; l < W; ++l)
      CHECK(t[l] == want32[first + l]);
  }
  CHECK(jit::fallbacksUsed(*jit) == 0);
}
