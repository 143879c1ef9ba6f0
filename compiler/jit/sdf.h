// sdf.h: the scene's point-distance function compiled with LLVM.
//
// The same min/max composition as SdfEvaluator (compiler/interp/sdf.h) and
// runtime/kernels/sdf.h, emitted with IRBuilder straight from the IR: the
// tree is unrolled and every parameter is a constant, so the code is
// specialized to the scene the way the ray code is. It exists for the
// sphere-tracing baseline of `csgc bench`. No LLVM header is included here.
#pragma once

#include "compiler/ir/scene_ir.h"
#include "compiler/jit/jit.h"

#include <memory>
#include <string>

namespace csgc::jit {

using SdfF64 = double (*)(const double p[3]);
using SdfF32 = float (*)(const float p[3]);

class SdfProgram {
public:
  virtual ~SdfProgram() = default;
  SdfF64 f64 = nullptr;
  SdfF32 f32 = nullptr;
  double distance(const double p[3]) const { return f64(p); }
  float distance(const float p[3]) const { return f32(p); }
};

// JIT-compiles csgc_sdf_f64 / csgc_sdf_f32 for the scene (opt.fma, opt.cpu
// and opt.optLevel are honoured); nullptr and *error on failure.
std::unique_ptr<SdfProgram> compileSdf(const ir::Scene &scene, const JitOptions &opt, std::string *error);

// The optimized LLVM IR of those functions (for tests and inspection).
std::string emitSdfLlvmIr(const ir::Scene &scene, const JitOptions &opt, std::string *error);

} // namespace csgc::jit
