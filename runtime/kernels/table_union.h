// table_union.h: a large union of convex leaves evaluated from tables.
//
// Same rules as kernels.h (header-only, IEEE semantics; the caller hands in
// the scratch, and only tableFirst() may take more from the heap, for lines
// that meet unusually many children). The JIT emits a
// large union whose children are all plain leaves of one kind (TableKind:
// spheres, leaves of half-spaces only, or any of those and cylinders and
// frusta mixed) as constant tables (a BVH over the children and
// one record per child) and calls tableUnion() on them, so the generated code
// and its compile time do not grow with the union. The walk is the
// interpreter's (Interpreter::evalBvhUnion): nearest box first; where only the
// scene's first crossing is asked for (phi, hit) and the union is the root,
// children are merged as they come and a box entered after the crossing
// found so far (by more than twice the tolerance) is put aside, looked at
// again only if the crossing moves past it.
#pragma once

#include "runtime/kernels/kernels_isa.h"
#include "runtime/kernels/bvh.h"
#include "runtime/kernels/kernels.h"

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>

// The walk's small helpers are lambdas; inline them whatever the compiler
// (GCC, which builds csgc's own copy, otherwise calls them: 3x slower).
#define CSGC_INLINE __attribute__((always_inline))

namespace csgc::kernels::inline CSGC_KERNELS_ISA {

// One node of the union's wide BVH (ir::WideBvhNode): its children's boxes
// side by side (rounded outward; empty past count) and the children, a node
// (>= 0, in the node table) or an item (< 0: -child - 1, in the item table).
constexpr int kTableArity = 4;
template <class T> struct TableNode {
  WideBoxes<T, kTableArity> boxes;
  int32_t child[kTableArity];
  int32_t count, pad[3];
};

// A union child that is one sphere: its centre and radius, and the sphere's
// part index relative to TableUnion::firstPart.
template <class T> struct TableSphere {
  T c[3], r;
  int32_t part;
};

// A union child made of half-spaces {x : a.x <= s} (kTablePolys), or any
// child of a mixed table (kTableMixed): its parts [part, part + count) in
// the part table (relative to firstPart), a curved one first.
struct TablePoly {
  int32_t part, count;
};

// One part of a table's leaves, indexed by part - firstPart: a half-space's
// normal a and offset s (pairNext: the next part is the opposite half-space,
// a slab whose dot products are formed once), or a sphere's centre a and
// radius s; and its leaf id (for normals).
template <class T> struct TablePart {
  T a[3], s;
  int32_t leaf, pairNext;
};

// The frame the BVH is built in (ir::BvhFrame): y = R x, |R|, and the
// union's world box as centre c and |half extents|_1 h1 (rounded up).
template <class T> struct TableFrame {
  T r[3][3], abs[3][3];
  T c[3], h1;
};

// Spheres; leaves of half-spaces (cubes, polyhedra); or "mixed": leaves of
// either kind and "rounds", one curved part, an infinite cylinder or a
// cone's nappe, then half-spaces (OpenSCAD's cylinder and its frustum), in
// one table, each child's kind read from its first part's record.
enum TableKind : int32_t { kTableSpheres = 0, kTablePolys = 1, kTableMixed = 2 };

// Of a mixed table's parts (kTableMixed), by part index relative to
// firstPart: which kind of part it is, and a curved part's axis b and, for
// a cone, sin of the half-angle (its TablePart's a is the axis point, the
// apex or the centre, s the radius or the cosine), as the interpreter
// rounds them.
enum TablePartKind : int32_t { kPartHalfSpace = 0, kPartCylinder = 1, kPartCone = 2, kPartSphere = 3 };
template <class T> struct TableAxis {
  T b[3], sinA;
  int32_t kind; // TablePartKind
  int32_t map;  // the part's leaf's frame in TableUnion::maps; -1: the world
};

// A mixed table child's frame (a leaf with its transform kept, such as a
// scaled ball): leafFromWorld, as the interpreter rounds it; its parts are
// in that frame, t stays the world line's parameter.
template <class T> struct TableMap {
  T m[3][4];
};

template <class T> struct TableUnion {
  const TableNode<T> *nodes;
  const void *items; // TableSphere<T> or TablePoly, by BVH leaf
  const TablePart<T> *parts;
  const TableFrame<T> *frame; // null: the boxes are world boxes
  const T *box;               // the BVH root's box: lo, then hi
  int32_t kind, nodeCount, itemCount, depth;
  int32_t firstPart, partCount;
  const TableAxis<T> *axes; // kTableMixed: one per part; else null
  const TableMap<T> *maps;  // kTableMixed: the frames TableAxis::map names
};

namespace detail {
// The line o + t d in a mapped child's frame, as the interpreter's leafSpan
// maps it.
template <class T> inline void mapLine(const TableMap<T> &f, const T o[3], const T d[3], T lo[3], T ld[3]) {
  for (int i = 0; i < 3; ++i) {
    lo[i] = f.m[i][0] * o[0] + f.m[i][1] * o[1] + f.m[i][2] * o[2] + f.m[i][3];
    ld[i] = f.m[i][0] * d[0] + f.m[i][1] * d[1] + f.m[i][2] * d[2];
  }
}
} // namespace detail

template <class T> struct TableEntry {
  int32_t node; // >= 0: a BVH node; < 0: item -node - 1, put aside
  T tNear;
};

// The traversal stack of a wide BVH of `depth` levels: arity - 1 entries per
// level, plus the root's and one taken back from those put aside.
constexpr size_t tableStackEntries(int32_t depth) { return size_t(kTableArity - 1) * size_t(depth) + 2; }

// Scratch for tableUnion(): two span lists of itemCount spans, the traversal
// stack and the list of entries put aside (every node and item at most
// once).
template <class T> constexpr size_t tableScratchBytes(int32_t nodeCount, int32_t itemCount, int32_t depth) {
  return 2 * sizeof(Span<T>) * size_t(itemCount > 0 ? itemCount : 1) +
         sizeof(TableEntry<T>) * (tableStackEntries(depth) + size_t(nodeCount) + size_t(itemCount));
}

namespace detail {

// Parts [first, end) of a child, all half-spaces, into its span s, as the
// interpreter's leafSpan adds them; false when the line misses one.
template <class T>
[[gnu::always_inline]] inline bool addHalfSpaces(const TableUnion<T> &u, int32_t first, int32_t end, const T o[3],
                                                 const T d[3], Span<T> &s) {
  for (int32_t k = first; k < end; ++k) {
    const TablePart<T> &p = u.parts[k];
    const int32_t tag = 2 * (u.firstPart + k);
    T t0, t1;
    if (p.pairNext) {
      const T nd = p.a[0] * d[0] + p.a[1] * d[1] + p.a[2] * d[2];
      const T no = p.a[0] * o[0] + p.a[1] * o[1] + p.a[2] * o[2];
      if (!halfSpaceFrom(nd, p.s - no, t0, t1))
        return false;
      convexAdd(s, t0, t1, tag);
      if (!halfSpaceFrom(-nd, u.parts[k + 1].s + no, t0, t1))
        return false;
      convexAdd(s, t0, t1, tag + 2);
      ++k;
      continue;
    }
    if (!halfSpaceInterval(o, d, p.a[0], p.a[1], p.a[2], p.s, t0, t1))
      return false;
    convexAdd(s, t0, t1, tag);
  }
  return true;
}

// The span of a child made of half-spaces, as the interpreter's leafSpan
// forms it; false when the line misses it.
template <class T>
[[gnu::always_inline]] inline bool polySpan(const TableUnion<T> &u, const TablePoly &item, const T o[3], const T d[3], T extent,
                     Span<T> &s) {
  convexBegin(s);
  if (!addHalfSpaces(u, item.part, item.part + item.count, o, d, s))
    return false;
  return convexEnd(s, extent);
}

// The span of a child of a mixed table (a ball, half-spaces, or a curved
// part then half-spaces, by its first part's kind), as the interpreter's
// leafSpan forms it; false when the line misses it.
template <class T>
[[gnu::always_inline]] inline bool mixedSpan(const TableUnion<T> &u, const TablePoly &item, const T *o,
                                             const T *d, T extent, Span<T> &s) {
  const TablePart<T> &c = u.parts[item.part];
  const TableAxis<T> &x = u.axes[item.part];
  T lo[3], ld[3];
  if (x.map >= 0) { // into the child's frame
    mapLine(u.maps[x.map], o, d, lo, ld);
    o = lo;
    d = ld;
  }
  if (x.kind == kPartHalfSpace)
    return polySpan(u, item, o, d, extent, s);
  T t0, t1;
  convexBegin(s);
  const bool met =
      x.kind == kPartSphere ? sphereInterval(o, d, c.a[0], c.a[1], c.a[2], c.s, t0, t1)
      : x.kind == kPartCone ? coneInterval(o, d, c.a[0], c.a[1], c.a[2], x.b[0], x.b[1], x.b[2], c.s, x.sinA, t0, t1)
                            : cylinderInterval(o, d, c.a[0], c.a[1], c.a[2], x.b[0], x.b[1], x.b[2], c.s, t0, t1);
  if (!met)
    return false;
  convexAdd(s, t0, t1, 2 * (u.firstPart + item.part));
  if (!addHalfSpaces(u, item.part + 1, item.part + item.count, o, d, s))
    return false;
  return convexEnd(s, extent);
}

template <class T>
[[gnu::always_inline]] inline bool sphereSpan(const TableUnion<T> &u, const TableSphere<T> &item, const T o[3], const T d[3], T extent,
                       Span<T> &s) {
  T t0, t1;
  convexBegin(s);
  if (!sphereInterval(o, d, item.c[0], item.c[1], item.c[2], item.r, t0, t1))
    return false;
  convexAdd(s, t0, t1, 2 * (u.firstPart + item.part));
  return convexEnd(s, extent);
}

// The union of the n spans a walk gathered unmerged (reordered in place),
// into out (room for n): sorted by start, merged in one regularizing pass.
template <class T> int32_t mergeGathered(Span<T> *s, int32_t n, Span<T> *out, T extent) {
  std::sort(s, s + n, [](const Span<T> &x, const Span<T> &y) {
    return x.t0 < y.t0 || (x.t0 == y.t0 && x.tag0 < y.tag0);
  });
  return spanUnion<T>(s, n, nullptr, 0, out, extent);
}

} // namespace detail

// Where a walk keeps the spans it merges or gathers (acc and tmp, room for
// spanCap each) and the entries it puts aside (room for asideCap). grow()
// moves them to the heap with room for the most any walk needs (itemCount
// spans; every node and item put aside once); false when there is no memory.
template <class T> struct TableBuffers {
  Span<T> *acc, *tmp;
  int32_t spanCap;
  TableEntry<T> *aside;
  int32_t asideCap;
  void *heap = nullptr;

  TableBuffers(Span<T> *a, Span<T> *t, int32_t sc, TableEntry<T> *e, int32_t ec)
      : acc(a), tmp(t), spanCap(sc), aside(e), asideCap(ec) {}
  TableBuffers(const TableBuffers &) = delete;
  ~TableBuffers() { std::free(heap); }

  bool grow(const TableUnion<T> &u, int32_t accN, int32_t asideN) {
    const int32_t spans = u.itemCount > 0 ? u.itemCount : 1, entries = u.nodeCount + u.itemCount;
    if (spanCap >= spans && asideCap >= entries)
      return false; // already as large as a walk can need
    void *mem = std::malloc(2 * sizeof(Span<T>) * size_t(spans) + sizeof(TableEntry<T>) * size_t(entries));
    if (!mem)
      return false;
    Span<T> *a = static_cast<Span<T> *>(mem), *t = a + spans;
    TableEntry<T> *e = reinterpret_cast<TableEntry<T> *>(t + spans);
    std::copy(acc, acc + accN, a);
    std::copy(aside, aside + asideN, e);
    std::free(heap);
    heap = mem;
    acc = a, tmp = t, spanCap = spans, aside = e, asideCap = entries;
    return true;
  }
};

// The walk over a union's tables: the hit children's spans merged into
// b.acc (firstOnly, pruned by the first crossing at or after tmin) or
// gathered there unmerged, accN of them; children wholly outside
// [wlo, whi] are skipped. stack: room for tableStackEntries(depth). False
// when b could not grow.
template <class T, int32_t Kind>
bool tableWalk(const TableUnion<T> &u, const T o[3], const T d[3], T tmin, bool firstOnly, T wlo, T whi, T extent,
               TableEntry<T> *stack, TableBuffers<T> &b, int32_t &accN) {
  using Entry = TableEntry<T>;
  const T inf = std::numeric_limits<T>::infinity();
  int32_t asideN = 0, top = 0;
  accN = 0;
  T best = inf;

  T fo[3], fd[3], finv[3], inv[3], pad[3];
  const T *bo = o, *bd = d;
  if (u.frame) {
    mapLineToFrame(u.frame->r, u.frame->abs, u.frame->c, u.frame->h1, o, d, fo, fd, finv, pad);
    bo = fo;
    bd = fd;
  } else {
    for (int k = 0; k < 3; ++k)
      inv[k] = T(1) / d[k];
  }
  LineBoxes<T> boxes(bo, bd, u.frame ? finv : inv);
  if (u.frame)
    boxes.widen(pad);

  auto pruned = [&](T tNear) CSGC_INLINE { return pastCrossing(best, tNear, extent); };
  auto childSpan = [&](int32_t k, Span<T> &s) CSGC_INLINE {
    if constexpr (Kind == kTableSpheres)
      return detail::sphereSpan(u, static_cast<const TableSphere<T> *>(u.items)[k], o, d, extent, s);
    else if constexpr (Kind == kTablePolys)
      return detail::polySpan(u, static_cast<const TablePoly *>(u.items)[k], o, d, extent, s);
    else
      return detail::mixedSpan(u, static_cast<const TablePoly *>(u.items)[k], o, d, extent, s);
  };
  auto putAside = [&](Entry e) CSGC_INLINE {
    if (asideN == b.asideCap && !b.grow(u, accN, asideN))
      return false;
    b.aside[asideN++] = e;
    return true;
  };
  // firstOnly: merged into acc as they come; else gathered for one merge.
  auto visitItem = [&](int32_t k) CSGC_INLINE {
    Span<T> s;
    if (!childSpan(k, s))
      return true;
    if (accN + 1 > b.spanCap && !b.grow(u, accN, asideN))
      return false;
    if (!firstOnly) {
      b.acc[accN++] = s;
      return true;
    }
    accN = spanUnion<T>(b.acc, accN, &s, 1, b.tmp, extent);
    std::swap(b.acc, b.tmp);
    int32_t tag, entering;
    best = firstCrossing<T>(b.acc, accN, tmin, extent, &tag, &entering);
    return true;
  };

  {
    T tNear, tFar;
    if (u.nodeCount > 0 && boxes.interval(u.box, tNear, tFar) && tFar >= wlo && tNear <= whi)
      stack[top++] = {0, tNear};
  }
  for (;;) {
    if (top == 0) {
      // The nearest entry put aside that is no longer past the crossing.
      int32_t pick = -1;
      for (int32_t k = 0; k < asideN; ++k)
        if (!pruned(b.aside[k].tNear) && (pick < 0 || b.aside[k].tNear < b.aside[pick].tNear))
          pick = k;
      if (pick < 0)
        break;
      stack[top++] = b.aside[pick];
      b.aside[pick] = b.aside[--asideN];
    }
    const Entry e = stack[--top];
    if (firstOnly && pruned(e.tNear)) { // a node or an item past the crossing
      if (!putAside(e))
        return false;
      continue;
    }
    if (e.node < 0) { // an item whose box the line meets
      if (!visitItem(-e.node - 1))
        return false;
      continue;
    }
    // The children whose boxes the line meets in the window, nearest popped
    // first.
    const TableNode<T> &n = u.nodes[e.node];
    T tn[kTableArity], tf[kTableArity];
    const unsigned mask = wideIntervals<T, kTableArity>(boxes, n.boxes, n.count, wlo, whi, tn, tf);
    pushNearestLast<Entry, T, kTableArity>(stack, top, n.child, mask, tn);
  }
  return true;
}

// The union's spans over the line o + t d into out (room for itemCount
// spans), their count returned. firstOnly: only the first crossing at or
// after tmin has to be right (the union is the scene), so children that
// cannot change it are skipped. A window [wlo, whi] narrower than the line
// skips children wholly outside it (windowedFirst). Kind is u.kind.
// scratch: tableScratchBytes(), enough for any walk.
template <class T, int32_t Kind>
int32_t tableUnion(const TableUnion<T> &u, const T o[3], const T d[3], T tmin, bool firstOnly, T wlo, T whi,
                   T extent, Span<T> *out, void *scratch) {
  const int32_t spans = u.itemCount > 0 ? u.itemCount : 1;
  Span<T> *acc = static_cast<Span<T> *>(scratch);
  TableEntry<T> *stack = reinterpret_cast<TableEntry<T> *>(acc + 2 * spans);
  TableBuffers<T> b(acc, acc + spans, spans, stack + tableStackEntries(u.depth), u.nodeCount + u.itemCount);
  int32_t n = 0;
  tableWalk<T, Kind>(u, o, d, tmin, firstOnly, wlo, whi, extent, stack, b, n); // b never needs to grow
  if (firstOnly) {
    std::copy(b.acc, b.acc + n, out);
    return n;
  }
  return detail::mergeGathered(b.acc, n, out, extent);
}

// A scene that is one table union: its first crossing at or after tmin
// (with its tag and direction), found by the pruned walk in the window
// [tmin - 2 tol, inf) (as the interpreter's firstCrossing looks) with small
// buffers in scratch (tableFirstScratchBytes()) that move to the heap only
// when a line meets more than they hold, so any number of children fits.
// NaN (tag -1) only when that memory cannot be had.
constexpr int32_t kTableFirstSpans = 64, kTableFirstAside = 128;
template <class T> constexpr size_t tableFirstScratchBytes(int32_t depth) {
  return 2 * sizeof(Span<T>) * kTableFirstSpans + sizeof(TableEntry<T>) * (tableStackEntries(depth) + kTableFirstAside);
}

template <class T, int32_t Kind>
T tableFirst(const TableUnion<T> &u, const T o[3], const T d[3], T tmin, T extent, int32_t *tag,
             int32_t *entering, void *scratch) {
  Span<T> *acc = static_cast<Span<T> *>(scratch);
  TableEntry<T> *stack = reinterpret_cast<TableEntry<T> *>(acc + 2 * kTableFirstSpans);
  TableBuffers<T> b(acc, acc + kTableFirstSpans, kTableFirstSpans, stack + tableStackEntries(u.depth),
                    kTableFirstAside);
  const T wlo = tmin - 2 * tolerance(tmin, extent);
  int32_t n = 0;
  *tag = -1;
  *entering = 0;
  if (!tableWalk<T, Kind>(u, o, d, tmin, true, wlo, std::numeric_limits<T>::infinity(), extent, stack, b, n))
    return std::numeric_limits<T>::quiet_NaN();
  if (n == 0)
    return std::numeric_limits<T>::infinity();
  return firstCrossing<T>(b.acc, n, tmin, extent, tag, entering);
}

// One crossing as csgc.h lays it out (csgc_crossing_f32, csgc_crossing_f64).
template <class T> struct TableCrossing {
  T t;
  T normal[3];
  int32_t leaf, entering;
};

// A scene that is one table union: its crossings at or after tmin in
// ascending order (the interpreter's list, forEachCrossing), the first `cap`
// of them into out with t and entering set and the crossing's tag in `leaf`
// (the generated code turns tags into normals and leaf ids); returns how many
// there are. Like tableFirst(), it starts in small buffers in scratch
// (tableFirstScratchBytes()) and moves to the heap only for a line that meets
// more children than they hold, so any number of children fits; -1 only when
// that memory cannot be had.
template <class T, int32_t Kind>
int32_t tableCrossings(const TableUnion<T> &u, const T o[3], const T d[3], T tmin, T extent, TableCrossing<T> *out,
                       int32_t cap, void *scratch) {
  const T inf = std::numeric_limits<T>::infinity();
  Span<T> *acc = static_cast<Span<T> *>(scratch);
  TableEntry<T> *stack = reinterpret_cast<TableEntry<T> *>(acc + 2 * kTableFirstSpans);
  TableBuffers<T> b(acc, acc + kTableFirstSpans, kTableFirstSpans, stack + tableStackEntries(u.depth),
                    kTableFirstAside);
  int32_t n = 0;
  if (!tableWalk<T, Kind>(u, o, d, tmin, false, -inf, inf, extent, stack, b, n))
    return -1;
  const int32_t merged = detail::mergeGathered(b.acc, n, b.tmp, extent); // (tmp has acc's room)
  int32_t count = 0;
  forEachCrossing<T>(b.tmp, merged, tmin, extent, [&](T t, int32_t tag, int32_t entering) {
    if (count < cap)
      out[count] = {t > tmin ? t : tmin, {0, 0, 0}, tag, entering};
    ++count;
  });
  return count;
}

// The scene's first crossing at or after tmin, for a scene with a table
// union below its root, as the interpreter's firstCrossing finds it: spans
// wholly before tmin - 2 tol cannot hold or merge into it, nor any outside
// where the root's crossings can be: the span `hull` of the root's spine
// leaf (through first children of differences and intersections; null when
// there is none), widened by twice the tolerance, else the root's box
// [near, far]. A first pass looks only 1/64 of the scene's extent past where
// the crossing may begin and is the answer when it finds a crossing clear of
// that end by twice the tolerance; else a second pass looks up to the end
// (the hull's, or the line's). eval(o, d, spans, tmin, firstOnly, wlo, whi)
// is the scene's evaluation with children outside [wlo, whi] skipped.
template <class T>
using WindowedEval = int32_t (*)(const T *o, const T *d, void *spans, T tmin, int32_t firstOnly, T wlo, T whi);

template <class T>
T windowedFirst(WindowedEval<T> eval, const T o[3], const T d[3], Span<T> *spans, T tmin, T extent,
                const T rootBox[6], const Span<T> *hull, int32_t *tag, int32_t *entering) {
  const T inf = std::numeric_limits<T>::infinity();
  *tag = -1;
  *entering = 0;
  auto pass = [&](T lo, T hi) {
    const int32_t n = eval(o, d, spans, tmin, 1, lo, hi);
    if (n == 0) {
      *tag = -1;
      return inf;
    }
    return firstCrossing<T>(spans, n, tmin, extent, tag, entering);
  };
  T wlo = tmin - 2 * tolerance(tmin, extent);
  T near, far;
  if (hull) {
    near = hull->t0 - 2 * tolerance(hull->t0, extent);
    far = hull->t1 + 2 * tolerance(hull->t1, extent);
  } else {
    const T inv[3] = {T(1) / d[0], T(1) / d[1], T(1) / d[2]};
    const LineBoxes<T> boxes(o, d, inv);
    if (!boxes.interval(rootBox, near, far))
      return inf;
  }
  if (far < wlo)
    return inf;
  wlo = detail::maxOf(wlo, near);
  const T whiAll = hull ? far : inf;
  const T whi = detail::maxOf(near, tmin) + extent / 64;
  if (whi < far) {
    const T t = pass(wlo, whi);
    if (t < whi - 2 * tolerance(whi, extent))
      return t;
  }
  return pass(wlo, whiAll);
}

// The outward unit normal of table part `k` (relative to firstPart) at x,
// not yet flipped; returns its leaf id.
template <class T> int32_t tableNormal(const TableUnion<T> &u, int32_t k, const T xWorld[3], T n[3]) {
  const TablePart<T> &p = u.parts[k];
  const TableMap<T> *map = u.kind == kTableMixed && u.axes[k].map >= 0 ? &u.maps[u.axes[k].map] : nullptr;
  T x[3] = {xWorld[0], xWorld[1], xWorld[2]};
  if (map) // the point in the child's frame
    for (int i = 0; i < 3; ++i)
      x[i] = map->m[i][0] * xWorld[0] + map->m[i][1] * xWorld[1] + map->m[i][2] * xWorld[2] + map->m[i][3];
  const int32_t kind = u.kind == kTableMixed ? u.axes[k].kind : u.kind == kTableSpheres ? kPartSphere : kPartHalfSpace;
  if (kind == kPartSphere) {
    sphereNormal(x, p.a[0], p.a[1], p.a[2], n);
  } else if (kind == kPartCylinder) {
    const TableAxis<T> &a = u.axes[k];
    cylinderNormal(x, p.a[0], p.a[1], p.a[2], a.b[0], a.b[1], a.b[2], n);
  } else if (kind == kPartCone) {
    const TableAxis<T> &a = u.axes[k];
    coneNormal(x, p.a[0], p.a[1], p.a[2], a.b[0], a.b[1], a.b[2], p.s, a.sinA, n);
  } else {
    halfSpaceNormal(p.a[0], p.a[1], p.a[2], n);
  }
  if (map) { // back by the transposed linear part, as the interpreter does
    T w[3];
    for (int j = 0; j < 3; ++j)
      w[j] = map->m[0][j] * n[0] + map->m[1][j] * n[1] + map->m[2][j] * n[2];
    const T len = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    for (int j = 0; j < 3; ++j)
      n[j] = w[j] / len;
  }
  return p.leaf;
}

} // namespace csgc::kernels
