// cmd_dump.cpp: `csgc dump --ast|--ir|--llvm|--asm FILE`.
#include "driver/commands.h"
#include "driver/common.h"

#include "compiler/jit/jit.h"
#include "compiler/parse/ast_dump.h"

#include <cstdio>

namespace csgc::driver {

Command addDump(CLI::App &app) {
  auto *cmd = app.add_subcommand("dump", "Print what a scene became: its AST, scene IR, LLVM IR or assembly");
  struct Args {
    std::string path;
    bool ast = false, ir = false, llvm = false, asmText = false;
    int optLevel = 3;
    CheckOptions check;
  };
  auto a = std::make_shared<Args>();
  auto *group = cmd->add_option_group("what", "what to print (one of)");
  group->add_flag("--ast", a->ast, "the syntax tree, as parsed");
  group->add_flag("--ir", a->ir, "the scene IR every backend consumes");
  group->add_flag("--llvm", a->llvm, "the LLVM IR of the generated code, as optimized (see -O)");
  group->add_flag("--asm", a->asmText, "the generated assembly for this host");
  group->require_option(1);
  cmd->add_option("FILE", a->path, "the .csg file")->required();
  cmd->add_option("-O,--opt-level", a->optLevel, "LLVM optimization level for --llvm and --asm, 0..3 (default 3)")
      ->check(CLI::Range(0, 3));
  addFacetsOption(*cmd, a->check);
  return [a] {
    auto c = compileFile(a->path, a->ast ? StopAfter::Parse : StopAfter::Lower, a->check);
    if (!c || c->diags.hasErrors())
      return 1;
    if (a->ast) {
      std::fputs(dumpAst(c->ast).c_str(), stdout);
      return 0;
    }
    if (a->ir) {
      std::fputs(ir::dump(*c->scene).c_str(), stdout);
      return 0;
    }
    std::string error;
    jit::JitOptions opt;
    opt.optLevel = a->optLevel;
    std::string text = a->llvm ? jit::emitLlvmIr(*c->scene, opt, &error) : jit::emitAsm(*c->scene, opt, &error);
    if (!error.empty()) {
      std::fprintf(stderr, "csgc: error: %s\n", error.c_str());
      return 1;
    }
    std::fputs(text.c_str(), stdout);
    return 0;
  };
}

} // namespace csgc::driver
