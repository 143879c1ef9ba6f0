// polyhedron.h: validating polyhedron(points, faces).
//
// Every leaf must be convex (each convex leaf meets a ray in one interval),
// so a polyhedron is accepted only when its faces bound a convex solid: at
// least 4 points, indices in range, planar faces, every edge shared by exactly
// two faces, and every point on the inner side of every face plane. The
// winding the user gave is not trusted: each face is oriented outward from
// the centroid, and a warning says when faces are not clockwise seen from
// outside (OpenSCAD's convention).
#pragma once

#include "compiler/check/solid_tree.h"
#include "compiler/check/value.h"
#include "compiler/source/diagnostics.h"

#include <optional>
#include <string_view>
#include <vector>

namespace csgc::check {

// Geometric tolerance relative to the polyhedron's size (the diagonal of its
// bounding box): points closer than this are the same point, a face whose
// vertices are this close to its plane is planar, and a point this far
// outside a face plane still counts as on it. Exported OpenSCAD models carry
// errors of about 1e-15 of their size, far below it; real non-convex or
// non-planar features are far above it.
constexpr Real kPolyhedronRelTolerance = 1e-9L;

struct CheckedPolyhedron {
  std::vector<Vec3> points;             // as given
  std::vector<std::vector<int>> faces;  // wound outward (right-hand rule), degenerate faces dropped,
                                        // duplicated points replaced by their first copy
};

// `points`/`faces` are the argument values (their ranges point into the
// source); `facesName` is "faces" or "triangles", for messages. Reports every
// problem into `diags` and returns nullopt when the polyhedron is rejected.
std::optional<CheckedPolyhedron> checkPolyhedron(const Value &points, const Value &faces,
                                                 std::string_view facesName, DiagnosticSink &diags);

} // namespace csgc::check
