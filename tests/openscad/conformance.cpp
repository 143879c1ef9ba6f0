// conformance.cpp: csgc against OpenSCAD, on OpenSCAD's own examples.
//
//   openscad_conformance --examples DIR --cache DIR [--fn N] [--export-only]
//                        [--report] [--rays N] [--only NAME] [--engine jit|interp]
//
// For every example OpenSCAD ships (DIR/<category>/<name>.scad):
// - pure-3D ones (no node outside the language in their .csg export) must
//   compile without errors; then a few thousand seeded rays (camera grids
//   framing the bounds, random rays through the bounds) are cast and
//   (a) f32 and f64 agree with the long double reference to their precision,
//   (b) hits agree with OpenSCAD's own CGAL mesh, and distances to it stay
//       within the tessellation's error bound (see leafSagitta);
// - every other one must fail the check, and its first error must name the
//   first unsupported node at that node's position, and say what the
//   language models.
// Rays near creases and tangencies are skipped by one rule (see isClean).
// Exit status: 0 pass, 1 failures, 77 skipped (no openscad or no examples).
#include "compiler/interp/interp_backend.h"
#include "compiler/interp/interpreter.h"
#include "compiler/jit/jit.h"
#include "compiler/pipeline/pipeline.h"
#include "tests/openscad/exports.h"
#include "tests/openscad/mesh.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <mutex>
#include <random>
#include <thread>

using namespace csgc;
using namespace csgc::openscad;

namespace {

constexpr int kSkip = 77;

struct Options {
  std::string examples, cache, only, engine = "jit";
  int fn = 200;
  int jitMaxLeaves = -1; // scenes with more leaves use the interpreter (-1: no limit)
  int rays = 3000;
  bool exportOnly = false, report = false;
};

struct Failures {
  std::vector<std::string> lines;
  void add(std::string s) { lines.push_back(std::move(s)); }
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

V3 operator+(const V3 &a, const V3 &b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
V3 operator-(const V3 &a, const V3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 operator*(double s, const V3 &a) { return {s * a[0], s * a[1], s * a[2]}; }
double dot(const V3 &a, const V3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
V3 cross(const V3 &a, const V3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
V3 unit(const V3 &a) { return (1 / std::sqrt(dot(a, a))) * a; }

struct Ray {
  V3 o, d; // d unit
};

// --- rays --------------------------------------------------------------------

// Camera grids from three fixed viewpoints at 3 bounding radii, framing the
// bounding sphere with a 10% margin, plus random rays from a sphere of 3
// radii aimed at uniform points of the box. Seeded, so a failure reproduces.
std::vector<Ray> makeRays(const V3 &lo, const V3 &hi, int count, uint64_t seed) {
  const V3 c = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * std::sqrt(dot(hi - lo, hi - lo)), 1e-3);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0, 1);
  std::normal_distribution<double> gauss;
  std::vector<Ray> rays;
  const int perView = count / 6, side = std::max(2, int(std::sqrt(double(perView))));
  const V3 views[3] = {{1, 0.7, 0.5}, {-0.3, -1, 0.8}, {0.2, 0.4, -1}};
  for (const V3 &view : views) {
    const V3 w = unit(view), up = std::fabs(w[2]) < 0.9 ? V3{0, 0, 1} : V3{1, 0, 0};
    const V3 s = unit(cross(up, w)), v = cross(w, s);
    const V3 eye = c + 3 * radius * w;
    for (int i = 0; i < side; ++i)
      for (int j = 0; j < side; ++j) {
        const double x = (2 * (i + u01(rng)) / side - 1) * 1.1 * radius;
        const double y = (2 * (j + u01(rng)) / side - 1) * 1.1 * radius;
        rays.push_back({eye, unit((c + x * s + y * v) - eye)});
      }
  }
  while (int(rays.size()) < count) {
    const V3 dir = unit({gauss(rng), gauss(rng), gauss(rng)});
    const V3 o = c + 3 * radius * dir;
    const V3 target{lo[0] + u01(rng) * (hi[0] - lo[0]), lo[1] + u01(rng) * (hi[1] - lo[1]),
                    lo[2] + u01(rng) * (hi[2] - lo[2])};
    rays.push_back({o, unit(target - o)});
  }
  return rays;
}

// --- the tessellation's error bound -------------------------------------------

// The largest stretch of the leaf's frame-to-world map: 1/sigma_min of the
// linear part of leafFromWorld, bounded by the Frobenius norm of its inverse.
double worldStretch(const ir::Leaf &leaf) {
  if (!leaf.mapped) return 1;
  const auto &m = leaf.leafFromWorld;
  const long double a = m[0][0], b = m[0][1], c = m[0][2], d = m[1][0], e = m[1][1], f = m[1][2],
                    g = m[2][0], h = m[2][1], i = m[2][2];
  const long double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
  const long double cof[9] = {e * i - f * h, c * h - b * i, b * f - c * e,
                              f * g - d * i, a * i - c * g, c * d - a * f,
                              d * h - e * g, b * g - a * h, a * e - b * d};
  long double sum = 0;
  for (long double x : cof) sum += x * x;
  return double(std::sqrt(sum) / std::fabs(det));
}

// The largest radius of a cylinder/cone leaf: an infinite cylinder part's
// radius, or, for a cone part, its radius at the cap planes that cut it.
double leafRadius(const ir::Leaf &leaf) {
  double r = 0;
  for (const ir::Part &p : leaf.parts) {
    if (p.kind == ir::PartKind::Sphere || p.kind == ir::PartKind::InfiniteCylinder)
      r = std::max(r, double(p.s));
    if (p.kind != ir::PartKind::Cone) continue;
    const long double tanA = std::sqrt(1 - p.s * p.s) / p.s;
    for (const ir::Part &q : leaf.parts) {
      if (q.kind != ir::PartKind::HalfSpace) continue;
      const long double nb = q.a[0] * p.b[0] + q.a[1] * p.b[1] + q.a[2] * p.b[2];
      if (std::fabs(nb) < 0.5L) continue; // not a cap
      const long double na = q.a[0] * p.a[0] + q.a[1] * p.a[1] + q.a[2] * p.a[2];
      r = std::max(r, double(std::fabs((q.s - na) / nb) * tanA));
    }
  }
  return r;
}

// How far OpenSCAD's mesh of one leaf may lie from the exact surface, with
// n fragments. Its vertices are on the surface and the mesh lies inside it:
// - a cylinder or cone ring is a regular n-gon: a facet's sagitta is
//   r (1 - cos(pi/n));
// - a sphere is (n+1)/2 rings of n-gons, so each facet spans at most 2 pi/n
//   both around and along a meridian: its corners lie within sqrt(2) pi/n
//   of its centre on the sphere, and it is within r (1 - cos(sqrt(2) pi/n));
// - cubes and polyhedra are meshed exactly.
// In world space the distance grows by at most the leaf's stretch.
double leafSagitta(const ir::Leaf &leaf, int n) {
  const double r = leafRadius(leaf) * worldStretch(leaf);
  if (leaf.kindName == "sphere") return r * (1 - std::cos(std::sqrt(2.0) * M_PI / n));
  if (leaf.kindName == "cylinder") return r * (1 - std::cos(M_PI / n));
  return 0;
}

// --- one example ---------------------------------------------------------------

struct Row {
  std::string name;
  int rays = 0, clean = 0, agree = 0, cleanAgree = 0, precisionChecked = 0;
  double maxDev = 0, maxDevRatio = 0; // against the mesh: |dt| and |dt| / bound
  double maxErr64 = 0, maxErr32 = 0;  // relative to the tolerance scale
  double compileSeconds = 0, traceSeconds = 0, cgalSeconds = -1;
  int triangles = 0, leaves = 0;
  std::string engine;
  bool ok = true;
};

struct Engines {
  std::unique_ptr<Backend> primary;  // what users call (the JIT unless --engine interp)
  std::unique_ptr<Backend> interp;   // the interpreter behind the same ABI
  std::unique_ptr<Interpreter<long double>> ref;
};

double phi64(const csgc_scene &s, const Ray &r, csgc_hit_f64 *h) {
  s.hit_f64(s.self, r.o.data(), r.d.data(), 0, h);
  return h->t;
}

// A ray is clean when four rays beside it, at distance rho, hit the same
// leaf (or all miss) with normals within 0.1 rad of its own. rho is four
// times the scene's largest sagitta (a crease or silhouette of the mesh is
// within about one sagitta of the exact one, so a ray that far from every
// crease sees the same surface in both) plus 1e-6 of the extent (float STL
// vertices and the 6-digit model leave that much even where nothing is
// tessellated). A tangent ray fails it: a neighbour misses or turns.
bool isClean(const csgc_scene &s, const Ray &r, const csgc_hit_f64 &h, double rho) {
  const V3 a = unit(cross(r.d, std::fabs(r.d[0]) < 0.9 ? V3{1, 0, 0} : V3{0, 1, 0}));
  const V3 b = cross(r.d, a);
  const V3 offsets[4] = {rho * a, -rho * a, rho * b, -rho * b};
  for (const V3 &off : offsets) {
    csgc_hit_f64 p{};
    phi64(s, Ray{r.o + off, r.d}, &p);
    if (p.leaf != h.leaf) return false;
    if (h.leaf < 0) continue;
    const double c = p.normal[0] * h.normal[0] + p.normal[1] * h.normal[1] + p.normal[2] * h.normal[2];
    if (!(c >= std::cos(0.1))) return false;
  }
  return true;
}

// Float inputs as the f32 entry points see them, widened exactly.
template <class T> void toArray(const V3 &v, T out[3]) {
  for (int k = 0; k < 3; ++k) out[k] = static_cast<T>(v[k]);
}

void checkPure(const Options &opt, const Example &ex, Row &row, Failures &fail) {
  const std::string tag = ex.name + ": ";
  // Source to callable: read, parse, check, lower, code generation.
  const auto t0 = Clock::now();
  std::string err;
  SourcePtr src = readSourceFile(ex.csg, &err);
  if (!src) {
    fail.add(tag + err);
    return;
  }
  Compilation comp(src);
  compileSource(comp);
  if (comp.diags.hasErrors() || !comp.scene) {
    fail.add(tag + "does not compile:\n" + comp.diags.render());
    return;
  }
  const ir::Scene &scene = *comp.scene;
  Engines eng;
  row.leaves = int(scene.leaves.size());
  // JIT compile time grows with the scene (minutes for example024's 221
  // leaves on a loaded machine), so the quick run may cap it; the
  // interpreter computes the same kernels (tests/unit/jit_compare.cpp).
  const bool useJit = opt.engine == "jit" && (opt.jitMaxLeaves < 0 || row.leaves <= opt.jitMaxLeaves);
  row.engine = useJit ? "jit" : "interp";
  if (useJit) {
    eng.primary = jit::compileScene(scene, jit::JitOptions{}, &err);
    if (!eng.primary) {
      fail.add(tag + "jit failed: " + err);
      return;
    }
  } else {
    eng.primary = makeInterpreterBackend(scene);
  }
  row.compileSeconds = since(t0);
  eng.interp = makeInterpreterBackend(scene);
  eng.ref = std::make_unique<Interpreter<long double>>(scene);
  const csgc_scene &s = eng.primary->table();

  Mesh mesh;
  if (!ex.emptyModel && !loadStl(ex.stl, mesh, &err)) {
    fail.add(tag + err);
    return;
  }
  row.triangles = int(mesh.triangles.size());
  row.cgalSeconds = ex.stlRenderSeconds;
  const Bvh bvh(mesh);

  // Frame the rays by the scene's box; an empty scene by the unit box.
  V3 lo{-1, -1, -1}, hi{1, 1, 1};
  if (!scene.bounds.empty() && scene.bounds.bounded())
    for (int k = 0; k < 3; ++k) {
      lo[k] = double(scene.bounds.lo[k]);
      hi[k] = double(scene.bounds.hi[k]);
    }
  const std::vector<Ray> rays = makeRays(lo, hi, opt.rays, std::hash<std::string>{}(ex.name));
  row.rays = int(rays.size());

  std::vector<double> sagitta(scene.leaves.size());
  double maxSagitta = 0;
  for (size_t i = 0; i < scene.leaves.size(); ++i) {
    sagitta[i] = leafSagitta(scene.leaves[i], opt.fn);
    maxSagitta = std::max(maxSagitta, sagitta[i]);
  }
  const double extent = double(scene.extent);
  const double rho = 4 * maxSagitta + 1e-6 * extent;
  // Float STL vertices: each coordinate within 2^-24 of its size, so a facet
  // moves by at most sqrt(3) 2^-24 max|x| along its normal.
  const double vertexError = std::sqrt(3.0) * std::ldexp(mesh.maxAbsCoord, -24);

  // Our trace time: the primary engine's f64 hit over all rays, once.
  std::vector<csgc_hit_f64> hits(rays.size());
  const auto t1 = Clock::now();
  for (size_t i = 0; i < rays.size(); ++i) phi64(s, rays[i], &hits[i]);
  row.traceSeconds = since(t1);

  int reported = 0;
  auto report = [&](std::string msg) {
    row.ok = false;
    if (++reported <= 5) fail.add(tag + msg);
  };
  const auto &interp = eng.interp->table();
  for (size_t i = 0; i < rays.size(); ++i) {
    const Ray &r = rays[i];
    const csgc_hit_f64 &h = hits[i];
    const bool hit = h.leaf >= 0;
    const MeshHit m = bvh.intersect(r.o, r.d);
    const bool meshHit = m.triangle >= 0;
    row.agree += hit == meshHit;
    if (!isClean(s, r, h, rho)) continue;
    ++row.clean;
    row.cleanAgree += hit == meshHit;
    const std::string where = fmt::format("ray {} o=({:.17g}, {:.17g}, {:.17g}) d=({:.17g}, {:.17g}, {:.17g})",
                                          i, r.o[0], r.o[1], r.o[2], r.d[0], r.d[1], r.d[2]);
    if (hit != meshHit) {
      report(fmt::format("{}: csgc {} (t={}) but the mesh {} (t={})", where, hit ? "hits" : "misses",
                         h.t, meshHit ? "hits" : "misses", m.t));
      continue;
    }

    // (a) precisions: each against the reference on its own inputs.
    const double cosA = hit ? std::fabs(dot(r.d, {h.normal[0], h.normal[1], h.normal[2]})) : 1;
    long double oL[3], dL[3];
    toArray(r.o, oL);
    toArray(r.d, dL);
    const long double tRef = eng.ref->phi(oL, dL, 0);
    float of[3], df[3];
    toArray(r.o, of);
    toArray(r.d, df);
    long double ofL[3] = {of[0], of[1], of[2]}, dfL[3] = {df[0], df[1], df[2]};
    const long double tRef32 = eng.ref->phi(ofL, dfL, 0);
    // The regularization tolerance (16 ulps of max(|t|, extent), kernels.h)
    // is how far any crossing may legitimately move; a parameter rounded to
    // T moves it by its ulp over the cosine of incidence. Four tolerances
    // over the cosine (floored at 0.05: clean rays are not grazing beyond it)
    // is the precision each engine must meet.
    const double grazing = std::max(cosA, 0.05);
    auto within = [&](long double t, long double tr, double eps, double *worst) {
      if (std::isinf(t) || std::isinf(tr)) return std::isinf(t) && std::isinf(tr);
      const double scale = 4 * kernels::kToleranceUlps * eps * std::max(double(std::fabs(tr)), extent) / grazing;
      *worst = std::max(*worst, double(std::fabs(t - tr)) / scale);
      return std::fabs(t - tr) <= scale;
    };
    ++row.precisionChecked;
    for (const csgc_scene *engine : {&s, &interp}) {
      const double t64 = engine->phi_f64(engine->self, r.o.data(), r.d.data(), 0);
      const float t32 = engine->phi_f32(engine->self, of, df, 0);
      if (!within(t64, tRef, std::numeric_limits<double>::epsilon(), &row.maxErr64))
        report(fmt::format("{}: f64 {} t={:.17g}, reference {:.21Lg}", where,
                           engine == &s ? row.engine : "interp", t64, tRef));
      if (!within(t32, tRef32, std::numeric_limits<float>::epsilon(), &row.maxErr32))
        report(fmt::format("{}: f32 {} t={:.9g}, reference {:.21Lg}", where,
                           engine == &s ? row.engine : "interp", t32, tRef32));
    }
    if (!hit) continue;

    // (b) the mesh, with the sagitta of leafSagitta. Where the
    // ray meets the exact surface over the facet it meets, the surface lies
    // between the facet's plane and the parallel plane one sagitta out, so
    // the two hits differ by at most sagitta / cos(angle to the facet
    // normal); the smaller of the facet's and the exact normal's cosines
    // covers a hit on the next facet over. Float vertices add their error
    // the same way, and both hits their f64 rounding.
    const double cosMesh = std::fabs(dot(r.d, m.normal));
    const double cosBound = std::max(std::min(cosMesh, cosA), 1e-3);
    const double bound = (sagitta[h.leaf] + vertexError) / cosBound +
                         64 * std::numeric_limits<double>::epsilon() * (extent + std::fabs(h.t));
    const double dev = std::fabs(h.t - m.t);
    row.maxDev = std::max(row.maxDev, dev);
    row.maxDevRatio = std::max(row.maxDevRatio, dev / bound);
    if (dev > bound)
      report(fmt::format("{}: csgc t={:.17g} (leaf {} {}), mesh t={:.17g}: |dt| = {:.3g} > bound {:.3g}",
                         where, h.t, h.leaf, scene.leaves[h.leaf].kindName, m.t, dev, bound));
  }
  if (reported > 5) fail.add(tag + fmt::format("... and {} more", reported - 5));
  if (row.rays > 0 && row.clean < row.rays / 4)
    report(fmt::format("only {} of {} rays are clean: the test says little", row.clean, row.rays));
}

// The first error of a non-pure example must name the first unsupported
// node, at its position, and say that it is not a solid the language models.
void checkForeign(const Example &ex, Failures &fail) {
  const std::string tag = ex.name + ": ";
  std::string err;
  SourcePtr src = readSourceFile(ex.csg, &err);
  if (!src) {
    fail.add(tag + err);
    return;
  }
  Compilation comp(src);
  compileSource(comp, StopAfter::Check);
  const Diagnostic *first = nullptr;
  for (const Diagnostic &d : comp.diags.diagnostics())
    if (d.severity == Severity::Error) {
      first = &d;
      break;
    }
  const UnsupportedNode &n = ex.firstUnsupported;
  if (!first) {
    fail.add(tag + fmt::format("compiles, but contains '{}' at {}:{}", n.name, n.line, n.col));
    return;
  }
  std::string lower = first->message;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  const bool names = first->message.find("'" + n.name + "'") != std::string::npos;
  const bool says = lower.find("not a 3d solid") != std::string::npos &&
                    lower.find("models") != std::string::npos;
  if (first->range.line != n.line || first->range.col != n.col || !names || !says)
    fail.add(tag + fmt::format("expected the first error at {}:{} naming '{}' as not a 3D solid the "
                               "language models; got {}:{}: {}",
                               n.line, n.col, n.name, first->range.line, first->range.col, first->message));
}

bool parseArgs(int argc, char **argv, Options &opt) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--examples") opt.examples = value();
    else if (a == "--cache") opt.cache = value();
    else if (a == "--only") opt.only = value();
    else if (a == "--engine") opt.engine = value();
    else if (a == "--fn") opt.fn = std::atoi(value().c_str());
    else if (a == "--rays") opt.rays = std::atoi(value().c_str());
    else if (a == "--jit-max-leaves") opt.jitMaxLeaves = std::atoi(value().c_str());
    else if (a == "--export-only") opt.exportOnly = true;
    else if (a == "--report") opt.report = true;
    else {
      fmt::print(stderr, "openscad_conformance: unknown option '{}'\n", a);
      return false;
    }
  }
  if (opt.examples.empty() || opt.cache.empty() || opt.fn < 3 || opt.rays < 12 ||
      (opt.engine != "jit" && opt.engine != "interp")) {
    fmt::print(stderr, "usage: openscad_conformance --examples DIR --cache DIR [--fn N>=3] "
                       "[--rays N] [--only NAME] [--engine jit|interp] [--jit-max-leaves N] [--export-only] [--report]\n");
    return false;
  }
  return true;
}

} // namespace

int main(int argc, char **argv) {
  Options opt;
  if (!parseArgs(argc, argv, opt)) return 2;
  ExportOptions eo;
  eo.openscad = findOpenscad();
  eo.cacheDir = opt.cache;
  eo.fn = opt.fn;
  const std::vector<std::string> scads = listExamples(opt.examples);
  if (eo.openscad.empty() || scads.empty()) {
    fmt::print("SKIP: {}\n", eo.openscad.empty() ? "openscad is not installed (set CSGC_OPENSCAD or PATH)"
                                                 : "no OpenSCAD examples under " + opt.examples);
    return kSkip;
  }
  std::filesystem::create_directories(opt.cache);

  // Export everything (two at a time: OpenSCAD is single-threaded).
  std::vector<Example> examples(scads.size());
  std::vector<std::string> exportErrors(scads.size());
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i; (i = next++) < scads.size();) {
      if (!opt.only.empty() && std::filesystem::path(scads[i]).stem() != opt.only) continue;
      exportExample(eo, scads[i], examples[i], &exportErrors[i]);
    }
  };
  std::thread helper(worker);
  worker();
  helper.join();

  Failures fail;
  int pure = 0, foreign = 0;
  std::vector<Row> rows;
  for (size_t i = 0; i < scads.size(); ++i) {
    if (!opt.only.empty() && std::filesystem::path(scads[i]).stem() != opt.only) continue;
    if (!exportErrors[i].empty()) {
      fail.add(exportErrors[i]);
      continue;
    }
    if (opt.exportOnly) continue;
    const Example &ex = examples[i];
    if (ex.pure3d) {
      ++pure;
      Row row;
      row.name = ex.name;
      checkPure(opt, ex, row, fail);
      rows.push_back(row);
    } else {
      ++foreign;
      checkForeign(ex, fail);
    }
  }

  if (opt.report) {
    fmt::print("{:<14} {:>6} {:>6} {:>6} {:>8} {:>8} {:>10} {:>7} {:>7} {:>7} {:>6} {:>9} {:>9} {:>9}\n", "example", "leaves", "rays",
               "clean", "agree%", "clean%", "max|dt|", "dt/bnd", "err64", "err32", "engine", "compile", "trace", "cgal");
    for (const Row &r : rows)
      fmt::print("{:<14} {:>6} {:>6} {:>6} {:>8.2f} {:>8.2f} {:>10.3g} {:>7.3f} {:>7.3f} {:>7.3f} {:>6} {:>8.1f}ms {:>8.1f}ms {:>8.1f}s\n",
                 r.name, r.leaves, r.rays, r.clean, 100.0 * r.agree / std::max(r.rays, 1),
                 100.0 * r.cleanAgree / std::max(r.clean, 1), r.maxDev, r.maxDevRatio, r.maxErr64,
                 r.maxErr32, r.engine, 1e3 * r.compileSeconds, 1e3 * r.traceSeconds, r.cgalSeconds);
    fmt::print("$fn = {}; agree%: csgc and the mesh agree on hit/miss over all rays; clean%: over rays away "
               "from creases and tangencies (must be 100); dt/bnd: worst |t - t_mesh| over its bound (must be "
               "<= 1); err64/err32: worst error over its tolerance (must be <= 1); compile: source to callable; "
               "trace: f64 hit over all rays; cgal: OpenSCAD's STL render\n",
               opt.fn);
  }
  for (const std::string &f : fail.lines) fmt::print("FAIL {}\n", f);
  if (!opt.exportOnly)
    fmt::print("{} pure-3D examples checked against OpenSCAD's meshes, {} others checked for their first "
               "error: {}\n",
               pure, foreign, fail.lines.empty() ? "ok" : fmt::format("{} failures", fail.lines.size()));
  return fail.lines.empty() ? 0 : 1;
}
