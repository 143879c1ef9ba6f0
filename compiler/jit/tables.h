// tables.h: which unions the code generator emits as tables, and the tables.
//
// A union with a BVH whose children are many plain leaves of one kind
// (spheres, or leaves of half-spaces only, none mapped) becomes constant data
// (runtime/kernels/table_union.h) walked by one kernel, instead of unrolled
// code: its code and compile time stay the same whatever the number of
// children. No LLVM header here (the driver asks how many leaves are
// unrolled).
#pragma once

#include "compiler/ir/scene_ir.h"
#include "compiler/jit/jit.h"
#include "runtime/kernels/table_union.h"

#include <cstddef>
#include <vector>

namespace csgc::jit {

// Which unions become tables, by their number of children (chosen by
// measurement, README "Large scenes"): for the scalar entry points every
// union with a BVH (8 children or more), whose pruned walk beats the
// unrolled one at every size; the packet entry points walk the BVH unrolled
// (box tests over all lanes at once, faster below 64 children) and run the
// scalar evaluation per lane once a union of kPacketTableMinItems or more is
// a table, so their code too stays bounded.
constexpr size_t kTableMinItems = 8;
constexpr size_t kPacketTableMinItems = 64;

// kernels::kTableSpheres or kTablePolys when node `index` is emitted as a
// table, else -1.
int tableKind(const ir::Scene &scene, int index);

template <class T> struct TableData {
  int32_t kind = kernels::kTableSpheres;
  std::vector<kernels::TableNode<T>> nodes;
  std::vector<kernels::TableSphere<T>> spheres; // kind kTableSpheres
  std::vector<kernels::TablePoly> polys;        // kind kTablePolys
  std::vector<kernels::TablePart<T>> parts;
  bool framed = false;
  kernels::TableFrame<T> frame{};
  T box[6]; // the BVH root's box
  int32_t depth = 0, firstPart = 0;
  size_t scratchBytes() const {
    return kernels::tableScratchBytes<T>(int32_t(nodes.size()), int32_t(spheres.size() + polys.size()), depth);
  }
};

// The tables of node `index` (tableKind(scene, index) >= 0), in T.
template <class T> TableData<T> buildTable(const ir::Scene &scene, int index);

} // namespace csgc::jit
