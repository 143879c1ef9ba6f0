// interpreter.h: the reference evaluator of a scene's ray-distance function.
//
// It walks the scene IR's node array (children first) with the shared
// kernels, keeping one span list per node. Instantiated for float and double
// (what the backends serve) and long double, the high-precision reference
// that error figures and tests compare against. Parameters are converted to
// T once, here, exactly as the JIT converts them to constants.
#pragma once

#include "compiler/ir/scene_ir.h"
#include "runtime/kernels/kernels.h"

#include <cstdint>
#include <vector>

namespace csgc {

template <class T> struct RayHit {
  T t;
  T normal[3]; // outward unit normal of the solid at the crossing
  int leaf;    // -1 on a miss
  bool entering;
};

template <class T> class Interpreter {
public:
  explicit Interpreter(const ir::Scene &scene);

  // The smallest crossing t >= tmin (kernels::firstCrossing); +inf if none.
  T phi(const T o[3], const T d[3], T tmin) const;
  // The same crossing with its normal and leaf; t = inf, leaf = -1 on a miss.
  RayHit<T> hit(const T o[3], const T d[3], T tmin) const;
  // Every crossing t >= tmin in ascending order (replaces out's contents).
  void crossings(const T o[3], const T d[3], T tmin, std::vector<RayHit<T>> &out) const;
  // The root's regularized spans over the whole line (t in R).
  std::vector<kernels::Span<T>> spans(const T o[3], const T d[3]) const;
  // Whether p lies in the closed solid, decided along a fixed line through p
  // with the same regularization as rays; `leaves` receives the ids of the
  // leaves whose own solid holds p.
  bool inside(const T p[3], std::vector<int> *leaves = nullptr) const;

  T extent() const { return extent_; }
  int leafCount() const { return static_cast<int>(leaves_.size()); }
  int maxCrossings() const { return 2 * rootCap(); }

private:
  struct PartT {
    ir::PartKind kind;
    T a[3], b[3], s;
  };
  struct LeafT {
    int firstPart, partCount;
    bool mapped;
    T m[3][4]; // leafFromWorld
  };
  struct NodeT {
    ir::NodeKind kind;
    int leaf;
    int childBegin, childEnd; // range in children_
    T lo[3], hi[3];
    int offset; // of its spans in the scratch buffer
  };

  int rootCap() const { return root_ < 0 ? 0 : nodeCap_[root_]; }
  // Evaluates every node into `buf` and returns the root's span count; its
  // spans start at buf + nodes_[root_].offset.
  int32_t evaluate(const T o[3], const T d[3], kernels::Span<T> *buf, int32_t *counts) const;
  // One leaf's span along the line (false when the line misses it).
  bool leafSpan(const LeafT &leaf, const T o[3], const T d[3], kernels::Span<T> &s) const;
  // The outward normal at o + t d of the part that made an end with `tag`.
  void normalAt(int32_t tag, const T o[3], const T d[3], T t, T n[3]) const;

  std::vector<PartT> parts_; // by global part index
  std::vector<int> partLeaf_;
  std::vector<LeafT> leaves_;
  std::vector<NodeT> nodes_;
  std::vector<int> children_;
  std::vector<int> nodeCap_; // spans a node can produce (capacity of its slot)
  int root_ = -1;
  int scratchSize_ = 0; // node slots plus two fold buffers
  int foldOffset_ = 0;
  int foldCap_ = 0;
  T extent_ = 1;
};

extern template class Interpreter<float>;
extern template class Interpreter<double>;
extern template class Interpreter<long double>;

} // namespace csgc
