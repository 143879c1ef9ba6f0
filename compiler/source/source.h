// source.h: a source buffer and positions inside it.
//
// Every token, AST node, checked solid and IR leaf carries a SourceRange, so
// a diagnostic or a hit can always name the line of the file it came from.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace csgc {

// A half-open byte range [begin, end) in one SourceBuffer, with the 1-based
// line and column of its first byte (columns count bytes).
struct SourceRange {
  uint32_t begin = 0;
  uint32_t end = 0;
  uint32_t line = 0; // 0: no position (synthesized)
  uint32_t col = 0;

  bool valid() const { return line != 0; }
};

// The text of one input (a file, a REPL entry) and its display name
// ("examples/showcase.csg", "<repl>", "<stdin>").
class SourceBuffer {
public:
  SourceBuffer(std::string name, std::string text);

  const std::string &name() const { return name_; }
  std::string_view text() const { return text_; }

  // The 1-based line and column of a byte offset.
  SourceRange rangeAt(uint32_t begin, uint32_t end) const;
  // The same, for a caller walking the text forwards: `line` (0-based index
  // of a line start, 0 at first) is where the search starts and is left at
  // begin's line, so offsets met in order cost O(1) each.
  SourceRange rangeAt(uint32_t begin, uint32_t end, uint32_t &line) const;
  // The text of a 1-based line, without its newline.
  std::string_view lineText(uint32_t line) const;
  uint32_t lineCount() const { return static_cast<uint32_t>(lineStarts_.size()); }

  // Lines in the REPL continue across entries: the first line of this buffer
  // is reported as `firstLine`.
  void setFirstLine(uint32_t firstLine) { firstLine_ = firstLine; }
  uint32_t firstLine() const { return firstLine_; }

private:
  // The range [begin, end) (clamped to the text) with begin on line `index`.
  SourceRange rangeOnLine(uint32_t begin, uint32_t end, uint32_t index) const;
  std::string name_;
  std::string text_;
  std::vector<uint32_t> lineStarts_;
  uint32_t firstLine_ = 1;
};

using SourcePtr = std::shared_ptr<const SourceBuffer>;

} // namespace csgc
