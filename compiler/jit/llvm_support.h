// llvm_support.h: the LLVM settings every JIT path shares (internal to
// compiler/jit: it includes LLVM headers, so nothing outside includes it).
//
// One place for the numerics policy of NUMERICS.md as LLVM sees it (FMA
// contraction only when asked for), the optimization-level mapping, the
// new pass manager's pipeline set-up, the contexts modules are made in, and
// how the JIT finds the process's own functions.
#pragma once

#include <llvm/ExecutionEngine/Orc/LLJIT.h>
#include <llvm/IR/LLVMContext.h>
#include <llvm/IR/Module.h>
#include <llvm/Support/CodeGen.h>
#include <llvm/Target/TargetMachine.h>
#include <llvm/Target/TargetOptions.h>

namespace csgc::jit {

// A context whose remarks and warnings (the optimizer's "loop not
// vectorized" for a target without vectors) are dropped, not printed to
// stderr: library code never prints. Errors keep LLVM's handling.
std::unique_ptr<llvm::LLVMContext> makeContext();

// Strict: never fuse a*b+c unless the FMA mode asked for it.
llvm::TargetOptions targetOptions(bool fma);

// 0..3 as LLVM's code generation levels (None, Less, Default, Aggressive).
llvm::CodeGenOptLevel codegenLevel(int level);

// Runs the default module pipeline of level 0..3 (O0 .. O3) for the target.
void optimizeModule(llvm::Module &m, llvm::TargetMachine &tm, int level);

// The process's symbols that generated code calls (memcpy, memmove, memset,
// malloc, free: what LLVM's lowering and the table walks' heap fallback
// reference) resolved from a table of their addresses, anything else by
// dlsym(RTLD_DEFAULT), instead of LLJIT's default (dlopen(NULL) when the
// JIT is made, dlsym at every link): both wait for the dynamic loader's
// lock, which another thread's dlopen holds for its whole length, and the
// renderer loads OpenImageIO (0.17-0.19 s, 261 libraries) on a thread of
// its own while the scene compiles.
void useHostSymbols(llvm::orc::LLJITBuilder &builder);

} // namespace csgc::jit
