// llvm_support.cpp: see llvm_support.h.
#include "compiler/jit/llvm_support.h"

#include <llvm/IR/DiagnosticHandler.h>
#include <llvm/IR/DiagnosticInfo.h>
#include <llvm/Passes/PassBuilder.h>
#include <llvm/Transforms/IPO/GlobalDCE.h>

namespace csgc::jit {

using namespace llvm;

namespace {
struct QuietDiagnostics : DiagnosticHandler {
  bool handleDiagnostics(const DiagnosticInfo &di) override { return di.getSeverity() != DS_Error; }
};
} // namespace

std::unique_ptr<LLVMContext> makeContext() {
  auto c = std::make_unique<LLVMContext>();
  c->setDiagnosticHandler(std::make_unique<QuietDiagnostics>());
  return c;
}

TargetOptions targetOptions(bool fma) {
  TargetOptions to;
  to.AllowFPOpFusion = fma ? FPOpFusion::Fast : FPOpFusion::Strict;
  return to;
}

CodeGenOptLevel codegenLevel(int level) {
  switch (level) {
  case 0: return CodeGenOptLevel::None;
  case 1: return CodeGenOptLevel::Less;
  case 2: return CodeGenOptLevel::Default;
  default: return CodeGenOptLevel::Aggressive;
  }
}

void optimizeModule(Module &m, TargetMachine &tm, int level) {
  LoopAnalysisManager lam;
  FunctionAnalysisManager fam;
  CGSCCAnalysisManager cgam;
  ModuleAnalysisManager mam;
  PassBuilder pb(&tm);
  pb.registerModuleAnalyses(mam);
  pb.registerCGSCCAnalyses(cgam);
  pb.registerFunctionAnalyses(fam);
  pb.registerLoopAnalyses(lam);
  pb.crossRegisterProxies(lam, fam, cgam, mam);
  // First and last, drop the kernels this scene does not call: the O0
  // pipeline would keep them (and inline into them), and code generation
  // would compile them all.
  ModulePassManager mpm;
  mpm.addPass(GlobalDCEPass());
  switch (level) {
  case 0: mpm.addPass(pb.buildO0DefaultPipeline(OptimizationLevel::O0)); break;
  case 1: mpm.addPass(pb.buildPerModuleDefaultPipeline(OptimizationLevel::O1)); break;
  case 2: mpm.addPass(pb.buildPerModuleDefaultPipeline(OptimizationLevel::O2)); break;
  default: mpm.addPass(pb.buildPerModuleDefaultPipeline(OptimizationLevel::O3)); break;
  }
  mpm.addPass(GlobalDCEPass());
  mpm.run(m, mam);
}

} // namespace csgc::jit
