// ast_dump.h: the syntax tree as text (`csgc dump --ast`).
//
// One node per line, two spaces of indent per level, every line ending with
// the node's `@line:col`, so tests can compare dumps line by line.
#pragma once

#include "compiler/parse/ast.h"

#include <string>

namespace csgc {

std::string dumpAst(const ast::File &file);

} // namespace csgc
