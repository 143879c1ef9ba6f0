// check_colors.cpp: colour names, hex colours and colour propagation.
#include "check_support.h"

#include "compiler/check/colors.h"

#include <catch2/catch.hpp>

using csgc::check::lookupColor;
using csgc::check::Rgba;
using csgc::checktest::checkMessages;
using csgc::checktest::CheckRun;

namespace {

void requireColor(const Rgba &c, float r, float g, float b, float a = 1) {
  CHECK(c.r == Approx(r));
  CHECK(c.g == Approx(g));
  CHECK(c.b == Approx(b));
  CHECK(c.a == Approx(a));
}

} // namespace

TEST_CASE("check: colour names", "[check]") {
  CHECK(csgc::check::namedColorCount() == 147);
  REQUIRE(lookupColor("red"));
  requireColor(*lookupColor("red"), 1, 0, 0);
  requireColor(*lookupColor("CornflowerBlue"), 100 / 255.f, 149 / 255.f, 237 / 255.f);
  requireColor(*lookupColor("YELLOWGREEN"), 154 / 255.f, 205 / 255.f, 50 / 255.f);
  requireColor(*lookupColor("aliceblue"), 240 / 255.f, 248 / 255.f, 1);
  requireColor(*lookupColor("grey"), 128 / 255.f, 128 / 255.f, 128 / 255.f);
  requireColor(*lookupColor("transparent"), 0, 0, 0, 0);
  requireColor(*lookupColor("#ff8000"), 1, 128 / 255.f, 0);
  requireColor(*lookupColor("#f00"), 1, 0, 0);
  requireColor(*lookupColor("#00ff0080"), 0, 1, 0, 128 / 255.f);
  CHECK_FALSE(lookupColor("nosuch"));
  CHECK_FALSE(lookupColor("#12345"));
  CHECK_FALSE(lookupColor("#gg0000"));
}

TEST_CASE("check: color() forms", "[check]") {
  CheckRun run("color(\"red\") cube(); color(\"RED\", 0.5) cube(); color([0, 0, 1]) cube();\n"
               "color([0, 1, 0, 0.25]) cube(); color(c = \"blue\", alpha = 0.3) cube(); color() cube();");
  REQUIRE(run.messages() == "");
  REQUIRE(run.topCount() == 6);
  for (size_t i = 0; i < 5; ++i)
    CHECK(run.top(i).children[0]->hasColor);
  requireColor(run.top(0).children[0]->color, 1, 0, 0);
  requireColor(run.top(1).children[0]->color, 1, 0, 0, 0.5f);
  requireColor(run.top(2).children[0]->color, 0, 0, 1);
  requireColor(run.top(3).children[0]->color, 0, 1, 0, 0.25f);
  requireColor(run.top(4).children[0]->color, 0, 0, 1, 0.3f);
  CHECK_FALSE(run.top(5).children[0]->hasColor);
  CHECK(checkMessages("color(\"nosuch\") cube();") == "1:7: error: unknown color name 'nosuch'\n");
  CHECK(checkMessages("color(\"#12\") cube();") == "1:7: error: invalid hex color '#12'\n");
  CHECK(checkMessages("color([1, 0]) cube();") ==
        "1:7: error: expected a color name or a vector of 3 or 4 numbers for 'c', got a vector of 2\n");
}

TEST_CASE("check: the nearest enclosing colour wins", "[check]") {
  CheckRun run("color(\"red\") { cube(); translate([1, 0, 0]) color(\"blue\") sphere(); difference() { cylinder(); cube(); } }\n"
               "cube();");
  REQUIRE(run.messages() == "");
  const auto &red = run.top(0);
  requireColor(red.children[0]->color, 1, 0, 0);
  const auto &translate = *red.children[1];
  CHECK(translate.hasColor);
  requireColor(translate.children[0]->children[0]->color, 0, 0, 1);
  requireColor(red.children[2]->children[1]->color, 1, 0, 0);
  CHECK_FALSE(run.top(1).hasColor);
}
