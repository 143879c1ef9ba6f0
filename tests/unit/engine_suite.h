// engine_suite.h: one suite for every backend, through the C ABI table.
//
// Engine tests (tests/unit/engine_*.cpp) loop over allBackends() and both
// precisions, and ask every question through query(), which calls the
// scalar phi, hit and crossings entry points and the packet forms, checks
// that they agree with one another, and returns one answer. A new backend
// added to allBackends() (tests/unit/backends.cpp) is checked by all of them.
#pragma once

#include "compiler/ir/backend.h"
#include "compiler/ir/scene_ir.h"
#include "runtime/csgc.h"
#include "runtime/kernels/kernels.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace csgc {

using BackendFactory = std::function<std::unique_ptr<csgc::Backend>(const ir::Scene &)>;
// Every backend the engine tests check, by name ("interp", "jit", ...).
std::vector<std::pair<std::string, BackendFactory>> allBackends();

} // namespace csgc

namespace csgc::test {

template <class T> struct Crossing {
  T t;
  T normal[3];
  int leaf;
  bool entering;
};

template <class T> struct Answer {
  T t; // phi
  T normal[3];
  int leaf; // -1 on a miss
  std::vector<Crossing<T>> crossings;
};

// The entry points of one precision.
template <class T> struct Entry;
template <> struct Entry<double> {
  using Hit = csgc_hit_f64;
  using Cross = csgc_crossing_f64;
  static int width(const csgc_scene &s) { return s.packet_width_f64; }
  static double phi(const csgc_scene &s, const double *o, const double *d, double tmin) {
    return s.phi_f64(s.self, o, d, tmin);
  }
  static int32_t hit(const csgc_scene &s, const double *o, const double *d, double tmin, Hit *h) {
    return s.hit_f64(s.self, o, d, tmin, h);
  }
  static int32_t crossings(const csgc_scene &s, const double *o, const double *d, double tmin, Cross *c,
                           int32_t cap) {
    return s.crossings_f64(s.self, o, d, tmin, c, cap);
  }
  static void phiPacket(const csgc_scene &s, const double *rays, double tmin, double *t) {
    s.phi_packet_f64(s.self, rays, tmin, t);
  }
  static void hitPacket(const csgc_scene &s, const double *rays, double tmin, double *out, int32_t *leaf) {
    s.hit_packet_f64(s.self, rays, tmin, out, leaf);
  }
};
template <> struct Entry<float> {
  using Hit = csgc_hit_f32;
  using Cross = csgc_crossing_f32;
  static int width(const csgc_scene &s) { return s.packet_width_f32; }
  static float phi(const csgc_scene &s, const float *o, const float *d, float tmin) {
    return s.phi_f32(s.self, o, d, tmin);
  }
  static int32_t hit(const csgc_scene &s, const float *o, const float *d, float tmin, Hit *h) {
    return s.hit_f32(s.self, o, d, tmin, h);
  }
  static int32_t crossings(const csgc_scene &s, const float *o, const float *d, float tmin, Cross *c,
                           int32_t cap) {
    return s.crossings_f32(s.self, o, d, tmin, c, cap);
  }
  static void phiPacket(const csgc_scene &s, const float *rays, float tmin, float *t) {
    s.phi_packet_f32(s.self, rays, tmin, t);
  }
  static void hitPacket(const csgc_scene &s, const float *rays, float tmin, float *out, int32_t *leaf) {
    s.hit_packet_f32(s.self, rays, tmin, out, leaf);
  }
};

// Same value, or within a few tolerances of one another (backends may
// vectorize differently; both infinite counts as equal).
template <class T> bool closeT(T a, T b, T extent, T factor = 4) {
  if (std::isinf(a) || std::isinf(b))
    return a == b;
  return std::fabs(a - b) <= factor * kernels::tolerance(std::max(std::fabs(a), std::fabs(b)), extent);
}

// Calls every entry point for the ray o + t d and checks their agreement:
// phi == hit.t == first crossing == packet lanes; crossings ascending, at
// most max_crossings, unit normals, no NaN. `lane` picks the packet lane the
// ray goes in (the other lanes carry decoys that must not leak into it).
template <class T>
Answer<T> query(const csgc_scene &s, const T o[3], const T d[3], T tmin = 0, int lane = -1) {
  using E = Entry<T>;
  const T inf = std::numeric_limits<T>::infinity();
  const T extent = static_cast<T>(s.extent);
  Answer<T> a{};
  a.t = E::phi(s, o, d, tmin);
  CHECK_FALSE(std::isnan(a.t));
  CHECK(a.t >= tmin);

  typename E::Hit h{};
  int32_t got = E::hit(s, o, d, tmin, &h);
  CHECK(closeT(h.t, a.t, extent));
  CHECK((got != 0) == (a.t < inf));
  CHECK((h.leaf >= 0) == (a.t < inf));
  a.leaf = h.leaf;
  for (int k = 0; k < 3; ++k)
    a.normal[k] = h.normal[k];
  if (got) {
    T len = std::sqrt(h.normal[0] * h.normal[0] + h.normal[1] * h.normal[1] + h.normal[2] * h.normal[2]);
    CHECK(std::fabs(len - 1) < T(1e-3));
    CHECK(h.leaf < s.leaf_count);
  }

  std::vector<typename E::Cross> cs(static_cast<size_t>(std::max(s.max_crossings, 1)));
  int32_t n = E::crossings(s, o, d, tmin, cs.data(), static_cast<int32_t>(cs.size()));
  CHECK(n >= 0);
  CHECK(n <= s.max_crossings);
  n = std::min<int32_t>(n, static_cast<int32_t>(cs.size()));
  for (int32_t i = 0; i < n; ++i) {
    CHECK_FALSE(std::isnan(cs[i].t));
    CHECK(cs[i].t >= tmin);
    CHECK(cs[i].t < inf);
    if (i > 0) {
      CHECK(cs[i].t >= cs[i - 1].t);
      CHECK(cs[i].entering != cs[i - 1].entering);
    }
    Crossing<T> c{cs[i].t, {cs[i].normal[0], cs[i].normal[1], cs[i].normal[2]}, cs[i].leaf, cs[i].entering != 0};
    a.crossings.push_back(c);
  }
  if (n > 0)
    CHECK(closeT(a.crossings[0].t, a.t, extent));
  else
    CHECK(a.t == inf);

  // Packets: the ray in one lane, decoys (reversed, shifted rays) elsewhere.
  const int W = E::width(s);
  REQUIRE(W > 0);
  if (lane < 0 || lane >= W)
    lane = W - 1;
  std::vector<T> rays(6 * static_cast<size_t>(W));
  for (int l = 0; l < W; ++l)
    for (int k = 0; k < 3; ++k) {
      rays[k * W + l] = l == lane ? o[k] : o[k] + T(l + 1) * T(0.37);
      rays[(3 + k) * W + l] = l == lane ? d[k] : -d[k];
    }
  std::vector<T> pt(W), ph(4 * static_cast<size_t>(W));
  std::vector<int32_t> pl(W);
  E::phiPacket(s, rays.data(), tmin, pt.data());
  E::hitPacket(s, rays.data(), tmin, ph.data(), pl.data());
  CHECK(closeT(pt[lane], a.t, extent));
  CHECK(closeT(ph[lane], a.t, extent));
  CHECK(pl[lane] == a.leaf);
  for (int l = 0; l < W; ++l)
    CHECK_FALSE(std::isnan(pt[l]));
  return a;
}

// One scene compiled by every backend, by name.
using Engines = std::vector<std::pair<std::string, std::unique_ptr<Backend>>>;
inline Engines makeEngines(const ir::Scene &scene) {
  Engines all;
  for (auto &[name, make] : allBackends()) {
    std::unique_ptr<Backend> b = make(scene);
    REQUIRE(b);
    all.emplace_back(name, std::move(b));
  }
  return all;
}

// Runs f(name, table, T{}) for each of the engines and both precisions.
template <class F> void forEachEngine(const Engines &engines, F &&f) {
  for (const auto &[name, b] : engines) {
    const csgc_scene &table = b->table();
    {
      INFO("backend " << name << " f64");
      f(name, table, double{});
    }
    {
      INFO("backend " << name << " f32");
      f(name, table, float{});
    }
  }
}

// Runs f(name, table, T{}) for every backend and both precisions.
template <class F> void forEachEngine(const ir::Scene &scene, F &&f) { forEachEngine(makeEngines(scene), f); }

// Hand-computed answers are checked to this many tolerances.
template <class T> bool near(T got, ir::Real want, T extent, T factor = 8) {
  if (std::isinf(want))
    return std::isinf(got) && (got > 0) == (want > 0);
  return std::fabs(static_cast<ir::Real>(got) - want) <=
         static_cast<ir::Real>(factor * kernels::tolerance(static_cast<T>(want), extent));
}

} // namespace csgc::test
