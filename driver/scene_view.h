// scene_view.h: what the renderer may know of a scene, taken from the IR.
// The renderer sees plain data only (colours, the finite part, anchors).
#pragma once

#include "compiler/ir/scene_ir.h"
#include "render/renderer.h"

namespace csgc::driver {

inline render::SceneView sceneView(const ir::Scene &scene, const csgc_scene &table) {
  render::SceneView view;
  view.scene = &table;
  ir::Box finite;
  for (const ir::Leaf &leaf : scene.leaves) {
    view.leafColors.push_back(render::Rgba{leaf.color.r, leaf.color.g, leaf.color.b, leaf.color.a});
    view.leafHasColor.push_back(leaf.hasColor);
    if (leaf.unbounded)
      view.anchors.push_back({double(leaf.anchor[0]), double(leaf.anchor[1]), double(leaf.anchor[2])});
    else
      finite.include(leaf.bounds);
  }
  // A bounded root (e.g. a cone cut by a box) frames tighter than its leaves.
  if (scene.bounds.bounded())
    finite = scene.bounds;
  for (int i = 0; i < 3; ++i) {
    view.boundsLo[i] = double(finite.lo[i]);
    view.boundsHi[i] = double(finite.hi[i]);
  }
  return view;
}

} // namespace csgc::driver
