// robust_limits.cpp: every input stays inside bounded time and memory, with
// one clear error at the limit instead of a crash: the syntax-tree size
// (kMaxSyntaxNodes), leaves (kMaxLeaves), evaluation work (kMaxEvalWork),
// the diagnostics kept (kMaxKeptDiagnostics), deep constant and expression
// nesting together, binary junk and truncated files.
#include "tests/unit/robust_support.h"
#include "compiler/check/eval.h"
#include "compiler/pipeline/pipeline.h"

#include <catch2/catch.hpp>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

using namespace csgc;

namespace {

struct Run {
  explicit Run(std::string text) : c(std::make_shared<SourceBuffer>("t.csg", std::move(text))) { compileSource(c); }

  // Errors as "line:col: message", in order.
  std::vector<std::string> errors() const {
    std::vector<std::string> out;
    for (const auto &d : c.diags.diagnostics())
      if (d.severity == Severity::Error)
        out.push_back(std::to_string(d.range.line) + ":" + std::to_string(d.range.col) + ": " + d.message);
    return out;
  }
  Compilation c;
};

using Lines = std::vector<std::string>;

using csgc::test::repeat;

} // namespace

TEST_CASE("robust: past kMaxLeaves leaves, one error at the first leaf too many", "[robust]") {
  REQUIRE(kMaxLeaves == 100000);
  Run ok(repeat("sphere();\n", kMaxLeaves));
  CHECK(ok.errors().empty());
  REQUIRE(ok.c.scene);
  CHECK(ok.c.scene->leaves.size() == kMaxLeaves);

  // nested leaves count too, and disabled ('*') ones do not
  Run over("*cube();\n" + repeat("group() { cube(); }\n", kMaxLeaves) + "sphere();\ncube();\n");
  CHECK(over.errors() == Lines{std::to_string(kMaxLeaves + 2) + ":1: scene has too many leaves (limit 100000)"});
  CHECK_FALSE(over.c.scene);
}

TEST_CASE("robust: a flood of errors or warnings keeps the first hundred", "[robust]") {
  REQUIRE(kMaxKeptDiagnostics == 100);
  Run errors(repeat("frobnicate();\n", 1000));
  CHECK(errors.c.diags.errorCount() == 1000);
  const auto &d = errors.c.diags.diagnostics();
  REQUIRE(d.size() == 101);
  CHECK(d[99].message == "unknown node 'frobnicate'");
  CHECK(d[99].range.line == 100);
  CHECK(d[100].severity == Severity::Note);
  CHECK(d[100].message == "too many errors; only the first 100 are shown");

  // the notes of a dropped error go with it
  Run notes(repeat("cube([1,\n2;\n", 300));
  for (const auto &diag : notes.c.diags.diagnostics())
    CHECK(diag.range.line <= 2 * 100 + 1);

  Run warnings(repeat("group();\n", 500) + "cube(0);\n");
  size_t kept = 0;
  for (const auto &diag : warnings.c.diags.diagnostics())
    kept += diag.severity == Severity::Warning;
  CHECK(kept == 100);
  // errors still come through after the warnings overflowed
  CHECK(warnings.errors().size() == 1);
  CHECK(warnings.c.diags.render().find("too many warnings; only the first 100 are shown") != std::string::npos);
}

TEST_CASE("robust: values that double at each name are stopped by the work budget", "[robust]") {
  std::string text = "a0 = [1, 1];\n";
  for (int i = 1; i <= 40; ++i)
    text += "a" + std::to_string(i) + " = [a" + std::to_string(i - 1) + ", a" + std::to_string(i - 1) + "];\n";
  text += "cube(len(a40));\n";
  Run doubling(text);
  Lines e = doubling.errors();
  REQUIRE_FALSE(e.empty());
  CHECK(e[0].find("constant expressions make too many values (limit 2000000)") != std::string::npos);

  // an outer product of two long vectors: n^2 values from 2n
  std::string col = "[", row = "[[";
  for (int i = 0; i < 20000; ++i) {
    col += std::string(i ? "," : "") + "[1]";
    row += std::string(i ? "," : "") + "1";
  }
  Run outer("m = " + col + "] * " + row + "]];\ncube(m[0][0]);\n");
  CHECK(outer.errors() == Lines{"1:5: constant expressions make too many values (limit 2000000)"});

  // well inside the budget, the same shapes evaluate
  Run small("a0 = [1, 1];\na1 = [a0, a0];\na2 = [a1, a1];\ncube(a2[1][0][1]);\n");
  CHECK(small.errors().empty());
}

TEST_CASE("robust: a chain of deep expressions stops at kMaxEvalNesting, not at the stack's end",
          "[robust]") {
  // Each constant sits behind 120 levels of expression nesting; the parser
  // bounds one expression and kMaxConstantDepth the chain, but together they
  // would multiply to 10^5 frames.
  REQUIRE(check::kMaxEvalNesting == 2500);
  const std::string wrap = repeat("-(", 120), unwrap = repeat(")", 120);
  auto chain = [&](int n) {
    std::string text;
    for (int i = 0; i < n; ++i)
      text += "a" + std::to_string(i) + " = " + wrap + "a" + std::to_string(i + 1) + unwrap + ";\n";
    return text + "a" + std::to_string(n) + " = 2;\ncube(a0);\n";
  };
  Run deep(chain(check::kMaxConstantDepth - 10));
  Lines e = deep.errors();
  REQUIRE(e.size() == 1);
  CHECK(e[0] == "21:164: constants and expressions nest too deeply (limit 2500 levels)");

  // just inside the bound: 19 x 121 levels
  Run ok(chain(19));
  CHECK(ok.errors().empty());
  REQUIRE(ok.c.scene);
  CHECK(ok.c.checked.root->children.at(0)->size[0] == 2);
}

TEST_CASE("robust: binary junk gives bounded errors, never a crash", "[robust]") {
  uint64_t x = 0x9E3779B97F4A7C15ull;
  for (size_t size : {size_t(1), size_t(100), size_t(1) << 20}) {
    std::string junk(size, '\0');
    for (char &ch : junk) {
      x ^= x << 13, x ^= x >> 7, x ^= x << 17;
      ch = static_cast<char>(x >> 56);
    }
    Run r(junk);
    CHECK(r.c.diags.hasErrors());
    CHECK(r.c.diags.diagnostics().size() <= 2 * (kMaxKeptDiagnostics + 1) + 1);
    // each shown line is windowed, so the text stays small too
    CHECK(r.c.diags.render().size() < 200'000);
  }
}

TEST_CASE("robust: every truncation of the examples compiles or reports, never crashes", "[robust]") {
  namespace fs = std::filesystem;
  size_t files = 0, failing = 0, cuts = 0;
  for (const auto &entry : fs::directory_iterator(fs::path(CSGC_SOURCE_DIR) / "examples")) {
    if (entry.path().extension() != ".csg")
      continue;
    std::ifstream in(entry.path(), std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    ++files;
    INFO(entry.path().string());
    Run full(text);
    CHECK(full.errors().empty());
    const size_t step = text.size() / 400 + 1;
    for (size_t cut = 0; cut < text.size(); cut += step) {
      Run r(text.substr(0, cut));
      ++cuts;
      // the pipeline's contract: a scene exactly when there are no errors
      CHECK(r.c.diags.hasErrors() != (r.c.scene != nullptr));
      failing += r.c.diags.hasErrors();
    }
  }
  CHECK(files >= 5);
  // most cuts land inside a node or a block
  CHECK(failing * 2 > cuts);
}

TEST_CASE("limits: a compilation that keeps only the scene gives the same scene", "[limits]") {
  // Keep::SceneOnly consumes each tree as it goes: the checker frees every
  // node statement once built (the assignments stay: scopes point to them,
  // so the constants here are used after nodes around them are gone), the
  // lowering every solid once lowered.
  std::string text = "s = 0.15;\ncolor(\"red\") difference() {\n  cube(2, center = true);\n  union() {\n"
                     "    k = s * 2;\n";
  for (int i = 0; i < 40; ++i)
    text += "    translate([" + std::to_string(i % 5 * 0.3 - 0.6) + ", " + std::to_string(i / 5 * 0.2 - 0.7) +
            ", 1]) sphere(r = " + (i % 2 ? "s" : "k / 2") + ");\n";
  text += "    %cube(k);\n  }\n  h = 3 * s;\n  translate([0, 0, -1]) cube(h, center = true);\n}\n"
          "rotate([30, 0, 0]) cylinder(h = 3, r1 = 1, r2 = 0.5);\nt = s;\n";
  for (bool facets : {false, true}) {
    CheckOptions options;
    options.openscadFacets = facets;
    auto source = std::make_shared<SourceBuffer>("t.csg", text);
    Compilation all(source), sceneOnly(source);
    compileSource(all, StopAfter::Lower, options, Keep::AllTrees);
    compileSource(sceneOnly, StopAfter::Lower, options, Keep::SceneOnly);
    REQUIRE(all.scene);
    REQUIRE(sceneOnly.scene);
    CHECK(ir::dump(*sceneOnly.scene) == ir::dump(*all.scene));
    CHECK(sceneOnly.diags.render(false) == all.diags.render(false));
    CHECK(sceneOnly.scene->leaves.size() == 43);
    CHECK(!all.ast.statements.empty());
    CHECK(all.checked.root);
    CHECK(sceneOnly.ast.statements.empty());
    CHECK(!sceneOnly.checked.root);
  }
}
