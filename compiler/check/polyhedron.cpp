// polyhedron.cpp: the convexity and closedness checks for polyhedron().
#include "compiler/check/polyhedron.h"

#include <algorithm>
#include <cstdint>
#include <cmath>
#include <map>
#include <numeric>
#include <string>

namespace csgc::check {

namespace {

Vec3 sub(const Vec3 &a, const Vec3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Real dot(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Real length(const Vec3 &a) { return std::sqrt(dot(a, a)); }

// Newell's normal: twice the vector area, robust for any planar polygon.
Vec3 newellNormal(const std::vector<Vec3> &pts, const std::vector<int> &face) {
  Vec3 n{0, 0, 0};
  for (size_t i = 0; i < face.size(); ++i) {
    const Vec3 &a = pts[face[i]];
    const Vec3 &b = pts[face[(i + 1) % face.size()]];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  return n;
}

Vec3 faceCentroid(const std::vector<Vec3> &pts, const std::vector<int> &face) {
  Vec3 c{0, 0, 0};
  for (int i : face)
    for (int k = 0; k < 3; ++k)
      c[k] += pts[i][k];
  for (int k = 0; k < 3; ++k)
    c[k] /= static_cast<Real>(face.size());
  return c;
}

// Reads `points` as a vector of 3-vectors; nullopt after an error.
std::optional<std::vector<Vec3>> readPoints(const Value &points, DiagnosticSink &diags) {
  if (!points.isVector()) {
    diags.error(points.range, "expected a vector of points for 'points', got " + describe(points));
    return std::nullopt;
  }
  std::vector<Vec3> out;
  bool ok = true;
  for (size_t i = 0; i < points.items.size(); ++i) {
    const Value &p = points.items[i];
    if (!p.isNumberVector(3)) {
      diags.error(p.range, "expected a vector of 3 numbers for point " + std::to_string(i) + ", got " +
                               describeForVector(p));
      ok = false;
      continue;
    }
    out.push_back({p.items[0].number, p.items[1].number, p.items[2].number});
  }
  if (!ok)
    return std::nullopt;
  if (out.size() < 4) {
    diags.error(points.range, "polyhedron needs at least 4 points, got " + std::to_string(out.size()));
    return std::nullopt;
  }
  return out;
}

// Reads `faces` as vectors of in-range integer indices; nullopt after an error.
std::optional<std::vector<std::vector<int>>> readFaces(const Value &faces, std::string_view facesName,
                                                       size_t pointCount, DiagnosticSink &diags) {
  if (!faces.isVector()) {
    diags.error(faces.range, "expected a vector of faces for '" + std::string(facesName) + "', got " +
                                 describe(faces));
    return std::nullopt;
  }
  std::vector<std::vector<int>> out;
  bool ok = true;
  for (size_t f = 0; f < faces.items.size(); ++f) {
    const Value &face = faces.items[f];
    std::string which = "polyhedron face " + std::to_string(f);
    if (!face.isVector()) {
      diags.error(face.range, which + " must be a vector of point indices, got " + describe(face));
      ok = false;
      continue;
    }
    std::vector<int> indices;
    for (const Value &index : face.items) {
      if (!index.isNumber()) {
        diags.error(index.range, which + ": expected a point index, got " + describe(index));
        ok = false;
      } else if (index.number != std::floor(index.number)) {
        diags.error(index.range, which + ": index " + formatNumber(index.number) + " is not an integer");
        ok = false;
      } else if (index.number < 0 || index.number >= static_cast<Real>(pointCount)) {
        diags.error(index.range, which + ": index " + formatNumber(index.number) +
                                     " is out of range (there are " + std::to_string(pointCount) +
                                     " points)");
        ok = false;
      } else {
        indices.push_back(static_cast<int>(index.number));
      }
    }
    out.push_back(std::move(indices));
  }
  if (!ok)
    return std::nullopt;
  return out;
}

// For each point, the first point within `tol` of it (itself when none):
// duplicated points are tolerated and welded. A sweep along x keeps this
// near-linear for ordinary inputs.
std::vector<int> weldPoints(const std::vector<Vec3> &pts, Real tol) {
  std::vector<int> order(pts.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return pts[a][0] < pts[b][0]; });
  std::vector<int> canon(pts.size());
  std::iota(canon.begin(), canon.end(), 0);
  for (size_t i = 0; i < order.size(); ++i) {
    int a = order[i];
    for (size_t j = i + 1; j < order.size() && pts[order[j]][0] - pts[a][0] <= tol; ++j) {
      int b = order[j];
      if (length(sub(pts[a], pts[b])) <= tol) {
        int root = std::min(canon[a], canon[b]);
        canon[a] = std::min(canon[a], root);
        canon[b] = std::min(canon[b], root);
      }
    }
  }
  // Resolve chains so every point maps to a point that maps to itself.
  for (size_t i = 0; i < canon.size(); ++i)
    while (canon[canon[i]] != canon[i])
      canon[i] = canon[canon[i]];
  return canon;
}

} // namespace

std::optional<CheckedPolyhedron> checkPolyhedron(const Value &pointsValue, const Value &facesValue,
                                                 std::string_view facesName, DiagnosticSink &diags) {
  auto points = readPoints(pointsValue, diags);
  // Indices are checked against the points as written, even when a point
  // itself was malformed, so both mistakes are reported in one run.
  size_t pointCount = pointsValue.isVector() ? pointsValue.items.size() : SIZE_MAX;
  auto rawFaces = readFaces(facesValue, facesName, pointCount, diags);
  if (!points || !rawFaces)
    return std::nullopt;
  const std::vector<Vec3> &pts = *points;

  // Step 1: the size the tolerance is relative to.
  Vec3 lo = pts[0], hi = pts[0];
  for (const Vec3 &p : pts)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], p[k]);
      hi[k] = std::max(hi[k], p[k]);
    }
  Real size = length(sub(hi, lo));
  Real tol = kPolyhedronRelTolerance * size;

  // Step 2: weld duplicated points, drop repeated vertices and zero-area faces.
  std::vector<int> canon = weldPoints(pts, tol);
  struct Face {
    int index; // in the user's list, for messages
    SourceRange range;
    std::vector<int> vertices;
    Vec3 normal;   // unit, right-hand rule of the given winding
    Vec3 centroid;
  };
  std::vector<Face> faces;
  for (size_t f = 0; f < rawFaces->size(); ++f) {
    std::vector<int> vs;
    for (int i : (*rawFaces)[f])
      if (vs.empty() || vs.back() != canon[i])
        vs.push_back(canon[i]);
    while (vs.size() > 1 && vs.front() == vs.back())
      vs.pop_back();
    if (vs.size() < 3)
      continue;
    Vec3 n = newellNormal(pts, vs);
    Real twiceArea = length(n);
    if (twiceArea <= 2 * tol * size)
      continue;
    for (Real &x : n)
      x /= twiceArea;
    faces.push_back({static_cast<int>(f), facesValue.items[f].range, std::move(vs), n, {}});
    faces.back().centroid = faceCentroid(pts, faces.back().vertices);
  }
  if (faces.size() < 4) {
    diags.error(facesValue.range, "polyhedron needs at least 4 faces of non-zero area, got " +
                                      std::to_string(faces.size()));
    return std::nullopt;
  }

  // Step 3: planar faces.
  for (const Face &face : faces)
    for (int v : face.vertices)
      if (std::fabs(dot(face.normal, sub(pts[v], face.centroid))) > tol) {
        diags.error(face.range, "polyhedron face " + std::to_string(face.index) + " is not planar");
        return std::nullopt; // one bent point usually bends several faces: report the first
      }

  // Step 4: a closed surface: every edge shared by exactly two faces.
  std::map<std::pair<int, int>, std::vector<int>> edgeFaces; // edge -> indices into `faces`
  for (size_t f = 0; f < faces.size(); ++f) {
    const auto &vs = faces[f].vertices;
    for (size_t i = 0; i < vs.size(); ++i) {
      int a = vs[i], b = vs[(i + 1) % vs.size()];
      edgeFaces[{std::min(a, b), std::max(a, b)}].push_back(static_cast<int>(f));
    }
  }
  for (const auto &[edge, owners] : edgeFaces)
    if (owners.size() != 2) {
      const Face &face = faces[owners[0]];
      diags.error(face.range, "polyhedron is not closed: the edge from point " + std::to_string(edge.first) +
                                  " to point " + std::to_string(edge.second) + " of face " +
                                  std::to_string(face.index) + " belongs to " + std::to_string(owners.size()) +
                                  (owners.size() == 1 ? " face" : " faces") +
                                  " (every edge must be shared by exactly two faces)");
      return std::nullopt;
    }

  // Step 5: orient every face outward from the centroid of the used points
  // (strictly inside a convex solid, so no face plane passes through it).
  std::vector<char> used(pts.size(), 0);
  for (const Face &face : faces)
    for (int v : face.vertices)
      used[v] = 1;
  Vec3 centre{0, 0, 0};
  Real usedCount = 0;
  for (size_t i = 0; i < pts.size(); ++i)
    if (used[i]) {
      for (int k = 0; k < 3; ++k)
        centre[k] += pts[i][k];
      usedCount += 1;
    }
  for (Real &x : centre)
    x /= usedCount;
  int notClockwise = 0, firstNotClockwise = -1;
  SourceRange firstNotClockwiseRange;
  for (Face &face : faces) {
    Real side = dot(face.normal, sub(face.centroid, centre));
    if (std::fabs(side) <= tol) {
      diags.error(face.range, "polyhedron is not convex: face " + std::to_string(face.index) +
                                  " lies in a plane through the polyhedron's centre");
      return std::nullopt;
    }
    if (side > 0) {
      // counterclockwise seen from outside: OpenSCAD wants the opposite
      if (notClockwise++ == 0) {
        firstNotClockwise = face.index;
        firstNotClockwiseRange = face.range;
      }
    } else {
      std::reverse(face.vertices.begin(), face.vertices.end());
      for (Real &x : face.normal)
        x = -x;
    }
  }

  // Step 6: convex: no used point outside any face plane.
  for (const Face &face : faces) {
    Real offset = dot(face.normal, face.centroid);
    for (size_t i = 0; i < pts.size(); ++i)
      if (used[i] && dot(face.normal, pts[i]) - offset > tol) {
        diags.error(face.range, "polyhedron is not convex: face " + std::to_string(face.index) +
                                    " has point " + std::to_string(i) + " on its outer side");
        return std::nullopt;
      }
  }

  if (notClockwise > 0) {
    std::string more = notClockwise > 1 ? " (and " + std::to_string(notClockwise - 1) + " more)" : "";
    diags.warning(firstNotClockwiseRange, "polyhedron face " + std::to_string(firstNotClockwise) +
                                              " is not clockwise seen from outside" + more +
                                              "; faces are oriented outward from the centroid");
  }

  CheckedPolyhedron out;
  out.points = pts;
  for (Face &face : faces)
    out.faces.push_back(std::move(face.vertices));
  return out;
}

} // namespace csgc::check
