// jit_bench.cpp: the JIT's numbers (csgc_jit_bench FILE.csg [rays]).
//
// Compile latency from source to callable functions (median of 9, optimized
// and tiered), and
// rays per second of phi: JIT f64 vs interpreter f64, JIT packet f32 vs JIT
// scalar f32 (best of 5 runs each). Rays start on a sphere around the scene
// and aim at its middle.
#include "compiler/interp/interp_backend.h"
#include "compiler/jit/jit.h"
#include "compiler/pipeline/pipeline.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace csgc;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::optional<ir::Scene> load(const std::string &path, std::string *error) {
  SourcePtr src = readSourceFile(path, error);
  if (!src)
    return std::nullopt;
  Compilation c(src);
  compileSource(c);
  if (!c.scene)
    *error = "the scene has errors (run csgc check)";
  return c.scene;
}

} // namespace

int main(int argc, char **argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: csgc_jit_bench FILE.csg [rays [opt-level]]\n");
    return 2;
  }
  const int count = argc > 2 ? std::atoi(argv[2]) : 1 << 20;
  jit::JitOptions options;
  if (argc > 3)
    options.optLevel = std::atoi(argv[3]);
  std::string error;
  auto t0 = Clock::now();
  std::optional<ir::Scene> scene = load(argv[1], &error);
  if (!scene) {
    std::fprintf(stderr, "csgc_jit_bench: %s\n", error.c_str());
    return 1;
  }
  auto t1 = Clock::now();
  // Median, min and max of `runs` compiles, source text to a callable phi
  // f64 (the previous backend is destroyed before the clock starts: with
  // tiering that waits for its optimized build).
  auto latency = [&](const jit::JitOptions &o, int runs, std::unique_ptr<Backend> &keep) {
    std::vector<double> ms;
    for (int i = 0; i < runs; ++i) {
      keep.reset();
      auto a = Clock::now();
      std::optional<ir::Scene> again = load(argv[1], &error);
      keep = jit::compileScene(*again, o, &error);
      ms.push_back(1e3 * seconds(a, Clock::now()));
      if (!keep)
        return std::vector<double>{};
    }
    std::sort(ms.begin(), ms.end());
    return ms;
  };
  std::unique_ptr<Backend> jit;
  std::vector<double> full = latency(options, 9, jit);
  if (full.empty()) {
    std::fprintf(stderr, "csgc_jit_bench: %s\n", error.c_str());
    return 1;
  }
  std::printf("scene %s: %zu leaves, %zu nodes; front end %.2f ms\n", argv[1], scene->leaves.size(),
              scene->nodes.size(), 1e3 * seconds(t0, t1));
  std::printf("compile latency source -> callable (jit, O%d): median %.1f ms, min %.1f ms, max %.1f ms\n",
              options.optLevel, full[full.size() / 2], full.front(), full.back());
  jit::JitOptions quick = options;
  quick.tiered = true;
  std::unique_ptr<Backend> tiered;
  std::vector<double> first = latency(quick, 9, tiered);
  tiered.reset();
  if (!first.empty())
    std::printf("compile latency source -> callable (jit, tiered: O0 first): median %.1f ms, min %.1f ms, "
                "max %.1f ms\n",
                first[first.size() / 2], first.front(), first.back());

  auto interp = makeInterpreterBackend(*scene);
  const csgc_scene &sj = jit->table(), &si = interp->table();
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g;
  const double r = 2 * std::max(1.0, sj.extent);
  std::vector<double> rays(6 * static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) {
    double o[3] = {g(rng), g(rng), g(rng)}, len = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    for (int k = 0; k < 3; ++k) {
      rays[6 * i + k] = r * o[k] / len;
      rays[6 * i + 3 + k] = -o[k] / len + 0.2 * g(rng);
    }
  }
  // Best of 5 timed runs (a shared machine's noise only ever slows a run).
  auto rate = [&](auto &&body) {
    body(); // warm up: the JIT compiles each entry point on its first call
    double best = 0;
    for (int run = 0; run < 5; ++run) {
      auto a = Clock::now();
      double sum = body();
      double s = seconds(a, Clock::now());
      if (sum == 42.4242)
        std::printf("!");
      best = std::max(best, count / s);
    }
    return best;
  };
  auto scalar64 = [&](const csgc_scene &s) {
    return rate([&] {
      double sum = 0;
      for (int i = 0; i < count; ++i) {
        double t = s.phi_f64(s.self, &rays[6 * i], &rays[6 * i + 3], 0);
        sum += std::isinf(t) ? 0 : t;
      }
      return sum;
    });
  };
  std::vector<float> raysF(rays.begin(), rays.end());
  auto scalar32 = [&](const csgc_scene &s) {
    return rate([&] {
      double sum = 0;
      for (int i = 0; i < count; ++i) {
        float t = s.phi_f32(s.self, &raysF[6 * i], &raysF[6 * i + 3], 0);
        sum += std::isinf(t) ? 0 : t;
      }
      return sum;
    });
  };
  const int W = sj.packet_width_f32;
  std::vector<float> soa(6 * static_cast<size_t>(count));
  for (int p = 0; p + W <= count; p += W)
    for (int l = 0; l < W; ++l)
      for (int k = 0; k < 6; ++k)
        soa[6 * p + k * W + l] = raysF[6 * (p + l) + k];
  auto packet32 = [&](const csgc_scene &s) {
    return rate([&] {
      double sum = 0;
      std::vector<float> t(W);
      for (int p = 0; p + W <= count; p += W) {
        s.phi_packet_f32(s.self, &soa[6 * p], 0, t.data());
        for (float v : t)
          sum += std::isinf(v) ? 0 : v;
      }
      return sum;
    });
  };
  {
    // The packet entry points compile on their first call (their own module).
    std::vector<float> t(W);
    auto a = Clock::now();
    sj.phi_packet_f32(sj.self, soa.data(), 0, t.data());
    std::printf("packet entry points (f32), compile on first call: %.1f ms\n", 1e3 * seconds(a, Clock::now()));
  }
  double ji = scalar64(sj), ii = scalar64(si);
  std::printf("phi f64: jit %.2f Mrays/s, interpreter %.2f Mrays/s (x%.1f)\n", ji / 1e6, ii / 1e6, ji / ii);
  {
    jit::JitOptions o0 = options;
    o0.optLevel = 0;
    auto quickJit = jit::compileScene(*scene, o0, &error);
    if (quickJit)
      std::printf("phi f64, tier 0 (O0): %.2f Mrays/s\n", scalar64(quickJit->table()) / 1e6);
  }
  double js = scalar32(sj), jp = packet32(sj);
  std::printf("phi f32: jit scalar %.2f Mrays/s, jit packet(W=%d) %.2f Mrays/s (x%.2f)\n", js / 1e6, W, jp / 1e6,
              jp / js);
  return 0;
}
