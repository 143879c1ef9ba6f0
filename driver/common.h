// common.h: what every subcommand does first: read the file, run the
// pipeline, print the diagnostics, and pick a backend.
#pragma once

#include "compiler/ir/backend.h"
#include "compiler/pipeline/pipeline.h"

#include <memory>
#include <string>

namespace CLI {
class App;
}

namespace csgc::driver {

// Registers `--facets exact|openscad` on a subcommand: exact quadrics (the
// default) or OpenSCAD's $fn/$fa/$fs polytopes; sets options.openscadFacets.
// `options` must outlive the parse (keep it in the command's shared state).
void addFacetsOption(CLI::App &cmd, CheckOptions &options);

// Reads and compiles `path`; prints diagnostics (and read errors) on stderr.
// Returns nullptr when the file cannot be read; check ->scene for success.
// A full compilation keeps the scene only (Keep::SceneOnly): ->ast and
// ->checked are empty then.
std::unique_ptr<Compilation> compileFile(const std::string &path, StopAfter stop = StopAfter::Lower,
                                         const CheckOptions &options = {});

enum class EngineKind { Jit, Interp };

// Parses "jit" / "interp".
bool parseEngine(const std::string &name, EngineKind *out);

// The backend for a scene: the JIT, or the interpreter. When the JIT cannot
// serve this host or scene, falls back to the interpreter with a note on
// stderr (that is always sound: both compute the same function).
// Scenes with more leaves than `maxJitLeaves` use the interpreter (with a
// note): their compile would cost more than the JIT saves. The renderer
// passes its own limit (its packet code compiles slower) and has its packet
// entry points compiled ahead (jit::JitOptions::packetsAhead).
struct BackendUse {
  size_t maxJitLeaves = 128;
  int packetsAhead = 0;
  bool tiered = false; // jit::JitOptions::tiered
  uint64_t expectedPacketRays = 0; // jit::JitOptions::expectedPacketRays
};
std::unique_ptr<Backend> makeBackend(std::shared_ptr<const ir::Scene> scene, EngineKind kind, const BackendUse &use = {});

bool stderrIsTerminal();

} // namespace csgc::driver
