// cmd_repl.cpp: `csgc repl [FILE]`: build a scene and query it interactively.
#include "driver/commands.h"

#include "repl/repl.h"
#include "repl/terminal.h"

#include <iostream>
#include <memory>
#include <unistd.h>

namespace csgc::driver {

Command addRepl(CLI::App &app) {
  auto *cmd = app.add_subcommand("repl", "Build a scene statement by statement and query its distances "
                                         "interactively (:help inside lists the commands)");
  struct Args {
    std::string path, engine = "jit", precision = "f64", history;
    int optLevel = repl::Options{}.jitOptLevel;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->path, "a .csg file to start from");
  cmd->add_option("--engine", a->engine, "jit (default) or interp")->check(CLI::IsMember({"jit", "interp"}));
  cmd->add_option("--precision", a->precision, "f64 (default) or f32")->check(CLI::IsMember({"f32", "f64"}));
  cmd->add_option("--jit-opt-level", a->optLevel, "LLVM optimization level of the JIT, 0..3")
      ->check(CLI::Range(0, 3));
  cmd->add_option("--history", a->history, "history file (default $CSGC_HISTORY, else ~/.csgc_history)");
  return [a] {
    repl::Options opt;
    opt.interactive = isatty(STDIN_FILENO) == 1;
    opt.color = opt.interactive && isatty(STDERR_FILENO) == 1;
    opt.engine = a->engine;
    opt.precision = a->precision;
    opt.jitOptLevel = a->optLevel;
    repl::Repl session(std::cout, std::cerr, opt);
    if (!a->path.empty() && !session.loadFile(a->path))
      return 1;
    if (opt.interactive)
      return repl::runInteractive(session, a->history.empty() ? repl::defaultHistoryPath() : a->history);
    return repl::runStream(session, stdin);
  };
}

} // namespace csgc::driver
