// repl_session.cpp: the REPL's session logic, driven through string streams.
#include "repl/continuation.h"
#include "repl/program.h"
#include "repl/queries.h"
#include "repl/repl.h"

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>

using namespace csgc::repl;

namespace {

struct Session {
  std::ostringstream out, err;
  Repl repl;
  explicit Session(std::string engine = "interp") : repl(out, err, options(engine)) {}
  static Options options(std::string engine) {
    Options o;
    o.engine = std::move(engine);
    return o;
  }
  // Feeds the lines and returns what they printed on stdout.
  std::string run(std::initializer_list<const char *> lines) {
    out.str("");
    for (const char *l : lines)
      repl.handleLine(l);
    return out.str();
  }
};

} // namespace

TEST_CASE("statements continue while brackets are open or unterminated", "[repl]") {
  CHECK(statementCompleteness("") == Completeness::Blank);
  CHECK(statementCompleteness("  // only a comment") == Completeness::Blank);
  CHECK(statementCompleteness("r = 3;") == Completeness::Complete);
  CHECK(statementCompleteness("r = 3") == Completeness::Unterminated);
  CHECK(statementCompleteness("translate([1, 0, 0])") == Completeness::Unterminated);
  CHECK(statementCompleteness("translate([1, 0, 0])\n  sphere(1);") == Completeness::Complete);
  CHECK(statementCompleteness("difference() {") == Completeness::Open);
  CHECK(statementCompleteness("difference() {\n cube(1);\n}") == Completeness::Complete);
  CHECK(statementCompleteness("cube([1,\n 2,") == Completeness::Open);
  CHECK(statementCompleteness("/* a comment ; still open") == Completeness::Open);
  CHECK(statementCompleteness("sphere(1); // ends { here") == Completeness::Complete);
  CHECK(statementCompleteness("color(\"{\") sphere(1);") == Completeness::Complete);
  CHECK(statementCompleteness("cube(1));") == Completeness::Complete); // the parser reports it
}

TEST_CASE("the program buffer puts each entry on its session line", "[repl]") {
  Program p;
  p.add(Entry{2, "r = 3;", ""});
  p.add(Entry{4, "difference() {\n  cube(1);\n}", ""});
  CHECK(p.bufferText() == "\nr = 3;\n\ndifference() {\n  cube(1);\n}\n");
  Entry extra{9, "sphere(r);", ""};
  CHECK(p.bufferText(&extra) == "\nr = 3;\n\ndifference() {\n  cube(1);\n}\n\n\nsphere(r);\n");
  CHECK(p.fileText() == "// written by csgc repl\nr = 3;\ndifference() {\n  cube(1);\n}\n");
  p.add(Entry{10, "a = 1;\nsphere(a);", "model.csg"});
  csgc::SourceRange inFile{0, 0, 11, 3};
  CHECK(p.describe(inFile) == "model.csg:2:3");
  csgc::SourceRange typed{0, 0, 4, 1};
  CHECK(p.describe(typed) == "<repl>:4:1");
}

TEST_CASE("numbers print as the shortest text that reads back", "[repl]") {
  CHECK(formatNumber(3.0) == "3");
  CHECK(formatNumber(0.1) == "0.1");
  CHECK(formatNumber(-0.0) == "0");
  CHECK(formatNumber(1.0 / 0.0) == "inf");
  CHECK(formatNumber(0.1f) == "0.1");
}

TEST_CASE("a sphere answers ray, all, inside, dist and bounds", "[repl]") {
  Session s;
  CHECK(s.run({"sphere(1);"}).empty());
  CHECK(s.err.str().empty());
  CHECK(s.run({"ray 0 0 3 0 0 -1"}) == "t=2 point=(0, 0, 1) normal=(0, 0, 1) entering leaf=0 sphere <repl>:1:1\n");
  CHECK(s.run({"ray 0 0 0 0 0 5"}) == "t=1 point=(0, 0, 1) normal=(0, 0, 1) leaving leaf=0 sphere <repl>:1:1\n");
  CHECK(s.run({"ray 5 5 5 1 0 0"}) == "t=inf\n");
  CHECK(s.run({"all 0 0 3 0 0 -1"}) == "crossings=2\n"
                                      "  t=2 point=(0, 0, 1) normal=(0, 0, 1) entering leaf=0 sphere <repl>:1:1\n"
                                      "  t=4 point=(0, 0, -1) normal=(0, 0, -1) leaving leaf=0 sphere <repl>:1:1\n");
  CHECK(s.run({"inside 0 0 0.5"}) == "inside leaves: 0 sphere <repl>:1:1\n");
  CHECK(s.run({"inside 0 0 2"}) == "outside leaves: none\n");
  CHECK(s.run({"dist 0 0 3"}) == "dist=2 exact\n");
  CHECK(s.run({"bounds"}) == "bounds lo=(-1, -1, -1) hi=(1, 1, 1)\n");
  CHECK_FALSE(s.repl.anyFailed());
}

TEST_CASE("an error is reported at its session position and leaves the scene alone", "[repl]") {
  Session s;
  s.run({"sphere(1);", "ray 0 0 3 0 0 -1"});
  s.err.str("");
  CHECK(s.run({"cube(-1);"}).empty());
  CHECK(s.err.str().find("<repl>:3:") == 0);
  CHECK(s.err.str().find("error:") != std::string::npos);
  CHECK(s.err.str().find("cube(-1);\n") != std::string::npos); // the source line
  CHECK(s.err.str().find('^') != std::string::npos);          // and the caret
  CHECK(s.repl.anyFailed());
  CHECK(s.repl.program().entries().size() == 1);
  // the session goes on with the old scene
  CHECK(s.run({"ray 0 0 3 0 0 -1"}).rfind("t=2 ", 0) == 0);
  // a later assignment that breaks an earlier statement is refused as a whole
  s.run({"r = 2;", "sphere(r);"});
  s.err.str("");
  s.run({"r = -1;"});
  CHECK(s.err.str().find("<repl>:6:8:") == 0); // at the sphere(r) line, not the new one
  CHECK(s.repl.program().entries().size() == 3);
}

TEST_CASE("a statement spans lines and the prompt says so", "[repl]") {
  Session s;
  CHECK(std::string(s.repl.prompt()) == "csg> ");
  s.run({"difference() {"});
  CHECK(std::string(s.repl.prompt()) == "...> ");
  s.run({"  cube(4, center=true);", "  sphere(2.2);"});
  CHECK(s.repl.continuing());
  s.run({"}"});
  CHECK(std::string(s.repl.prompt()) == "csg> ");
  REQUIRE(s.repl.program().entries().size() == 1);
  CHECK(s.repl.program().entries()[0].line == 1);
  // down the axis the ray stays in the ball the cube lost; near the corner it meets the cube
  std::string a = s.run({"ray 0 0 10 0 0 -1"});
  CHECK(a == "t=inf\n");
  a = s.run({"ray 1.9 1.9 10 0 0 -1"});
  CHECK(a == "t=8 point=(1.9, 1.9, 2) normal=(0, 0, 1) entering leaf=0 cube <repl>:2:3\n");
  // a blank line hands an unterminated statement to the parser
  s.err.str("");
  s.run({"r = 3", ""});
  CHECK(s.err.str().find("<repl>:") == 0);
  CHECK_FALSE(s.repl.continuing());
}

TEST_CASE("query and command mistakes point at their argument", "[repl]") {
  Session s;
  s.run({"ray 1 2 3"});
  CHECK(s.err.str().rfind("<repl>:1:5: error: expected 6 numbers, got 3", 0) == 0);
  s.err.str("");
  s.run({"ray 0 0 0 0 0 0"});
  CHECK(s.err.str().find("the direction is zero") != std::string::npos);
  s.err.str("");
  s.run({":frobnicate"});
  CHECK(s.err.str().rfind("<repl>:3:1: error: unknown command ':frobnicate'", 0) == 0);
  s.err.str("");
  s.run({":undo"});
  CHECK(s.err.str().find("nothing to undo") != std::string::npos);
  // `ray = 1;` is a statement, not a query
  s.err.str("");
  s.run({"ray = 1;"});
  CHECK(s.err.str().empty());
}

TEST_CASE("undo, reset, list and engines", "[repl]") {
  Session s;
  s.run({"sphere(1);", "translate([5, 0, 0]) cube(1);"});
  CHECK(s.run({":list"}) == "1  <repl>:1  sphere(1);\n2  <repl>:2  translate([5, 0, 0]) cube(1);\n");
  CHECK(s.run({"ray 10 0.5 0.5 -1 0 0"}).rfind("t=4 ", 0) == 0);
  CHECK(s.run({":undo"}) == "removed translate([5, 0, 0]) cube(1);\n");
  CHECK(s.run({"ray 10 0.5 0.5 -1 0 0"}).rfind("t=", 0) == 0);
  CHECK(s.run({"ray 10 0 0 -1 0 0"}).rfind("t=9 ", 0) == 0);
  CHECK(s.run({":precision f32", "ray 10 0 0 -1 0 0"}) == "precision=f32\n"
                                                          "t=9 point=(1, 0, 0) normal=(1, 0, 0) entering leaf=0 sphere <repl>:1:1\n");
  CHECK(s.run({":reset", "ray 10 0 0 -1 0 0"}) == "scene cleared\nt=inf\n");
  CHECK_FALSE(s.repl.anyFailed());
}

TEST_CASE("the JIT answers as the interpreter does", "[repl][jit]") {
  Session jit("jit"), interp("interp");
  for (Session *s : {&jit, &interp})
    s->run({"difference() { cube(2, center=true); sphere(1.3); }"});
  for (const char *q : {"all 0 0 5 0 0 -1", "all 0.9 0.9 5 0 0 -1", "ray 3 0.2 0.1 -1 0 0", "bounds"})
    CHECK(jit.run({q}) == interp.run({q}));
  CHECK(jit.run({":engine"}) == "engine=jit (jit)\n");
}

TEST_CASE(":save writes a file that loads back to the same answers", "[repl]") {
  std::string path = std::string(std::getenv("TMPDIR") ? std::getenv("TMPDIR") : "/tmp") + "/repl_save_test.csg";
  Session a;
  a.run({"r = 1.5;", "translate([0, 0, 1])", "  sphere(r);"});
  CHECK(a.run({(":save " + path).c_str()}) == "saved 2 statements to " + path + "\n");
  Session b;
  b.run({(":load " + path).c_str()});
  CHECK(b.err.str().empty());
  const char *q = "all 0 0 10 0 0 -1";
  std::string fromFile = b.run({q});
  CHECK(fromFile.find("sphere " + path + ":4:3") != std::string::npos); // positions in the file (after its header line)
  std::string typed = a.run({q});
  CHECK(typed.find("sphere <repl>:3:3") != std::string::npos);
  CHECK(fromFile.substr(0, fromFile.find(" leaf=")) == typed.substr(0, typed.find(" leaf=")));
  std::remove(path.c_str());
}

TEST_CASE("completion offers commands, queries, nodes and assigned names", "[repl]") {
  Session s;
  s.run({"radius = 2;"});
  auto c = s.repl.completions("", ":re");
  CHECK(c == std::vector<std::string>{":render", ":reset"});
  c = s.repl.completions("", "sp");
  CHECK(c == std::vector<std::string>{"sphere"});
  c = s.repl.completions("sphere(", "rad");
  CHECK(c == std::vector<std::string>{"radius"});
  c = s.repl.completions(":engine ", "");
  CHECK(c == std::vector<std::string>{"interp", "jit"});
}

// Enter-to-prompt latency with 30 leaves: run with `csgc_tests "[.latency]" -s`.
TEST_CASE("repl latency for a 30-leaf scene", "[.latency]") {
  using Clock = std::chrono::steady_clock;
  Session s("jit");
  for (int i = 0; i < 29; ++i)
    s.repl.handleLine("translate([" + std::to_string(i) + ", 0, 0]) sphere(0.4);");
  s.run({"ray -5 0 0 1 0 0"}); // waits for the JIT of 29 leaves
  auto t0 = Clock::now();
  s.repl.handleLine("translate([29, 0, 0]) sphere(0.4);");
  auto t1 = Clock::now();
  std::string a = s.run({"ray 35 0 0 -1 0 0"}); // waits for the JIT of 30 leaves
  auto t2 = Clock::now();
  CHECK(a.rfind("t=5.6", 0) == 0);
  auto ms = [](auto d) { return std::chrono::duration<double, std::milli>(d).count(); };
  std::cout << "enter to prompt (statement checked, interpreter ready): " << ms(t1 - t0) << " ms\n"
            << "enter to first JIT answer: " << ms(t2 - t0) << " ms (jit alone "
            << s.repl.lastCompileTiming().jitMs << " ms)\n";
}
