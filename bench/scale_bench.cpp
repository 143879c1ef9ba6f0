// scale_bench.cpp: how compile time, memory and ray cost grow with a scene's
// size (csgc_scale_bench FILE.csg... [--size 512] [--threads 2] [--rounds 3]
// [--jit] [--embree]).
//
// One line of figures per scene. With one scene per process the max RSS is
// this scene's; with several, each scene's RSS includes the ones before it,
// and every way of tracing of every scene runs in the same rounds (below),
// so that rates at different sizes come from the same minutes. Compile time is
// source -> IR (BVHs included) -> interpreter ready. Rays: a size x size
// pinhole camera at (0, 0, 5) framing [-1, 1]^3, phi with tmin = 0 in float,
// rows split over the threads, through the interpreter. With --embree, the
// same rays through Embree 3 (RTC_GEOMETRY_TYPE_SPHERE_POINT over the IR's
// unmapped sphere leaves), its build time, and how many rays the two
// disagree on (hit vs miss, or t farther apart than 1e-4 relative). With
// --jit (only in csgc_scale_bench_jit, the same source linked with LLVM,
// which adds some 45 MiB to the max RSS, so csgc_scale_bench reports the
// interpreter's memory alone), the same rays through the JIT's phi f32 (-O3;
// its large unions as tables, compiler/jit/tables.h): its compile time (IR
// -> a callable phi f32; and jit_tiered_compile_s, the same for the tiered
// JIT that queries, the REPL and the renderer start on) and rate, and on
// how many rays its t is not the interpreter's bit for bit; or jit=refused
// (the reason on stderr) when the JIT does not take the scene.
// Packets, as csgc's renderer traces: the JIT's phi_packet f32 over blocks
// of W pixels (W its packet width: 4 x 2 pixels for 8, 4 x 4 for 16), and
// Embree's rtcIntersect16 over blocks of 4 x 4, with the same checks; and
// both over runs of W (16) pixels of a row (the *_row_* figures).
// Every way of tracing (of every scene) runs once per round, in an order
// that turns by one each round, and reports its best round:
// csgc_scale_bench_jit --jit --embree thus sets the JIT against Embree, and
// N = 100 against N = 1e5, in the same minutes, which on a shared machine
// two processes do not.
// Last, the malloc it ran on.
#include "compiler/interp/interpreter.h"
#ifdef CSGC_SCALE_JIT
#include "compiler/jit/jit.h"
#endif
#include "compiler/pipeline/pipeline.h"
#include "render/packet_block.h"

#include <algorithm>
#include <array>
#include <limits>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstring>
#include <dlfcn.h>
#include <functional>
#include <string>
#include <sys/resource.h>
#include <thread>
#include <vector>

#ifdef CSGC_HAVE_EMBREE
#include <embree3/rtcore.h>
#endif

using namespace csgc;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
double maxRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0; // kilobytes on Linux
}

// The malloc this process runs on: jemalloc (with its transparent-huge-page
// setting) when it is linked in (driver/allocator), else the C library's.
std::string allocatorName() {
  using Mallctl = int (*)(const char *, void *, size_t *, void *, size_t);
  auto mallctl = reinterpret_cast<Mallctl>(dlsym(RTLD_DEFAULT, "mallctl"));
  if (!mallctl)
    return "libc";
  const char *thp = nullptr;
  size_t len = sizeof thp;
  if (mallctl("opt.thp", &thp, &len, nullptr, 0) != 0 || !thp)
    return "jemalloc";
  return std::string("jemalloc/thp:") + thp;
}

// The camera's rays, computed once before the rounds, so that a timed pass
// is the tracing (and each way's copying of its rays into its own layout),
// not the camera's square roots and divisions: at N = 100 those were about
// a third of a packet pass, which the ray cost's growth with N hid.
struct Camera {
  int size;
  std::vector<float> rays; // o, then d, per pixel (row by row)
  explicit Camera(int n) : size(n), rays(6 * static_cast<size_t>(n) * n) {
    const float s = 0.3f; // tan of the half field of view: [-1, 1]^3 fills the frame
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        float u = ((x + 0.5f) / n * 2 - 1) * s, v = ((y + 0.5f) / n * 2 - 1) * s;
        float len = std::sqrt(u * u + v * v + 1);
        float *r = &rays[6 * (static_cast<size_t>(y) * n + x)];
        r[0] = 0, r[1] = 0, r[2] = 5;
        r[3] = u / len, r[4] = v / len, r[5] = -1 / len;
      }
  }
  void ray(int x, int y, float o[3], float d[3]) const {
    const float *r = &rays[6 * (static_cast<size_t>(y) * size + x)];
    o[0] = r[0], o[1] = r[1], o[2] = r[2];
    d[0] = r[3], d[1] = r[4], d[2] = r[5];
  }
};

// The block of pixels a packet of W rays takes, as in csgc's renderer.
using Block = render::PacketBlock;

// Runs body(row) over the rows on `threads` threads; returns the seconds.
template <class F> double overRows(int rows, int threads, F body) {
  auto t0 = Clock::now();
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k)
    pool.emplace_back([&, k] {
      for (int y = k; y < rows; y += threads)
        body(y);
    });
  for (auto &t : pool)
    t.join();
  return seconds(t0, Clock::now());
}

// One scene of the run: what its ways of tracing use, its figures from
// before the rounds (head), and the reports of its answers after them.
struct Run {
  std::unique_ptr<Compilation> comp;
  std::unique_ptr<Interpreter<float>> interp;
  std::string head;
  size_t interpM = 0; // its interpreter's method
  std::vector<std::function<void()>> reports;
#ifdef CSGC_SCALE_JIT
  std::unique_ptr<Backend> jit;
#endif
#ifdef CSGC_HAVE_EMBREE
  RTCDevice dev = nullptr;
  RTCScene sc = nullptr;
  std::vector<size_t> embreeMethods;
#endif
};

// printf onto s.
[[gnu::format(printf, 2, 3)]] void appendf(std::string &s, const char *format, ...) {
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  if (n > 0) {
    const size_t at = s.size();
    s.resize(at + size_t(n) + 1);
    std::vsnprintf(&s[at], size_t(n) + 1, format, again);
    s.resize(at + size_t(n));
  }
  va_end(again);
}

} // namespace

int main(int argc, char **argv) {
  std::vector<std::string> paths;
  int size = 512, threads = 2, rounds = 3;
  bool embree = false, withJit = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--size") && i + 1 < argc)
      size = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
      threads = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--rounds") && i + 1 < argc)
      rounds = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--embree"))
      embree = true;
    else if (!std::strcmp(argv[i], "--jit"))
      withJit = true;
    else if (argv[i][0] == '-') {
      std::fprintf(stderr, "csgc_scale_bench: error: unknown argument '%s'\n", argv[i]);
      return 2;
    } else
      paths.push_back(argv[i]);
  }
  if (paths.empty()) {
    std::fprintf(stderr,
                 "usage: csgc_scale_bench FILE.csg... [--size N] [--threads N] [--rounds N] [--jit] [--embree]\n");
    return 2;
  }
  if (size < 16 || size > 8192 || threads < 1 || threads > 256 || rounds < 1 || rounds > 100) {
    std::fprintf(stderr, "csgc_scale_bench: error: --size takes 16..8192, --threads 1..256, --rounds 1..100\n");
    return 2;
  }

  // (Its rays are computed once the scenes are compiled, so that the first
  // scene's rss_mib is its compile's alone.)
  Camera cam(0);
  const size_t pixels = static_cast<size_t>(size) * size;
  const double rays = double(pixels);
  // The ways of tracing the camera's rays: each fills its own answers (t
  // per pixel, inf on a miss) in one timed pass.
  struct Method {
    std::string name; // its fields' prefix
    std::function<void(std::vector<float> &)> pass;
    std::vector<float> t;
    double best = std::numeric_limits<double>::infinity(); // seconds
  };
  std::vector<Method> methods;
  auto add = [&](std::string name, std::function<void(std::vector<float> &)> pass) {
    methods.push_back(Method{std::move(name), std::move(pass), std::vector<float>(pixels)});
    return methods.size() - 1;
  };
  auto rate = [&](const Method &m) { return rays / m.best / 1e6; }; // Mrays/s
  auto oneRay = [&](auto &&trace) { // trace(o, d) -> t, over the rows
    return [&, trace](std::vector<float> &t) {
      overRows(size, threads, [&](int y) {
        for (int x = 0; x < size; ++x) {
          float o[3], d[3];
          cam.ray(x, y, o, d);
          t[static_cast<size_t>(y) * size + x] = trace(o, d);
        }
      });
    };
  };
  // The scenes: each compiled, its ways of tracing added to `methods` and
  // its figures before the rounds kept in its head.
  std::vector<std::unique_ptr<Run>> runs;
  for (const std::string &path : paths) {
    runs.push_back(std::make_unique<Run>());
    Run &r = *runs.back();
    auto c0 = Clock::now();
    std::string error;
    SourcePtr src = readSourceFile(path, &error);
    if (!src) {
      std::fprintf(stderr, "csgc_scale_bench: error: %s\n", error.c_str());
      return 1;
    }
    r.comp = std::make_unique<Compilation>(src);
    Compilation &comp = *r.comp;
    compileSource(comp, StopAfter::Lower, {}, Keep::SceneOnly);
    if (!comp.scene) {
      std::fputs(comp.diags.render(false).c_str(), stderr);
      return 1;
    }
    auto c1 = Clock::now();
    r.interp = std::make_unique<Interpreter<float>>(*comp.scene);
    Interpreter<float> &interp = *r.interp;
    auto c2 = Clock::now();
    const double rssCompile = maxRssMiB();
    appendf(r.head, "file=%s leaves=%zu nodes=%zu front_s=%.4f interp_build_s=%.4f compile_s=%.4f rss_mib=%.1f rounds=%d",
                path.c_str(), comp.scene->leaves.size(), comp.scene->nodes.size(), seconds(c0, c1), seconds(c1, c2),
                seconds(c0, c2), rssCompile, rounds);

    const size_t interpM = r.interpM = add("", oneRay([&](const float *o, const float *d) { return interp.phi(o, d, 0.0f); }));
    // The answers' checks, printed after the rounds.
    auto &reports = r.reports;
    [[maybe_unused]] auto bitDiffer = [&, interpM](const Method &m) {
      size_t n = 0;
      for (size_t i = 0; i < pixels; ++i)
        n += !(m.t[i] == methods[interpM].t[i]);
      return n;
    };

#ifdef CSGC_SCALE_JIT
    std::unique_ptr<Backend> &jit = r.jit;
    if (withJit) {
      std::string jitError;
      // What a query, the REPL or the renderer waits for (JitOptions::tiered:
      // -O0 first, the table walks csgc's own copies) before its first ray,
      // timed alone: that backend is dropped before the -O3 one, the rays'.
      double tieredSeconds = -1;
      {
        jit::JitOptions tiered;
        tiered.tiered = true;
        auto t0 = Clock::now();
        std::unique_ptr<Backend> first = jit::compileScene(comp.scene, tiered, &jitError);
        if (first) {
          const float o[3] = {0, 0, 5}, d[3] = {0, 0, -1};
          first->table().phi_f32(first->table().self, o, d, 0.0f);
          tieredSeconds = seconds(t0, Clock::now());
        }
      }
      auto j0 = Clock::now();
      jit = jit::compileScene(comp.scene, {}, &jitError);
      if (jit) { // phi f32 compiles on its first call: make that call here
        const float o[3] = {0, 0, 5}, d[3] = {0, 0, -1};
        jit->table().phi_f32(jit->table().self, o, d, 0.0f);
      }
      auto j1 = Clock::now();
      if (!jit) {
        std::fprintf(stderr, "csgc_scale_bench: the JIT refused the scene: %s\n", jitError.c_str());
        appendf(r.head, " jit=refused");
      } else {
        appendf(r.head, " jit_compile_s=%.4f jit_tiered_compile_s=%.4f", seconds(j0, j1), tieredSeconds);
        const csgc_scene *tab = &jit->table();
        const size_t one =
            add("jit_", oneRay([tab](const float *o, const float *d) { return tab->phi_f32(tab->self, o, d, 0.0f); }));
        reports.push_back([&, one, bitDiffer] {
          const Method &m = methods[one];
          std::printf(" jit_trace_s=%.4f jit_mrays_s=%.3f jit_differ=%zu", m.best, rate(m), bitDiffer(m));
        });
        // Packets: W pixels at a time (SoA rays), a block of bw x bh as the
        // renderer takes them (render/camera.h, tilePixelOrder), and a run of
        // W pixels of a row for comparison.
        const int W = tab->packet_width_f32;
        const Block block = render::packetBlock(W);
        if (W > 0 && W <= 64 && size % block.w == 0 && size % block.h == 0 && size % W == 0) { // (t: 64 lanes)
          auto packets = [&, tab, W](Block b) {
            return [&, tab, W, b](std::vector<float> &out) {
              overRows(size / b.h, threads, [&](int by) { // rows [by * b.h, (by + 1) * b.h)
                std::vector<float> soa(6 * static_cast<size_t>(W));
                float t[64];
                for (int x0 = 0; x0 < size; x0 += b.w) {
                  for (int l = 0; l < W; ++l) {
                    float o[3], d[3];
                    cam.ray(x0 + l % b.w, by * b.h + l / b.w, o, d);
                    for (int k = 0; k < 3; ++k) {
                      soa[k * W + l] = o[k];
                      soa[(3 + k) * W + l] = d[k];
                    }
                  }
                  tab->phi_packet_f32(tab->self, soa.data(), 0.0f, t);
                  for (int l = 0; l < W; ++l)
                    out[static_cast<size_t>(by * b.h + l / b.w) * size + x0 + l % b.w] = t[l];
                }
              });
            };
          };
          { // the packet entry points compile on their first call
            std::vector<float> soa(6 * static_cast<size_t>(W), 0.0f);
            float t[64];
            for (int l = 0; l < W; ++l)
              soa[5 * W + l] = -1, soa[2 * W + l] = 5;
            tab->phi_packet_f32(tab->self, soa.data(), 0.0f, t);
          }
          const size_t blocks = add("jit_packet_", packets(block));
          const size_t row = add("jit_packet_row_", packets(Block{W, 1}));
          reports.push_back([&, W, block, blocks, row, bitDiffer] {
            std::printf(" jit_packet_width=%d jit_packet_block=%dx%d jit_packet_mrays_s=%.3f jit_packet_differ=%zu"
                        " jit_packet_row_mrays_s=%.3f jit_packet_row_differ=%zu",
                        W, block.w, block.h, rate(methods[blocks]), bitDiffer(methods[blocks]), rate(methods[row]),
                        bitDiffer(methods[row]));
          });
        }
      }
    }
#else
    if (withJit)
      appendf(r.head, " jit=unavailable");
#endif

#ifdef CSGC_HAVE_EMBREE
    RTCDevice &dev = r.dev;
    RTCScene &sc = r.sc;
    std::vector<size_t> &embreeMethods = r.embreeMethods;
    if (embree) {
      auto e0 = Clock::now();
      std::string config = "threads=" + std::to_string(threads);
      dev = rtcNewDevice(config.c_str());
      sc = rtcNewScene(dev);
      std::vector<std::array<float, 4>> pts;
      for (const ir::Leaf &leaf : comp.scene->leaves)
        if (!leaf.mapped && leaf.parts.size() == 1 && leaf.parts[0].kind == ir::PartKind::Sphere) {
          const ir::Part &p = leaf.parts[0];
          pts.push_back({float(p.a[0]), float(p.a[1]), float(p.a[2]), float(p.s)});
        }
      RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_SPHERE_POINT);
      auto *v = static_cast<float *>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 16, pts.size()));
      std::memcpy(v, pts.data(), pts.size() * 16);
      rtcCommitGeometry(g);
      rtcAttachGeometry(sc, g);
      rtcReleaseGeometry(g);
      rtcCommitScene(sc);
      appendf(r.head, " embree_build_s=%.4f", seconds(e0, Clock::now()));
      const size_t one = add("embree_", [&](std::vector<float> &out) {
        overRows(size, threads, [&](int y) {
          RTCIntersectContext ctx;
          rtcInitIntersectContext(&ctx);
          for (int x = 0; x < size; ++x) {
            float o[3], d[3];
            cam.ray(x, y, o, d);
            RTCRayHit rh{};
            rh.ray.org_x = o[0], rh.ray.org_y = o[1], rh.ray.org_z = o[2];
            rh.ray.dir_x = d[0], rh.ray.dir_y = d[1], rh.ray.dir_z = d[2];
            rh.ray.tnear = 0;
            rh.ray.tfar = std::numeric_limits<float>::infinity();
            rh.ray.mask = ~0u;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(sc, &ctx, &rh);
            out[static_cast<size_t>(y) * size + x] =
                rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? std::numeric_limits<float>::infinity() : rh.ray.tfar;
          }
        });
      });
      embreeMethods.push_back(one);
      auto disagreements = [&, interpM](const Method &m) {
        const std::vector<float> &ts = methods[interpM].t;
        size_t n = 0;
        for (size_t i = 0; i < pixels; ++i) {
          bool a = std::isfinite(ts[i]), b = std::isfinite(m.t[i]);
          if (a != b || (a && std::fabs(ts[i] - m.t[i]) > 1e-4f * std::max(1.0f, std::fabs(ts[i]))))
            ++n;
        }
        return n;
      };
      reports.push_back([&, one, disagreements] {
        const Method &m = methods[one];
        std::printf(" embree_trace_s=%.4f embree_mrays_s=%.3f disagree=%zu", m.best, rate(m), disagreements(m));
      });
      // Packets of 16 pixels (rtcIntersect16): 4 x 4 blocks, as csgc's
      // renderer would take them, and runs of 16 pixels of a row.
      auto packets16 = [&](Block b) {
        return [&, b](std::vector<float> &out) {
          overRows(size / b.h, threads, [&](int by) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            alignas(64) int valid[16];
            alignas(64) RTCRayHit16 rh;
            for (int l = 0; l < 16; ++l)
              valid[l] = -1;
            for (int x0 = 0; x0 < size; x0 += b.w) {
              for (int l = 0; l < 16; ++l) {
                float o[3], d[3];
                cam.ray(x0 + l % b.w, by * b.h + l / b.w, o, d);
                rh.ray.org_x[l] = o[0], rh.ray.org_y[l] = o[1], rh.ray.org_z[l] = o[2];
                rh.ray.dir_x[l] = d[0], rh.ray.dir_y[l] = d[1], rh.ray.dir_z[l] = d[2];
                rh.ray.tnear[l] = 0;
                rh.ray.tfar[l] = std::numeric_limits<float>::infinity();
                rh.ray.mask[l] = ~0u;
                rh.ray.time[l] = 0;
                rh.ray.flags[l] = 0;
                rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
              }
              rtcIntersect16(valid, sc, &ctx, &rh);
              for (int l = 0; l < 16; ++l)
                out[static_cast<size_t>(by * b.h + l / b.w) * size + x0 + l % b.w] =
                    rh.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID ? std::numeric_limits<float>::infinity()
                                                                : rh.ray.tfar[l];
            }
          });
        };
      };
      if (size % 16 == 0) {
        const size_t blocks = add("embree16_", packets16(render::packetBlock(16)));
        const size_t row = add("embree16_row_", packets16(Block{16, 1}));
        embreeMethods.push_back(blocks);
        embreeMethods.push_back(row);
        reports.push_back([&, blocks, row, disagreements] {
          std::printf(" embree16_mrays_s=%.3f embree16_disagree=%zu embree16_row_mrays_s=%.3f embree16_row_disagree=%zu",
                      rate(methods[blocks]), disagreements(methods[blocks]), rate(methods[row]),
                      disagreements(methods[row]));
        });
      }
    }
#else
    if (embree)
      appendf(r.head, " embree=unavailable");
#endif

  }

  cam = Camera(size);
  // The rounds: every method once per round, starting one further on each
  // round, so that none is always first (or second) after another.
  for (int r = 0; r < rounds; ++r)
    for (size_t k = 0; k < methods.size(); ++k) {
      Method &m = methods[(r + k) % methods.size()];
      auto t0 = Clock::now();
      m.pass(m.t);
      m.best = std::min(m.best, seconds(t0, Clock::now()));
    }

  for (const std::unique_ptr<Run> &run : runs) {
    const Run &r = *run;
    std::fputs(r.head.c_str(), stdout);
    const Method &in = methods[r.interpM];
    const size_t hits = std::count_if(in.t.begin(), in.t.end(), [](float t) { return std::isfinite(t); });
    std::printf(" trace_s=%.4f mrays_s=%.3f hits=%zu", in.best, rate(in), hits);
    for (auto &report : r.reports)
      report();
#ifdef CSGC_HAVE_EMBREE
    if (embree) {
      double best = 0;
      for (size_t k : r.embreeMethods)
        best = std::max(best, rate(methods[k]));
      std::printf(" embree_best_mrays_s=%.3f rss_all_mib=%.1f", best, maxRssMiB());
      rtcReleaseScene(r.sc);
      rtcReleaseDevice(r.dev);
    }
#endif
    std::printf(" malloc=%s\n", allocatorName().c_str());
  }
  return 0;
}
