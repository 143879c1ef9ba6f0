// mesh_test.cpp: the witness side of the conformance test, checked on meshes
// made by hand (a unit cube, a tessellated sphere), and the export helpers.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>

#include "tests/openscad/exports.h"
#include "tests/openscad/mesh.h"

#include <cmath>
#include <cstring>
#include <random>

using namespace csgc::openscad;

namespace {

// The unit cube [0,1]^3 as 12 triangles, wound outward.
std::vector<Triangle> cubeTriangles() {
  const V3 p[8] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
                   {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                        {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  std::vector<Triangle> out;
  for (const auto &t : f) out.push_back(Triangle{p[t[0]], p[t[1]], p[t[2]]});
  return out;
}

std::string asciiStl(const std::vector<Triangle> &tris) {
  std::string s = "solid cube\n";
  for (const Triangle &t : tris) {
    s += "  facet normal 0 0 0\n    outer loop\n";
    for (const V3 *v : {&t.v0, &t.v1, &t.v2})
      s += "      vertex " + std::to_string((*v)[0]) + " " + std::to_string((*v)[1]) + " " +
           std::to_string((*v)[2]) + "\n";
    s += "    endloop\n  endfacet\n";
  }
  return s + "endsolid cube\n";
}

std::string binaryStl(const std::vector<Triangle> &tris) {
  // A header that starts with "solid", as some writers emit: the size decides.
  std::string s = "solid but binary";
  s.resize(80, ' ');
  const uint32_t n = static_cast<uint32_t>(tris.size());
  s.append(reinterpret_cast<const char *>(&n), 4);
  for (const Triangle &t : tris) {
    float f[12] = {0, 0, 0};
    for (int k = 0; k < 3; ++k) {
      f[3 + k] = static_cast<float>(t.v0[k]);
      f[6 + k] = static_cast<float>(t.v1[k]);
      f[9 + k] = static_cast<float>(t.v2[k]);
    }
    s.append(reinterpret_cast<const char *>(f), sizeof f);
    s.append(2, '\0');
  }
  return s;
}

} // namespace

TEST_CASE("stl: ascii and binary cubes load to the same 12 triangles", "[openscad][stl]") {
  const auto tris = cubeTriangles();
  Mesh a, b;
  std::string err;
  REQUIRE(parseStl(asciiStl(tris), a, &err));
  REQUIRE(parseStl(binaryStl(tris), b, &err));
  REQUIRE(a.triangles.size() == 12);
  REQUIRE(b.triangles.size() == 12);
  for (int k = 0; k < 3; ++k) {
    CHECK(a.lo[k] == 0);
    CHECK(a.hi[k] == 1);
    CHECK(b.lo[k] == 0);
    CHECK(b.hi[k] == 1);
  }
  CHECK(b.maxAbsCoord == 1);
  CHECK(b.triangles[5].v2 == tris[5].v2);
}

TEST_CASE("stl: malformed input is an error, an empty solid is not", "[openscad][stl]") {
  Mesh m;
  std::string err;
  CHECK_FALSE(parseStl("this is not an stl", m, &err));
  CHECK(!err.empty());
  CHECK_FALSE(parseStl("solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n", m, &err));
  std::string truncated = binaryStl(cubeTriangles());
  truncated.resize(truncated.size() - 10); // size no longer 84 + 50n, and no ascii facets
  CHECK(parseStl(truncated, m, &err));     // reads as ascii: "solid..." with no facets
  CHECK(m.triangles.empty());
  CHECK(parseStl("solid empty\nendsolid empty\n", m, &err));
  CHECK(m.triangles.empty());
}

TEST_CASE("ray-triangle: hits, misses, edges and the direction's length", "[openscad][stl]") {
  const Triangle t{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  double hit = 0;
  REQUIRE(intersectTriangle(t, {0.25, 0.25, 2}, {0, 0, -1}, 0, &hit));
  CHECK(hit == 2);
  REQUIRE(intersectTriangle(t, {0.25, 0.25, 2}, {0, 0, -4}, 0, &hit));
  CHECK(hit == 0.5); // t in units of |d|
  CHECK(intersectTriangle(t, {0.5, 0.5, 2}, {0, 0, -1}, 0, &hit)); // on the hypotenuse
  CHECK(intersectTriangle(t, {0, 0, 2}, {0, 0, -1}, 0, &hit));     // on a vertex
  CHECK_FALSE(intersectTriangle(t, {0.6, 0.6, 2}, {0, 0, -1}, 0, &hit));
  CHECK_FALSE(intersectTriangle(t, {0.25, 0.25, 2}, {0, 0, 1}, 0, &hit)); // behind
  CHECK_FALSE(intersectTriangle(t, {0.25, 0.25, 0}, {1, 0, 0}, 0, &hit)); // in its plane
  CHECK_FALSE(intersectTriangle(t, {0.25, 0.25, 2}, {0, 0, -1}, 2, &hit)); // t must exceed tmin
}

TEST_CASE("bvh: the unit cube seen from outside, inside, along an edge", "[openscad][bvh]") {
  Mesh m;
  std::string err;
  REQUIRE(parseStl(binaryStl(cubeTriangles()), m, &err));
  const Bvh bvh(m);
  MeshHit h = bvh.intersect({0.3, 0.4, -2}, {0, 0, 1});
  CHECK(h.t == 2);
  CHECK(std::fabs(h.normal[2]) == 1);
  h = bvh.intersect({0.5, 0.5, 0.5}, {1, 0, 0}); // from inside: the exit
  CHECK(h.t == 0.5);
  CHECK(std::fabs(h.normal[0]) == 1);
  h = bvh.intersect({1, 1, -3}, {0, 0, 1}); // along the edge x = y = 1
  CHECK(h.triangle >= 0);
  CHECK(h.t == 3);
  CHECK(bvh.intersect({2, 0.5, 0.5}, {0, 1, 0}).triangle == -1); // passes beside
  CHECK(bvh.intersect({0.5, 0.5, 3}, {0, 0, 1}).triangle == -1); // points away
  const auto all = bvh.allHits({0.3, 0.4, -2}, {0, 0, 1});
  REQUIRE(all.size() == 2);
  CHECK(all[0] == 2);
  CHECK(all[1] == 3);
}

TEST_CASE("bvh: agrees with brute force on a tessellated sphere", "[openscad][bvh]") {
  // A UV sphere of radius 2 with 40 x 20 quads: enough triangles for a deep tree.
  Mesh m;
  const int nu = 40, nv = 20;
  auto at = [](int i, int j) {
    const double u = 2 * M_PI * i / 40, v = M_PI * j / 20;
    return V3{2 * std::sin(v) * std::cos(u), 2 * std::sin(v) * std::sin(u), 2 * std::cos(v)};
  };
  std::string bytes;
  std::vector<Triangle> tris;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  std::string err;
  REQUIRE(parseStl(binaryStl(tris), m, &err));
  const Bvh bvh(m);
  CHECK(bvh.nodeCount() > 100);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int hits = 0;
  for (int r = 0; r < 500; ++r) {
    const V3 o{4 * u(rng), 4 * u(rng), 4 * u(rng)};
    const V3 d{u(rng), u(rng), u(rng)};
    double best = INFINITY;
    for (const Triangle &t : m.triangles) {
      double tt;
      if (intersectTriangle(t, o, d, 0, &tt)) best = std::min(best, tt);
    }
    const MeshHit h = bvh.intersect(o, d);
    REQUIRE(h.t == best);
    hits += h.triangle >= 0;
  }
  CHECK(hits > 50); // the sample really tests hits, not only misses
}

TEST_CASE("exports: the first node the language does not model", "[openscad][export]") {
  UnsupportedNode n = firstUnsupportedNode(
      "group() {\n\tcube(size = [1, 1, 1], center = false);\n\tcolor(\"red\") {\n"
      "\t\tlinear_extrude(height = 2) {\n\t\t\tsquare(size = 1);\n\t\t}\n\t}\n}\n");
  CHECK(n.name == "linear_extrude");
  CHECK(n.line == 4);
  CHECK(n.col == 3);
  // Strings and arguments are not nodes; modeled nodes pass.
  n = firstUnsupportedNode("text_holder = 1;\ncolor(\"circle(1)\") sphere(r = 1);\n"
                           "multmatrix([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]) "
                           "polyhedron(points = [[0, 0, 0]], faces = [[0]]);\n");
  CHECK(n.name.empty());
  n = firstUnsupportedNode("/* square(1) */ // circle(2)\n  surface(file = \"x.dat\");\n");
  CHECK(n.name == "surface");
  CHECK(n.line == 2);
  CHECK(n.col == 3);
}

TEST_CASE("exports: every $fn becomes the chosen fragment count", "[openscad][export]") {
  CHECK(withFragments("sphere($fn = 0, $fa = 12, $fs = 2, r = 25);", 200) ==
        "sphere($fn = 200, $fa = 12, $fs = 2, r = 25);");
  CHECK(withFragments("a($fn = 100) b($fn=6.5, r=1) $fn", 64) == "a($fn = 64) b($fn=64, r=1) $fn");
}
