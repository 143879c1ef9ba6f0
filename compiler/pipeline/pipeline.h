// pipeline.h: the front half of the compiler as a list of passes.
//
//   source text -> parse -> check -> lower -> scene IR
//
// Every tool (check, query, dump, render, compile, repl, bench) enters here,
// so they all see the same diagnostics and the same IR.
#pragma once

#include "compiler/check/checker.h"
#include "compiler/check/solid_tree.h"
#include "compiler/ir/scene_ir.h"
#include "compiler/parse/ast.h"
#include "compiler/parse/parser.h" // kMaxSourceBytes
#include "compiler/source/diagnostics.h"

#include <memory>
#include <string>

namespace csgc {

// Reads a whole file; nullptr and *error on failure (missing, unreadable,
// a directory, larger than kMaxSourceBytes).
SourcePtr readSourceFile(const std::string &path, std::string *error);

struct Compilation {
  explicit Compilation(SourcePtr source) : source(source), diags(source) {}
  SourcePtr source;
  DiagnosticSink diags;
  ast::File ast;
  check::CheckedScene checked;
  // Set when there were no errors; shared, so that a backend that compiles
  // on first use (the JIT) keeps it without a copy.
  std::shared_ptr<ir::Scene> scene;
};

enum class StopAfter { Parse, Check, Lower };
// What a full compilation keeps besides the scene: every tree (the REPL and
// the tests read the AST and the solids), or the scene only, each tree
// consumed by the pass that reads it (the checker frees each node statement
// once built, the lowering each solid once lowered), so that a large
// scene's solids reuse its AST's memory and its IR its solids' instead of
// touching fresh pages.
enum class Keep { AllTrees, SceneOnly };

// Runs the passes in order, stopping at the first pass that reports errors.
void compileSource(Compilation &c, StopAfter stop = StopAfter::Lower, const CheckOptions &options = {},
                   Keep keep = Keep::AllTrees);

} // namespace csgc
