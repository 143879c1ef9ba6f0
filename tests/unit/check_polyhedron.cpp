// check_polyhedron.cpp: polyhedron validation (convex, closed, planar, indices).
#include "check_support.h"

#include "compiler/check/polyhedron.h"

#include <catch2/catch.hpp>

using csgc::check::SolidKind;
using csgc::check::Vec3;
using csgc::checktest::checkMessages;
using csgc::checktest::CheckRun;

namespace {

// OpenSCAD's manual cube: faces clockwise seen from outside.
const std::string kCubePoints =
    "[[0, 0, 0], [10, 0, 0], [10, 7, 0], [0, 7, 0], [0, 0, 5], [10, 0, 5], [10, 7, 5], [0, 7, 5]]";
const std::string kCubeFaces = "[[0, 1, 2, 3], [4, 5, 1, 0], [7, 6, 5, 4], [5, 6, 2, 1], [6, 7, 3, 2], [7, 4, 0, 3]]";

const std::string kTetPoints = "[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]]";

Vec3 sub(const Vec3 &a, const Vec3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3 &a, const Vec3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Every face's right-hand normal points away from `inside`.
void requireOutward(const csgc::check::Solid &s, const Vec3 &inside) {
  for (const auto &face : s.faces) {
    REQUIRE(face.size() >= 3);
    Vec3 n = cross(sub(s.points[face[1]], s.points[face[0]]), sub(s.points[face[2]], s.points[face[0]]));
    Vec3 out = sub(s.points[face[0]], inside);
    CHECK(n[0] * out[0] + n[1] * out[1] + n[2] * out[2] > 0);
  }
}

} // namespace

TEST_CASE("check: a clockwise polyhedron is accepted and wound outward", "[check]") {
  CheckRun run("polyhedron(points = " + kCubePoints + ", faces = " + kCubeFaces + ", convexity = 1);");
  REQUIRE(run.messages() == "");
  const auto &p = run.top();
  CHECK(p.kind == SolidKind::Polyhedron);
  CHECK(p.points.size() == 8);
  CHECK(p.faces.size() == 6);
  requireOutward(p, {5, 3.5, 2.5});
  // triangles is the old name of faces
  CHECK(checkMessages("polyhedron(" + kTetPoints + ", triangles = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]]);") == "");
}

TEST_CASE("check: counterclockwise faces are turned and warned about", "[check]") {
  CheckRun run("polyhedron(" + kTetPoints + ", [[2, 1, 0], [1, 3, 0], [3, 2, 0], [2, 3, 1]]);");
  CHECK(run.messages() == "1:59: warning: polyhedron face 0 is not clockwise seen from outside (and 3 more); "
                          "faces are oriented outward from the centroid\n");
  REQUIRE(run.topCount() == 1);
  requireOutward(run.top(), {0.25, 0.25, 0.25});
  // mixed windings: only the counterclockwise one is named
  CheckRun mixed("polyhedron(" + kTetPoints + ", [[0, 1, 2], [0, 3, 1], [3, 2, 0], [1, 3, 2]]);");
  CHECK(mixed.messages() == "1:81: warning: polyhedron face 2 is not clockwise seen from outside; "
                            "faces are oriented outward from the centroid\n");
  requireOutward(mixed.top(), {0.25, 0.25, 0.25});
}

TEST_CASE("check: polyhedron index and size errors", "[check]") {
  CHECK(checkMessages("polyhedron([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]]);") ==
        "1:12: error: polyhedron needs at least 4 points, got 3\n");
  CHECK(checkMessages("polyhedron(" + kTetPoints + ", [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 7]]);") ==
        "1:99: error: polyhedron face 3: index 7 is out of range (there are 4 points)\n");
  CHECK(checkMessages("polyhedron(" + kTetPoints + ", [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 1.5]]);") ==
        "1:99: error: polyhedron face 3: index 1.5 is not an integer\n");
  CHECK(checkMessages("polyhedron([[0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], [[0, 1, 2]]);") ==
        "1:13: error: expected a vector of 3 numbers for point 0, got 2\n");
  // all faces in one plane: no solid
  CHECK(checkMessages("polyhedron([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], [[0, 1, 2, 3], [3, 2, 1, 0]]);") ==
        "1:58: error: polyhedron needs at least 4 faces of non-zero area, got 2\n");
}

TEST_CASE("check: non-convex, non-planar and open polyhedra are rejected", "[check]") {
  // a square bipyramid whose lower apex is pushed up into the solid
  std::string dented = "polyhedron([[1, 1, 0], [-1, 1, 0], [-1, -1, 0], [1, -1, 0], [0, 0, 1], [0, 0, 0.5]],\n"
                       "  [[0, 1, 4], [1, 2, 4], [2, 3, 4], [3, 0, 4], [1, 0, 5], [2, 1, 5], [3, 2, 5], [0, 3, 5]]);";
  CHECK(checkMessages(dented) == "2:48: error: polyhedron is not convex: face 4 has point 4 on its outer side\n");

  std::string bent = "polyhedron(" + kCubePoints + ", " + kCubeFaces + ");";
  bent.replace(bent.find("[10, 7, 5]"), 10, "[10, 7, 6]");
  CHECK(checkMessages(bent) == "1:135: error: polyhedron face 2 is not planar\n");

  std::string open = "polyhedron(" + kCubePoints + ", [[0, 1, 2, 3], [4, 5, 1, 0], [5, 6, 2, 1], [6, 7, 3, 2], [7, 4, 0, 3]]);";
  CHECK(checkMessages(open) == "1:121: error: polyhedron is not closed: the edge from point 4 to point 5 of face 1 "
                               "belongs to 1 face (every edge must be shared by exactly two faces)\n");
}

TEST_CASE("check: duplicated points and zero-area faces are tolerated", "[check]") {
  // point 8 repeats point 0; the left face uses the copy; one face is degenerate
  std::string points = kCubePoints;
  points.insert(points.size() - 1, ", [0, 0, 0]");
  CheckRun run("polyhedron(" + points +
               ", [[0, 1, 2, 3], [4, 5, 1, 0], [7, 6, 5, 4], [5, 6, 2, 1], [6, 7, 3, 2], [7, 4, 8, 3], [1, 2, 1]]);");
  REQUIRE(run.messages() == "");
  const auto &p = run.top();
  CHECK(p.faces.size() == 6); // the degenerate face is gone
  for (const auto &face : p.faces)
    for (int i : face)
      CHECK(i != 8); // the copy is welded to point 0
  requireOutward(p, {5, 3.5, 2.5});
  // a copy within the tolerance of the size is the same point
  std::string nearly = points;
  nearly.replace(nearly.rfind("[0, 0, 0]"), 9, "[0, 0, 1e-12]");
  CHECK(checkMessages("polyhedron(" + nearly +
                      ", [[0, 1, 2, 3], [4, 5, 1, 0], [7, 6, 5, 4], [5, 6, 2, 1], [6, 7, 3, 2], [7, 4, 8, 3]]);") == "");
  CHECK(csgc::check::kPolyhedronRelTolerance == 1e-9L);
}

TEST_CASE("check: polyhedron arguments may come from constants", "[check]") {
  CheckRun run("P = " + kCubePoints + ";\nF = " + kCubeFaces + ";\npolyhedron(P, F);");
  REQUIRE(run.messages() == "");
  CHECK(run.top().faces.size() == 6);
  // an index error points into the constant's definition
  CHECK(checkMessages("F = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 9]];\npolyhedron(" + kTetPoints + ", F);") ==
        "1:46: error: polyhedron face 3: index 9 is out of range (there are 4 points)\n");
}
