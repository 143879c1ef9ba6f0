// diagnostics.h: errors and warnings with source positions.
//
// Library code never prints: every stage reports into a DiagnosticSink, and
// the driver (or a test) decides what to do with the collected diagnostics.
// Rendered in the GNU/clang form:
//   file:line:col: error: message
//     source line
//     ^~~~~
#pragma once

#include "compiler/source/source.h"

#include <string>
#include <vector>

namespace csgc {

enum class Severity { Note, Warning, Error };

// Errors and warnings kept (each kind) before the rest are only counted, so a
// file of junk cannot fill memory and the terminal with millions of them;
// a note says how many were left out.
inline constexpr int kMaxKeptDiagnostics = 100;

struct Diagnostic {
  Severity severity = Severity::Error;
  SourceRange range;  // may be invalid for whole-file problems
  std::string message; // lowercase, no trailing period
};

class DiagnosticSink {
public:
  explicit DiagnosticSink(SourcePtr source) : source_(std::move(source)) {}

  void error(SourceRange range, std::string message);
  void warning(SourceRange range, std::string message);
  void note(SourceRange range, std::string message);

  bool hasErrors() const { return errorCount_ > 0; }
  int errorCount() const { return errorCount_; }
  const std::vector<Diagnostic> &diagnostics() const { return diagnostics_; }
  const SourcePtr &source() const { return source_; }

  // All diagnostics rendered with source line and caret, one after another.
  // `color` adds ANSI colours (only for terminals).
  std::string render(bool color = false) const;
  // One diagnostic rendered the same way.
  std::string render(const Diagnostic &d, bool color = false) const;

private:
  // Whether a diagnostic of `severity` is kept (see kMaxKeptDiagnostics).
  bool keep(Severity severity);

  SourcePtr source_;
  std::vector<Diagnostic> diagnostics_;
  int errorCount_ = 0;
  int warningCount_ = 0;
  bool droppedLast_ = false; // a note belongs to the diagnostic before it
};

} // namespace csgc
