// mesh.h: the triangle mesh OpenSCAD renders, as an independent witness.
//
// The conformance test compares csgc's exact ray distances with the mesh that
// OpenSCAD's CGAL renderer writes as STL. This is the mesh side: an STL
// loader (binary and ASCII), a bounding volume hierarchy with median splits,
// and a Moller-Trumbore ray-triangle test in double precision. It knows
// nothing of csgc, so a bug in the compiler cannot hide in it.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace csgc::openscad {

using V3 = std::array<double, 3>;

struct Triangle {
  V3 v0, v1, v2;
};

struct Mesh {
  std::vector<Triangle> triangles;
  V3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::infinity()};
  V3 hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        -std::numeric_limits<double>::infinity()};
  double maxAbsCoord = 0; // the largest |coordinate| of any vertex
};

// Reads a binary or ASCII STL. Binary STL is recognized by its size (84 +
// 50 * count bytes), since ASCII files may not start with "solid" and
// binary ones sometimes do. False and *error on failure; an empty file (no
// facets) is a valid empty mesh.
bool loadStl(const std::string &path, Mesh &mesh, std::string *error);
// The same from bytes already in memory (for tests).
bool parseStl(const std::string &bytes, Mesh &mesh, std::string *error);

struct MeshHit {
  double t = std::numeric_limits<double>::infinity();
  V3 normal{0, 0, 0}; // unit geometric normal of the hit triangle (winding not trusted)
  int triangle = -1;  // -1 on a miss
};

// Median-split BVH over a mesh's triangles.
class Bvh {
public:
  explicit Bvh(const Mesh &mesh);
  // The nearest triangle hit with t > tmin (t in units of |d|).
  MeshHit intersect(const V3 &o, const V3 &d, double tmin = 0) const;
  // Every hit t > tmin along the ray, sorted (duplicates at shared edges kept).
  std::vector<double> allHits(const V3 &o, const V3 &d, double tmin = 0) const;
  size_t nodeCount() const { return nodes_.size(); }

private:
  struct Node {
    V3 lo, hi;
    int32_t left = -1, right = -1; // children, -1 for a leaf
    int32_t begin = 0, end = 0;    // triangle range in order_ for a leaf
  };
  int32_t build(int32_t begin, int32_t end, int depth);
  template <class Visit> void traverse(const V3 &o, const V3 &d, double tmin, double &tmax,
                                       Visit &&visit) const;

  const Mesh &mesh_;
  std::vector<int32_t> order_; // triangle indices, permuted by build
  std::vector<Node> nodes_;
  std::vector<V3> centroids_;
};

// Moller-Trumbore in double: true and *t when the ray meets the triangle at
// t > tmin. Hits on an edge count (barycentric tests are inclusive), so a ray
// through a shared edge is not lost between two triangles.
bool intersectTriangle(const Triangle &tri, const V3 &o, const V3 &d, double tmin, double *t);

} // namespace csgc::openscad
