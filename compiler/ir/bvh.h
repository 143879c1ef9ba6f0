// bvh.h: binned-SAH bounding-volume hierarchies over a union's children.
//
// A union of N children costs O(N) per ray if every child box is tested; a
// BVH over the children's boxes lets a backend visit only the children whose
// boxes the line meets, nearest first. The hierarchy lives in the IR
// (ir::Node::bvh, ir::Node::bvhItems) so that every backend reads the same
// one; lowering builds it after flattening.
//
// Children that are boxes turned the same way (OpenSCAD's Menger sponge is
// 220 bars under one rotation) have world boxes far larger than themselves,
// all overlapping. Such a union gets its BVH in the bars' frame: an
// orthonormal R from one child's face normals, each child bounded there
// (Node::bvhFrame) when that cuts the children's
// total box area below 0.7 of their world boxes'. A backend maps the line
// into the frame once per union (o' = R o, d' = R d: the same t) and widens
// the boxes by a bound on that mapping's rounding. BvhNode::box stays the
// world box of the same tree, for backends that test world boxes.
#pragma once

#include "compiler/ir/scene_ir.h"

#include <vector>

namespace csgc::ir {

// Unions with fewer children keep the plain fold: a BVH does not pay off.
constexpr int kBvhMinChildren = 8;
// A node of at most this many children is a leaf.
constexpr int kBvhLeafItems = 4;
// A leaf never holds more than this many: up to it, a node stays a leaf when
// no split lowers the SAH cost.
constexpr int kBvhMaxLeafItems = 4 * kBvhLeafItems;

// The hierarchy over `boxes` (all bounded and non-empty): nodes with bvh[0]
// the root, and `items`, the box indices in leaf order.
void buildBvh(const std::vector<Box> &boxes, std::vector<BvhNode> &bvh, std::vector<int> &items);

// The binary hierarchy `bvh` collapsed to wide nodes (WideBvhNode): a node
// takes the place of its binary node and, while it has room, opens the child
// of largest box area (by `nodeBoxes`, per binary node) into that child's
// children; a binary leaf opens into its items when they all fit, and one
// with more items than a wide node holds becomes a node of nodes of them.
// Returns the wide hierarchy's number of levels. The boxes are set from
// `itemBoxes` (by item, in leaf order).
int collapseBvh(const std::vector<BvhNode> &bvh, const std::vector<Box> &nodeBoxes, const std::vector<Box> &itemBoxes,
                std::vector<WideBvhNode> &wide);
// The boxes of `wide`'s nodes over items boxed by `itemBoxes`.
std::vector<Box> wideBoxes(const std::vector<WideBvhNode> &wide, const std::vector<Box> &itemBoxes);

// Builds the BVH of every union node with at least `minChildren` children
// whose boxes are all bounded (a half-space child would make every box
// infinite); other nodes are left without one. Clears stale hierarchies.
void buildBvhs(Scene &scene, int minChildren = kBvhMinChildren);

} // namespace csgc::ir
