// common.cpp: shared driver steps.
#include "driver/common.h"

#include "compiler/interp/interp_backend.h"
#include "compiler/jit/jit.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <unistd.h>

namespace csgc::driver {

void addFacetsOption(CLI::App &cmd, CheckOptions &options) {
  cmd.add_option_function<std::string>(
         "--facets", [&options](const std::string &mode) { options.openscadFacets = mode == "openscad"; },
         "exact (default): true spheres and cylinders; openscad: the polytopes OpenSCAD makes of them "
         "from $fn, $fa, $fs")
      ->check(CLI::IsMember({"exact", "openscad"}));
}

bool stderrIsTerminal() { return isatty(STDERR_FILENO) == 1; }

std::unique_ptr<Compilation> compileFile(const std::string &path, StopAfter stop,
                                         const CheckOptions &options) {
  std::string error;
  SourcePtr source = readSourceFile(path, &error);
  if (!source) {
    std::fprintf(stderr, "csgc: error: %s\n", error.c_str());
    return nullptr;
  }
  auto c = std::make_unique<Compilation>(source);
  compileSource(*c, stop, options, Keep::SceneOnly); // no command reads the trees after
  std::string text = c->diags.render(stderrIsTerminal());
  std::fputs(text.c_str(), stderr);
  return c;
}

bool parseEngine(const std::string &name, EngineKind *out) {
  if (name == "jit")
    *out = EngineKind::Jit;
  else if (name == "interp")
    *out = EngineKind::Interp;
  else
    return false;
  return true;
}

// The JIT unrolls every leaf outside its tables (jit::unrolledLeaves), so its
// compile time grows with their count (a 221-leaf scene took about 100 s
// under load) while the interpreter's BVH keeps large unions cheap per ray;
// past this many unrolled leaves it wins overall.
std::unique_ptr<Backend> makeBackend(std::shared_ptr<const ir::Scene> scene, EngineKind kind, const BackendUse &use) {
  const size_t unrolled = kind == EngineKind::Jit ? jit::unrolledLeaves(*scene) : 0;
  if (kind == EngineKind::Jit && unrolled > use.maxJitLeaves) {
    std::fprintf(stderr,
                 "csgc: note: %zu leaves outside tables is more than the JIT compiles quickly (%zu); using "
                 "the interpreter\n",
                 unrolled, use.maxJitLeaves);
    kind = EngineKind::Interp;
  }
  if (kind == EngineKind::Jit) {
    std::string error;
    jit::JitOptions options;
    options.packetsAhead = use.packetsAhead;
    options.tiered = use.tiered;
    options.expectedPacketRays = use.expectedPacketRays;
    auto jit = jit::compileScene(scene, options, &error);
    if (jit)
      return jit;
    std::fprintf(stderr, "csgc: note: the JIT failed (%s); using the interpreter\n", error.c_str());
  }
  return makeInterpreterBackend(*scene);
}

} // namespace csgc::driver
