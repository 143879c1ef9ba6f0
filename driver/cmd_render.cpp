// cmd_render.cpp: `csgc render FILE -o OUT`: a picture of the scene.
#include "driver/commands.h"
#include "driver/common.h"
#include "driver/scene_view.h"

#include "render/cli.h"
#include "render/renderer.h"

#include <cstdio>
#include <memory>

namespace csgc::driver {

Command addRender(CLI::App &app) {
  auto *cmd = app.add_subcommand("render", "Render a scene to an image (png, jpg, tif, exr, ...)");
  struct Args {
    std::string path, engine = "jit";
    render::RenderOptions opt;
    CheckOptions check;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->path, "the .csg file")->required();
  cmd->add_option("--engine", a->engine, "jit (default) or interp")->check(CLI::IsMember({"jit", "interp"}));
  render::addRenderOptions(*cmd, a->opt);
  addFacetsOption(*cmd, a->check);
  return [a] {
    render::RenderOptions &opt = a->opt;
    std::string error;
    // Bad outputs are reported before any work is done.
    if (!render::validateOutputs(opt, &error)) {
      std::fprintf(stderr, "csgc: error: %s\n", error.c_str());
      return 1;
    }
    auto c = compileFile(a->path, StopAfter::Lower, a->check);
    if (!c || !c->scene)
      return 1;
    EngineKind kind = EngineKind::Jit;
    parseEngine(a->engine, &kind);
    auto backend = makeBackend(*c->scene, kind);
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
