// check_transforms.cpp: transform matrices against hand-computed ones.
#include "check_support.h"

#include <catch2/catch.hpp>

using csgc::check::Affine;
using csgc::check::SolidKind;
using csgc::checktest::checkMessages;
using csgc::checktest::CheckRun;

namespace {

Affine matrixOf(const std::string &transform) {
  CheckRun run(transform + " cube();");
  INFO(transform << "\n" << run.messages());
  REQUIRE(run.messages() == "");
  REQUIRE(run.topCount() == 1);
  REQUIRE(run.top().kind == SolidKind::Transform);
  REQUIRE(run.top().children.size() == 1);
  return run.top().matrix;
}

Affine linear(std::array<std::array<double, 3>, 3> rows, std::array<double, 3> t = {0, 0, 0}) {
  Affine m{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      m[i][j] = rows[i][j];
    m[i][3] = t[i];
  }
  return m;
}

void requireNear(const Affine &got, const Affine &want, double tol) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) {
      INFO("entry " << i << "," << j);
      CHECK(static_cast<double>(got[i][j]) == Approx(static_cast<double>(want[i][j])).margin(tol));
    }
}

const Affine kIdentity = linear({{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}});

} // namespace

TEST_CASE("check: translate, scale and mirror", "[check]") {
  CHECK(matrixOf("translate([1, 2, 3])") == linear({{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, {1, 2, 3}));
  CHECK(matrixOf("translate([1, 2])") == linear({{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, {1, 2, 0}));
  CHECK(matrixOf("scale(2)") == linear({{{2, 0, 0}, {0, 2, 0}, {0, 0, 2}}}));
  CHECK(matrixOf("scale([2, 3])") == linear({{{2, 0, 0}, {0, 3, 0}, {0, 0, 1}}}));
  CHECK(matrixOf("scale(v = [2, 3, 4])") == linear({{{2, 0, 0}, {0, 3, 0}, {0, 0, 4}}}));
  CHECK(matrixOf("mirror([1, 0, 0])") == linear({{{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}));
  CHECK(matrixOf("mirror([0, 2])") == linear({{{1, 0, 0}, {0, -1, 0}, {0, 0, 1}}}));
  CHECK(matrixOf("mirror()") == linear({{{-1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}));
  requireNear(matrixOf("mirror([1, 1, 0])"), linear({{{0, -1, 0}, {-1, 0, 0}, {0, 0, 1}}}), 1e-18);
  CheckRun zero("mirror([0, 0, 0]) cube();");
  CHECK(zero.messages() == "1:8: warning: mirror with a zero normal vector is the identity\n");
  CHECK(zero.top().matrix == kIdentity);
}

TEST_CASE("check: rotate forms", "[check]") {
  // exact quarter turns (exact sin/cos at multiples of 90 degrees)
  CHECK(matrixOf("rotate(90)") == linear({{{0, -1, 0}, {1, 0, 0}, {0, 0, 1}}}));
  CHECK(matrixOf("rotate([90, 0, 0])") == linear({{{1, 0, 0}, {0, 0, -1}, {0, 1, 0}}}));
  CHECK(matrixOf("rotate([0, 90, 0])") == linear({{{0, 0, 1}, {0, 1, 0}, {-1, 0, 0}}}));
  // x, then y, then z: Rz(90) * Ry(90), so x goes to -z
  CHECK(matrixOf("rotate([0, 90, 90])") == linear({{{0, -1, 0}, {0, 0, 1}, {-1, 0, 0}}}));
  CHECK(matrixOf("rotate([90, 0, 90])") == linear({{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}}}));
  CHECK(matrixOf("rotate(a = 90, v = [0, 0, 1])") == matrixOf("rotate(90)"));
  CHECK(matrixOf("rotate(90, [0, 0, 2])") == matrixOf("rotate(90)"));
  CHECK(matrixOf("rotate(a = -90, v = [1, 0, 0])") == linear({{{1, 0, 0}, {0, 0, 1}, {0, -1, 0}}}));
  // Rodrigues: a third of a turn about the diagonal permutes the axes
  requireNear(matrixOf("rotate(a = 120, v = [1, 1, 1])"), linear({{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}}}), 1e-15);
  double c = std::cos(30 * M_PI / 180), s = std::sin(30 * M_PI / 180);
  requireNear(matrixOf("rotate([30, 0, 0])"), linear({{{1, 0, 0}, {0, c, -s}, {0, s, c}}}), 1e-15);
  requireNear(matrixOf("rotate(a = 30, v = [0, 1, 0])"), linear({{{c, 0, s}, {0, 1, 0}, {-s, 0, c}}}), 1e-15);
  CHECK(matrixOf("rotate()") == kIdentity);
  CheckRun zero("rotate(30, [0, 0, 0]) cube();");
  CHECK(zero.messages() == "1:12: warning: rotate about a zero axis vector is the identity\n");
  CHECK(zero.top().matrix == kIdentity);
}

TEST_CASE("check: multmatrix", "[check]") {
  CHECK(matrixOf("multmatrix([[1, 0, 0, 1], [0, 1, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]])") ==
        linear({{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, {1, 2, 3}));
  CHECK(matrixOf("multmatrix([[1, 0, 0, 1], [0, 2, 0, 2], [0, 0, 1, 3]])") ==
        linear({{{1, 0, 0}, {0, 2, 0}, {0, 0, 1}}}, {1, 2, 3}));
  CHECK(matrixOf("multmatrix(m = [[2, 0, 0, 2], [0, 2, 0, 4], [0, 0, 2, 6], [0, 0, 0, 2]])") ==
        linear({{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, {1, 2, 3}));
  CHECK(checkMessages("multmatrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]) cube();") ==
        "1:12: error: multmatrix is not affine (last row must be [0, 0, 0, w])\n");
  CHECK(checkMessages("multmatrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 0]]) cube();") ==
        "1:12: error: transform is singular\n");
  CHECK(checkMessages("multmatrix([[1, 2, 3, 0], [2, 4, 6, 0], [0, 0, 1, 0]]) cube();") ==
        "1:12: error: transform is singular\n");
  CHECK(checkMessages("multmatrix([[1, 0, 0], [0, 1, 0], [0, 0, 1]]) cube();") ==
        "1:12: error: expected a 4x4 or 3x4 matrix for 'm', got a vector of 3\n");
}

TEST_CASE("check: singular and malformed transforms", "[check]") {
  CHECK(checkMessages("scale([0, 1, 1]) cube();") == "1:7: error: transform is singular\n");
  CHECK(checkMessages("scale(0) cube();") == "1:7: error: transform is singular\n");
  CHECK(checkMessages("scale([1e-6, 1e6, 1]) cube();") == ""); // extreme but invertible
  CHECK(checkMessages("translate(5) cube();") ==
        "1:11: error: expected a vector of 2 or 3 numbers for 'v', got a number\n");
  CHECK(checkMessages("rotate(\"x\") cube();") ==
        "1:8: error: expected a number or a vector of 3 numbers for 'a', got a string\n");
  // an error in the transform does not hide one in its children
  CHECK(checkMessages("scale(0) sphere(-1);") ==
        "1:7: error: transform is singular\n1:17: error: sphere radius must be positive, got -1\n");
}

TEST_CASE("check: transforms keep all their children", "[check]") {
  CheckRun run("translate([1, 0, 0]) { cube(); sphere(); } rotate(90) translate([0, 1, 0]) cylinder();");
  REQUIRE(run.messages() == "");
  CHECK(run.top(0).children.size() == 2);
  CHECK(run.top(0).nodeName == "translate");
  REQUIRE(run.top(1).children.size() == 1);
  CHECK(run.top(1).children[0]->kind == SolidKind::Transform);
  CHECK(run.top(1).children[0]->children[0]->kind == SolidKind::Cylinder);
}
