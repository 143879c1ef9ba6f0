// check_nodes.cpp: argument binding, defaults and the leaf checks.
#include "check_support.h"

#include <catch2/catch.hpp>

using csgc::check::SolidKind;
using csgc::checktest::checkMessages;
using csgc::checktest::CheckRun;

TEST_CASE("check: defaults of OpenSCAD's primitives", "[check]") {
  CheckRun run("cube(); sphere(); cylinder();");
  REQUIRE(run.messages() == "");
  REQUIRE(run.topCount() == 3);
  const auto &cube = run.top(0);
  CHECK(cube.kind == SolidKind::Cube);
  CHECK(cube.size == csgc::check::Vec3{1, 1, 1});
  CHECK_FALSE(cube.center);
  CHECK(cube.range.line == 1);
  CHECK(cube.range.col == 1);
  CHECK(run.top(1).kind == SolidKind::Sphere);
  CHECK(run.top(1).r == 1);
  CHECK(run.top(1).range.col == 9);
  const auto &cyl = run.top(2);
  CHECK(cyl.kind == SolidKind::Cylinder);
  CHECK(cyl.h == 1);
  CHECK(cyl.r1 == 1);
  CHECK(cyl.r2 == 1);
}

TEST_CASE("check: positional and named arguments follow OpenSCAD", "[check]") {
  CheckRun run("cube(2, true); cube([1, 2, 3]); cylinder(10, 5); cylinder(h = 2, r = 3);\n"
               "cylinder(h = 2, d = 4, r = 7); cylinder(1, r = 2, r1 = 5); cylinder(1, d1 = 6, r1 = 1, r2 = 0);\n"
               "sphere(d = 4); sphere(r = 1, d = 6); cylinder(1, 2, 3, true);");
  REQUIRE(run.messages() == "");
  CHECK(run.top(0).size == csgc::check::Vec3{2, 2, 2});
  CHECK(run.top(0).center);
  CHECK(run.top(1).size == csgc::check::Vec3{1, 2, 3});
  CHECK(run.top(2).h == 10);
  CHECK(run.top(2).r1 == 5);
  CHECK(run.top(2).r2 == 1); // cylinder(10, 5): r2 keeps its default
  CHECK(run.top(3).r1 == 3);
  CHECK(run.top(3).r2 == 3);
  CHECK(run.top(4).r1 == 2); // d beats r
  CHECK(run.top(4).r2 == 2);
  CHECK(run.top(5).r1 == 5); // r1 beats r
  CHECK(run.top(5).r2 == 2);
  CHECK(run.top(6).r1 == 3); // d1 beats r1
  CHECK(run.top(6).r2 == 0);
  CHECK(run.top(7).r == 2);
  CHECK(run.top(8).r == 3);
  CHECK(run.top(9).r1 == 2);
  CHECK(run.top(9).r2 == 3);
  CHECK(run.top(9).center);
}

TEST_CASE("check: the seed's primitives bind positionally", "[check]") {
  CheckRun run("plane([1, 2, 3], [0, 1, 0]); cone([0, 0, 1], [1, 0, 0], 30); infinite_cylinder([1, 0, 0], [0, 1, 0], 2);\n"
               "plane(); cone(angle = 45); infinite_cylinder(r = 1);");
  REQUIRE(run.messages() == "");
  CHECK(run.top(0).kind == SolidKind::Plane);
  CHECK(run.top(0).point == csgc::check::Vec3{1, 2, 3});
  CHECK(run.top(0).normal == csgc::check::Vec3{0, 1, 0});
  CHECK(run.top(1).kind == SolidKind::Cone);
  CHECK(run.top(1).point == csgc::check::Vec3{0, 0, 1});
  CHECK(run.top(1).normal == csgc::check::Vec3{1, 0, 0});
  CHECK(run.top(1).angleDeg == 30);
  CHECK(run.top(2).kind == SolidKind::InfiniteCylinder);
  CHECK(run.top(2).normal == csgc::check::Vec3{0, 1, 0});
  CHECK(run.top(2).r == 2);
  CHECK(run.top(3).normal == csgc::check::Vec3{0, 0, 1});
  CHECK(run.top(3).point == csgc::check::Vec3{0, 0, 0});
  CHECK(run.top(4).normal == csgc::check::Vec3{0, 0, 1});
  CHECK(run.top(5).r == 1);
}

TEST_CASE("check: $fn, $fa, $fs are accepted and kept", "[check]") {
  CheckRun run("$fn = 20;\nsphere($fn = 10, $fa = 5, $fs = 0.5, r = 2); cylinder($fn = 0, $fa = 12, $fs = 2, h = 1, r1 = 1, r2 = 1, center = false); sphere();");
  REQUIRE(run.messages() == "");
  CHECK(run.top(0).fn == 10);
  CHECK(run.top(0).fa == 5);
  CHECK(run.top(0).fs == 0.5L);
  CHECK(run.top(0).r == 2);
  CHECK(run.top(1).fn == 0);
  CHECK(run.top(2).fn == 20);
  CHECK(run.top(2).fa == 12);
}

TEST_CASE("check: argument binding errors", "[check]") {
  CHECK(checkMessages("cube(foo = 1);") == "1:6: error: unknown argument 'foo' for cube\n");
  CHECK(checkMessages("cube(1, size = 2);") == "1:9: error: duplicate argument 'size' for cube\n");
  CHECK(checkMessages("sphere(1, 2);") == "1:11: error: sphere takes at most 1 positional arguments, got 2\n");
  CHECK(checkMessages("group(1) cube();") == "1:7: error: group takes no arguments\n");
  CHECK(checkMessages("cone();") == "1:1: error: missing required argument 'angle' for cone\n");
  CHECK(checkMessages("infinite_cylinder([0, 0, 0]);") ==
        "1:1: error: missing required argument 'r' for infinite_cylinder\n");
  CHECK(checkMessages("polyhedron(faces = [[0, 1, 2]]);") ==
        "1:1: error: missing required argument 'points' for polyhedron\n");
}

TEST_CASE("check: argument type errors say what they got", "[check]") {
  CHECK(checkMessages("cube([1, 2]);") == "1:6: error: expected a vector of 3 numbers for 'size', got 2\n");
  CHECK(checkMessages("cube(\"big\");") ==
        "1:6: error: expected a number or a vector of 3 numbers for 'size', got a string\n");
  CHECK(checkMessages("sphere(r = [1, 2]);") == "1:8: error: expected a number for 'r', got a vector of 2\n");
  CHECK(checkMessages("cube(1, center = 1);") == "1:9: error: expected true or false for 'center', got a number\n");
  CHECK(checkMessages("plane(normal = [0, 1]);") ==
        "1:7: error: expected a vector of 3 numbers for 'normal', got 2\n");
}

TEST_CASE("check: radius, size and height checks", "[check]") {
  CHECK(checkMessages("sphere(-1);") == "1:8: error: sphere radius must be positive, got -1\n");
  CHECK(checkMessages("sphere(r = 0);") == "1:8: error: sphere radius must be positive, got 0\n");
  CHECK(checkMessages("sphere(d = -2);") == "1:8: error: sphere diameter must be positive, got -2\n");
  CHECK(checkMessages("cube(0);") == "1:6: error: cube size must be positive, got 0\n");
  CHECK(checkMessages("cube([1, 0, 1]);") == "1:6: error: cube size must be positive, got [1, 0, 1]\n");
  CHECK(checkMessages("cylinder(h = 0);") == "1:10: error: cylinder height must be positive, got 0\n");
  CHECK(checkMessages("cylinder(-2);") == "1:10: error: cylinder height must be positive, got -2\n");
  CHECK(checkMessages("cylinder(r = 0);") == "1:10: error: cylinder radii are both 0, which is not a solid\n");
  CHECK(checkMessages("cylinder(1, 0, 0);") == "1:1: error: cylinder radii are both 0, which is not a solid\n");
  CHECK(checkMessages("cylinder(1, r1 = -1);") == "1:13: error: cylinder radius r1 must not be negative, got -1\n");
  CHECK(checkMessages("cylinder(1, d = -4);") == "1:13: error: cylinder diameter must not be negative, got -4\n");
  CHECK(checkMessages("cylinder(1, r1 = 0, r2 = 2);") == ""); // a cone
  CHECK(checkMessages("infinite_cylinder(r = 0);") ==
        "1:19: error: infinite_cylinder radius must be positive, got 0\n");
}

TEST_CASE("check: cone angles and zero vectors", "[check]") {
  CHECK(checkMessages("cone(angle = 90);") ==
        "1:6: error: cone angle 90 is a half-space, not a cone; use plane(point, normal) instead\n");
  CHECK(checkMessages("cone(angle = 120);") == "1:6: error: cone angle must be between 0 and 90 degrees, got 120\n");
  CHECK(checkMessages("cone(angle = 0);") == "1:6: error: cone angle must be between 0 and 90 degrees, got 0\n");
  CHECK(checkMessages("cone(angle = 89.99); cone(angle = 0.01);") == "");
  CHECK(checkMessages("cone(axis = [0, 0, 0], angle = 30);") == "1:6: error: cone axis must not be the zero vector\n");
  CHECK(checkMessages("plane([1, 1, 1], [0, 0, 0]);") == "1:18: error: plane normal must not be the zero vector\n");
  CHECK(checkMessages("infinite_cylinder(axis = [0, 0, 0], r = 1);") ==
        "1:19: error: infinite_cylinder axis must not be the zero vector\n");
}

TEST_CASE("check: nodes outside the language", "[check]") {
  CHECK(checkMessages("torus(1, 2);") ==
        "1:1: error: torus is not convex and is not in the language; every leaf must be convex\n");
  CHECK(checkMessages("translate([1, 0, 0]) linear_extrude(height = 2) square(1);") ==
        "1:22: error: 'linear_extrude' is not a 3D solid this language models (it models cube, sphere, cylinder, "
        "polyhedron, plane, cone, infinite_cylinder and their booleans and transforms)\n");
  CHECK(checkMessages("hull() { cube(); }").find("1:1: error: 'hull' is not a 3D solid") == 0);
  CHECK(checkMessages("foo();") == "1:1: error: unknown node 'foo'\n");
}

TEST_CASE("check: several independent errors in one run", "[check]") {
  CHECK(checkMessages("sphere(-1);\ncube(0);\nfoo();\ngroup() { cylinder(h = -1); cube(); }\nsphere(x);") ==
        "1:8: error: sphere radius must be positive, got -1\n"
        "2:6: error: cube size must be positive, got 0\n"
        "3:1: error: unknown node 'foo'\n"
        "4:20: error: cylinder height must be positive, got -1\n"
        "5:8: error: unknown name 'x'\n");
  // two bad arguments of one node are both reported
  CHECK(checkMessages("cylinder(h = -1, r1 = -1, r2 = 1);") ==
        "1:10: error: cylinder height must be positive, got -1\n"
        "1:18: error: cylinder radius r1 must not be negative, got -1\n");
}

TEST_CASE("check: warnings for empty and childless nodes", "[check]") {
  CHECK(checkMessages("group();") == "1:1: warning: empty group is an empty solid\n");
  CHECK(checkMessages("union() { }") == "1:1: warning: empty union is an empty solid\n");
  CHECK(checkMessages("difference() cube();") == "1:1: warning: difference has no subtracted children\n");
  CHECK(checkMessages("difference() { cube(); sphere(); }") == "");
  CHECK(checkMessages("cube() sphere();") == "1:1: warning: cube takes no children; they are ignored\n");
  CHECK(checkMessages("cube() { }") == "");
  CheckRun run("cube() sphere();");
  REQUIRE(run.topCount() == 1);
  CHECK(run.top().children.empty());
}

TEST_CASE("check: booleans keep their children", "[check]") {
  CheckRun run("difference() { cube(); sphere(); cylinder(); } intersection() { cube(); sphere(); } union() cube();\n"
               "render(convexity = 2) group() { cube(); }");
  REQUIRE(run.messages() == "");
  CHECK(run.top(0).kind == SolidKind::Difference);
  CHECK(run.top(0).children.size() == 3);
  CHECK(run.top(0).children[1]->kind == SolidKind::Sphere);
  CHECK(run.top(1).kind == SolidKind::Intersection);
  CHECK(run.top(2).kind == SolidKind::Union);
  CHECK(run.top(2).children.size() == 1);
  CHECK(run.top(3).kind == SolidKind::Union);
  CHECK(run.top(3).nodeName == "render");
  CHECK(run.top(3).children[0]->nodeName == "group");
}

TEST_CASE("check: modifiers", "[check]") {
  CheckRun disabled("*cube(); sphere(); #cylinder();");
  REQUIRE(disabled.messages() == "");
  REQUIRE(disabled.topCount() == 2);
  CHECK(disabled.top(0).kind == SolidKind::Sphere);
  CHECK(disabled.top(1).kind == SolidKind::Cylinder);

  CheckRun background("%cube(); sphere();");
  REQUIRE(background.topCount() == 1);
  CHECK(background.top(0).kind == SolidKind::Sphere);

  // '*' is not evaluated; '%' is checked though dropped
  CHECK(checkMessages("*sphere(-1); cube();") == "");
  CHECK(checkMessages("%sphere(-1); cube();") == "1:9: error: sphere radius must be positive, got -1\n");
  CHECK(checkMessages("group() { *cube(); }") == "");

  CheckRun root("cube(); translate([5, 0, 0]) { !rotate(90) sphere(); cube(); } cylinder();");
  REQUIRE(root.messages() == "");
  REQUIRE(root.topCount() == 1);
  CHECK(root.top().kind == SolidKind::Transform);
  CHECK(root.top().nodeName == "rotate");
  CHECK(root.top().children[0]->kind == SolidKind::Sphere);

  CheckRun twice("!group() { !cube(); sphere(); } !cylinder();");
  CHECK(twice.messages() == "1:13: warning: root modifier '!' is used more than once; only the first is used\n"
                            "1:34: warning: root modifier '!' is used more than once; only the first is used\n");
  REQUIRE(twice.topCount() == 1);
  CHECK(twice.top().nodeName == "group");
  CHECK(twice.top().children.size() == 2);
}
