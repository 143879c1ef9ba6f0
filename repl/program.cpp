// program.cpp: laying accepted entries out at their session lines.
#include "repl/program.h"

#include <algorithm>

namespace csgc::repl {

uint32_t Entry::lineCount() const {
  return 1 + static_cast<uint32_t>(std::count(text.begin(), text.end(), '\n'));
}

std::string Program::bufferText(const Entry *extra) const {
  std::string out;
  uint32_t line = 1; // the line `out` currently ends on
  auto place = [&](const Entry &e) {
    // Entries are laid out in increasing line order and never overlap, as
    // the session hands out lines; pad with newlines up to the entry's line.
    while (line < e.line) {
      out += '\n';
      ++line;
    }
    out += e.text;
    line += e.lineCount() - 1;
  };
  for (const Entry &e : entries_)
    place(e);
  if (extra)
    place(*extra);
  out += '\n';
  return out;
}

std::string Program::describe(const SourceRange &range) const {
  if (!range.valid())
    return "<repl>";
  for (const Entry &e : entries_) {
    if (range.line < e.line || range.line > e.lastLine() || e.file.empty())
      continue;
    return e.file + ":" + std::to_string(range.line - e.line + 1) + ":" + std::to_string(range.col);
  }
  return "<repl>:" + std::to_string(range.line) + ":" + std::to_string(range.col);
}

std::string Program::fileText() const {
  std::string out = "// written by csgc repl\n";
  for (const Entry &e : entries_) {
    out += e.text;
    out += '\n';
  }
  return out;
}

} // namespace csgc::repl
