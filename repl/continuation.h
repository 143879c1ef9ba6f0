// continuation.h: whether the lines typed so far form whole statements.
//
// The REPL reads a statement over as many lines as it takes: it keeps
// reading (prompt "...> ") while a bracket, brace or parenthesis is open, a
// block comment is unterminated, or the last token does not end a statement
// (`r = 3` without its ';', `translate([1, 0, 0])` still waiting for its
// child). The decision is lexical only; the parser reports real mistakes.
#pragma once

#include <string_view>

namespace csgc::repl {

enum class Completeness {
  Blank,      // only blanks and comments: nothing to check
  Open,       // a bracket, brace, parenthesis or block comment is open: keep reading
  Unterminated, // all closed, but the last token does not end a statement: keep reading
  Complete,   // hand the text to the parser (it may still be wrong)
};

Completeness statementCompleteness(std::string_view text);

} // namespace csgc::repl
