// codegen.h: the scene IR as LLVM IR (internal to compiler/jit).
//
// buildSceneModule parses the embedded kernel bitcode into a module, makes
// the kernels internal and always-inline, and adds the scene's entry points
// (csgc.h's functions without `self`, named <prefix>_phi_f64, ...) whose
// bodies call the kernels with the scene's parameters as constants. With
// `jitThunks` it also adds csgc_jit_<entry> functions that take (and ignore)
// the table's `self` first, for the JIT's table.
#pragma once

#include "compiler/ir/scene_ir.h"
#include "compiler/jit/tables.h"

#include <llvm/IR/LLVMContext.h>
#include <llvm/IR/Module.h>
#include <llvm/Support/Error.h>

#include <memory>
#include <string>

namespace csgc::jit {

struct CodegenOptions {
  std::string prefix = "scene";
  bool f32 = true, f64 = true;
  bool fma = false;      // kernels compiled with contraction, `contract` on our own arithmetic
  bool jitThunks = false;
  // The table walks (host_kernels.h) only declared, for the JIT to resolve
  // to this program's copy (tier-0 code); off for optimized code and
  // object files, which compile their own.
  bool hostKernels = false;
  std::string thunkPrefix = "csgc_jit"; // the thunks' names: <thunkPrefix>_<entry>_<f32|f64>
  int packetF32 = 4, packetF64 = 2;
  // Which entry points to emit: bit i stands for kEntryNames[i]. The JIT
  // compiles each scalar entry and the packet pair in modules of their own,
  // on first use, so a caller pays only for the entry points it calls.
  unsigned entries = 0x1f;
  // The scene's tables built by the caller (tables.h), or null: the code
  // generator builds its own. With externalTables their arrays (nodes,
  // items, parts) are only declared, named by tableSymbol, for the JIT to
  // resolve to its own copy: a large scene's tables then never pass
  // through LLVM (constants, code generation, linking) for each module.
  const SceneTables<float> *tablesF32 = nullptr;
  const SceneTables<double> *tablesF64 = nullptr;
  bool externalTables = false;
};

// Entry point names, shared by the code generator and the JIT's lookups.
inline const char *const kEntryNames[] = {"phi", "hit", "crossings", "phi_packet", "hit_packet"};

llvm::Expected<std::unique_ptr<llvm::Module>>
buildSceneModule(llvm::LLVMContext &context, const ir::Scene &scene, const CodegenOptions &opt);

} // namespace csgc::jit
