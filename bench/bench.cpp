// bench.cpp: the methods, their timings and their error against the reference.
#include "bench/bench.h"

#include "bench/rays.h"
#include "compiler/interp/interp_backend.h"
#include "compiler/interp/sdf.h"
#include "compiler/jit/jit.h"
#include "compiler/jit/sdf.h"
#include "runtime/kernels/kernels.h"

#include <fmt/format.h>
#include <tbb/blocked_range.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <unistd.h>

namespace csgc::bench {
namespace {

using Clock = std::chrono::steady_clock;

// A method evaluates rays [begin, end) into out[begin, end); `width` is the
// granule its ranges must respect (the packet width, 1 for scalar code).
struct Method {
  std::string name, precision;
  int width = 1;
  std::function<void(size_t, size_t, double *)> run;
  std::function<void(size_t, size_t, double *)> runWithStats; // optional: the accuracy pass
};

// Rays in the SoA packet layout of csgc.h, padded with copies of the last
// ray so that every packet is full.
template <class T> std::vector<T> packets(const RaySet<T> &rays, int w) {
  size_t n = rays.size(), np = (n + w - 1) / w;
  std::vector<T> out(np * 6 * w);
  for (size_t p = 0; p < np; ++p)
    for (int l = 0; l < w; ++l) {
      size_t i = std::min(n - 1, p * w + l);
      for (int k = 0; k < 3; ++k) {
        out[p * 6 * w + k * w + l] = rays.o[3 * i + k];
        out[p * 6 * w + (3 + k) * w + l] = rays.d[3 * i + k];
      }
    }
  return out;
}

// Rays per second over repeated passes (at least one, until minSeconds).
double timeRun(const Method &m, size_t n, int threads, double minSeconds, std::vector<double> &scratch) {
  scratch.resize(n);
  if (n > 0)
    m.run(0, std::min(n, static_cast<size_t>(std::max(1, m.width))), scratch.data()); // the JIT compiles an entry point on its first call: not timed
  long long done = 0;
  auto start = Clock::now();
  double elapsed = 0;
  tbb::task_arena arena(threads);
  do {
    if (threads == 1) {
      m.run(0, n, scratch.data());
    } else {
      size_t w = static_cast<size_t>(m.width), np = (n + w - 1) / w;
      arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<size_t>(0, np, std::max<size_t>(1, 256 / w)),
                          [&](const tbb::blocked_range<size_t> &r) {
                            m.run(r.begin() * w, std::min(n, r.end() * w), scratch.data());
                          });
      });
    }
    done += static_cast<long long>(n);
    elapsed = std::chrono::duration<double>(Clock::now() - start).count();
  } while (elapsed < minSeconds);
  return elapsed > 0 ? static_cast<double>(done) / elapsed : 0;
}

void errorStats(MethodResult &r, const std::vector<double> &out, const Reference &ref, double extent,
                const std::vector<RayFamily> &family) {
  const long double inf = std::numeric_limits<long double>::infinity();
  std::vector<double> errs;
  double worst = -1;
  long long good = 0, disagree = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    if (std::isnan(out[i]))
      ++r.nan;
    if (!ref.good[i])
      continue;
    ++good;
    bool refHit = ref.t[i] < inf, hit = out[i] < std::numeric_limits<double>::infinity();
    if (refHit != hit) {
      ++disagree;
      continue;
    }
    if (!hit)
      continue;
    long double diff = std::fabs(static_cast<long double>(out[i]) - ref.t[i]);
    errs.push_back(static_cast<double>(diff / extent));
    r.errMaxRel = std::max(r.errMaxRel, static_cast<double>(diff / std::max<long double>(std::fabs(ref.t[i]), extent)));
    if (errs.back() > worst) {
      worst = errs.back();
      r.worstRay = static_cast<long long>(i);
      r.worstT = out[i];
      r.worstRef = static_cast<double>(ref.t[i]);
      r.worstFamily = familyName(family[i]);
    }
  }
  r.compared = static_cast<long long>(errs.size());
  r.hitmiss = good > 0 ? static_cast<double>(disagree) / static_cast<double>(good) : 0;
  if (errs.empty())
    return;
  auto at = [&](double q) {
    size_t k = std::min(errs.size() - 1, static_cast<size_t>(q * static_cast<double>(errs.size() - 1) + 0.5));
    std::nth_element(errs.begin(), errs.begin() + static_cast<long>(k), errs.end());
    return errs[k];
  };
  r.errMax = *std::max_element(errs.begin(), errs.end());
  r.errP99 = at(0.99);
  r.errMedian = at(0.5);
}

// What the interpreter's walk does per ray: it tests every non-empty node's
// box and evaluates the leaves whose box the line meets.
void countWork(const ir::Scene &scene, const RaySet<double> &rays, SceneResult &res) {
  size_t n = std::min<size_t>(rays.size(), 4096);
  long long boxes = 0, leaves = 0, parts = 0;
  for (size_t i = 0; i < n; ++i)
    for (const ir::Node &node : scene.nodes) {
      if (node.kind == ir::NodeKind::Empty)
        continue;
      ++boxes;
      double lo[3], hi[3];
      for (int k = 0; k < 3; ++k) {
        lo[k] = static_cast<double>(node.bounds.lo[k]);
        hi[k] = static_cast<double>(node.bounds.hi[k]);
      }
      if (node.kind == ir::NodeKind::Leaf && !kernels::lineMissesBox(&rays.o[3 * i], &rays.d[3 * i], lo, hi)) {
        ++leaves;
        parts += static_cast<long long>(scene.leaves[node.leaf].parts.size());
      }
    }
  if (n > 0) {
    res.boxesPerRay = static_cast<double>(boxes) / static_cast<double>(n);
    res.leavesPerRay = static_cast<double>(leaves) / static_cast<double>(n);
    res.partsPerRay = static_cast<double>(parts) / static_cast<double>(n);
  }
}

long long objectSize(const ir::Scene &scene, const jit::JitOptions &opt, std::string *error) {
  namespace fs = std::filesystem;
  fs::path path = fs::temp_directory_path() / fmt::format("csgc-bench-{}.o", static_cast<long>(getpid()));
  jit::ObjectOptions oo;
  oo.objectPath = path.string();
  oo.jit = opt;
  if (!jit::writeObject(scene, oo, error))
    return -1;
  std::error_code ec;
  long long size = static_cast<long long>(fs::file_size(path, ec));
  fs::remove(path, ec);
  return size;
}

template <class Table> void addTableMethods(std::vector<Method> &ms, const Table &tab, const std::string &prefix,
                                            const RaySuite &suite, bool packets,
                                            std::vector<std::vector<double>> &keep64,
                                            std::vector<std::vector<float>> &keep32) {
  const RaySet<double> &r64 = suite.rays64;
  const RaySet<float> &r32 = suite.rays32;
  ms.push_back({prefix + "-f64", "f64", 1, [&tab, &r64](size_t b, size_t e, double *out) {
                  for (size_t i = b; i < e; ++i)
                    out[i] = tab.phi_f64(tab.self, &r64.o[3 * i], &r64.d[3 * i], 0.0);
                }, {}});
  ms.push_back({prefix + "-f32", "f32", 1, [&tab, &r32](size_t b, size_t e, double *out) {
                  for (size_t i = b; i < e; ++i)
                    out[i] = tab.phi_f32(tab.self, &r32.o[3 * i], &r32.d[3 * i], 0.0f);
                }, {}});
  if (!packets)
    return;
  const int w64 = std::max(1, tab.packet_width_f64), w32 = std::max(1, tab.packet_width_f32);
  keep64.push_back(bench::packets(r64, w64));
  keep32.push_back(bench::packets(r32, w32));
  const double *p64 = keep64.back().data();
  const float *p32 = keep32.back().data();
  ms.push_back({prefix + "-f64-packet", "f64", w64, [&tab, p64, w64](size_t b, size_t e, double *out) {
                  double t[64];
                  for (size_t i = b; i < e; i += static_cast<size_t>(w64)) {
                    tab.phi_packet_f64(tab.self, p64 + (i / w64) * 6 * w64, 0.0, t);
                    for (size_t l = 0; l < static_cast<size_t>(w64) && i + l < e; ++l)
                      out[i + l] = t[l];
                  }
                }, {}});
  ms.push_back({prefix + "-f32-packet", "f32", w32, [&tab, p32, w32](size_t b, size_t e, double *out) {
                  float t[64];
                  for (size_t i = b; i < e; i += static_cast<size_t>(w32)) {
                    tab.phi_packet_f32(tab.self, p32 + (i / w32) * 6 * w32, 0.0f, t);
                    for (size_t l = 0; l < static_cast<size_t>(w32) && i + l < e; ++l)
                      out[i + l] = t[l];
                  }
                }, {}});
}

} // namespace

bool benchScene(const ir::Scene &scene, const BenchOptions &opt, SceneResult &res, std::string *error) {
  const int allThreads = opt.threads > 0 ? opt.threads : tbb::info::default_concurrency();
  res.name = scene.name;
  res.leaves = static_cast<int>(scene.leaves.size());
  res.parts = scene.partCount();
  res.nodes = static_cast<int>(scene.nodes.size());
  res.extent = static_cast<double>(scene.extent);

  RaySuite suite = makeRaySuite(scene, std::max(4, opt.rays), opt.seed, allThreads);
  const size_t n = suite.rays64.size();
  res.rays = static_cast<long long>(n);
  res.good64 = std::count(suite.ref64.good.begin(), suite.ref64.good.end(), 1);
  res.good32 = std::count(suite.ref32.good.begin(), suite.ref32.good.end(), 1);
  countWork(scene, suite.rays64, res);

  jit::JitOptions jo;
  jo.fma = opt.fma;
  std::string jitError;
  auto t0 = Clock::now();
  auto jitBackend = jit::compileScene(scene, jo, &jitError);
  res.compileMs = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (!jitBackend)
    res.notes.push_back("jit: " + jitError);
  std::string objError;
  res.objectBytes = jitBackend ? objectSize(scene, jo, &objError) : -1;
  if (jitBackend && res.objectBytes < 0)
    res.notes.push_back("object size: " + objError);
  auto interpBackend = makeInterpreterBackend(scene);

  std::vector<Method> methods;
  std::vector<std::vector<double>> keep64;
  std::vector<std::vector<float>> keep32;
  keep64.reserve(2);
  keep32.reserve(2);
  if (jitBackend)
    addTableMethods(methods, jitBackend->table(), "jit", suite, true, keep64, keep32);
  addTableMethods(methods, interpBackend->table(), "interp", suite, false, keep64, keep32);

  // Sphere tracing on the JIT-compiled distance bound (the evaluator when the
  // JIT is not available, with a note).
  std::unique_ptr<jit::SdfProgram> sdfJit;
  SdfEvaluator<double> sdfEval(scene);
  SphereTraceStats traceStats[5];
  const double thresholds[5] = {1e-2, 1e-3, 1e-4, 1e-5, 1e-6};
  if (opt.sphereTracing) {
    std::string sdfError;
    sdfJit = jit::compileSdf(scene, jo, &sdfError);
    if (!sdfJit)
      res.notes.push_back("sdf jit: " + sdfError + " (sphere tracing on the evaluator)");
    jit::SdfF64 fn = sdfJit ? sdfJit->f64 : nullptr;
    for (int k = 0; k < 5; ++k) {
      SphereTraceOptions so;
      so.threshold = thresholds[k] * res.extent;
      const RaySet<double> &r = suite.rays64;
      const double *c = suite.center;
      const double radius = suite.radius;
      auto body = [fn, &sdfEval, so, &r, c, radius](size_t b, size_t e, double *out, SphereTraceStats *st) {
        for (size_t i = b; i < e; ++i) {
          const double *o = &r.o[3 * i], *d = &r.d[3 * i];
          double dx = o[0] - c[0], dy = o[1] - c[1], dz = o[2] - c[2];
          SphereTraceOptions local = so;
          // Far enough for any hit of the finite region and for most hits of
          // unbounded leaves: a thousand times the origin's reach.
          local.tFar = 1e3 * (std::sqrt(dx * dx + dy * dy + dz * dz) + radius);
          out[i] = fn ? sphereTrace<double>([fn](const double p[3]) { return fn(p); }, o, d, 0.0, local, st)
                      : sphereTrace<double>([&sdfEval](const double p[3]) { return sdfEval.distance(p); }, o, d,
                                            0.0, local, st);
        }
      };
      SphereTraceStats *st = &traceStats[k];
      methods.push_back({fmt::format("sphere-trace-1e-{}", k + 2), "f64", 1,
                         [body](size_t b, size_t e, double *out) { body(b, e, out, nullptr); },
                         [body, st](size_t b, size_t e, double *out) { body(b, e, out, st); }});
    }
  }

  std::vector<double> out(n), scratch;
  for (const Method &m : methods) {
    MethodResult r;
    r.name = m.name;
    r.precision = m.precision;
    (m.runWithStats ? m.runWithStats : m.run)(0, n, out.data()); // the accuracy pass
    errorStats(r, out, m.precision == "f64" ? suite.ref64 : suite.ref32, res.extent, suite.family);
    r.raysPerS1t = timeRun(m, n, 1, opt.minSeconds, scratch);
    r.raysPerS = allThreads > 1 ? timeRun(m, n, allThreads, opt.minSeconds, scratch) : r.raysPerS1t;
    res.methods.push_back(r);
  }
  for (int k = 0; k < 5 && opt.sphereTracing; ++k)
    for (MethodResult &r : res.methods)
      if (r.name == fmt::format("sphere-trace-1e-{}", k + 2)) {
        r.stepsPerRay = static_cast<double>(traceStats[k].steps) / static_cast<double>(n);
        r.capped = traceStats[k].capped;
      }
  double jit1 = 0, interp1 = 0;
  for (const MethodResult &r : res.methods) {
    if (r.name == "jit-f64")
      jit1 = r.raysPerS1t;
    if (r.name == "interp-f64")
      interp1 = r.raysPerS1t;
  }
  res.specializationGain = interp1 > 0 ? jit1 / interp1 : 0;
  if (res.methods.empty()) {
    if (error)
      *error = "no method could run";
    return false;
  }
  return true;
}

} // namespace csgc::bench
