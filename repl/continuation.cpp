// continuation.cpp: a bracket and comment scanner for multi-line input.
#include "repl/continuation.h"

namespace csgc::repl {

Completeness statementCompleteness(std::string_view text) {
  int depth = 0;          // open ( [ { not yet closed
  char lastSignificant = 0; // the last byte outside comments and blanks
  bool inBlockComment = false;
  for (size_t i = 0; i < text.size(); ++i) {
    char c = text[i];
    char next = i + 1 < text.size() ? text[i + 1] : '\0';
    if (inBlockComment) {
      if (c == '*' && next == '/') {
        inBlockComment = false;
        ++i;
      }
      continue;
    }
    if (c == '/' && next == '/') {
      while (i < text.size() && text[i] != '\n')
        ++i;
      continue;
    }
    if (c == '/' && next == '*') {
      inBlockComment = true;
      ++i;
      continue;
    }
    if (c == '"') {
      // Strings never span lines: an unterminated one is the lexer's error
      // to report, so the text goes to the parser as it is.
      ++i;
      while (i < text.size() && text[i] != '"' && text[i] != '\n') {
        if (text[i] == '\\')
          ++i;
        ++i;
      }
      if (i >= text.size() || text[i] == '\n')
        return Completeness::Complete;
      lastSignificant = '"';
      continue;
    }
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n')
      continue;
    if (c == '(' || c == '[' || c == '{')
      ++depth;
    else if (c == ')' || c == ']' || c == '}')
      --depth;
    lastSignificant = c;
  }
  if (inBlockComment)
    return Completeness::Open;
  if (lastSignificant == 0)
    return Completeness::Blank;
  // A stray closer can never be completed by more input: let the parser say so.
  if (depth < 0)
    return Completeness::Complete;
  if (depth > 0)
    return Completeness::Open;
  return lastSignificant == ';' || lastSignificant == '}' ? Completeness::Complete : Completeness::Unterminated;
}

} // namespace csgc::repl
