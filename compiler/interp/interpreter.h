// interpreter.h: the reference evaluator of a scene's ray-distance function.
//
// It walks the scene IR's node array (children first) with the shared
// kernels, keeping one span list per node. Instantiated for float and double
// (what the backends serve) and long double, the high-precision reference
// that error figures and tests compare against. Parameters are converted to
// T once, here, exactly as the JIT converts them to constants.
#pragma once

#include "compiler/ir/scene_ir.h"
#include "runtime/kernels/bvh.h"
#include "runtime/kernels/kernels.h"

#include <array>
#include <cstdint>
#include <limits>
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
    T sinA; // cones only: sin(half-angle), rounded from long double (kernels::coneSin)
    bool pairNext; // a half-space whose next part is the opposite half-space (a slab)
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
    T box[6]; // lo, then hi (rounded outward)
    int offset; // of its spans in the scratch buffer
    int bvhRoot = -1; // in bvh_, for a union evaluated through its BVH
    int bvhDepth = 0; // its levels
    int frame = -1;   // in frames_: its BVH's boxes are in that frame
    T bvhBox[6];      // the BVH root's box (in the frame, if any)
  };
  // A BVH frame (ir::Node::bvhFrame) in T, its entries' magnitudes, and the
  // union's world box as centre c and |half extents|_1 h1 (rounded up).
  struct FrameT {
    T r[3][3], abs[3][3];
    T c[3], h1;
  };
  // A node of a union's wide BVH (ir::WideBvhNode): its children's boxes
  // (rounded outward; empty past count) and the children, >= 0 a node in
  // bvh_, < 0 the item -child - 1 in items_.
  struct BvhNodeT {
    kernels::WideBoxes<T, ir::kWideBvhArity> boxes;
    int32_t child[ir::kWideBvhArity];
    int count;
  };
  struct Line {
    const T *o, *d;
    const T *inv; // 1 / d per axis
    const kernels::LineBoxes<T> *boxes; // the box tests
    kernels::Span<T> *buf;
    int32_t *counts;
    bool firstOnly; // only the root's first crossing >= tmin is wanted
    T tmin;
    // BVH children whose boxes lie wholly outside [wlo, whi] are skipped:
    // the booleans act point by point along the line, so the spans inside
    // the window stay exact (up to the tolerance at its ends).
    T wlo, whi;
  };

  int rootCap() const { return root_ < 0 ? 0 : nodeCap_[root_]; }
  // Evaluates every node into `buf` and returns the root's span count; its
  // spans start at buf + nodes_[root_].offset.
  // With firstOnly, the root's spans may be cut short past its first
  // crossing >= tmin (that crossing is exact).
  int32_t evaluate(const T o[3], const T d[3], kernels::Span<T> *buf, int32_t *counts,
                   bool firstOnly = false, T tmin = 0, T wlo = -kInf, T whi = kInf) const;
  static constexpr T kInf = std::numeric_limits<T>::infinity();
  // The root's first crossing >= tmin (inf and tag -1 when none), through a
  // window first where the scene has BVH unions below its root.
  T firstCrossing(const T o[3], const T d[3], T tmin, int32_t &tag, int32_t &entering) const;
  // One node's spans into its slot, its children already evaluated (or
  // evaluated here, for a union with a BVH).
  void evalNode(int i, const Line &line) const;
  // Node c's whole subtree, for a union that reached c through its BVH.
  void evalSubtree(int c, const Line &line) const;
  // A union through its BVH: visit the children whose boxes the line meets,
  // nearest first, and merge their spans.
  int32_t evalBvhUnion(int i, const Line &line, kernels::Span<T> *out) const;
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
  std::vector<BvhNodeT> bvh_;  // every BVH union's nodes
  // A BVH leaf's child, all a traversal reads of it in one record: its node,
  // and for an unmapped leaf that is one sphere (a union of balls) the
  // sphere itself.
  struct ItemT {
    int node;
    int spherePart = -1; // the sphere's global part index, or -1
    T sphere[4];         // centre, radius
  };
  std::vector<ItemT> items_; // by BVH leaf
  std::vector<FrameT> frames_;
  std::vector<char> deferred_; // a child of a BVH union: evaluated by its parent
  // The nodes each evaluation step runs, in order: owned_[ownedBegin_[0],
  // ownedBegin_[1]) at the top level, owned_[ownedBegin_[c + 1],
  // ownedBegin_[c + 2]) before the deferred node c.
  std::vector<int> owned_;
  std::vector<int> ownedBegin_;
  int root_ = -1;
  bool windowed_ = false; // firstCrossing looks through a window first
  int spineLeaf_ = -1;    // a leaf whose span holds every crossing of the root
  int scratchSize_ = 0; // node slots plus two fold buffers
  int foldOffset_ = 0;
  int foldCap_ = 0;
  T extent_ = 1;
};

extern template class Interpreter<float>;
extern template class Interpreter<double>;
extern template class Interpreter<long double>;

} // namespace csgc
