// check_expr.cpp: constants, scopes, operators and builtin functions.
#include "check_support.h"

#include "compiler/check/builtins.h"
#include "compiler/check/value.h"
#include "decimal_spellings.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

using csgc::check::Real;
using csgc::checktest::checkMessages;
using csgc::checktest::CheckRun;

namespace {

// The radius `expr` evaluates to, through sphere(r = expr).
Real radiusOf(const std::string &expr, const std::string &prelude = "") {
  CheckRun run(prelude + "sphere(r = " + expr + ");");
  INFO(expr << "\n" << run.messages());
  REQUIRE(run.messages() == "");
  REQUIRE(run.topCount() == 1);
  return run.top().r;
}

csgc::check::Vec3 sizeOf(const std::string &expr) {
  CheckRun run("cube(size = " + expr + ");");
  INFO(expr << "\n" << run.messages());
  REQUIRE(run.messages() == "");
  return run.top().size;
}

} // namespace

TEST_CASE("check: a name has the value of its last assignment in its scope", "[check]") {
  CHECK(radiusOf("a", "a = 1; ") == 1);
  CheckRun run("a = 1; sphere(a); a = 2;");
  REQUIRE(run.messages() == "");
  CHECK(run.top().r == 2);

  CheckRun blocks("a = 1; b = 5; group() { a = 3; sphere(a); sphere(b); } sphere(a);\n"
                  "translate([1, 0, 0]) { c = a + 10; sphere(c); }");
  REQUIRE(blocks.messages() == "");
  CHECK(blocks.top(0).children[0]->r == 3); // the inner block shadows
  CHECK(blocks.top(0).children[1]->r == 5); // outer names are visible inside
  CHECK(blocks.top(1).r == 1);              // inner assignments stay inside
  CHECK(blocks.top(2).children[0]->r == 11);
  // a constant is evaluated where it is defined, not where it is used
  CheckRun lexical("x = 2; y = x * 3; group() { x = 100; sphere(y); }");
  REQUIRE(lexical.messages() == "");
  CHECK(lexical.top().children[0]->r == 6);
}

TEST_CASE("check: unknown names and self-reference", "[check]") {
  CHECK(checkMessages("sphere(x);") == "1:8: error: unknown name 'x'\n");
  CHECK(checkMessages("group() { y = 1; cube(); } sphere(y);") == "1:35: error: unknown name 'y'\n");
  CHECK(checkMessages("a = b; b = a + 1; sphere(a);") == "1:12: error: constant 'a' refers to itself\n");
  CHECK(checkMessages("a = a + 1; sphere(a); cube(a);") == "1:5: error: constant 'a' refers to itself\n");
  // an unused cycle is never evaluated
  CHECK(checkMessages("p = q; q = p; cube();") == "");
  CHECK(radiusOf("$fn + $fa") == 12); // special variables have defaults
}

TEST_CASE("check: literals are read in extended precision", "[check]") {
  CHECK(radiusOf("0.1") == 0.1L);
  CHECK(radiusOf("0.1") != static_cast<Real>(0.1));
  CHECK(radiusOf("2.5E+4") == 25000);
  CHECK(radiusOf(".5") == 0.5L);
  CHECK(radiusOf("1e-3") == 0.001L);
}

TEST_CASE("check: arithmetic, logic and vectors", "[check]") {
  CHECK(radiusOf("1 + 2 * 3 - 4 / 2") == 5);
  CHECK(radiusOf("7 % 4") == 3);
  CHECK(radiusOf("-(-2)") == 2);
  CHECK(radiusOf("1 < 2 && !false ? 3 : 4") == 3);
  CHECK(radiusOf("(2 >= 3 || 1 == 2) ? 3 : 4") == 4);
  CHECK(radiusOf("[1, 2] == [1, 2] && \"a\" != \"b\" ? 1 : 2") == 1);
  CHECK(radiusOf("[1, 2, 3] * [1, 1, 1]") == 6);
  CHECK(radiusOf("v[2]", "v = [1, 2, 3]; ") == 3);
  CHECK(sizeOf("[1, 2, 3] + [1, 1, 1]") == csgc::check::Vec3{2, 3, 4});
  CHECK(sizeOf("[4, 5, 6] - [1, 1, 1]") == csgc::check::Vec3{3, 4, 5});
  CHECK(sizeOf("2 * [1, 2, 3]") == csgc::check::Vec3{2, 4, 6});
  CHECK(sizeOf("[2, 4, 6] / 2") == csgc::check::Vec3{1, 2, 3});
  CHECK(sizeOf("-[-1, -2, -3]") == csgc::check::Vec3{1, 2, 3});
  CHECK(sizeOf("[[2, 0, 0], [0, 3, 0], [0, 0, 4]] * [1, 1, 1]") == csgc::check::Vec3{2, 3, 4});
  CHECK(sizeOf("concat([1], [2, 3])") == csgc::check::Vec3{1, 2, 3});
}

TEST_CASE("check: expression type errors say what they got", "[check]") {
  CHECK(checkMessages("x = 1 + [1, 2]; sphere(x);") == "1:9: error: expected a number, got a vector of 2\n");
  CHECK(checkMessages("sphere(sqrt(\"a\"));") == "1:13: error: expected a number, got a string\n");
  CHECK(checkMessages("sphere([1, 2] + [1, 2, 3]);") ==
        "1:8: error: '+' needs vectors of the same length, got 2 and 3\n");
  CHECK(checkMessages("sphere(undef * 2);") == "1:8: error: expected a number or a vector, got undef\n");
  CHECK(checkMessages("sphere(foo(1));") == "1:8: error: unknown function 'foo'\n");
  CHECK(checkMessages("sphere(sin(1, 2));") == "1:8: error: sin takes 1 argument, got 2\n");
  CHECK(checkMessages("sphere([1, 2][5]);") == "1:15: error: index 5 is out of range for a vector of 2\n");
}

TEST_CASE("check: non-finite arithmetic is an error at the expression", "[check]") {
  CHECK(checkMessages("sphere(1 / 0);") == "1:8: error: arithmetic result is not finite\n");
  CHECK(checkMessages("sphere(sqrt(-1));") == "1:8: error: arithmetic result is not finite\n");
  CHECK(checkMessages("x = 1e308 * 10; cube(x);") == "1:5: error: arithmetic result is not finite\n");
  CHECK(checkMessages("cube([1, 2, 3] / 0);") == "1:6: error: arithmetic result is not finite\n");
  CHECK(checkMessages("x = 1 / 0; cube();") == ""); // never used, never evaluated
}

TEST_CASE("check: builtin functions work in degrees", "[check]") {
  CHECK(radiusOf("sin(30)") == 0.5L);
  CHECK(radiusOf("1 + cos(90)") == 1);
  CHECK(radiusOf("-cos(180)") == 1);
  CHECK(radiusOf("tan(45)") == 1);
  CHECK(radiusOf("atan2(1, 1)") == Approx(45).epsilon(1e-15));
  CHECK(radiusOf("asin(1)") == Approx(90).epsilon(1e-15));
  CHECK(radiusOf("acos(0)") == Approx(90).epsilon(1e-15));
  CHECK(radiusOf("atan(1)") == Approx(45).epsilon(1e-15));
  CHECK(radiusOf("sqrt(16)") == 4);
  CHECK(radiusOf("abs(-3)") == 3);
  CHECK(radiusOf("min(4, 2, 8)") == 2);
  CHECK(radiusOf("max([1, 5, 3])") == 5);
  CHECK(radiusOf("pow(2, 10)") == 1024);
  CHECK(radiusOf("ln(exp(2))") == Approx(2).epsilon(1e-15));
  CHECK(radiusOf("log(100)") == Approx(2).epsilon(1e-15));
  CHECK(radiusOf("log(2, 8)") == Approx(3).epsilon(1e-15));
  CHECK(radiusOf("floor(2.7) + ceil(0.2)") == 3);
  CHECK(radiusOf("round(2.5)") == 3);
  CHECK(radiusOf("-round(-2.5)") == 3); // halves away from zero
  CHECK(radiusOf("norm([3, 4])") == 5);
  CHECK(radiusOf("len([1, 2, 3]) + len(\"ab\")") == 5);
  CHECK(csgc::check::sinDegrees(-330) == 0.5L);
  CHECK(csgc::check::cosDegrees(420) == 0.5L);
  CHECK(csgc::check::sinDegrees(360) == 0);
}

TEST_CASE("check: long chains of constants are bounded", "[check]") {
  auto chain = [](int n) {
    std::string text;
    for (int i = 0; i < n; ++i)
      text += "a" + std::to_string(i) + " = a" + std::to_string(i + 1) + " + 1;\n";
    return text + "a" + std::to_string(n) + " = 1;\nsphere(a0);";
  };
  CheckRun ok(chain(500));
  REQUIRE(ok.messages() == "");
  CHECK(ok.top().r == 501);
  std::string deep = checkMessages(chain(5000));
  CHECK(deep.find("error: constants refer to each other too deeply (more than 1000 levels)") != std::string::npos);
  CHECK(std::count(deep.begin(), deep.end(), '\n') == 1);
}

TEST_CASE("check: a literal's extended value is strtold's, bit for bit", "[check]") {
  // parseDecimal's exact path (up to 19 significant digits, powers of ten
  // up to 27) and its strtold fallback must give strtold's correctly
  // rounded long double for every spelling: random ones as exports write
  // them, and the paths' edges.
  std::vector<std::string> spellings = {"0",        "0.0",      "000.000e5", "1",         "10",
                                        "0.1",      ".5",       "5.",        "1e27",      "1e28",
                                        "1e-27",    "1e-28",    "9999999999999999999", "10000000000000000000",
                                        "18446744073709551615", "0.0000000000000000000000000001234",
                                        "1234567890123456789e-27", "1234567890123456789e-28", "7e4931", "1e5000",
                                        "1e-5000",  "3.3621e-4932", "1.000000000000000000000000001"};
  for (std::string &d : csgc::test::randomDecimals(3, 5000, 22, 3, 40))
    spellings.push_back(std::move(d));
  for (const std::string &s : spellings) {
    INFO(s);
    const Real want = std::strtold(s.c_str(), nullptr), got = csgc::check::parseDecimal(s);
    CHECK((got == want || (std::isnan(got) && std::isnan(want))));
    CHECK(std::signbit(got) == std::signbit(want));
  }
}
