// checker.h: the AST -> checked tree of solids pass.
//
// Evaluates every constant expression, binds node arguments by OpenSCAD's
// rules and defaults, resolves modifiers and colours, and runs every check of
// LANGUAGE.md ("Checks", "Rulings"). Errors and warnings go to the sink; an
// error in one subtree does not stop the checking of its siblings, so one run
// reports every independent mistake. The returned scene is only meaningful
// when the sink holds no errors.
#pragma once

#include "compiler/check/solid_tree.h"
#include "compiler/parse/ast.h"
#include "compiler/source/diagnostics.h"

namespace csgc {

// Most leaves a scene may have (each costs a few KB through lowering and
// every ray visits its box): past it, one error and no more leaves are built.
inline constexpr size_t kMaxLeaves = 100'000;

struct CheckOptions {
  // --facets openscad: spheres and cylinders become the polytopes OpenSCAD
  // makes of them from $fn/$fa/$fs (compiler/lower/facets.h); off, they are exact.
  bool openscadFacets = false;
};

check::CheckedScene checkFile(const ast::File &file, DiagnosticSink &diags, const CheckOptions &options = {});
// The same, consuming the AST: each node statement is freed once checked, so
// that the solids reuse its memory (a large scene's peak).
check::CheckedScene checkFile(ast::File &&file, DiagnosticSink &diags, const CheckOptions &options = {});

} // namespace csgc
