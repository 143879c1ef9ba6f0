// jit.h: the scene IR compiled to native ray-distance functions with LLVM.
//
// The code generator (codegen.cpp) emits, per scene, functions that call the
// shared kernels (runtime/kernels, embedded as bitcode) with the scene's
// parameters as constants; LLVM then inlines and specializes everything. The
// result is either JIT-compiled into this process (compileScene, an ORC
// LLJIT behind the C ABI table of runtime/csgc.h) or written to an object
// file plus a C header (writeObject). No LLVM header is included here.
#pragma once

#include "compiler/ir/backend.h"
#include "compiler/ir/scene_ir.h"

#include <memory>
#include <string>

namespace csgc::jit {

struct JitOptions {
  bool fma = false;           // allow FMA contraction (off: IEEE as the interpreter)
  std::string cpu = "native"; // an LLVM CPU name, or "native" (the host's, with its features)
  std::string triple;         // empty: the host's (the JIT accepts only the host's)
  int optLevel = 3;           // 0..3
  // 32 or 64: also compile that precision's packet entry points from the
  // start, on a background thread, while the scalar f64 ones compile (the
  // renderer uses both); 0: every group compiles on its first call.
  int packetsAhead = 0;
  // Tiered: each entry point first compiles at -O0 and answers at once
  // (scalar phi, hit, crossings: a fifth to a quarter of the -O3 compile
  // time, 52-73% of the speed: the kernels still inline; the packets: a
  // fifth to an eighth of it, 20-75% of the speed); its optLevel build starts on
  // a background thread, after 100,000 calls of a scalar entry, or once a
  // precision's packets have run for six times as long as their -O0 build
  // took, and replaces it when ready (the answers do not change: no
  // fast-math). For queries, the REPL and the renderer; the benchmarks take
  // optimized code.
  bool tiered = false;
  // Tiered: how many rays the caller expects to trace in packets, in each
  // precision (the renderer's camera and shadow rays; 0: not known). The
  // packets then also tier up as soon as their measured rate says that the
  // rays still to come would take as long as the optimized build is
  // expected to (six times their -O0 build), instead of only once they have
  // run that long, which a render of a few seconds never reached in time.
  uint64_t expectedPacketRays = 0;
};

// Compiles the scene; nullptr and *error on failure (host not supported, a
// bad cpu or triple, an LLVM failure). The backend compiles its entry points
// on first use, so it keeps the scene: shared, or a copy of it.
std::unique_ptr<Backend> compileScene(std::shared_ptr<const ir::Scene> scene, const JitOptions &opt,
                                      std::string *error);
std::unique_ptr<Backend> compileScene(const ir::Scene &scene, const JitOptions &opt, std::string *error);

// The leaves the generated code unrolls: all but the children of the large
// unions it emits as tables in every entry point (tables.h,
// kPacketTableMinItems). Its compile time grows with these.
size_t unrolledLeaves(const ir::Scene &scene);

// For a tiered JIT backend: how many optimized builds have started, and how
// many have replaced tier-0 code so far (0 for any other backend). Tests
// wait on them.
int tierUpsStarted(const Backend &backend);
int tierUpsDone(const Backend &backend);

// For a JIT backend: how many entry points (of the ten: five per precision)
// the interpreter answers for because their compile failed, a fallback the
// answers do not show (0 for any other backend). Tests assert none.
int fallbacksUsed(const Backend &backend);

struct ObjectOptions {
  std::string objectPath, headerPath;
  std::string prefix = "scene"; // exported names: <prefix>_phi_f64, ...
  bool f32 = true, f64 = true;
  JitOptions jit;
};

// Writes an object file exporting <prefix>_{phi,hit,crossings,phi_packet,
// hit_packet}_{f32,f64} (the csgc.h entry points without `self`) and a C
// header declaring them. False and *error on failure.
bool writeObject(const ir::Scene &scene, const ObjectOptions &opt, std::string *error);

// The optimized LLVM IR / the target assembly of the scene's functions (for
// `csgc compile --emit=ir|asm` and tests); empty and *error on failure.
std::string emitLlvmIr(const ir::Scene &scene, const JitOptions &opt, std::string *error);
std::string emitAsm(const ir::Scene &scene, const JitOptions &opt, std::string *error);

// Packet widths the generated code uses for a CPU: 16/8 floats/doubles with
// AVX-512, 8/4 with AVX2, else 4/2.
struct PacketWidths {
  int f32 = 4, f64 = 2;
};
PacketWidths packetWidths(const JitOptions &opt, std::string *error);

} // namespace csgc::jit
