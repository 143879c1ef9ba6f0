// cmd_render.cpp: `csgc render FILE -o OUT`: a picture of the scene.
#include "driver/commands.h"
#include "driver/common.h"
#include "driver/output_files.h"
#include "driver/scene_view.h"

#include "render/cli.h"
#include "render/image_writer.h"
#include "render/renderer.h"

#include <chrono>
#include <cstdio>
#include <memory>
#include <vector>

namespace csgc::driver {
namespace {

// The JIT compiles each entry point on its first call; make those calls here,
// on one dummy packet, so that the renderer's trace time is tracing only.
// The scalar hit first: it compiles on this thread while the packets
// compile ahead on another (JitOptions::packetsAhead), instead of after them.
void warmUpForRender(const csgc_scene &s, const render::RenderOptions &opt) {
  // framing and the AOVs' centre rays use the scalar f64 hit
  const double o[3] = {0, 0, 0}, d[3] = {0, 0, 1};
  csgc_hit_f64 h;
  s.hit_f64(s.self, o, d, 0, &h);
  auto packet = [](auto phiPacket, auto hitPacket, const csgc_scene &s, int width, auto zero) {
    using T = decltype(zero);
    std::vector<T> rays(6 * width, T(0)), out(4 * width);
    std::vector<int32_t> leaf(width);
    for (int i = 0; i < width; ++i)
      rays[5 * width + i] = T(1); // d = +z
    phiPacket(s.self, rays.data(), T(0), out.data());
    hitPacket(s.self, rays.data(), T(0), out.data(), leaf.data());
  };
  if (opt.precision == render::Precision::F32)
    packet(s.phi_packet_f32, s.hit_packet_f32, s, s.packet_width_f32, 0.0f);
  else
    packet(s.phi_packet_f64, s.hit_packet_f64, s, s.packet_width_f64, 0.0);
}

} // namespace

Command addRender(CLI::App &app) {
  auto *cmd = app.add_subcommand("render", "Render a scene to an image (png, jpg, tif, exr, ...)");
  struct Args {
    std::string path, engine = "jit";
    bool optimized = false;
    render::RenderOptions opt;
    CheckOptions check;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->path, "the .csg file")->required();
  cmd->add_option("--engine", a->engine, "jit (default) or interp")->check(CLI::IsMember({"jit", "interp"}));
  cmd->add_flag("--optimized", a->optimized,
                "JIT: compile optimized (-O3) code before tracing starts, so the trace time measures it "
                "(default: -O0 code at once, replaced by -O3 code once the render has run long enough to pay "
                "for its compile)");
  render::addRenderOptions(*cmd, a->opt);
  addFacetsOption(*cmd, a->check);
  return [a] {
    render::RenderOptions &opt = a->opt;
    std::string error;
    opt.onTemporary = trackTemporary; // an interrupt removes the files being written
    // The image writer (OpenImageIO: 0.17-0.19 s to load) loads while the
    // scene compiles; bad outputs are reported once it is in, before any
    // rendering. Its load waits until the JIT's compile thread runs (a thread
    // started during the load would wait for its end: the JIT's start,
    // 85 ms alone, took 196-275 ms beside it), or 50 ms at most, so that a
    // large scene's front end still overlaps it.
    render::preloadImageWriter(std::chrono::milliseconds(50));
    auto c = compileFile(a->path, StopAfter::Lower, a->check);
    if (!c || !c->scene)
      return 1;
    EngineKind kind = EngineKind::Jit;
    parseEngine(a->engine, &kind);
    // The packet code of a leaf costs about 30 ms of compile at -O3
    // (measured with tools/jit_table.sh); past 48 leaves the interpreter
    // renders sooner.
    BackendUse use;
    use.maxJitLeaves = 48;
    use.packetsAhead = opt.precision == render::Precision::F32 ? 32 : 64;
    // -O0 code first (the packets' costs a tenth of the -O3 compile), -O3
    // code once the render has spent as long in it as its compile is
    // expected to take (jit::JitOptions::tiered).
    use.tiered = !a->optimized;
    // Its camera rays and at most one shadow ray per sample: the -O3 build
    // starts once the tier-0 packets' rate says the rest of the render would
    // take as long as that build (showcase.csg at 16 samples per pixel: 1.83
    // s before, 1.10-1.17 s; 0.85 s with --optimized).
    use.expectedPacketRays = 2 * uint64_t(opt.width) * uint64_t(opt.height) * uint64_t(opt.spp);
    auto backend = makeBackend(c->scene, kind, use);
    render::releaseImageWriterPreload();
    warmUpForRender(backend->table(), opt);
    if (!render::validateOutputs(opt, &error)) {
      std::fprintf(stderr, "csgc: error: %s\n", error.c_str());
      return 1;
    }
    render::SceneView view = sceneView(*c->scene, backend->table());
    if (!opt.quiet && opt.progress && stderrIsTerminal()) {
      auto drawn = std::make_shared<bool>(false);
      opt.onProgress = [drawn](double fraction, double elapsed) {
        if (!*drawn && elapsed < 1.0)
          return; // renders that take under a second draw no bar
        *drawn = true;
        std::fputs(render::formatProgress(fraction, elapsed).c_str(), stderr);
        if (fraction >= 1.0)
          std::fputs("\n", stderr);
        std::fflush(stderr);
      };
    }
    render::RenderStats stats;
    if (!render::renderToFiles(view, opt, &stats, &error)) {
      std::fprintf(stderr, "csgc: error: %s\n", error.c_str());
      return 1;
    }
    if (opt.stats)
      std::fputs(render::formatStats(stats).c_str(), stdout);
    return 0;
  };
}

} // namespace csgc::driver
