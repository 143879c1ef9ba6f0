// parser.h: tokens -> syntax tree (grammar/csg.ebnf).
//
// A recursive-descent parser with panic-mode recovery: the first mistake in
// a statement is reported, the rest of that statement is skipped, and parsing
// resumes at the next statement, so one run reports every independent syntax
// error and never a cascade. Nesting is bounded (kMaxNesting) so no input can
// overflow the stack, here or in any later pass that recurses over the tree.
#pragma once

#include "compiler/parse/ast.h"
#include "compiler/source/diagnostics.h"

namespace csgc {

// Deepest nesting of statements (node children) and, separately, of
// expressions (brackets, operators) the parser accepts.
inline constexpr int kMaxNesting = 256;
// Largest source accepted, in bytes.
inline constexpr size_t kMaxSourceBytes = size_t(64) << 20;
// Most statements plus primary expressions one source may hold: bounds the
// tree's memory (a few hundred bytes a node) whatever the bytes are; past it
// the parser reports once and stops.
inline constexpr size_t kMaxSyntaxNodes = 2'000'000;

// Parse a whole source. Never throws; syntax errors go to `diags`, and the
// returned tree is only meaningful when `diags` has no errors.
ast::File parse(SourcePtr source, DiagnosticSink &diags);

} // namespace csgc
