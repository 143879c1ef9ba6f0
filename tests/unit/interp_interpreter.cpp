// interp_interpreter.cpp: the interpreter's own API (spans, inside,
// crossings, threads) and its C ABI table beyond what the engine suite asks.
#include "compiler/interp/interp_backend.h"
#include "compiler/interp/interpreter.h"
#include "scene_builder.h"

#include <catch2/catch.hpp>

#include <cstring>
#include <thread>

using namespace csgc;
using namespace csgc::test;

namespace {

// A slab x in [0, 4] minus a ball at x = 2, r = 1, unioned with a far sphere.
ir::Scene holeScene() {
  SceneBuilder b;
  int slab = b.box({0, -2, -2}, {4, 2, 2});
  int ball = b.sphere({2, 0, 0}, 1);
  int diff = b.subtract({slab, ball});
  int far = b.sphere({10, 0, 0}, 1);
  b.unite({diff, far});
  return b.finish();
}

} // namespace

TEMPLATE_TEST_CASE("interpreter: spans over the whole line", "[interp]", float, double, long double) {
  using T = TestType;
  Interpreter<T> in(holeScene());
  const T o[3] = {-1, 0, 0}, d[3] = {1, 0, 0};
  auto s = in.spans(o, d);
  REQUIRE(s.size() == 3);
  CHECK(s[0].t0 == Approx(1));
  CHECK(s[0].t1 == Approx(2));
  CHECK(s[1].t0 == Approx(4));
  CHECK(s[1].t1 == Approx(5));
  CHECK(s[2].t0 == Approx(10));
  CHECK(s[2].t1 == Approx(12));
  // Spans are over t in R: the same line from the other side, reversed.
  const T o2[3] = {20, 0, 0}, d2[3] = {-1, 0, 0};
  auto r = in.spans(o2, d2);
  REQUIRE(r.size() == 3);
  CHECK(r[0].t0 == Approx(9));
  CHECK(r[2].t1 == Approx(20));
  const T miss[3] = {-1, 5, 0};
  CHECK(in.spans(miss, d).empty());
  CHECK(in.extent() > 0);
  CHECK(in.leafCount() == 3);
}

TEMPLATE_TEST_CASE("interpreter: inside", "[interp]", float, double, long double) {
  using T = TestType;
  Interpreter<T> in(holeScene());
  std::vector<int> leaves;
  const T a[3] = {0.5, 0, 0}, hole[3] = {2, 0, 0}, out[3] = {6, 0, 0}, far[3] = {10.5, 0.2, 0};
  CHECK(in.inside(a, &leaves));
  CHECK(leaves == std::vector<int>{0});
  CHECK_FALSE(in.inside(hole, &leaves));
  CHECK(leaves == std::vector<int>{0, 1}); // in both the slab and the ball
  CHECK_FALSE(in.inside(out, &leaves));
  CHECK(leaves.empty());
  CHECK(in.inside(far));
  // The closed solid holds its boundary: on a face, on the hole's wall.
  const T face[3] = {0, 1, 1}, wall[3] = {1, 0, 0};
  CHECK(in.inside(face));
  CHECK(in.inside(wall));
}

TEMPLATE_TEST_CASE("interpreter: hit and crossings", "[interp]", float, double, long double) {
  using T = TestType;
  Interpreter<T> in(holeScene());
  const T o[3] = {-1, 0, 0}, d[3] = {1, 0, 0};
  RayHit<T> h = in.hit(o, d, 0);
  CHECK(h.t == Approx(1));
  CHECK(h.leaf == 0);
  CHECK(h.entering);
  CHECK(h.normal[0] == Approx(-1));
  std::vector<RayHit<T>> cs;
  in.crossings(o, d, T(1.5), cs);
  REQUIRE(cs.size() == 5);
  CHECK(cs[0].t == Approx(2));
  CHECK_FALSE(cs[0].entering);
  CHECK(cs[0].leaf == 1);
  CHECK(cs[0].normal[0] == Approx(1)); // the hole's wall faces into the hole
  CHECK(cs[1].entering);
  CHECK(cs[1].normal[0] == Approx(-1));
  CHECK(cs[4].leaf == 2);
  const T miss[3] = {-1, 5, 0};
  RayHit<T> m = in.hit(miss, d, 0);
  CHECK(m.leaf == -1);
  CHECK(std::isinf(m.t));
  CHECK(std::isinf(in.phi(miss, d, 0)));
}

TEST_CASE("interpreter: the C ABI table", "[interp]") {
  ir::Scene scene = holeScene();
  auto b = makeInterpreterBackend(scene);
  const csgc_scene &s = b->table();
  CHECK(std::strcmp(b->name(), "interp") == 0);
  CHECK(s.self != nullptr);
  CHECK(s.leaf_count == 3);
  CHECK(s.max_crossings == scene.maxCrossings());
  CHECK(s.packet_width_f64 == 8);
  CHECK(s.packet_width_f32 == 16);
  CHECK(s.bounds_lo[0] == 0);
  CHECK(s.bounds_hi[0] == 11);
  CHECK(s.extent == Approx(static_cast<double>(scene.extent)));
  // crossings: at most `capacity` written, the full count returned.
  const double o[3] = {-1, 0, 0}, d[3] = {1, 0, 0};
  csgc_crossing_f64 out[2];
  out[1].t = -7;
  CHECK(s.crossings_f64(s.self, o, d, 0, out, 1) == 6);
  CHECK(out[0].t == 1);
  CHECK(out[1].t == -7);
  csgc_hit_f64 miss{};
  const double away[3] = {0, 0, 1};
  CHECK(s.hit_f64(s.self, o, away, 0, &miss) == 0);
  CHECK(miss.leaf == -1);
  CHECK(std::isinf(miss.t));
}

TEST_CASE("interpreter: concurrent calls share no state", "[interp]") {
  ir::Scene scene = holeScene();
  Interpreter<double> in(scene);
  auto work = [&](double y, std::vector<double> &out) {
    for (int i = 0; i < 2000; ++i) {
      const double o[3] = {-1, y, 0.001 * (i % 7)}, d[3] = {1, 0, 0};
      out.push_back(in.phi(o, d, 0.0001 * (i % 11)));
    }
  };
  std::vector<double> a, b, a2, b2;
  std::thread t1(work, 0.0, std::ref(a)), t2(work, 1.5, std::ref(b));
  t1.join();
  t2.join();
  work(0.0, a2);
  work(1.5, b2);
  CHECK(a == a2);
  CHECK(b == b2);
}

TEST_CASE("interpreter: packets of the widths the backend was made with", "[interp]") {
  // The JIT answers a packet entry it could not compile from an interpreter
  // made with the JIT's widths (8 / 4 on AVX2 hosts): every lane of those,
  // and nothing past them. The buffers have room for the widest packets, so
  // a backend that used other widths fails the checks instead of overrunning.
  SceneBuilder b;
  b.sphere({0, 0, 0}, 1);
  const ir::Scene scene = b.finish();
  constexpr int kMost = 16;
  for (auto [w64, w32] : {std::pair{2, 4}, std::pair{4, 8}, std::pair{8, 16}}) {
    INFO("widths " << w64 << " " << w32);
    auto backend = makeInterpreterBackend(scene, w64, w32);
    const csgc_scene &s = backend->table();
    CHECK(s.packet_width_f64 == w64);
    CHECK(s.packet_width_f32 == w32);
    std::vector<double> rd(6 * kMost), td(kMost, -7), outd(4 * kMost, -7);
    std::vector<float> rf(6 * kMost), tf(kMost, -7);
    std::vector<int32_t> leafd(kMost, -7);
    for (int l = 0; l < w64; ++l) { // from z = 5 + l straight down onto the ball
      rd[2 * w64 + l] = 5 + l;
      rd[5 * w64 + l] = -1;
    }
    for (int l = 0; l < w32; ++l) {
      rf[2 * w32 + l] = 5.0f + float(l);
      rf[5 * w32 + l] = -1;
    }
    s.phi_packet_f64(s.self, rd.data(), 0, td.data());
    s.hit_packet_f64(s.self, rd.data(), 0, outd.data(), leafd.data());
    s.phi_packet_f32(s.self, rf.data(), 0, tf.data());
    for (int l = 0; l < w64; ++l) {
      CHECK(td[l] == Approx(4 + l));
      CHECK(outd[l] == Approx(4 + l));
      CHECK(outd[3 * w64 + l] == Approx(1)); // normal z
      CHECK(leafd[l] == 0);
    }
    for (int l = 0; l < w32; ++l)
      CHECK(tf[l] == Approx(4 + l));
    for (int l = w64; l < kMost; ++l) { // nothing written past the lanes
      CHECK(td[l] == -7);
      CHECK(leafd[l] == -7);
    }
    for (int l = 4 * w64; l < 4 * kMost; ++l)
      CHECK(outd[l] == -7);
    for (int l = w32; l < kMost; ++l)
      CHECK(tf[l] == -7);
  }
}
