// Parser: the tree it builds (through dumpAst), every syntax error with its
// position, recovery, nesting bounds, and diagnostic rendering.
#include "compiler/parse/ast_dump.h"
#include "compiler/parse/parser.h"

#include <catch2/catch.hpp>

#include <random>

using namespace csgc;

namespace {

struct Parsed {
  SourcePtr source;
  DiagnosticSink diags;
  ast::File file;
  explicit Parsed(std::string text, std::string name = "t.csg")
      : source(std::make_shared<SourceBuffer>(std::move(name), std::move(text))), diags(source),
        file(parse(source, diags)) {}

  // Errors as "line:col: message", in order.
  std::vector<std::string> errors() const {
    std::vector<std::string> out;
    for (const auto &d : diags.diagnostics())
      if (d.severity == Severity::Error)
        out.push_back(std::to_string(d.range.line) + ":" + std::to_string(d.range.col) + ": " +
                      d.message);
    return out;
  }
  std::string dump() const { return dumpAst(file); }
};

using Lines = std::vector<std::string>;

} // namespace

TEST_CASE("parser: dumpAst of a small file", "[parser]") {
  Parsed p("r = 3;\n"
           "difference() {\n"
           "  cube(4, center=true);\n"
           "  *sphere(r = -r * 2, $fn = 0);\n"
           "}\n"
           ";\n"
           "translate([1, 2,]) color(\"red\\n\") cylinder();\n");
  REQUIRE(p.errors().empty());
  CHECK(p.dump() == "assign r @1:1\n"
                    "  number 3 @1:5\n"
                    "node difference @2:1\n"
                    "  node cube @3:3\n"
                    "    arg @3:8\n"
                    "      number 4 @3:8\n"
                    "    arg center @3:11\n"
                    "      bool true @3:18\n"
                    "  node *sphere @4:3\n"
                    "    arg r @4:11\n"
                    "      binary * @4:15\n"
                    "        unary - @4:15\n"
                    "          name r @4:16\n"
                    "        number 2 @4:20\n"
                    "    arg $fn @4:23\n"
                    "      number 0 @4:29\n"
                    "empty @6:1\n"
                    "node translate @7:1\n"
                    "  arg @7:11\n"
                    "    vector @7:11\n"
                    "      number 1 @7:12\n"
                    "      number 2 @7:15\n"
                    "  node color @7:20\n"
                    "    arg @7:26\n"
                    "      string \"red\\n\" @7:26\n"
                    "    node cylinder @7:35\n");
}

TEST_CASE("parser: expression precedence and associativity", "[parser]") {
  Parsed p("x = a || b && c == d < e + f * -g[1] % h;\n"
           "y = a ? b : c ? d : e;\n"
           "z = 1 - 2 - 3;\n");
  REQUIRE(p.errors().empty());
  CHECK(p.dump() == "assign x @1:1\n"
                    "  binary || @1:5\n"
                    "    name a @1:5\n"
                    "    binary && @1:10\n"
                    "      name b @1:10\n"
                    "      binary == @1:15\n"
                    "        name c @1:15\n"
                    "        binary < @1:20\n"
                    "          name d @1:20\n"
                    "          binary + @1:24\n"
                    "            name e @1:24\n"
                    "            binary % @1:28\n"
                    "              binary * @1:28\n"
                    "                name f @1:28\n"
                    "                unary - @1:32\n"
                    "                  index @1:33\n"
                    "                    name g @1:33\n"
                    "                    number 1 @1:35\n"
                    "              name h @1:40\n"
                    "assign y @2:1\n"
                    "  ternary @2:5\n"
                    "    name a @2:5\n"
                    "    name b @2:9\n"
                    "    ternary @2:13\n"
                    "      name c @2:13\n"
                    "      name d @2:17\n"
                    "      name e @2:21\n"
                    "assign z @3:1\n"
                    "  binary - @3:5\n"
                    "    binary - @3:5\n"
                    "      number 1 @3:5\n"
                    "      number 2 @3:9\n"
                    "    number 3 @3:13\n");
}

TEST_CASE("parser: calls, parentheses and ranges", "[parser]") {
  Parsed p("v = max(sin(30), (1 + 2), [],);\n"
           "  %cube(1);\n");
  REQUIRE(p.errors().empty());
  CHECK(p.dump() == "assign v @1:1\n"
                    "  call max @1:5\n"
                    "    arg @1:9\n"
                    "      call sin @1:9\n"
                    "        arg @1:13\n"
                    "          number 30 @1:13\n"
                    "    arg @1:18\n"
                    "      binary + @1:18\n"
                    "        number 1 @1:19\n"
                    "        number 2 @1:23\n"
                    "    arg @1:27\n"
                    "      vector @1:27\n"
                    "node %cube @2:3\n"
                    "  arg @2:9\n"
                    "    number 1 @2:9\n");
  const ast::Stmt &assign = *p.file.statements[0];
  CHECK(assign.range.begin == 0);
  CHECK(assign.range.end == 31); // through the ';'
  const ast::Expr &call = *assign.value;
  CHECK(call.range.end == 30); // through the ')'
  CHECK(call.args[1].value->range.end - call.args[1].value->range.begin == 7); // "(1 + 2)"
  const ast::Stmt &cube = *p.file.statements[1];
  CHECK(cube.modifier == ast::Modifier::Background);
  CHECK(cube.nameRange.col == 4);
  CHECK(cube.nameRange.end - cube.nameRange.begin == 4);
  CHECK_FALSE(cube.hasBlock);
}

TEST_CASE("parser: number spelling is kept for extended precision", "[parser]") {
  Parsed p("x = [0.1, 1e-3, 2.5E+4, .5];");
  REQUIRE(p.errors().empty());
  const auto &v = p.file.statements[0]->value->operands;
  REQUIRE(v.size() == 4);
  CHECK(v[0]->text == "0.1");
  CHECK(v[0]->number == 0.1);
  CHECK(v[1]->text == "1e-3");
  CHECK(v[2]->number == 25000.0);
  CHECK(v[3]->text == ".5");
}

TEST_CASE("parser: a typical OpenSCAD export parses", "[parser]") {
  Parsed p("// Generated by OpenSCAD\n"
           "group() {\n"
           "\tmultmatrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]) {\n"
           "\t\tdifference() {\n"
           "\t\t\tcube(size = [10, 10, 10], center = true);\n"
           "\t\t\tsphere($fn = 0, $fa = 12, $fs = 2, r = 6.5);\n"
           "\t\t\tcylinder($fn = 0, $fa = 12, $fs = 2, h = 20, r1 = 2, r2 = 2, center = true);\n"
           "\t\t}\n"
           "\t}\n"
           "\tcolor([1, 0, 0, 1]) {\n"
           "\t\tmultmatrix([[1, 0, 0, 15], [0, 1, 0, -2.5], [0, 0, 1, 1e-05], [0, 0, 0, 1]]) {\n"
           "\t\t\tpolyhedron(points = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], "
           "faces = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]], convexity = 1);\n"
           "\t\t}\n"
           "\t}\n"
           "\trender(convexity = 2) group();\n"
           "\tgroup();\n"
           "}\n");
  REQUIRE(p.errors().empty());
  REQUIRE(p.file.statements.size() == 1);
  const ast::Stmt &top = *p.file.statements[0];
  CHECK(top.name == "group");
  CHECK(top.hasBlock);
  REQUIRE(top.children.size() == 4);
  const ast::Stmt &mm = *top.children[0];
  CHECK(mm.name == "multmatrix");
  REQUIRE(mm.args.size() == 1);
  CHECK(mm.args[0].value->kind == ast::ExprKind::Vector);
  CHECK(mm.args[0].value->operands.size() == 4);
  const ast::Stmt &diff = *mm.children[0];
  REQUIRE(diff.children.size() == 3);
  const ast::Stmt &cyl = *diff.children[2];
  REQUIRE(cyl.args.size() == 7);
  CHECK(cyl.args[0].name == "$fn");
  CHECK(cyl.args[6].name == "center");
  CHECK(cyl.nameRange.line == 7);
  CHECK(cyl.nameRange.col == 4);
  const ast::Stmt &color = *top.children[1];
  CHECK(color.args[0].value->operands.size() == 4);
  const auto &row1 = *color.children[0]->args[0].value->operands[1];
  CHECK(row1.operands[3]->kind == ast::ExprKind::Unary); // -2.5
  const ast::Stmt &render = *top.children[2];
  REQUIRE(render.children.size() == 1);
  CHECK_FALSE(render.hasBlock);
  CHECK(render.children[0]->name == "group");
}

TEST_CASE("parser: each syntax error, its position and message", "[parser]") {
  struct Case {
    const char *source;
    const char *error;
  };
  const Case cases[] = {
      {"r = 3\ncube(r);", "1:6: expected ';' after assignment"},
      {"sphere(1 2);", "1:10: expected ')' to close argument list"},
      {"a = [1, 2;", "1:10: expected ']' to close vector"},
      {"x = ;", "1:5: expected expression, found ';'"},
      {"cylinder(h=1) 5;", "1:14: expected ';' or a child after 'cylinder(...)'"},
      {"cube(1)", "1:8: expected ';' or a child after 'cube(...)'"},
      {"}", "1:1: unmatched '}'"},
      {"b = (1 + 2;", "1:11: expected ')' to close parenthesized expression"},
      {"c = a[1;", "1:8: expected ']' to close index"},
      {"d = a ? b;", "1:10: expected ':' in conditional expression"},
      {"e = 1 +;", "1:8: expected expression, found ';'"},
      {"%5;", "1:2: expected a node after modifier '%'"},
      {"##cube();", "1:2: only one modifier is allowed before a node"},
      {"  foo bar;", "1:7: expected '(' after node name 'foo'"},
      {"\"x\";", "1:1: expected a node or an assignment, found string"},
      {"group() {\n  cube();\n", "3:1: expected '}' to close the block of 'group'"},
      {"x = 1e400;", "1:5: number literal out of range"},
      {"cube(size = [1, 2 3]);", "1:19: expected ']' to close vector"},
      {"f = sin(30;", "1:11: expected ')' to close argument list"},
      {"cube(, 1);", "1:6: expected expression, found ','"},
  };
  for (const auto &c : cases) {
    INFO(c.source);
    Parsed p(c.source);
    CHECK(p.errors() == Lines{c.error});
  }
}

TEST_CASE("parser: a missing bracket on another line gets a note at the opener", "[parser]") {
  Parsed p("cube(1\n  sphere(2);");
  CHECK(p.errors() == Lines{"2:3: expected ')' to close argument list"});
  REQUIRE(p.diags.diagnostics().size() == 2);
  const auto &note = p.diags.diagnostics()[1];
  CHECK(note.severity == Severity::Note);
  CHECK(note.message == "to match this '('");
  CHECK(note.range.line == 1);
  CHECK(note.range.col == 5);
}

TEST_CASE("parser: recovery reports exactly the independent errors", "[parser]") {
  Parsed p("r = 3\n"                   // missing ';' (next line starts a statement)
           "cube(r);\n"
           "sphere(1 2);\n"            // bad argument list
           "group() {\n"
           "  cube([1, 2;\n"           // unclosed vector inside a block
           "  sphere(2);\n"            // fine: recovered at the ';'
           "  x = ;\n"                 // missing expression
           "}\n"
           "cube(size = [1 2 3],\n"    // one error, not one per line of the call
           "     center = true);\n"
           "translate([1, 0, 0]) {\n"
           "  cylinder(h = 1 r = 2) { sphere(); }\n" // skipped with its block
           "  cube();\n"
           "}\n"
           "ok = 1;\n");
  CHECK(p.errors() == Lines{
                          "1:6: expected ';' after assignment",
                          "3:10: expected ')' to close argument list",
                          "5:13: expected ']' to close vector",
                          "7:7: expected expression, found ';'",
                          "9:16: expected ']' to close vector",
                          "12:18: expected ')' to close argument list",
                      });
  // The statements around the errors survive.
  const auto &s = p.file.statements;
  REQUIRE(s.size() == 7);
  CHECK(s[1]->name == "cube");
  CHECK(s[3]->name == "group");
  REQUIRE(s[3]->children.size() == 3);
  CHECK(s[3]->children[1]->name == "sphere");
  CHECK(s[5]->name == "translate");
  REQUIRE(s[5]->children.size() == 2);
  CHECK(s[5]->children[1]->name == "cube");
  CHECK(s[6]->name == "ok");
}

TEST_CASE("parser: lexer errors do not cascade into parse errors", "[parser]") {
  Parsed p("cube(1 @);\n"
           "color(\"red) cube();\n"
           "sphere(\x01\x02);\n"
           "ok();\n");
  CHECK(p.errors() == Lines{
                          "1:8: unexpected character '@'",
                          "2:7: unterminated string",
                          "3:8: 2 invalid bytes starting with 0x01",
                      });
  REQUIRE_FALSE(p.file.statements.empty());
  CHECK(p.file.statements.back()->name == "ok");
}

TEST_CASE("parser: random binary junk never crashes and reports bounded errors", "[parser]") {
  std::mt19937 rng(12345);
  for (int round = 0; round < 50; ++round) {
    std::string junk;
    const int n = 1 + static_cast<int>(rng() % 2000);
    for (int i = 0; i < n; ++i) {
      // Mix raw bytes with the language's own punctuation so the parser, not
      // just the lexer, sees hostile input.
      static const char punct[] = "(){}[];,=?:+-*/%!#<>\"e.1a$ \n";
      junk += rng() % 2 ? static_cast<char>(rng() % 256) : punct[rng() % (sizeof punct - 1)];
    }
    Parsed p(junk);
    CHECK(p.diags.hasErrors());
    // At most one error per input byte: no cascades multiplying them.
    CHECK(p.diags.errorCount() <= n);
    (void)p.dump();
  }
}

TEST_CASE("parser: nesting limit is exact", "[parser]") {
  auto repeat = [](const std::string &s, int n) {
    std::string out;
    for (int i = 0; i < n; ++i)
      out += s;
    return out;
  };
  SECTION("expressions") {
    CHECK(Parsed("x = " + repeat("(", 256) + "1" + repeat(")", 256) + ";").errors().empty());
    CHECK(Parsed("x = " + repeat("(", 257) + "1" + repeat(")", 257) + ";\nbad(;").errors() ==
          Lines{"1:261: nesting too deep (limit 256)", "2:5: expected expression, found ';'"});
    CHECK(Parsed("x = " + repeat("-", 257) + "1;").errors() ==
          Lines{"1:261: nesting too deep (limit 256)"});
    CHECK(Parsed("x = 1" + repeat("+1", 256) + ";").errors().empty());
    CHECK(Parsed("x = 1" + repeat("+1", 257) + ";").errors() ==
          Lines{"1:518: nesting too deep (limit 256)"});
  }
  SECTION("statements") {
    CHECK(Parsed(repeat("group() ", 256) + "cube();").errors().empty());
    CHECK(Parsed(repeat("group() ", 257) + "cube();").errors() ==
          Lines{"1:2057: nesting too deep (limit 256)"});
    CHECK(Parsed(repeat("group(){", 256) + repeat("}", 256)).errors().empty());
    Parsed deep(repeat("group(){", 300) + "cube();" + repeat("}", 300) + "\nsphere(;\nok();");
    CHECK(deep.errors() == Lines{"1:2056: nesting too deep (limit 256)",
                                 "2:8: expected expression, found ';'"});
    CHECK(deep.file.statements.back()->name == "ok");
  }
}

TEST_CASE("parser: a million open brackets give one error, fast and without overflow",
          "[parser]") {
  const int n = 1000000;
  std::string groups;
  for (int i = 0; i < n; ++i)
    groups += "group(){";
  CHECK(Parsed(groups).errors() == Lines{"1:2056: nesting too deep (limit 256)"});
  CHECK(Parsed("x = " + std::string(n, '(')).errors() ==
        Lines{"1:261: nesting too deep (limit 256)"});
  CHECK(Parsed("x = " + std::string(n, '[')).errors() ==
        Lines{"1:261: nesting too deep (limit 256)"});
}

TEST_CASE("parser: a source over 64 MiB is rejected", "[parser]") {
  Parsed big(std::string(kMaxSourceBytes + 1, ' '));
  REQUIRE(big.errors().size() == 1);
  CHECK(big.diags.diagnostics()[0].message == "file too large (limit 64 MiB)");
  CHECK_FALSE(big.diags.diagnostics()[0].range.valid());
  CHECK(big.diags.render() == "t.csg: error: file too large (limit 64 MiB)\n");
}

TEST_CASE("diagnostics: render with source line and caret", "[diagnostics]") {
  Parsed p("x = 1;\n\tfoo bar;\n");
  CHECK(p.diags.render() == "t.csg:2:6: error: expected '(' after node name 'foo'\n"
                            "\tfoo bar;\n"
                            "\t    ^~~\n");

  auto src = std::make_shared<SourceBuffer>("<repl>", "cube(1);\nsphere(r = 2);");
  src->setFirstLine(7);
  DiagnosticSink d(src);
  const SourceRange r = src->rangeAt(16, 21); // "r = 2"
  CHECK(r.line == 8);
  CHECK(r.col == 8);
  d.warning(r, "something odd");
  d.note(src->rangeAt(0, 4), "declared here");
  CHECK(d.render() == "<repl>:8:8: warning: something odd\n"
                      "sphere(r = 2);\n"
                      "       ^~~~~\n"
                      "<repl>:7:1: note: declared here\n"
                      "cube(1);\n"
                      "^~~~\n");
  CHECK_FALSE(d.hasErrors());
  CHECK(src->lineText(9).empty());
  CHECK(src->lineText(6).empty());
}

TEST_CASE("diagnostics: a missing ';' points just after the previous token", "[diagnostics]") {
  Parsed p("r = 3 // comment\ncube();");
  CHECK(p.diags.render() == "t.csg:1:6: error: expected ';' after assignment\n"
                            "r = 3 // comment\n"
                            "     ^\n");
}

TEST_CASE("diagnostics: colour only when asked, and long lines are windowed", "[diagnostics]") {
  Parsed p("x = ;");
  CHECK(p.diags.render(false).find('\x1b') == std::string::npos);
  CHECK(p.diags.render(true).find("\x1b[1;31merror") != std::string::npos);

  Parsed wide("x = 1" + std::string(1000, ' ') + "+;");
  const std::string text = wide.diags.render();
  CHECK(text.size() < 500);
  // The caret still sits under the ';' in the shown window.
  const auto lines = [&] {
    std::vector<std::string> out;
    size_t start = 0, nl;
    while ((nl = text.find('\n', start)) != std::string::npos) {
      out.push_back(text.substr(start, nl - start));
      start = nl + 1;
    }
    return out;
  }();
  REQUIRE(lines.size() == 3);
  const size_t caret = lines[2].find('^');
  REQUIRE(caret != std::string::npos);
  CHECK(lines[1][caret] == ';');
}

TEST_CASE("source: rangeAt with a line hint answers as the plain lookup", "[parser]") {
  // Empty lines, CRLF, a trailing newline and a line far from the last one.
  std::string text = "a\n\nbb\r\ncube();\n";
  for (int i = 0; i < 40; ++i)
    text += std::string(static_cast<size_t>(i % 7), 'x') + "\n";
  text += "end";
  const SourceBuffer src("hint.csg", text);
  auto same = [&](uint32_t begin, uint32_t end, uint32_t &hint) {
    const SourceRange a = src.rangeAt(begin, end), b = src.rangeAt(begin, end, hint);
    CHECK(a.begin == b.begin);
    CHECK(a.end == b.end);
    CHECK(a.line == b.line);
    CHECK(a.col == b.col);
    CHECK(b.line == src.firstLine() + hint);
  };
  uint32_t hint = 0;
  const auto size = static_cast<uint32_t>(text.size());
  for (uint32_t at = 0; at <= size + 3; ++at) // forwards, and past the end
    same(at, at + 2, hint);
  std::mt19937 rng(3);
  for (int k = 0; k < 2000; ++k) { // jumps either way, a stale or wild hint
    const uint32_t at = rng() % (size + 5);
    if (k % 3 == 0)
      hint = rng() % 1000;
    same(at, at + rng() % 5, hint);
  }
}
