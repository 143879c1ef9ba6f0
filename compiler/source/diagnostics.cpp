// diagnostics.cpp: collecting diagnostics and rendering them clang-style.
#include "compiler/source/diagnostics.h"

#include <algorithm>

namespace csgc {

bool DiagnosticSink::keep(Severity severity) {
  if (severity == Severity::Note)
    return !droppedLast_;
  int &count = severity == Severity::Error ? errorCount_ : warningCount_;
  ++count;
  droppedLast_ = count > kMaxKeptDiagnostics;
  if (count == kMaxKeptDiagnostics + 1)
    diagnostics_.push_back({Severity::Note, SourceRange{},
                            std::string("too many ") + (severity == Severity::Error ? "errors" : "warnings") +
                                "; only the first " + std::to_string(kMaxKeptDiagnostics) + " are shown"});
  return !droppedLast_;
}

void DiagnosticSink::error(SourceRange range, std::string message) {
  if (keep(Severity::Error))
    diagnostics_.push_back({Severity::Error, range, std::move(message)});
}

void DiagnosticSink::warning(SourceRange range, std::string message) {
  if (keep(Severity::Warning))
    diagnostics_.push_back({Severity::Warning, range, std::move(message)});
}

void DiagnosticSink::note(SourceRange range, std::string message) {
  if (keep(Severity::Note))
    diagnostics_.push_back({Severity::Note, range, std::move(message)});
}

namespace {

const char *severityWord(Severity s) {
  switch (s) {
  case Severity::Error: return "error";
  case Severity::Warning: return "warning";
  case Severity::Note: return "note";
  }
  return "error";
}

const char *severityColor(Severity s) {
  switch (s) {
  case Severity::Error: return "\x1b[1;31m";
  case Severity::Warning: return "\x1b[1;35m";
  case Severity::Note: return "\x1b[1;36m";
  }
  return "";
}

// Source lines longer than this are shown as a window around the column, so
// a one-line file of a million tokens does not produce a megabyte message.
constexpr size_t kMaxShownLine = 160;

bool isUtf8Continuation(unsigned char c) { return (c & 0xC0) == 0x80; }

} // namespace

std::string DiagnosticSink::render(const Diagnostic &d, bool color) const {
  const char *bold = color ? "\x1b[1m" : "";
  const char *reset = color ? "\x1b[0m" : "";
  std::string out;
  out += bold;
  out += source_ ? source_->name() : std::string("<unknown>");
  if (d.range.valid())
    out += ":" + std::to_string(d.range.line) + ":" + std::to_string(d.range.col);
  out += ": ";
  out += reset;
  if (color)
    out += severityColor(d.severity);
  out += severityWord(d.severity);
  out += ": ";
  out += reset;
  out += bold;
  out += d.message;
  out += reset;
  out += "\n";
  if (!source_ || !d.range.valid())
    return out;

  std::string_view line = source_->lineText(d.range.line);
  // Byte offsets within the line of the caret and the end of the range.
  size_t caret = d.range.col - 1;
  if (caret > line.size())
    caret = line.size();
  size_t rangeLen = d.range.end > d.range.begin ? d.range.end - d.range.begin : 1;
  size_t stop = std::min(line.size(), caret + rangeLen);
  if (stop <= caret)
    stop = caret + 1; // a caret just past the end of the line

  // Window very long lines around the caret.
  size_t first = 0;
  size_t last = line.size();
  if (line.size() > kMaxShownLine) {
    first = caret > kMaxShownLine / 2 ? caret - kMaxShownLine / 2 : 0;
    last = std::min(line.size(), first + kMaxShownLine);
    stop = std::min(stop, std::max(last, caret + 1));
  }

  std::string shown;
  std::string marks;
  if (first > 0) {
    shown += "...";
    marks += "   ";
  }
  for (size_t i = first; i < last; ++i) {
    const auto c = static_cast<unsigned char>(line[i]);
    // Control bytes would corrupt a terminal; show one '?' each so the caret
    // stays aligned.
    shown += (c < 0x20 && c != '\t') || c == 0x7f ? '?' : static_cast<char>(c);
  }
  if (last < line.size())
    shown += "...";

  for (size_t i = first; i < stop; ++i) {
    const auto c = i < line.size() ? static_cast<unsigned char>(line[i]) : ' ';
    // Multi-byte UTF-8 characters take one column on screen.
    if (i > caret && isUtf8Continuation(c))
      continue;
    if (i < caret) {
      if (c == '\t')
        marks += '\t'; // tabs copied so the caret lines up with the source
      else if (!isUtf8Continuation(c))
        marks += ' ';
    } else if (i == caret)
      marks += '^';
    else
      marks += '~';
  }

  out += shown;
  out += "\n";
  if (color)
    out += "\x1b[1;32m";
  out += marks;
  out += reset;
  out += "\n";
  return out;
}

std::string DiagnosticSink::render(bool color) const {
  std::string out;
  for (const auto &d : diagnostics_)
    out += render(d, color);
  return out;
}

} // namespace csgc
