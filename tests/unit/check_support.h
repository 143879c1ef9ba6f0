// check_support.h: parse a string, run the checker, read the diagnostics.
#pragma once

#include "compiler/check/checker.h"
#include "compiler/check/solid_tree.h"
#include "compiler/parse/parser.h"
#include "compiler/source/diagnostics.h"

#include <memory>
#include <string>

namespace csgc::checktest {

struct CheckRun {
  explicit CheckRun(const std::string &text)
      : source(std::make_shared<SourceBuffer>("t.csg", text)), diags(source) {
    ast::File file = parse(source, diags);
    scene = checkFile(file, diags);
  }

  // Every diagnostic as "line:col: severity: message", one per line.
  std::string messages() const {
    std::string out;
    for (const Diagnostic &d : diags.diagnostics()) {
      const char *sev = d.severity == Severity::Error ? "error" : d.severity == Severity::Warning ? "warning" : "note";
      out += std::to_string(d.range.line) + ":" + std::to_string(d.range.col) + ": " + sev + ": " + d.message + "\n";
    }
    return out;
  }

  // The i-th top-level solid.
  const check::Solid &top(size_t i = 0) const { return *scene.root->children.at(i); }
  size_t topCount() const { return scene.root->children.size(); }

  SourcePtr source;
  DiagnosticSink diags;
  check::CheckedScene scene;
};

// The messages of checking `text` (empty when it is clean).
inline std::string checkMessages(const std::string &text) { return CheckRun(text).messages(); }

} // namespace csgc::checktest
