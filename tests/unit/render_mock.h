// render_mock.h: an analytic csgc_scene for the renderer's tests.
//
// The union of an optional ball and an optional half-space
// {x : (x - point).normal >= 0} (LANGUAGE.md's plane), with the exact
// interval algebra of two intervals, in both precisions, scalar and packet
// forms. It counts calls so tests can see which entry points were used.
#pragma once

#include "runtime/csgc.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>

namespace csgc::render::test {

struct MockScene {
  bool hasSphere = true;
  std::array<double, 3> centre{0, 0, 0};
  double radius = 1;
  bool hasPlane = false;
  std::array<double, 3> planePoint{0, 0, -1};
  std::array<double, 3> planeNormal{0, 0, -1}; // solid: the side it points to
  mutable std::atomic<uint64_t> scalarCalls{0}, packetCalls{0};
  csgc_scene table{};

  // Fills the table; packets = false leaves the packet entry points null.
  void build(bool packets = true);
  void resetCounts() {
    scalarCalls = 0;
    packetCalls = 0;
  }
};

namespace detail {

template <class T> struct End {
  T t;
  T n[3];
  int32_t leaf;
};
template <class T> struct Interval {
  bool any = false;
  End<T> lo, hi;
};

template <class T> Interval<T> sphereInterval(const MockScene &m, const T o[3], const T d[3]) {
  Interval<T> iv;
  T f[3], c[3];
  for (int k = 0; k < 3; ++k) {
    c[k] = T(m.centre[k]);
    f[k] = o[k] - c[k];
  }
  T a = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  T b = f[0] * d[0] + f[1] * d[1] + f[2] * d[2];
  T q[3];
  for (int k = 0; k < 3; ++k) q[k] = f[k] - (b / a) * d[k];
  T r = T(m.radius);
  T disc = r * r - (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  if (!(disc > 0)) return iv;
  T root = std::sqrt(a * disc);
  T t0 = (-b - root) / a, t1 = (-b + root) / a;
  iv.any = true;
  iv.lo.t = t0;
  iv.hi.t = t1;
  for (int k = 0; k < 3; ++k) {
    iv.lo.n[k] = (o[k] + t0 * d[k] - c[k]) / r;
    iv.hi.n[k] = (o[k] + t1 * d[k] - c[k]) / r;
  }
  iv.lo.leaf = iv.hi.leaf = 0;
  return iv;
}

template <class T> Interval<T> planeInterval(const MockScene &m, const T o[3], const T d[3]) {
  constexpr T inf = std::numeric_limits<T>::infinity();
  Interval<T> iv;
  T g = 0, dm = 0;
  for (int k = 0; k < 3; ++k) {
    g += (o[k] - T(m.planePoint[k])) * T(m.planeNormal[k]);
    dm += d[k] * T(m.planeNormal[k]);
  }
  iv.lo.leaf = iv.hi.leaf = 1;
  for (int k = 0; k < 3; ++k) iv.lo.n[k] = iv.hi.n[k] = -T(m.planeNormal[k]);
  if (dm == 0) {
    if (!(g >= 0)) return iv;
    iv.any = true;
    iv.lo.t = -inf;
    iv.hi.t = inf;
    return iv;
  }
  T root = -g / dm;
  iv.any = true;
  iv.lo.t = dm > 0 ? root : -inf;
  iv.hi.t = dm > 0 ? inf : root;
  return iv;
}

// The first finite crossing t >= tmin of the union; false when none.
template <class T>
bool firstCrossing(const MockScene &m, const T o[3], const T d[3], T tmin, End<T> &out) {
  Interval<T> list[2];
  int n = 0;
  if (m.hasSphere) {
    Interval<T> s = sphereInterval(m, o, d);
    if (s.any) list[n++] = s;
  }
  if (m.hasPlane) {
    Interval<T> p = planeInterval(m, o, d);
    if (p.any) list[n++] = p;
  }
  if (n == 2 && list[1].lo.t < list[0].lo.t) std::swap(list[0], list[1]);
  if (n == 2 && list[1].lo.t <= list[0].hi.t) { // overlapping: merge
    if (list[1].hi.t > list[0].hi.t) list[0].hi = list[1].hi;
    n = 1;
  }
  for (int k = 0; k < n; ++k) {
    for (const End<T> *e : {&list[k].lo, &list[k].hi}) {
      if (std::isfinite(e->t) && e->t >= tmin) {
        out = *e;
        return true;
      }
    }
  }
  return false;
}

template <class T, class Hit> int32_t hitScalar(const void *self, const T *o, const T *d, T tmin, Hit *out) {
  auto &m = *static_cast<const MockScene *>(self);
  ++m.scalarCalls;
  End<T> e;
  if (!firstCrossing(m, o, d, tmin, e)) {
    out->t = std::numeric_limits<T>::infinity();
    out->normal[0] = out->normal[1] = out->normal[2] = 0;
    out->leaf = -1;
    return 0;
  }
  out->t = e.t;
  for (int k = 0; k < 3; ++k) out->normal[k] = e.n[k];
  out->leaf = e.leaf;
  return 1;
}

template <class T> T phiScalar(const void *self, const T *o, const T *d, T tmin) {
  auto &m = *static_cast<const MockScene *>(self);
  ++m.scalarCalls;
  End<T> e;
  return firstCrossing(m, o, d, tmin, e) ? e.t : std::numeric_limits<T>::infinity();
}

template <class T, int W> void phiPacket(const void *self, const T *rays, T tmin, T *t_out) {
  auto &m = *static_cast<const MockScene *>(self);
  ++m.packetCalls;
  for (int lane = 0; lane < W; ++lane) {
    T o[3] = {rays[lane], rays[W + lane], rays[2 * W + lane]};
    T d[3] = {rays[3 * W + lane], rays[4 * W + lane], rays[5 * W + lane]};
    End<T> e;
    t_out[lane] = firstCrossing(m, o, d, tmin, e) ? e.t : std::numeric_limits<T>::infinity();
  }
}

template <class T, int W>
void hitPacket(const void *self, const T *rays, T tmin, T *out, int32_t *leaf_out) {
  auto &m = *static_cast<const MockScene *>(self);
  ++m.packetCalls;
  for (int lane = 0; lane < W; ++lane) {
    T o[3] = {rays[lane], rays[W + lane], rays[2 * W + lane]};
    T d[3] = {rays[3 * W + lane], rays[4 * W + lane], rays[5 * W + lane]};
    End<T> e;
    bool hit = firstCrossing(m, o, d, tmin, e);
    out[lane] = hit ? e.t : std::numeric_limits<T>::infinity();
    for (int k = 0; k < 3; ++k) out[(1 + k) * W + lane] = hit ? e.n[k] : T(0);
    leaf_out[lane] = hit ? e.leaf : -1;
  }
}

} // namespace detail

inline void MockScene::build(bool packets) {
  table = csgc_scene{};
  table.self = this;
  table.leaf_count = 2;
  table.max_crossings = 4;
  table.packet_width_f64 = packets ? 4 : 0;
  table.packet_width_f32 = packets ? 8 : 0;
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    table.bounds_lo[k] = hasPlane ? -inf : centre[k] - radius;
    table.bounds_hi[k] = hasPlane ? inf : centre[k] + radius;
  }
  table.extent = 2 * radius;
  table.phi_f64 = &detail::phiScalar<double>;
  table.hit_f64 = &detail::hitScalar<double, csgc_hit_f64>;
  table.phi_f32 = &detail::phiScalar<float>;
  table.hit_f32 = &detail::hitScalar<float, csgc_hit_f32>;
  if (packets) {
    table.phi_packet_f64 = &detail::phiPacket<double, 4>;
    table.hit_packet_f64 = &detail::hitPacket<double, 4>;
    table.phi_packet_f32 = &detail::phiPacket<float, 8>;
    table.hit_packet_f32 = &detail::hitPacket<float, 8>;
  }
}

} // namespace csgc::render::test
