// llvm_support.cpp: see llvm_support.h.
#include "compiler/jit/llvm_support.h"

#include <llvm/ExecutionEngine/Orc/Core.h>
#include <llvm/IR/DiagnosticHandler.h>
#include <llvm/IR/DiagnosticInfo.h>
#include <llvm/Passes/PassBuilder.h>
#include <llvm/Transforms/IPO/GlobalDCE.h>

#include <dlfcn.h>

#include <cstdlib>
#include <cstring>

namespace csgc::jit {

using namespace llvm;

namespace {
struct QuietDiagnostics : DiagnosticHandler {
  bool handleDiagnostics(const DiagnosticInfo &di) override { return di.getSeverity() != DS_Error; }
};

// useHostSymbols()'s generator for the process-symbols JITDylib.
class HostSymbols final : public orc::DefinitionGenerator {
public:
  Error tryToGenerate(orc::LookupState &, orc::LookupKind, orc::JITDylib &jd, orc::JITDylibLookupFlags,
                      const orc::SymbolLookupSet &symbols) override {
    orc::SymbolMap found;
    for (const auto &entry : symbols) {
      const std::string name = (*entry.first).str();
      if (void *address = lookup(name))
        found[entry.first] = {orc::ExecutorAddr::fromPtr(address), JITSymbolFlags::Exported | JITSymbolFlags::Callable};
    }
    if (found.empty())
      return Error::success();
    return jd.define(orc::absoluteSymbols(std::move(found)));
  }

private:
  static void *lookup(const std::string &name) {
    static const struct {
      const char *name;
      void *address;
    } table[] = {
        {"memcpy", reinterpret_cast<void *>(&std::memcpy)},   {"memmove", reinterpret_cast<void *>(&std::memmove)},
        {"memset", reinterpret_cast<void *>(&std::memset)},   {"malloc", reinterpret_cast<void *>(&std::malloc)},
        {"free", reinterpret_cast<void *>(&std::free)},
    };
    for (const auto &t : table)
      if (name == t.name)
        return t.address;
    return dlsym(RTLD_DEFAULT, name.c_str()); // (none seen in csgc's modules)
  }
};
} // namespace

void useHostSymbols(orc::LLJITBuilder &builder) {
  builder.setProcessSymbolsJITDylibSetup([](orc::LLJIT &jit) -> Expected<orc::JITDylibSP> {
    orc::JITDylib &jd = jit.getExecutionSession().createBareJITDylib("<Process Symbols>");
    jd.addGenerator(std::make_unique<HostSymbols>());
    return &jd;
  });
}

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
