// rays.cpp: ray families, the long double reference and the conditioning rule.
#include "bench/rays.h"

#include "compiler/interp/interpreter.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>

namespace csgc::bench {

const char *familyName(RayFamily f) {
  switch (f) {
  case RayFamily::Camera: return "camera";
  case RayFamily::Random: return "random";
  case RayFamily::Inside: return "inside";
  case RayFamily::Grazing: return "grazing";
  }
  return "?";
}

namespace {

using V3 = std::array<double, 3>;
using L3 = std::array<long double, 3>;

V3 add(V3 a, V3 b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 sub(V3 a, V3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 mul(double s, V3 a) { return {s * a[0], s * a[1], s * a[2]}; }
double dot(V3 a, V3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(V3 a, V3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
V3 unit(V3 a) { return mul(1 / std::sqrt(dot(a, a)), a); }

// Two unit vectors perpendicular to d and to each other.
void basis(V3 d, V3 &e1, V3 &e2) {
  V3 a = std::fabs(d[0]) < 0.6 ? V3{1, 0, 0} : (std::fabs(d[1]) < 0.6 ? V3{0, 1, 0} : V3{0, 0, 1});
  e1 = unit(cross(d, a));
  e2 = unit(cross(d, e1));
}

// The finite region the rays aim at: the leaves' finite boxes, or a box of
// side 10 around the unbounded leaves' anchors when no leaf is bounded.
void region(const ir::Scene &scene, V3 &lo, V3 &hi) {
  ir::Box finite;
  for (const ir::Leaf &l : scene.leaves)
    if (l.bounds.bounded())
      finite.include(l.bounds);
  if (!finite.empty()) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = static_cast<double>(finite.lo[k]);
      hi[k] = static_cast<double>(finite.hi[k]);
    }
    return;
  }
  V3 c{0, 0, 0};
  int n = 0;
  for (const ir::Leaf &l : scene.leaves)
    if (l.unbounded) {
      for (int k = 0; k < 3; ++k)
        c[k] += static_cast<double>(l.anchor[k]);
      ++n;
    }
  if (n > 0)
    c = mul(1.0 / n, c);
  for (int k = 0; k < 3; ++k) {
    lo[k] = c[k] - 5;
    hi[k] = c[k] + 5;
  }
}

struct RefAnswer {
  long double t;
  L3 n;
};

RefAnswer refHit(const Interpreter<long double> &interp, const L3 &o, const L3 &d) {
  RayHit<long double> h = interp.hit(o.data(), d.data(), 0.0L);
  return {h.t, {h.normal[0], h.normal[1], h.normal[2]}};
}

// The conditioning rule of rays.h for one ray given in long double.
bool wellConditioned(const Interpreter<long double> &interp, const L3 &o, const L3 &d, const RefAnswer &a,
                     double delta, double extent) {
  const long double inf = std::numeric_limits<long double>::infinity();
  bool hit = a.t < inf;
  long double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (hit) {
    long double c = std::fabs(a.n[0] * d[0] + a.n[1] * d[1] + a.n[2] * d[2]) / len;
    if (!(c >= kMinCosine))
      return false;
  }
  V3 dv{static_cast<double>(d[0]), static_cast<double>(d[1]), static_cast<double>(d[2])};
  V3 e1, e2;
  basis(unit(dv), e1, e2);
  const long double shift = static_cast<long double>(delta) * extent;
  const long double maxDt = kMaxGrowth * shift / len; // t is in units of |d|
  for (int k = 0; k < 4; ++k) {
    V3 e = k < 2 ? e1 : e2;
    long double sgn = (k & 1) ? -1 : 1;
    L3 op{o[0] + sgn * shift * e[0], o[1] + sgn * shift * e[1], o[2] + sgn * shift * e[2]};
    long double t = interp.phi(op.data(), d.data(), 0.0L);
    bool h = t < inf;
    if (h != hit)
      return false;
    if (hit && !(std::fabs(t - a.t) <= maxDt))
      return false;
  }
  return true;
}

template <class T> void pushRay(RaySet<T> &set, V3 o, V3 d) {
  for (int k = 0; k < 3; ++k) {
    set.o.push_back(static_cast<T>(o[k]));
    set.d.push_back(static_cast<T>(d[k]));
  }
}

} // namespace

RaySuite makeRaySuite(const ir::Scene &scene, int n, uint64_t seed, int threads) {
  RaySuite s;
  Interpreter<long double> interp(scene);
  s.extent = static_cast<double>(scene.extent);
  V3 lo, hi;
  region(scene, lo, hi);
  V3 c = mul(0.5, add(lo, hi));
  double radius = 0.5 * std::sqrt(dot(sub(hi, lo), sub(hi, lo)));
  if (!(radius > 0))
    radius = 0.5 * s.extent;
  for (int k = 0; k < 3; ++k)
    s.center[k] = c[k];
  s.radius = radius;

  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto randomUnit = [&] { return unit(V3{gauss(rng), gauss(rng), gauss(rng)}); };
  auto inRegion = [&] {
    return V3{lo[0] + uni(rng) * (hi[0] - lo[0]), lo[1] + uni(rng) * (hi[1] - lo[1]),
              lo[2] + uni(rng) * (hi[2] - lo[2])};
  };
  auto add1 = [&](V3 o, V3 d, RayFamily f) {
    pushRay(s.rays64, o, d);
    s.family.push_back(f);
  };
  auto randomRay = [&](V3 &o, V3 &d) {
    o = add(c, mul(1.5 * radius, randomUnit()));
    d = unit(sub(inRegion(), o));
  };

  const int nCamera = n / 4, nInside = n / 4, nGrazing = n / 4;
  const int nRandom = n - nCamera - nInside - nGrazing;

  // Camera rays: OpenSCAD's three-quarter view, the region's ball filling the frame.
  {
    V3 f = unit(V3{-1, 1.3, -0.9});
    V3 eye = sub(c, mul(2.2 * radius, f));
    V3 r = unit(cross(f, V3{0, 0, 1}));
    V3 u = cross(r, f);
    double tanHalf = std::tan(std::asin(1 / 2.2)) * 1.1;
    int side = std::max(1, static_cast<int>(std::ceil(std::sqrt(static_cast<double>(nCamera)))));
    for (int i = 0; i < nCamera; ++i) {
      int px = i % side, py = i / side;
      double sx = 2 * (px + uni(rng)) / side - 1, sy = 1 - 2 * (py + uni(rng)) / side;
      add1(eye, unit(add(f, add(mul(sx * tanHalf, r), mul(sy * tanHalf, u)))), RayFamily::Camera);
    }
  }
  for (int i = 0; i < nRandom; ++i) {
    V3 o, d;
    randomRay(o, d);
    add1(o, d, RayFamily::Random);
  }
  // Inside: rejection sampling of the region by the reference inside test.
  {
    int made = 0;
    for (int tries = 0; made < nInside && tries < 40 * std::max(1, nInside); ++tries) {
      V3 p = inRegion();
      L3 pl{p[0], p[1], p[2]};
      if (interp.inside(pl.data())) {
        add1(p, randomUnit(), RayFamily::Inside);
        ++made;
      }
    }
    for (; made < nInside; ++made) { // a scene with little volume in its region
      V3 o, d;
      randomRay(o, d);
      add1(o, d, RayFamily::Random);
    }
  }
  // Grazing: through a reference hit point, almost in its tangent plane;
  // a tenth exactly tangent to the plane there.
  for (int i = 0; i < nGrazing; ++i) {
    V3 o, d;
    RefAnswer a{std::numeric_limits<long double>::infinity(), {0, 0, 0}};
    for (int tries = 0; tries < 20 && !(a.t < std::numeric_limits<long double>::infinity()); ++tries) {
      randomRay(o, d);
      a = refHit(interp, {o[0], o[1], o[2]}, {d[0], d[1], d[2]});
    }
    if (!(a.t < std::numeric_limits<long double>::infinity())) {
      add1(o, d, RayFamily::Random);
      continue;
    }
    V3 x = add(o, mul(static_cast<double>(a.t), d));
    V3 nrm = unit(V3{static_cast<double>(a.n[0]), static_cast<double>(a.n[1]), static_cast<double>(a.n[2])});
    V3 e1, e2;
    basis(nrm, e1, e2);
    double phase = 6.283185307179586 * uni(rng);
    V3 tangent = add(mul(std::cos(phase), e1), mul(std::sin(phase), e2));
    double tilt = (i % 10 == 0) ? 0.0 : std::pow(10.0, -1 - 5 * uni(rng)) * (uni(rng) < 0.5 ? -1 : 1);
    V3 v = unit(add(tangent, mul(tilt, nrm)));
    add1(sub(x, mul(radius * (0.2 + 0.8 * uni(rng)), v)), v, RayFamily::Grazing);
  }

  for (size_t i = 0; i < s.rays64.o.size(); ++i) {
    s.rays32.o.push_back(static_cast<float>(s.rays64.o[i]));
    s.rays32.d.push_back(static_cast<float>(s.rays64.d[i]));
  }

  // References and conditioning, in parallel (the interpreter is reentrant).
  const size_t count = s.rays64.size();
  s.ref64.t.assign(count, 0);
  s.ref64.good.assign(count, 0);
  s.ref32.t.assign(count, 0);
  s.ref32.good.assign(count, 0);
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<size_t>(0, count, 64), [&](const tbb::blocked_range<size_t> &r) {
      for (size_t i = r.begin(); i != r.end(); ++i) {
        L3 o{s.rays64.o[3 * i], s.rays64.o[3 * i + 1], s.rays64.o[3 * i + 2]};
        L3 d{s.rays64.d[3 * i], s.rays64.d[3 * i + 1], s.rays64.d[3 * i + 2]};
        RefAnswer a = refHit(interp, o, d);
        s.ref64.t[i] = a.t;
        s.ref64.good[i] = wellConditioned(interp, o, d, a, kDeltaF64, s.extent);
        L3 o32{s.rays32.o[3 * i], s.rays32.o[3 * i + 1], s.rays32.o[3 * i + 2]};
        L3 d32{s.rays32.d[3 * i], s.rays32.d[3 * i + 1], s.rays32.d[3 * i + 2]};
        RefAnswer b = refHit(interp, o32, d32);
        s.ref32.t[i] = b.t;
        s.ref32.good[i] = wellConditioned(interp, o32, d32, b, kDeltaF32, s.extent);
      }
    });
  });
  return s;
}

} // namespace csgc::bench
