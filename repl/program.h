// program.h: the statements a REPL session has accepted, as one program.
//
// Each accepted entry keeps the session line it was typed on, and the whole
// program is checked as ONE buffer named "<repl>" in which every entry sits
// at its own session line (the lines between are blank). So every position
// the compiler reports, and every leaf's source range, is a session position,
// and OpenSCAD's rule that the last assignment to a name wins holds across
// entries exactly as it does within one file.
#pragma once

#include "compiler/source/source.h"

#include <cstdint>
#include <string>
#include <vector>

namespace csgc::repl {

struct Entry {
  uint32_t line = 1; // the session line of its first line
  std::string text;  // one or more complete statements, without a final newline
  // Where the text came from: empty for typed input, else the file a
  // `:load` read (its line 1 is `line` in the session).
  std::string file;

  uint32_t lineCount() const;
  uint32_t lastLine() const { return line + lineCount() - 1; }
};

class Program {
public:
  const std::vector<Entry> &entries() const { return entries_; }
  bool empty() const { return entries_.empty(); }

  // The "<repl>" buffer text of the entries, plus `extra` when given.
  std::string bufferText(const Entry *extra = nullptr) const;

  void add(Entry e) { entries_.push_back(std::move(e)); }
  void removeLast() { entries_.pop_back(); }
  void clear() { entries_.clear(); }

  // A buffer position as the user knows it: "<repl>:3:1", or
  // "model.csg:12:5" for text a `:load` brought in.
  std::string describe(const SourceRange &range) const;

  // The entries as a .csg file that compiles to the same scene (statements
  // in order, each entry on its own lines).
  std::string fileText() const;

private:
  std::vector<Entry> entries_;
};

} // namespace csgc::repl
