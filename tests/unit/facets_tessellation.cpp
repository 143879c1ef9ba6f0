// facets_tessellation.cpp: OpenSCAD's fragment rule, degree trigonometry and
// polytopes (compiler/lower/facets.h), and the --facets openscad pipeline.
// The comparison with the installed openscad is in facets_openscad.cpp.
#include "compiler/interp/interpreter.h"
#include "compiler/lower/facets.h"
#include "compiler/pipeline/pipeline.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <map>
#include <memory>
#include <set>
#include <utility>

using namespace csgc;
using check::Vec3;

namespace {

long double dot(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Newell's normal of a face (not normalized).
Vec3 newell(const facets::Polytope &p, const std::vector<int> &face) {
  Vec3 n{0, 0, 0};
  for (size_t i = 0; i < face.size(); ++i) {
    const Vec3 &a = p.points[face[i]], &b = p.points[face[(i + 1) % face.size()]];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return n;
}

// A closed convex polytope with outward faces: every face is planar, its
// normal points away from the centroid, every point lies on or behind every
// face plane, every edge is used once in each direction, and V - E + F = 2.
void requireConvexClosed(const facets::Polytope &p, long double size) {
  Vec3 centroid{0, 0, 0};
  for (const Vec3 &q : p.points)
    for (int k = 0; k < 3; ++k)
      centroid[k] += q[k] / p.points.size();
  std::map<std::pair<int, int>, int> edges;
  for (const auto &face : p.faces) {
    REQUIRE(face.size() >= 3);
    Vec3 n = newell(p, face);
    long double len = std::sqrt(dot(n, n));
    REQUIRE(len > 0);
    for (auto &x : n)
      x /= len;
    long double d = dot(n, p.points[face[0]]);
    CHECK(d - dot(n, centroid) > 0); // outward
    for (int i : face)
      CHECK(std::fabs(dot(n, p.points[i]) - d) < 1e-12L * size); // planar
    for (const Vec3 &q : p.points)
      CHECK(dot(n, q) - d < 1e-12L * size); // convex
    for (size_t i = 0; i < face.size(); ++i)
      ++edges[{face[i], face[(i + 1) % face.size()]}];
  }
  for (const auto &[e, count] : edges) {
    CHECK(count == 1);
    CHECK(edges.count({e.second, e.first}) == 1);
  }
  long double v = p.points.size(), e = edges.size() / 2.0L, f = p.faces.size();
  CHECK(v - e + f == 2);
}

struct Compiled {
  explicit Compiled(const std::string &text, bool facetsOn = true)
      : c(std::make_shared<SourceBuffer>("t.csg", text)) {
    CheckOptions options;
    options.openscadFacets = facetsOn;
    compileSource(c, StopAfter::Lower, options);
  }
  double phi(Vec3 o, Vec3 d) const {
    Interpreter<double> in(*c.scene);
    const double oo[3] = {double(o[0]), double(o[1]), double(o[2])};
    const double dd[3] = {double(d[0]), double(d[1]), double(d[2])};
    return in.phi(oo, dd, 0);
  }
  Compilation c;
};

} // namespace

TEST_CASE("facets: fragment count follows get_fragments_from_r", "[facets]") {
  using facets::fragmentsFromRadius;
  // $fn wins when positive, at least 3, truncated
  CHECK(fragmentsFromRadius(10, 6, 2, 12) == 6);
  CHECK(fragmentsFromRadius(10, 2, 2, 12) == 3);
  CHECK(fragmentsFromRadius(10, 6.9, 2, 12) == 6);
  // otherwise ceil(max(min(360 / $fa, 2 pi r / $fs), 5)) with the defaults
  CHECK(fragmentsFromRadius(10, 0, 2, 12) == 30);
  CHECK(fragmentsFromRadius(3, 0, 2, 12) == 10); // 9.42 -> 10
  CHECK(fragmentsFromRadius(1, 0, 2, 12) == 5);
  CHECK(fragmentsFromRadius(1, -4, 2, 12) == 5); // a negative $fn is unset
  CHECK(fragmentsFromRadius(3, 0, 0.5, 20) == 18);
  // $fs and $fa are clamped to 0.01 first
  CHECK(fragmentsFromRadius(1, 0, 0, 12) == 30);
  CHECK(fragmentsFromRadius(1000, 0, 2, 0) == 3142);
  // radii below OpenSCAD's fine grid get 3
  CHECK(fragmentsFromRadius(1e-7, 100, 2, 12) == 3);
  CHECK(fragmentsFromRadius(1, INFINITY, 2, 12) == 3);
}

TEST_CASE("facets: degree trigonometry is exact where OpenSCAD's is", "[facets]") {
  CHECK(facets::cosDegrees(60) == 0.5);
  CHECK(facets::sinDegrees(30) == 0.5);
  CHECK(facets::sinDegrees(150) == 0.5);
  CHECK(facets::cosDegrees(90) == 0);
  CHECK(facets::cosDegrees(270) == 0);
  CHECK(facets::sinDegrees(180) == 0);
  CHECK(std::signbit(facets::sinDegrees(180))); // OpenSCAD prints "-0" there
  CHECK(facets::cosDegrees(180) == -1);
  CHECK(facets::sinDegrees(45) == facets::cosDegrees(45));
  CHECK(facets::sinDegrees(45) == 0.70710678118654752440);
  CHECK(facets::sinDegrees(-90) == -1);
  CHECK(facets::cosDegrees(720 + 60) == 0.5);
  CHECK(facets::sinDegrees(10) == Approx(std::sin(10 * M_PI / 180)).epsilon(1e-15));
  CHECK(std::isnan(facets::sinDegrees(1e300)));
}

TEST_CASE("facets: sphere polytope", "[facets]") {
  facets::Polytope p = facets::sphere(10, 8);
  REQUIRE(p.points.size() == 4 * 8); // (8 + 1) / 2 = 4 rings of 8
  REQUIRE(p.faces.size() == 2 + 3 * 8);
  for (const Vec3 &q : p.points)
    CHECK(std::sqrt(dot(q, q)) == Approx(10).epsilon(1e-15));
  // the first ring is at polar angle 22.5 degrees, its first point at azimuth 0
  CHECK(p.points[0][0] == Approx(10 * std::sin(M_PI / 8)).epsilon(1e-15));
  CHECK(p.points[0][1] == 0);
  CHECK(p.points[0][2] == Approx(10 * std::cos(M_PI / 8)).epsilon(1e-15));
  CHECK(p.points[2][0] == 0); // azimuth 90: exactly 0, as OpenSCAD's STL shows
  requireConvexClosed(p, 20);
  for (int n : {3, 4, 5, 7, 30})
    requireConvexClosed(facets::sphere(2.5, n), 5);
}

TEST_CASE("facets: cylinder, frustum and cone polytopes", "[facets]") {
  facets::Polytope hex = facets::cylinder(2, 5, 5, false, 6);
  REQUIRE(hex.points.size() == 12);
  REQUIRE(hex.faces.size() == 8);
  CHECK(hex.points[1][0] == 2.5); // cos 60 is exactly 1/2
  CHECK(hex.points[1][1] == 5 * 0.86602540378443859659);
  CHECK(hex.points[6][2] == 2);
  requireConvexClosed(hex, 10);

  facets::Polytope centred = facets::cylinder(4, 3, 1, true, 7);
  CHECK(centred.points[0][2] == -2);
  CHECK(centred.points[7][2] == 2);
  requireConvexClosed(centred, 6);

  facets::Polytope up = facets::cylinder(5, 3, 0, false, 7); // apex on top
  CHECK(up.points.size() == 8);
  CHECK(up.faces.size() == 8);
  requireConvexClosed(up, 6);
  facets::Polytope down = facets::cylinder(5, 0, 3, false, 5); // apex below
  CHECK(down.faces.size() == 6);
  requireConvexClosed(down, 6);
}

TEST_CASE("facets: face counts match the polytopes", "[facets]") {
  Compiled c("sphere(r = 3, $fn = 9); cylinder(h = 1, r1 = 0, r2 = 2, $fn = 5); cylinder(h = 1, r = 2);");
  REQUIRE(c.c.scene);
  for (const auto &s : c.c.checked.root->children)
    CHECK(facets::leafFaceCount(*s) == facets::tessellate(*s).faces.size());
  CHECK(facets::leafFragments(*c.c.checked.root->children[2]) == 7); // default $fa/$fs at r = 2
}

TEST_CASE("facets: the pipeline lowers faceted leaves to half-spaces", "[facets]") {
  const std::string text = "cylinder(h = 2, r = 1, $fn = 6);";
  Compiled faceted(text), exact(text, false);
  REQUIRE(faceted.c.scene);
  REQUIRE(faceted.c.scene->leaves.size() == 1);
  const ir::Leaf &leaf = faceted.c.scene->leaves[0];
  CHECK(leaf.kindName == "cylinder");
  CHECK(leaf.parts.size() == 8);
  for (const ir::Part &p : leaf.parts)
    CHECK(p.kind == ir::PartKind::HalfSpace);
  CHECK(exact.c.scene->leaves[0].parts[0].kind != ir::PartKind::HalfSpace);

  // toward a vertex at x = 1: both agree; toward the flat side at y = sqrt(3)/2
  CHECK(faceted.phi({10, 0, 1}, {-1, 0, 0}) == Approx(9).epsilon(1e-14));
  CHECK(faceted.phi({0, 10, 1}, {0, -1, 0}) == Approx(10 - std::sqrt(3.0) / 2).epsilon(1e-14));
  CHECK(exact.phi({0, 10, 1}, {0, -1, 0}) == Approx(9).epsilon(1e-14));
  // from inside, out through the flat side
  CHECK(faceted.phi({0, 0, 1}, {0, 1, 0}) == Approx(std::sqrt(3.0) / 2).epsilon(1e-14));
}

TEST_CASE("facets: settings come from the scope and survive transforms", "[facets]") {
  // $fn assigned in the file reaches the leaves; a non-uniform scale folds
  // into the half-spaces
  Compiled c("$fn = 4; scale([2, 1, 1]) sphere(r = 1); translate([10, 0, 0]) sphere(r = 1, $fn = 3);");
  REQUIRE(c.c.scene);
  REQUIRE(c.c.scene->leaves.size() == 2);
  CHECK(c.c.scene->leaves[0].parts.size() == 2 + 1 * 4);
  CHECK(c.c.scene->leaves[1].parts.size() == 2 + 1 * 3);
  CHECK_FALSE(c.c.scene->leaves[0].mapped);
  // $fn = 4 sphere: two rings at polar 45 and 135 degrees; along +x the ray
  // meets the vertical band face x = sin 45 (scaled by 2 in x)
  CHECK(c.phi({-5, 0, 0}, {1, 0, 0}) == Approx(5 - 2 * std::sqrt(0.5)).epsilon(1e-14));
}

TEST_CASE("facets: too many faces is an error, clamped settings warn", "[facets]") {
  Compiled big("sphere(r = 1, $fn = 1000);");
  CHECK_FALSE(big.c.scene);
  REQUIRE(big.c.diags.errorCount() == 1);
  CHECK(big.c.diags.diagnostics()[0].message ==
        "sphere with 1000 fragments has 499002 faces; --facets openscad allows at most 100000");
  Compiled fine("sphere(r = 1, $fn = 1000);", false); // exact mode ignores $fn
  CHECK(fine.c.scene);

  Compiled clamped("cylinder(h = 1, r = 1, $fs = 0);");
  REQUIRE(clamped.c.scene);
  REQUIRE(clamped.c.diags.diagnostics().size() == 1);
  CHECK(clamped.c.diags.diagnostics()[0].severity == Severity::Warning);
  CHECK(clamped.c.diags.diagnostics()[0].message == "$fs too small for cylinder; openscad clamps it to 0.01");
  CHECK(clamped.c.scene->leaves[0].parts.size() == 30 + 2);
}
