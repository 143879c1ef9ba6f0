// jit_bench.cpp: the JIT's numbers (csgc_jit_bench FILE.csg [rays]).
//
// Compile latency from source to callable functions (median of 9, optimized
// and tiered), and
// rays per second of phi: JIT f64 vs interpreter f64, JIT packet f32 vs JIT
// scalar f32 (best of 5 runs each). Rays start on a sphere around the scene
// and aim at its middle; packets and scalar f32 also on a camera's rays
// (neighbouring pixels in a packet, as a renderer traces them).
#include "compiler/interp/interp_backend.h"
#include "compiler/jit/jit.h"
#include "compiler/pipeline/pipeline.h"
#include "render/packet_block.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

using namespace csgc;
using Clock = std::chrono::steady_clock;

namespace {

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::shared_ptr<ir::Scene> load(const std::string &path, std::string *error) {
  SourcePtr src = readSourceFile(path, error);
  if (!src)
    return nullptr;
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
  std::shared_ptr<ir::Scene> scene = load(argv[1], &error);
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
      std::shared_ptr<ir::Scene> again = load(argv[1], &error);
      keep = jit::compileScene(again, o, &error);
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
  // Best of 5 timed runs of `rays` rays (a shared machine's noise only ever
  // slows a run).
  auto rateOver = [&](int rays, auto &&body) {
    body(); // warm up: the JIT compiles each entry point on its first call
    double best = 0;
    for (int run = 0; run < 5; ++run) {
      auto a = Clock::now();
      double sum = body();
      double s = seconds(a, Clock::now());
      if (sum == 42.4242)
        std::printf("!");
      best = std::max(best, rays / s);
    }
    return best;
  };
  auto rate = [&](auto &&body) { return rateOver(count, body); };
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
    auto quickJit = jit::compileScene(scene, o0, &error);
    if (quickJit)
      std::printf("phi f64, tier 0 (O0): %.2f Mrays/s\n", scalar64(quickJit->table()) / 1e6);
  }
  double js = scalar32(sj), jp = packet32(sj);
  std::printf("phi f32: jit scalar %.2f Mrays/s, jit packet(W=%d) %.2f Mrays/s (x%.2f)\n", js / 1e6, W, jp / 1e6,
              jp / js);
  // The rays a renderer traces in packets: a camera's (512 x 512, from 2
  // extents away on a diagonal towards the origin, a field of view of twice
  // the extent there), W neighbouring pixels of a row per packet, and then
  // a block of pixels per packet.
  {
    const int side = 512;
    const double eye[3] = {0.6 * r, -0.7 * r, 0.4 * r};
    double w[3], len = std::sqrt(eye[0] * eye[0] + eye[1] * eye[1] + eye[2] * eye[2]);
    for (int k = 0; k < 3; ++k)
      w[k] = -eye[k] / len;
    double u[3] = {-w[1], w[0], 0}, ul = std::sqrt(u[0] * u[0] + u[1] * u[1]);
    for (double &c : u)
      c /= ul;
    const double v[3] = {w[1] * u[2] - w[2] * u[1], w[2] * u[0] - w[0] * u[2], w[0] * u[1] - w[1] * u[0]};
    const int cameraCount = side * side - side * side % W;
    std::vector<float> cam(6 * static_cast<size_t>(cameraCount)), camSoa(cam.size());
    for (int i = 0; i < cameraCount; ++i) {
      const double x = ((i % side + 0.5) / side * 2 - 1) * 0.5, y = ((i / side + 0.5) / side * 2 - 1) * 0.5;
      double d[3], dl = 0;
      for (int k = 0; k < 3; ++k) {
        d[k] = w[k] + x * u[k] + y * v[k];
        dl += d[k] * d[k];
      }
      for (int k = 0; k < 3; ++k) {
        cam[6 * i + k] = float(eye[k]);
        cam[6 * i + 3 + k] = float(d[k] / std::sqrt(dl));
      }
    }
    for (int p = 0; p < cameraCount; p += W)
      for (int l = 0; l < W; ++l)
        for (int k = 0; k < 6; ++k)
          camSoa[6 * p + k * W + l] = cam[6 * (p + l) + k];
    const double cs = rateOver(cameraCount, [&] {
      double sum = 0;
      for (int i = 0; i < cameraCount; ++i) {
        float t = sj.phi_f32(sj.self, &cam[6 * i], &cam[6 * i + 3], 0);
        sum += std::isinf(t) ? 0 : t;
      }
      return sum;
    });
    const double cp = rateOver(cameraCount, [&] {
      double sum = 0;
      std::vector<float> t(W);
      for (int p = 0; p < cameraCount; p += W) {
        sj.phi_packet_f32(sj.self, &camSoa[6 * p], 0, t.data());
        for (float x : t)
          sum += std::isinf(x) ? 0 : x;
      }
      return sum;
    });
    std::printf("phi f32, camera rays: jit scalar %.2f Mrays/s, jit packet(W=%d) %.2f Mrays/s (x%.2f)\n", cs / 1e6,
                W, cp / 1e6, cp / cs);
    // The same rays as csgc's renderer now packs them: a block of bw x bh
    // pixels per packet (render/camera.h, tilePixelOrder).
    const render::PacketBlock block = render::packetBlock(W);
    const int bw = block.w, bh = block.h;
    if (side % bw == 0 && side % bh == 0 && bw * bh == W && cameraCount == side * side) {
      std::vector<float> blockSoa(6 * static_cast<size_t>(side) * side);
      int p = 0;
      for (int by = 0; by < side; by += bh)
        for (int bx = 0; bx < side; bx += bw, p += W)
          for (int l = 0; l < W; ++l)
            for (int k = 0; k < 6; ++k)
              blockSoa[6 * static_cast<size_t>(p) + k * W + l] =
                  cam[6 * (static_cast<size_t>(by + l / bw) * side + bx + l % bw) + k];
      auto packets = [&](const std::vector<float> &soa) {
        double sum = 0;
        std::vector<float> t(W);
        for (int q = 0; q < p; q += W) {
          sj.phi_packet_f32(sj.self, &soa[6 * static_cast<size_t>(q)], 0, t.data());
          for (float x : t)
            sum += std::isinf(x) ? 0 : x;
        }
        return sum;
      };
      // Rows and blocks alternately, best of 7 each: measured one after the
      // other, blocks came out 0.88-0.98x rows where an interleaved run of
      // the same code gave 1.00-1.07x.
      double rows = 0, blocks = 0;
      for (int run = 0; run < 7; ++run) {
        rows = std::max(rows, rateOver(p, [&] { return packets(camSoa); }));
        blocks = std::max(blocks, rateOver(p, [&] { return packets(blockSoa); }));
      }
      std::printf("phi f32, camera rays in %dx%d blocks: jit packet(W=%d) %.2f Mrays/s (x%.2f of scalar), in rows"
                  " %.2f Mrays/s (x%.2f of rows)\n",
                  bw, bh, W, blocks / 1e6, blocks / cs, rows / 1e6, blocks / rows);
    }
  }
  return 0;
}
