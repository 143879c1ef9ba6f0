// engine_expect.h: hand-computed expectations checked through query().
#pragma once

#include "compiler/interp/interpreter.h"
#include "engine_suite.h"
#include "scene_builder.h"

#include <array>
#include <type_traits>

namespace csgc::test {

using V3 = std::array<ir::Real, 3>;

template <class T> void toT(const V3 &v, T out[3]) {
  for (int k = 0; k < 3; ++k)
    out[k] = static_cast<T>(v[k]);
}

template <class T> T normalTolerance() { return sizeof(T) == sizeof(float) ? T(2e-3) : T(1e-8); }

// The first crossing from o along d is at wantT with outward normal wantN on
// leaf wantLeaf (wantT = inf: no crossing).
template <class T>
Answer<T> expectHit(const csgc_scene &s, const V3 &o, const V3 &d, ir::Real wantT, const V3 &wantN,
                    int wantLeaf, ir::Real tmin = 0) {
  T to[3], td[3];
  toT(o, to);
  toT(d, td);
  Answer<T> a = query<T>(s, to, td, static_cast<T>(tmin));
  const T extent = static_cast<T>(s.extent);
  INFO("o = " << o[0] << "," << o[1] << "," << o[2] << "  d = " << d[0] << "," << d[1] << "," << d[2]);
  INFO("got t = " << a.t << " want " << static_cast<double>(wantT));
  CHECK(near(a.t, wantT, extent));
  if (std::isfinite(wantT)) {
    INFO("normal " << a.normal[0] << "," << a.normal[1] << "," << a.normal[2]);
    for (int k = 0; k < 3; ++k)
      CHECK(std::fabs(a.normal[k] - static_cast<T>(wantN[k])) <= normalTolerance<T>());
    CHECK(a.leaf == wantLeaf);
  } else {
    CHECK(a.leaf == -1);
  }
  return a;
}

// The crossings from o along d (t >= tmin) are exactly `want`, entering
// alternately as flagged.
template <class T>
void expectCrossings(const csgc_scene &s, const V3 &o, const V3 &d, std::vector<ir::Real> want,
                     bool firstEntering, ir::Real tmin = 0) {
  T to[3], td[3];
  toT(o, to);
  toT(d, td);
  Answer<T> a = query<T>(s, to, td, static_cast<T>(tmin));
  const T extent = static_cast<T>(s.extent);
  INFO("o = " << o[0] << "," << o[1] << "," << o[2] << "  d = " << d[0] << "," << d[1] << "," << d[2]);
  std::string got;
  for (const Crossing<T> &c : a.crossings)
    got += " " + std::to_string(static_cast<double>(c.t)) + (c.entering ? "(in)" : "(out)");
  INFO("got crossings" << got);
  REQUIRE(a.crossings.size() == want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    INFO("crossing " << i << " got " << a.crossings[i].t << " want " << static_cast<double>(want[i]));
    CHECK(near(a.crossings[i].t, want[i], extent));
    CHECK(a.crossings[i].entering == (firstEntering == (i % 2 == 0)));
  }
}

inline V3 unit(V3 v) {
  ir::Real l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {v[0] / l, v[1] / l, v[2] / l};
}

// Answers from the long double reference interpreter, in query()'s form.
inline Answer<long double> askReference(const Interpreter<long double> &ref, const long double o[3],
                                        const long double d[3], long double tmin) {
  Answer<long double> a{};
  RayHit<long double> h = ref.hit(o, d, tmin);
  a.t = h.t;
  a.leaf = h.leaf;
  for (int k = 0; k < 3; ++k)
    a.normal[k] = h.normal[k];
  CHECK(ref.phi(o, d, tmin) == h.t);
  std::vector<RayHit<long double>> cs;
  ref.crossings(o, d, tmin, cs);
  for (size_t i = 0; i < cs.size(); ++i) {
    CHECK_FALSE(std::isnan(cs[i].t));
    if (i > 0)
      CHECK(cs[i].t >= cs[i - 1].t);
    a.crossings.push_back({cs[i].t, {cs[i].normal[0], cs[i].normal[1], cs[i].normal[2]}, cs[i].leaf, cs[i].entering});
  }
  CHECK((cs.empty() ? std::numeric_limits<long double>::infinity() : cs[0].t) == h.t);
  return a;
}

// Runs f(ask, extent) for every engine of precision T: each backend's table
// for float and double, the reference interpreter for long double. ask(o, d,
// tmin) returns an Answer<T>.
template <class T, class F> void forEachAsker(const ir::Scene &scene, F &&f) {
  const T extent = static_cast<T>(scene.extent);
  if constexpr (std::is_same_v<T, long double>) {
    Interpreter<long double> ref(scene);
    INFO("reference interpreter, long double");
    f([&](const T *o, const T *d, T tmin) { return askReference(ref, o, d, tmin); }, extent);
  } else {
    for (auto &[name, make] : allBackends()) {
      std::unique_ptr<Backend> b = make(scene);
      const csgc_scene &table = b->table();
      INFO("backend " << name << (sizeof(T) == 4 ? " f32" : " f64"));
      f([&](const T *o, const T *d, T tmin) { return query<T>(table, o, d, tmin); }, extent);
    }
  }
}

} // namespace csgc::test
