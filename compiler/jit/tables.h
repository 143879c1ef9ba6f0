// tables.h: which unions the code generator emits as tables, and the tables.
//
// A union with a BVH whose children are many plain leaves of one kind
// (spheres, or leaves of half-spaces only, none mapped; or, from 64
// children, those and "rounds", a cylinder or cone nappe cut by
// half-spaces, mixed, mapped or not) becomes constant data
// (runtime/kernels/table_union.h) walked by one kernel, instead of unrolled
// code: its code and compile time stay the same whatever the number of
// children. Object files carry the data; the JIT builds it once per
// precision and keeps it in its own memory, which its modules name
// (SceneTables, tableSymbol). No LLVM header here (the driver asks how many
// leaves are unrolled).
#pragma once

#include "compiler/ir/scene_ir.h"
#include "compiler/jit/jit.h"
#include "runtime/kernels/table_union.h"

#include <cstddef>
#include <memory>
#include <new>
#include <string>
#include <vector>

namespace csgc::jit {

// Which unions become tables, by their number of children (chosen by
// measurement): for the scalar entry points every union with a BVH (8
// children or more), whose pruned walk beats the unrolled one at every
// size; the packet entry points walk the BVH unrolled (box tests over all
// lanes at once, faster below 64 children) and run the scalar evaluation
// per lane once a union of kPacketTableMinItems or more is a table, so
// their code too stays bounded.
constexpr size_t kTableMinItems = 8;
constexpr size_t kPacketTableMinItems = 64;
// A union whose children are plain leaves of several kinds (a mixed table)
// becomes one from 64 children: below that its unrolled code compiles in
// seconds and ran 0.90-1.12x the table's rate (12 and 32 rods), so the
// small unions stay as they were.
constexpr size_t kMixedTableMinItems = 64;

// kernels::kTableSpheres, kTablePolys or kTableMixed when node `index` is
// emitted as a table, else -1.
int tableKind(const ir::Scene &scene, int index);

// Arrays on whole cache lines (as the code generator's constants are), so
// that a node's boxes load as whole lines wherever the tables live.
template <class U> struct CacheLineAllocator {
  using value_type = U;
  static constexpr std::align_val_t kAlign{64};
  CacheLineAllocator() = default;
  template <class V> CacheLineAllocator(const CacheLineAllocator<V> &) {}
  U *allocate(size_t n) { return static_cast<U *>(::operator new(n * sizeof(U), kAlign)); }
  void deallocate(U *p, size_t) { ::operator delete(p, kAlign); }
  template <class V> bool operator==(const CacheLineAllocator<V> &) const { return true; }
  template <class V> bool operator!=(const CacheLineAllocator<V> &) const { return false; }
};
template <class U> using TableArray = std::vector<U, CacheLineAllocator<U>>;

template <class T> struct TableData {
  int32_t kind = kernels::kTableSpheres;
  TableArray<kernels::TableNode<T>> nodes;
  TableArray<kernels::TableSphere<T>> spheres; // kind kTableSpheres
  TableArray<kernels::TablePoly> polys;        // kinds kTablePolys and kTableMixed
  TableArray<kernels::TablePart<T>> parts;
  TableArray<kernels::TableAxis<T>> axes; // kind kTableMixed: one per part (TablePartKind)
  TableArray<kernels::TableMap<T>> maps;  // kind kTableMixed: its mapped children's frames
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

// Every table of a scene in T, by node (null where the node is no table):
// what the JIT builds once per precision and keeps in its own memory for all
// the modules it compiles (CodegenOptions::tablesF32, externalTables).
template <class T> using SceneTables = std::vector<std::unique_ptr<const TableData<T>>>;
template <class T> SceneTables<T> buildTables(const ir::Scene &scene);

// The symbol of array `field` (".nodes", ".items", ".parts", ".axes", ".maps") of node
// `node`'s table in a module of entry points named <prefix>_..._<f32|f64>.
std::string tableSymbol(const std::string &prefix, size_t node, bool f32, const char *field);

} // namespace csgc::jit
