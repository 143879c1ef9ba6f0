// source.cpp: line tables for SourceBuffer.
#include "compiler/source/source.h"

#include <algorithm>

namespace csgc {

SourceBuffer::SourceBuffer(std::string name, std::string text)
    : name_(std::move(name)), text_(std::move(text)) {
  // One entry per line start; a trailing newline opens an (empty) last line,
  // which is where an end-of-file position after it is reported.
  lineStarts_.push_back(0);
  for (size_t i = 0; i < text_.size(); ++i)
    if (text_[i] == '\n')
      lineStarts_.push_back(static_cast<uint32_t>(i + 1));
}

SourceRange SourceBuffer::rangeAt(uint32_t begin, uint32_t end) const {
  // The last line start not after `begin`.
  const uint32_t at = std::min(begin, static_cast<uint32_t>(std::min<size_t>(text_.size(), UINT32_MAX)));
  auto it = std::upper_bound(lineStarts_.begin(), lineStarts_.end(), at);
  return rangeOnLine(begin, end, static_cast<uint32_t>(it - lineStarts_.begin()) - 1);
}

SourceRange SourceBuffer::rangeAt(uint32_t begin, uint32_t end, uint32_t &line) const {
  const uint32_t at = std::min(begin, static_cast<uint32_t>(std::min<size_t>(text_.size(), UINT32_MAX)));
  const auto lines = static_cast<uint32_t>(lineStarts_.size());
  if (line >= lines || lineStarts_[line] > at)
    line = 0;
  // A few lines ahead at most, for a forward walk; else the binary search.
  for (int step = 0; step < 4 && line + 1 < lines && lineStarts_[line + 1] <= at; ++step)
    ++line;
  if (line + 1 < lines && lineStarts_[line + 1] <= at)
    line = static_cast<uint32_t>(std::upper_bound(lineStarts_.begin(), lineStarts_.end(), at) - lineStarts_.begin()) - 1;
  return rangeOnLine(begin, end, line);
}

SourceRange SourceBuffer::rangeOnLine(uint32_t begin, uint32_t end, uint32_t index) const {
  const auto size = static_cast<uint32_t>(std::min<size_t>(text_.size(), UINT32_MAX));
  begin = std::min(begin, size);
  end = std::clamp(end, begin, size);
  SourceRange r;
  r.begin = begin;
  r.end = end;
  r.line = firstLine_ + index;
  r.col = begin - lineStarts_[index] + 1;
  return r;
}

std::string_view SourceBuffer::lineText(uint32_t line) const {
  // `line` is numbered as SourceRange::line is, i.e. from firstLine().
  if (line < firstLine_ || line - firstLine_ >= lineStarts_.size())
    return {};
  const uint32_t index = line - firstLine_;
  const size_t start = lineStarts_[index];
  size_t stop = index + 1 < lineStarts_.size() ? lineStarts_[index + 1] - 1 : text_.size();
  if (stop > start && text_[stop - 1] == '\r')
    --stop; // CRLF files: the '\r' is not part of the line
  return std::string_view(text_).substr(start, stop - start);
}

} // namespace csgc
