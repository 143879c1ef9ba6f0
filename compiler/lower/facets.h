// facets.h: OpenSCAD's tessellation of spheres and cylinders (--facets openscad).
//
// By default csgc's spheres and cylinders are exact. People who write
// `cylinder(r = 5, $fn = 6)` mean a hexagonal prism, so this mode rebuilds
// each sphere and cylinder as the polytope OpenSCAD 2021.01 makes of it
// (primitives.cc, calc.cc, degree_trig.cc): the same fragment count from
// $fn/$fa/$fs, the same degree trigonometry (exact at multiples of 30 and 45
// degrees), the same vertices in double precision. Every such polytope is
// convex, so it stays one convex leaf: lowering turns its faces into
// half-spaces. Verified against the STL the installed openscad writes
// (tests/unit/facets_openscad.cpp).
#pragma once

#include "compiler/check/solid_tree.h"
#include "compiler/source/diagnostics.h"

#include <cstddef>
#include <vector>

namespace csgc::facets {

// OpenSCAD clamps $fa and $fs to this before using them (with a warning).
constexpr double kMinAngleOrSize = 0.01;
// A faceted leaf becomes one half-space per face; beyond this a scene is
// refused rather than made slow beyond use (a sphere with $fn = 400 has
// about 80,000 faces).
constexpr size_t kMaxFaces = 100000;

// Calc::get_fragments_from_r: the number of segments of a circle of radius r.
int fragmentsFromRadius(double r, double fn, double fs, double fa);

// OpenSCAD's sin/cos of degrees: exact 0, 1/2, sqrt(1/2), sqrt(3/4) and 1 at
// the angles that have them, so a hexagon's vertices land where people expect.
double sinDegrees(double deg);
double cosDegrees(double deg);

// A convex polytope as its vertices and its faces, each face's vertex indices
// counter-clockwise seen from outside (its right-hand normal points out).
struct Polytope {
  std::vector<check::Vec3> points;
  std::vector<std::vector<int>> faces;
};

// The fragment count OpenSCAD uses for a sphere or cylinder leaf.
int leafFragments(const check::Solid &solid);
// How many faces the leaf's polytope has, without building it.
size_t leafFaceCount(const check::Solid &solid);

Polytope sphere(double r, int fragments);
Polytope cylinder(double h, double r1, double r2, bool center, int fragments);
// The polytope of a Sphere or Cylinder solid, from its own $fn/$fa/$fs.
Polytope tessellate(const check::Solid &solid);

// Whether a solid is one that this mode replaces by its polytope.
inline bool isFaceted(check::SolidKind kind) {
  return kind == check::SolidKind::Sphere || kind == check::SolidKind::Cylinder;
}

// The pass that runs between check and lower in this mode: an error for a
// leaf whose polytope would exceed kMaxFaces, and OpenSCAD's warning where
// $fa or $fs is clamped.
void checkFacets(const check::CheckedScene &scene, DiagnosticSink &diags);

} // namespace csgc::facets
