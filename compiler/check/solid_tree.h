// solid_tree.h: the checked tree of solids.
//
// The checker evaluates every expression, binds arguments by OpenSCAD's rules,
// applies the defaults and runs every check of LANGUAGE.md. What remains is a
// tree whose leaves are valid convex solids with numeric parameters in their
// own frames, and whose inner nodes are booleans and affine transforms.
// Modifiers are resolved here: '*' and '%' subtrees are gone, '!' makes its
// subtree the whole model (as in OpenSCAD), '#' is ignored.
// Lowering (compiler/lower) turns it into the flat scene IR.
#pragma once

#include "compiler/source/source.h"

#include <array>
#include <memory>
#include <string>
#include <vector>

namespace csgc::check {

using Real = long double; // parameters are kept in extended precision
using Vec3 = std::array<Real, 3>;
// Row-major 3x4 affine map: y = M[:, 0..2] x + M[:, 3].
using Affine = std::array<std::array<Real, 4>, 3>;

enum class SolidKind {
  // OpenSCAD's primitives
  Cube,       // size, center
  Sphere,     // r
  Cylinder,   // h, r1, r2, center
  Polyhedron, // points, faces (validated convex, faces oriented outward)
  // the seed's unbounded primitives
  Plane,            // point, normal (solid on the side the normal points to)
  Cone,             // apex, axis, angle (degrees, in (0, 90))
  InfiniteCylinder, // point, axis, r
  // booleans
  Union,        // also group, render, color and the implicit union of a block
  Intersection,
  Difference,   // first child minus the union of the rest
  // a transform of its children (their implicit union)
  Transform,
};

struct Rgba {
  float r = 0, g = 0, b = 0, a = 1;
};

struct Solid;
using SolidPtr = std::unique_ptr<Solid>;

struct Solid {
  SolidKind kind = SolidKind::Union;
  SourceRange range; // the node's name in the source (where a hit points to)
  std::string nodeName; // as written: "cube", "group", "multmatrix", ...

  // Cube
  Vec3 size{1, 1, 1};
  bool center = false;
  // Sphere: r; Cylinder: h, r1, r2 (center above); InfiniteCylinder: r
  Real r = 1, h = 1, r1 = 1, r2 = 1;
  // Plane: point, normal; Cone: apex (=point), axis (=normal), angleDeg;
  // InfiniteCylinder: point, axis (=normal)
  Vec3 point{0, 0, 0};
  Vec3 normal{0, 0, 1};
  Real angleDeg = 0;
  // Polyhedron: points and faces with indices, every face wound so that its
  // normal (right-hand rule) points out of the solid; degenerate faces removed.
  std::vector<Vec3> points;
  std::vector<std::vector<int>> faces;

  // OpenSCAD's facet settings ($fn, $fa, $fs) in effect at this node: the
  // geometry is exact and ignores them; kept for tools that mimic OpenSCAD.
  Real fn = 0, fa = 12, fs = 2;

  // Transform: worldFromChild (as multmatrix/translate/... give it)
  Affine matrix{{{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}}};

  // The colour of this subtree, from the nearest enclosing color() node.
  bool hasColor = false;
  Rgba color;

  std::vector<SolidPtr> children;
};

struct CheckedScene {
  SourcePtr source;
  SolidPtr root; // a Union; empty children means an empty solid
};

} // namespace csgc::check
