// backends.cpp: the list of backends every engine test runs against.
#include "engine_suite.h"

#include "compiler/interp/interp_backend.h"
#include "compiler/jit/jit.h"

namespace csgc {

std::vector<std::pair<std::string, BackendFactory>> allBackends() {
  std::vector<std::pair<std::string, BackendFactory>> all;
  all.emplace_back("interp", [](const ir::Scene &scene) { return makeInterpreterBackend(scene); });
  all.emplace_back("jit", [](const ir::Scene &scene) {
    std::string error;
    std::unique_ptr<Backend> b = jit::compileScene(scene, jit::JitOptions{}, &error);
    INFO("jit: " << error);
    REQUIRE(b);
    return b;
  });
  return all;
}

} // namespace csgc
