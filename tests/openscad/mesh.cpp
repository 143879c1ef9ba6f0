// mesh.cpp: STL loading, a median-split BVH, Moller-Trumbore.
#include "tests/openscad/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>

namespace csgc::openscad {

namespace {

V3 sub(const V3 &a, const V3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V3 cross(const V3 &a, const V3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const V3 &a, const V3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

void addTriangle(Mesh &mesh, const Triangle &tri) {
  mesh.triangles.push_back(tri);
  for (const V3 *v : {&tri.v0, &tri.v1, &tri.v2})
    for (int k = 0; k < 3; ++k) {
      mesh.lo[k] = std::min(mesh.lo[k], (*v)[k]);
      mesh.hi[k] = std::max(mesh.hi[k], (*v)[k]);
      mesh.maxAbsCoord = std::max(mesh.maxAbsCoord, std::fabs((*v)[k]));
    }
}

bool parseBinary(const std::string &bytes, Mesh &mesh, std::string *error) {
  uint32_t count = 0;
  std::memcpy(&count, bytes.data() + 80, 4);
  for (uint32_t i = 0; i < count; ++i) {
    const char *rec = bytes.data() + 84 + size_t(i) * 50;
    float f[12];
    std::memcpy(f, rec, sizeof f); // normal, then three vertices
    Triangle tri{{f[3], f[4], f[5]}, {f[6], f[7], f[8]}, {f[9], f[10], f[11]}};
    for (float x : f)
      if (!std::isfinite(x)) {
        if (error) *error = "non-finite coordinate in facet " + std::to_string(i);
        return false;
      }
    addTriangle(mesh, tri);
  }
  return true;
}

// solid NAME / facet normal n n n / outer loop / vertex x y z (x3) /
// endloop / endfacet / ... / endsolid NAME
bool parseAscii(const std::string &bytes, Mesh &mesh, std::string *error) {
  std::istringstream in(bytes);
  std::string word;
  std::vector<V3> loop;
  int line = 0;
  while (in >> word) {
    ++line;
    if (word == "vertex") {
      V3 v;
      if (!(in >> v[0] >> v[1] >> v[2])) {
        if (error) *error = "malformed vertex in ascii stl";
        return false;
      }
      loop.push_back(v);
    } else if (word == "endloop") {
      if (loop.size() != 3) {
        if (error) *error = "facet with " + std::to_string(loop.size()) + " vertices in ascii stl";
        return false;
      }
      addTriangle(mesh, Triangle{loop[0], loop[1], loop[2]});
      loop.clear();
    }
    // Other words (solid, facet, normal and its numbers, outer, loop,
    // endfacet, endsolid, names) carry nothing we need: the normal is
    // recomputed from the vertices because writers disagree on its sign.
  }
  if (!loop.empty()) {
    if (error) *error = "unterminated facet in ascii stl";
    return false;
  }
  return true;
}

} // namespace

bool parseStl(const std::string &bytes, Mesh &mesh, std::string *error) {
  mesh = Mesh{};
  if (bytes.size() >= 84) {
    uint32_t count = 0;
    std::memcpy(&count, bytes.data() + 80, 4);
    if (bytes.size() == 84 + size_t(count) * 50) return parseBinary(bytes, mesh, error);
  }
  if (bytes.compare(0, 5, "solid") != 0 && !bytes.empty()) {
    if (error) *error = "neither a binary stl (size mismatch) nor an ascii one (no 'solid')";
    return false;
  }
  return parseAscii(bytes, mesh, error);
}

bool loadStl(const std::string &path, Mesh &mesh, std::string *error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (error) *error = "cannot open " + path;
    return false;
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return parseStl(ss.str(), mesh, error);
}

bool intersectTriangle(const Triangle &tri, const V3 &o, const V3 &d, double tmin, double *t) {
  const V3 e1 = sub(tri.v1, tri.v0), e2 = sub(tri.v2, tri.v0);
  const V3 p = cross(d, e2);
  const double det = dot(e1, p);
  if (det == 0 || !std::isfinite(det)) return false; // parallel or degenerate
  const double inv = 1.0 / det;
  const V3 s = sub(o, tri.v0);
  const double u = dot(s, p) * inv;
  if (u < 0 || u > 1) return false;
  const V3 q = cross(s, e1);
  const double v = dot(d, q) * inv;
  if (v < 0 || u + v > 1) return false;
  const double tt = dot(e2, q) * inv;
  if (!(tt > tmin)) return false;
  *t = tt;
  return true;
}

Bvh::Bvh(const Mesh &mesh) : mesh_(mesh) {
  const int32_t n = static_cast<int32_t>(mesh.triangles.size());
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0);
  centroids_.resize(n);
  for (int32_t i = 0; i < n; ++i) {
    const Triangle &tr = mesh.triangles[i];
    for (int k = 0; k < 3; ++k) centroids_[i][k] = (tr.v0[k] + tr.v1[k] + tr.v2[k]) / 3;
  }
  nodes_.reserve(2 * size_t(n) + 1);
  if (n > 0) build(0, n, 0);
}

int32_t Bvh::build(int32_t begin, int32_t end, int depth) {
  const int32_t index = static_cast<int32_t>(nodes_.size());
  nodes_.push_back(Node{});
  Node node;
  constexpr double inf = std::numeric_limits<double>::infinity();
  node.lo = {inf, inf, inf};
  node.hi = {-inf, -inf, -inf};
  V3 clo = node.lo, chi = node.hi;
  for (int32_t i = begin; i < end; ++i) {
    const Triangle &tr = mesh_.triangles[order_[i]];
    for (const V3 *v : {&tr.v0, &tr.v1, &tr.v2})
      for (int k = 0; k < 3; ++k) {
        node.lo[k] = std::min(node.lo[k], (*v)[k]);
        node.hi[k] = std::max(node.hi[k], (*v)[k]);
      }
    for (int k = 0; k < 3; ++k) {
      clo[k] = std::min(clo[k], centroids_[order_[i]][k]);
      chi[k] = std::max(chi[k], centroids_[order_[i]][k]);
    }
  }
  constexpr int32_t kLeafSize = 4;
  if (end - begin <= kLeafSize || depth > 60) {
    node.begin = begin;
    node.end = end;
    nodes_[index] = node;
    return index;
  }
  // Split at the median centroid along the widest centroid axis.
  int axis = 0;
  for (int k = 1; k < 3; ++k)
    if (chi[k] - clo[k] > chi[axis] - clo[axis]) axis = k;
  const int32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](int32_t a, int32_t b) { return centroids_[a][axis] < centroids_[b][axis]; });
  node.left = build(begin, mid, depth + 1);
  node.right = build(mid, end, depth + 1);
  nodes_[index] = node;
  return index;
}

namespace {

// Slab test, widened slightly so that rays through the box's boundary (a
// face of an axis-aligned cube) are not lost to rounding.
bool hitsBox(const V3 &lo, const V3 &hi, const V3 &o, const V3 &inv, double tmin, double tmax) {
  double t0 = tmin, t1 = tmax;
  for (int k = 0; k < 3; ++k) {
    double a = (lo[k] - o[k]) * inv[k], b = (hi[k] - o[k]) * inv[k];
    if (std::isnan(a) || std::isnan(b)) { // origin on the slab plane, direction 0
      if (o[k] < lo[k] || o[k] > hi[k]) return false;
      continue;
    }
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b * (1 + 4 * std::numeric_limits<double>::epsilon()));
  }
  return t0 <= t1;
}

} // namespace

template <class Visit>
void Bvh::traverse(const V3 &o, const V3 &d, double tmin, double &tmax, Visit &&visit) const {
  if (nodes_.empty()) return;
  const V3 inv{1 / d[0], 1 / d[1], 1 / d[2]};
  int32_t stack[128];
  int sp = 0;
  stack[sp++] = 0;
  while (sp > 0) {
    const Node &node = nodes_[stack[--sp]];
    if (!hitsBox(node.lo, node.hi, o, inv, tmin, tmax)) continue;
    if (node.left < 0) {
      for (int32_t i = node.begin; i < node.end; ++i) visit(order_[i], tmax);
      continue;
    }
    stack[sp++] = node.left;
    stack[sp++] = node.right;
  }
}

MeshHit Bvh::intersect(const V3 &o, const V3 &d, double tmin) const {
  MeshHit best;
  double tmax = std::numeric_limits<double>::infinity();
  traverse(o, d, tmin, tmax, [&](int32_t tri, double &tcap) {
    double t;
    if (intersectTriangle(mesh_.triangles[tri], o, d, tmin, &t) && t < best.t) {
      best.t = t;
      best.triangle = tri;
      tcap = t;
    }
  });
  if (best.triangle >= 0) {
    const Triangle &tr = mesh_.triangles[best.triangle];
    V3 n = cross(sub(tr.v1, tr.v0), sub(tr.v2, tr.v0));
    const double len = std::sqrt(dot(n, n));
    for (int k = 0; k < 3; ++k) best.normal[k] = n[k] / len;
  }
  return best;
}

std::vector<double> Bvh::allHits(const V3 &o, const V3 &d, double tmin) const {
  std::vector<double> ts;
  double tmax = std::numeric_limits<double>::infinity();
  traverse(o, d, tmin, tmax, [&](int32_t tri, double &) {
    double t;
    if (intersectTriangle(mesh_.triangles[tri], o, d, tmin, &t)) ts.push_back(t);
  });
  std::sort(ts.begin(), ts.end());
  return ts;
}

} // namespace csgc::openscad
