// lower.h: from the checked tree of solids to the flat scene IR.
//
// Transforms are pushed down to the leaves and folded where exact; unions are
// flattened; empty solids are propagated; every node gets its conservative
// box and its static span bound.
#pragma once

#include "compiler/check/solid_tree.h"
#include "compiler/ir/scene_ir.h"

namespace csgc {

struct LowerOptions {
  // Spheres and cylinders become OpenSCAD's polytopes (compiler/lower/facets.h)
  // instead of exact quadrics.
  bool openscadFacets = false;
};

ir::Scene lowerScene(const check::CheckedScene &checked, const LowerOptions &options = {});
// The same, consuming the tree: each subtree is freed once lowered, so that
// the scene's allocations reuse its memory (a large scene's peak).
ir::Scene lowerScene(check::CheckedScene &&checked, const LowerOptions &options = {});

} // namespace csgc
