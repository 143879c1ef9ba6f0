// stability_test.cpp: the hard cases of NUMERICS.md ("Hard cases every engine
// must survive") for every engine and precision, scalar and packet, with the
// JIT's FMA contraction off and on.
//
// Each case is a scene, a ray and the regularized answer worked out by hand
// (or "reference" where only the long double interpreter can say). Checks:
// - the reference (Interpreter<long double>) gives the hand answer;
// - every engine: no NaN, crossings sorted and alternating, phi equal to the
//   first crossing, a miss exactly where the reference misses, and
//   |t - t_ref| <= kUlps * eps(T) * cond * max(|t_ref|, extent), where t_ref
//   is the reference on the same T-rounded ray and cond is the case's stated
//   conditioning (1 for a transversal hit).
#include "scene_builder.h"

#include "compiler/interp/interp_backend.h"
#include "compiler/interp/interpreter.h"
#include "compiler/jit/jit.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace {

using csgc::test::SceneBuilder;
using csgc::test::scaling;
using csgc::test::translation;
using L = long double;
const L kInfL = std::numeric_limits<L>::infinity();
constexpr L kPi = 3.14159265358979323846264338327950288L;

// The error bound in units of eps(T) times max(|t_ref|, extent).
constexpr double kUlps = 64;

struct Ray {
  L o[3], d[3];
  L expect;        // the hand answer; NaN: "whatever the reference says"
  double cond = 1; // stated amplification of the bound (near-degenerate rays)
  std::string what;
};

struct Case {
  std::string name;
  csgc::ir::Scene scene;
  std::vector<Ray> rays;
};

const L kAny = std::numeric_limits<L>::quiet_NaN();

Ray ray(std::string what, std::initializer_list<L> o, std::initializer_list<L> d, L expect, double cond = 1) {
  Ray r;
  std::copy(o.begin(), o.end(), r.o);
  std::copy(d.begin(), d.end(), r.d);
  r.expect = expect;
  r.cond = cond;
  r.what = std::move(what);
  return r;
}

std::vector<Case> hardCases() {
  std::vector<Case> cases;
  auto add = [&](std::string name, SceneBuilder &b, std::vector<Ray> rays) {
    cases.push_back({std::move(name), b.finish(), std::move(rays)});
  };
  { // far small sphere, 0.5 and 0.99 of r off centre
    SceneBuilder b;
    b.sphere({0, 0, 0}, 1);
    std::vector<Ray> rs;
    for (L dist : {1e3L, 1e4L, 1e5L})
      for (L off : {0.5L, 0.99L})
        rs.push_back(ray("far " + std::to_string(double(dist)) + " off " + std::to_string(double(off)),
                         {off, 0, -dist}, {0, 0, 1}, dist - std::sqrt(1 - off * off)));
    rs.push_back(ray("exact tangent", {1, 0, -5}, {0, 0, 1}, kInfL));
    rs.push_back(ray("on surface, outward", {0, 0, -1}, {0, 0, -1}, 0));
    rs.push_back(ray("on surface, inward", {0, 0, -1}, {0, 0, 1}, 0));
    rs.push_back(ray("on surface, tangential", {0, 0, -1}, {1, 0, 0}, kInfL));
    add("sphere", b, rs);
  }
  { // huge sphere hit from just outside
    SceneBuilder b;
    b.sphere({0, 0, 0}, 1e6L);
    add("huge sphere", b, {ray("just outside", {0, 0, -1e6L - 1}, {0, 0, 1}, 1)});
  }
  { // sphere under translate(1e6) and a non-uniform scale, non-unit direction
    SceneBuilder b;
    b.mapped(b.sphere({0, 0, 0}, 1), csgc::ir::compose(translation(1e6L, 0, 0), scaling(2, 1, 0.5L)));
    add("mapped sphere", b,
        {ray("down the z axis, |d| = 3", {1e6L, 0, -10}, {0, 0, 3}, 9.5L / 3),
         ray("along x, |d| = 0.5", {1e6L - 10, 0, 0.25L}, {0.5L, 0, 0}, (10 - 2 * std::sqrt(0.75L)) / 0.5L)});
  }
  { // infinite cylinder of radius 1 about the z axis
    SceneBuilder b;
    b.infiniteCylinder({0, 0, 0}, {0, 0, 1}, 1);
    std::vector<Ray> rs;
    rs.push_back(ray("parallel inside", {0.5L, 0, 0}, {0, 0, 1}, kInfL));
    rs.push_back(ray("parallel outside", {2, 0, 0}, {0, 0, 1}, kInfL));
    for (L a : {1e-4L, 1e-6L})
      rs.push_back(ray("off axis " + std::to_string(double(a)) + " rad", {0, 0, 0}, {std::sin(a), 0, std::cos(a)},
                       1 / std::sin(a)));
    rs.push_back(ray("on the surface line", {1, 0, 0}, {0, 0, 1}, kInfL));
    rs.push_back(ray("tangent", {1, -5, 0}, {0, 1, 0}, kInfL));
    add("infinite cylinder", b, rs);
  }
  { // thin far cylinder
    SceneBuilder b;
    b.infiniteCylinder({1e4L, 0, 0}, {0, 0, 1}, 0.01L);
    add("thin far cylinder", b,
        {ray("through, 0.5 r off", {0, 0.005L, 0}, {1, 0, 0}, 1e4L - std::sqrt(1e-4L - 2.5e-5L))});
  }
  { // a 30 degree cone, apex at the origin, opening up
    SceneBuilder b;
    b.cone({0, 0, 0}, {0, 0, 1}, 30);
    L s = std::sin(kPi / 6), c = std::cos(kPi / 6);
    add("cone 30", b,
        {ray("along the axis from below the apex", {0, 0, -1}, {0, 0, 1}, 1),
         ray("through the apex sideways", {-1, 0, 0}, {1, 0, 0}, kInfL),
         ray("parallel to a generator (c2 = 0)", {0.5L, 0, 0}, {-s, 0, c}, kAny, 1e3),
         ray("only the mirror nappe", {-5, 0, -3}, {1, 0, 0}, kInfL),
         ray("between the nappes", {2, 0, 0}, {0, 1, 0}, kInfL),
         ray("from above, through both walls", {-5, 0, 2}, {1, 0, 0}, 5 - 2 * std::tan(kPi / 6))});
  }
  for (L deg : {0.01L, 89.99L}) { // very thin and very flat cones
    SceneBuilder b;
    b.cone({0, 0, 0}, {0, 0, 1}, deg);
    L w = std::tan(deg * kPi / 180); // half-width at height 1
    // In f32, cos(0.01 deg) = 1 - 1.5e-8 rounds to 1.0f: the f32 opening comes from the sin passed alongside.
    add("cone " + std::to_string(double(deg)), b,
        {ray("along the axis from below", {0, 0, -1}, {0, 0, 1}, 1),
         ray("across at height 1 from inside", {0, 0, 1}, {1, 0, 0}, w, 1e2)});
  }
  { // half-space z <= 0: rays in its plane with +0 and -0 components
    SceneBuilder b;
    b.halfSpace({0, 0, 1}, 0);
    add("half-space", b,
        {ray("in the plane, +0", {0, 0, 0}, {1, 0, 0.0L}, kInfL),
         ray("in the plane, -0", {0, 0, 0}, {1, 0, -0.0L}, kInfL),
         ray("parallel 1e-30 above", {0, 0, 1e-30L}, {1, -0.0L, 0.0L}, kInfL),
         ray("parallel 1e-30 below", {0, 0, -1e-30L}, {1, 0.0L, -0.0L}, kInfL),
         ray("down from 1e-30", {0, 0, 1e-30L}, {0, 0, -1}, 1e-30L)});
  }
  { // ray along a box edge
    SceneBuilder b;
    b.box({0, 0, 0}, {1, 1, 1});
    add("box edge", b,
        {ray("along the edge x = y = 0", {0, 0, -1}, {0, 0, 1}, 1),
         ray("in the face x = 0, from inside the face", {0, 0.5L, 0.5L}, {0, 0, 1}, 0.5L)});
  }
  for (bool viaMap : {false, true}) { // boxes sharing the face x = 1, B through scale(0.7) and translate(1)
    SceneBuilder b;
    int a = b.box({0, 0, 0}, {1, 1, 1});
    int bx = b.box({0, 0, 0}, {1, 1, 1});
    csgc::ir::Affine t = csgc::ir::compose(translation(1, 0, 0), scaling(0.7L, 1, 1));
    viaMap ? b.mapped(bx, t) : b.folded(bx, t);
    b.unite({a, bx});
    std::vector<Ray> rs;
    for (int k = 0; k < 8; ++k) {
      L y = 0.1L + 0.1L * k, z = 0.93L - 0.11L * k;
      rs.push_back(ray("through the shared face " + std::to_string(k), {0.5L, y, z}, {1, 0.001L * k, -0.001L * k},
                       1.2L));
    }
    add(std::string("shared face ") + (viaMap ? "mapped" : "folded"), b, rs);
  }
  { // difference with a coplanar cut built through a transform
    SceneBuilder b;
    int a = b.box({0, 0, 0}, {1, 1, 1});
    int cut = b.box({0, 0, 0}, {1, 1, 1});
    b.folded(cut, csgc::ir::compose(translation(0.5L, 0, 0), scaling(0.5L, 1, 1)));
    b.subtract({a, cut});
    add("coplanar cut", b,
        {ray("inside to the cut", {0.25L, 0.5L, 0.5L}, {1, 0, 0}, 0.25L),
         ray("from outside across", {-1, 0.5L, 0.5L}, {1, 0, 0}, 1),
         ray("in the shared top face", {0.25L, 0.5L, 1}, {1, 0, 0}, 0.25L, 1e2),
         ray("into the cut from beyond", {2, 0.5L, 0.5L}, {-1, 0, 0}, 1.5L)});
  }
  { // two spheres touching at the origin
    SceneBuilder b;
    b.unite({b.sphere({-1, 0, 0}, 1), b.sphere({1, 0, 0}, 1)});
    add("tangent spheres", b,
        {ray("from outside through the contact", {-3, 0, 0}, {1, 0, 0}, 1),
         ray("from inside the first", {-0.5L, 0, 0}, {1, 0, 0}, 2.5L),
         ray("at the contact, across", {0, 0, -3}, {0, 0, 1}, kInfL)});
  }
  { // A - A with A built through T and T^-1 (a mapped copy of the same sphere)
    SceneBuilder b;
    int a = b.sphere({0.3L, 0.2L, 0.1L}, 1);
    int a2 = b.sphere({0.3L, 0.2L, 0.1L}, 1);
    csgc::ir::Affine t = csgc::ir::compose(translation(0.1L, 0.2L, 0.3L), scaling(3, 0.7L, 1.3L));
    b.mapped(a2, csgc::ir::compose(t, csgc::ir::inverse(t)));
    b.subtract({a, a2});
    add("A - A", b,
        {ray("through the centre", {-3, 0.2L, 0.1L}, {1, 0, 0}, kInfL),
         ray("from inside", {0.3L, 0.2L, 0.1L}, {0.3L, 0.5L, 0.8L}, kInfL)});
  }
  { // A intersected with the complement of A (a big box minus A)
    SceneBuilder b;
    int a = b.box({0, 0, 0}, {1, 1, 1});
    int big = b.box({-5, -5, -5}, {5, 5, 5});
    int a2 = b.box({0, 0, 0}, {1, 1, 1});
    b.intersect({a, b.subtract({big, a2})});
    add("A and not A", b,
        {ray("through", {-2, 0.5L, 0.5L}, {1, 0, 0}, kInfL),
         ray("along a face", {-2, 0, 0.5L}, {1, 0, 0}, kInfL)});
  }
  return cases;
}

// --- engines ------------------------------------------------------------------

struct EngineUnderTest {
  std::string name;
  std::unique_ptr<csgc::Backend> backend;
};

template <class T> struct Api;
template <> struct Api<double> {
  static double phi(const csgc_scene &s, const double *o, const double *d) { return s.phi_f64(s.self, o, d, 0.0); }
  static int width(const csgc_scene &s) { return s.packet_width_f64; }
  static void packet(const csgc_scene &s, const double *rays, double *t) { s.phi_packet_f64(s.self, rays, 0.0, t); }
  static int crossings(const csgc_scene &s, const double *o, const double *d, std::vector<double> &t,
                       std::vector<int> &entering) {
    std::vector<csgc_crossing_f64> buf(std::max(1, s.max_crossings));
    int n = s.crossings_f64(s.self, o, d, 0.0, buf.data(), static_cast<int32_t>(buf.size()));
    for (int i = 0; i < n && i < static_cast<int>(buf.size()); ++i) {
      t.push_back(buf[i].t);
      entering.push_back(buf[i].entering);
    }
    return n;
  }
};
template <> struct Api<float> {
  static float phi(const csgc_scene &s, const float *o, const float *d) { return s.phi_f32(s.self, o, d, 0.0f); }
  static int width(const csgc_scene &s) { return s.packet_width_f32; }
  static void packet(const csgc_scene &s, const float *rays, float *t) { s.phi_packet_f32(s.self, rays, 0.0f, t); }
  static int crossings(const csgc_scene &s, const float *o, const float *d, std::vector<float> &t,
                       std::vector<int> &entering) {
    std::vector<csgc_crossing_f32> buf(std::max(1, s.max_crossings));
    int n = s.crossings_f32(s.self, o, d, 0.0f, buf.data(), static_cast<int32_t>(buf.size()));
    for (int i = 0; i < n && i < static_cast<int>(buf.size()); ++i) {
      t.push_back(buf[i].t);
      entering.push_back(buf[i].entering);
    }
    return n;
  }
};

template <class T>
void checkRay(const std::string &engine, const Case &c, const Ray &r, const csgc_scene &s,
              const csgc::Interpreter<L> &ref) {
  T o[3], d[3];
  L ol[3], dl[3];
  for (int k = 0; k < 3; ++k) {
    o[k] = static_cast<T>(r.o[k]);
    d[k] = static_cast<T>(r.d[k]);
    ol[k] = o[k];
    dl[k] = d[k];
  }
  const L tRef = ref.phi(ol, dl, 0.0L);
  const L extent = ref.extent();
  const L len = std::sqrt(dl[0] * dl[0] + dl[1] * dl[1] + dl[2] * dl[2]);
  const L bound = kUlps * std::numeric_limits<T>::epsilon() * r.cond * std::max(std::fabs(tRef), extent) / len;
  const bool refHit = tRef < kInfL;

  INFO(engine << " / " << c.name << " / " << r.what << " (" << (sizeof(T) == 8 ? "f64" : "f32") << ")");
  INFO("reference t = " << static_cast<double>(tRef) << ", bound " << static_cast<double>(bound));

  // A reference span no longer than T's regularization tolerance (NUMERICS.md
  // "Policy") is not solid in T: the engine may drop it, and that is the
  // regularized answer in T (a 0.017 chord at t = 1e4 in f32, for example).
  bool belowTolerance = false;
  for (const auto &sp : ref.spans(ol, dl)) {
    L m = std::max(std::fabs(sp.t0), std::fabs(sp.t1));
    if ((sp.t0 == tRef || sp.t1 == tRef) && m < kInfL &&
        sp.t1 - sp.t0 <= 2 * static_cast<L>(csgc::kernels::tolerance<T>(static_cast<T>(m), static_cast<T>(extent))))
      belowTolerance = true;
  }

  // scalar
  T t = Api<T>::phi(s, o, d);
  INFO("scalar t = " << static_cast<double>(t) << (belowTolerance ? " (reference span below T's tolerance)" : ""));
  CHECK_FALSE(std::isnan(t));
  const bool hit = t < std::numeric_limits<T>::infinity();
  CHECK((hit == refHit || (belowTolerance && !hit)));
  if (refHit && std::isfinite(t))
    CHECK(std::fabs(static_cast<L>(t) - tRef) <= bound);

  // packet: the ray in every lane
  const int w = std::max(1, Api<T>::width(s));
  std::vector<T> rays(6 * w), tp(w);
  for (int l = 0; l < w; ++l)
    for (int k = 0; k < 3; ++k) {
      rays[k * w + l] = o[k];
      rays[(3 + k) * w + l] = d[k];
    }
  Api<T>::packet(s, rays.data(), tp.data());
  for (int l = 0; l < w; ++l) {
    INFO("packet lane " << l << " t = " << static_cast<double>(tp[l]));
    CHECK((tp[l] == t || (std::isnan(tp[l]) && std::isnan(t))));
  }

  // crossings: sorted, alternating, the first one is phi
  std::vector<T> ts;
  std::vector<int> ent;
  int n = Api<T>::crossings(s, o, d, ts, ent);
  CHECK(n <= s.max_crossings);
  for (size_t i = 0; i < ts.size(); ++i) {
    CHECK_FALSE(std::isnan(ts[i]));
    if (i > 0) {
      CHECK(ts[i - 1] <= ts[i]);
      CHECK(ent[i - 1] != ent[i]);
    }
  }
  if (!ts.empty())
    CHECK(ts[0] == t);
  else
    CHECK(t == std::numeric_limits<T>::infinity());
}

// The reference must give the hand answer (in long double, on the exact rays).
void checkReference(const Case &c, const csgc::Interpreter<L> &ref) {
  for (const Ray &r : c.rays) {
    if (std::isnan(r.expect))
      continue;
    L t = ref.phi(r.o, r.d, 0.0L);
    INFO("reference / " << c.name << " / " << r.what << ": t = " << static_cast<double>(t) << ", expected "
                        << static_cast<double>(r.expect));
    if (r.expect == kInfL) {
      CHECK(t == kInfL);
    } else {
      L scale = std::max(std::fabs(r.expect), ref.extent());
      CHECK(std::fabs(t - r.expect) <= 1e-12L * r.cond * scale);
    }
  }
}

void runEngine(const std::string &engine, const Case &c, const csgc_scene &s, const csgc::Interpreter<L> &ref) {
  for (const Ray &r : c.rays) {
    checkRay<double>(engine, c, r, s, ref);
    checkRay<float>(engine, c, r, s, ref);
  }
}

} // namespace

TEST_CASE("stability: the reference gives the regularized hand answers", "[stability]") {
  for (const Case &c : hardCases())
    checkReference(c, csgc::Interpreter<L>(c.scene));
}

TEST_CASE("stability: the interpreter survives the hard cases", "[stability]") {
  for (const Case &c : hardCases()) {
    csgc::Interpreter<L> ref(c.scene);
    auto backend = csgc::makeInterpreterBackend(c.scene);
    runEngine("interp", c, backend->table(), ref);
  }
}

TEST_CASE("stability: the JIT survives the hard cases, FMA off and on", "[stability][jit]") {
  for (bool fma : {false, true}) {
    csgc::jit::JitOptions opt;
    opt.fma = fma;
    opt.optLevel = 1; // contraction happens in codegen at any level; O1 keeps the suite fast
    for (const Case &c : hardCases()) {
      csgc::Interpreter<L> ref(c.scene);
      std::string error;
      auto backend = csgc::jit::compileScene(c.scene, opt, &error);
      INFO(c.name << ": " << error);
      REQUIRE(backend);
      runEngine(fma ? "jit-fma" : "jit", c, backend->table(), ref);
    }
  }
}
