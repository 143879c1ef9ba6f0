// scene_view.h: what the renderer may know of a scene, taken from the IR.
// The renderer sees plain data only (colours, the finite part, anchors).
#pragma once

#include "compiler/ir/scene_ir.h"
#include "render/renderer.h"

#include <cmath>
#include <vector>

namespace csgc::driver {

inline render::SceneView sceneView(const ir::Scene &scene, const csgc_scene &table) {
  render::SceneView view;
  view.scene = &table;
  // The finite part: every bounded node whose parent is unbounded (a cone
  // cut by two planes is finite even though its leaves are not), and the
  // anchors of unbounded leaves that no bounded node contains.
  std::vector<int> parent(scene.nodes.size(), -1);
  for (size_t i = 0; i < scene.nodes.size(); ++i)
    for (int c : scene.nodes[i].children)
      parent[c] = static_cast<int>(i);
  std::vector<char> insideBounded(scene.nodes.size(), 0);
  ir::Box finite;
  for (int i = static_cast<int>(scene.nodes.size()) - 1; i >= 0; --i) {
    const ir::Node &n = scene.nodes[i];
    bool covered = parent[i] >= 0 && insideBounded[parent[i]];
    bool bounded = !n.bounds.empty() && n.bounds.bounded();
    insideBounded[i] = covered || bounded;
    if (bounded && !covered)
      finite.include(n.bounds);
    if (n.kind == ir::NodeKind::Leaf && !insideBounded[i] && scene.leaves[n.leaf].unbounded) {
      const ir::Vec3 &a = scene.leaves[n.leaf].anchor;
      view.anchors.push_back({double(a[0]), double(a[1]), double(a[2])});
    }
  }
  for (const ir::Leaf &leaf : scene.leaves) {
    view.leafColors.push_back(render::Rgba{leaf.color.r, leaf.color.g, leaf.color.b, leaf.color.a});
    view.leafHasColor.push_back(leaf.hasColor);
  }
  for (int i = 0; i < 3; ++i) {
    view.boundsLo[i] = double(finite.lo[i]);
    view.boundsHi[i] = double(finite.hi[i]);
  }
  // Tile culling: the children of a root union when they are few and all
  // bounded (the gaps between objects then show background without
  // tracing), else the root's box; rounded outwards to double.
  auto outward = [](const ir::Box &b) {
    render::SceneView::Box out;
    for (int k = 0; k < 3; ++k) {
      double lo = double(b.lo[k]), hi = double(b.hi[k]);
      if (ir::Real(lo) > b.lo[k]) lo = std::nextafter(lo, -INFINITY);
      if (ir::Real(hi) < b.hi[k]) hi = std::nextafter(hi, INFINITY);
      out.lo[k] = lo;
      out.hi[k] = hi;
    }
    return out;
  };
  constexpr size_t kMaxCullBoxes = 16;
  if (scene.root >= 0 && scene.nodes[scene.root].bounds.bounded()) {
    const ir::Node &root = scene.nodes[scene.root];
    bool split = root.kind == ir::NodeKind::Union && root.children.size() <= kMaxCullBoxes;
    for (int c : root.children)
      split = split && (scene.nodes[c].bounds.empty() || scene.nodes[c].bounds.bounded());
    if (split) {
      for (int c : root.children)
        if (!scene.nodes[c].bounds.empty())
          view.cullBoxes.push_back(outward(scene.nodes[c].bounds));
    } else {
      view.cullBoxes.push_back(outward(root.bounds));
    }
  }
  return view;
}

} // namespace csgc::driver
