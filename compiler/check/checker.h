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

struct CheckOptions {
  bool openscadFacets = false; // reserved for later
};

check::CheckedScene checkFile(const ast::File &file, DiagnosticSink &diags, const CheckOptions &options = {});

} // namespace csgc
