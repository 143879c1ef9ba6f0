// bvh.h: binned-SAH bounding-volume hierarchies over a union's children.
//
// A union of N children costs O(N) per ray if every child box is tested; a
// BVH over the children's boxes lets a backend visit only the children whose
// boxes the line meets, nearest first. The hierarchy lives in the IR
// (ir::Node::bvh, ir::Node::bvhItems) so that every backend reads the same
// one; lowering builds it after flattening.
#pragma once

#include "compiler/ir/scene_ir.h"

#include <vector>

namespace csgc::ir {

// Unions with fewer children keep the plain fold: a BVH does not pay off.
constexpr int kBvhMinChildren = 8;
// A BVH leaf holds at most this many children.
constexpr int kBvhMaxLeafItems = 4;

// The hierarchy over `boxes` (all bounded and non-empty): nodes with bvh[0]
// the root, and `items`, the box indices in leaf order.
void buildBvh(const std::vector<Box> &boxes, std::vector<BvhNode> &bvh, std::vector<int> &items);

// Builds the BVH of every union node with at least `minChildren` children
// whose boxes are all bounded (a half-space child would make every box
// infinite); other nodes are left without one. Clears stale hierarchies.
void buildBvhs(Scene &scene, int minChildren = kBvhMinChildren);

} // namespace csgc::ir
