// span_packet.h: the span-list booleans and the first crossing of spans.h
// for W lanes at once, without a branch on any lane's data.
//
// A packet list of `cap` positions holds W span lists side by side (lane l's
// span p at index p * W + l of each of four blocks: t0, t1, tag0, tag1, the
// tags as integers as wide as T) and a count per lane. Each operation runs
// the scalar kernel's loop for every lane in lockstep, for as many steps as
// the capacities allow, with each step's effect masked to the lanes whose
// own loop is still at that step; reads and writes at a lane's own index are
// selects over the (few) positions. So lane l of every result is the scalar
// kernel's result on lane l's inputs, operation for operation (a test checks
// them bit for bit); positions at or past a lane's count are unspecified but
// always initialized. The capacities are compile-time constants in the
// generated code, which unrolls these loops (their cost grows with the
// square of the capacity: codegen uses them for small scenes only).
#pragma once

#include "runtime/kernels/kernels_isa.h"
#include "runtime/kernels/kernels.h"

#include <cstdint>
#include <limits>
#include <type_traits>

// Vectors pass by value between these always-inlined helpers: the ABI note
// on vector arguments wider than the build's baseline does not apply.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"

// Loops the JIT unrolls, where their trip counts are constants (clang
// compiles the bitcode; other compilers leave the loops to themselves).
#if defined(__clang__)
#define CSGC_UNROLL _Pragma("clang loop unroll(full)")
#else
#define CSGC_UNROLL
#endif

namespace csgc::kernels::inline CSGC_KERNELS_ISA {

template <class T, int W> struct PacketSpans {
  typedef T V __attribute__((vector_size(W * sizeof(T))));
  using Int = std::conditional_t<sizeof(T) == 4, int32_t, int64_t>;
  typedef Int I __attribute__((vector_size(W * sizeof(T)))); // masks: -1 true, 0 false
  using UInt = std::make_unsigned_t<Int>;
  typedef UInt U __attribute__((vector_size(W * sizeof(T))));
  // a + b on counts and indices, in unsigned arithmetic: the values are
  // small, and GCC 12's signed-overflow checks on vectors (UBSan without
  // recovery) miscompiled the signed form.
  [[gnu::always_inline]] static I add(I a, I b) { return I(U(a) + U(b)); }
  [[gnu::always_inline]] static I sub(I a, I b) { return I(U(a) - U(b)); }
  [[gnu::always_inline]] static I splatI(Int v) { return I(U{} + UInt(v)); }

  // The four blocks of a list of cap positions at `base`.
  struct List {
    T *t0, *t1;
    Int *tag0, *tag1;
    int cap;
  };
  static List at(void *base, int cap) {
    T *t = static_cast<T *>(base);
    Int *g = reinterpret_cast<Int *>(t + 2 * cap * W);
    return {t, t + cap * W, g, g + cap * W, cap};
  }
  static constexpr int bytes(int cap) { return 4 * cap * W * int(sizeof(T)); }

  [[gnu::always_inline]] static V loadV(const T *p) {
    V v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
  }
  [[gnu::always_inline]] static I loadI(const Int *p) {
    I v;
    __builtin_memcpy(&v, p, sizeof v);
    return v;
  }
  [[gnu::always_inline]] static void store(T *p, V v) { __builtin_memcpy(p, &v, sizeof v); }
  [[gnu::always_inline]] static void store(Int *p, I v) { __builtin_memcpy(p, &v, sizeof v); }

  // detail::absOf (fabs: the sign bit cleared).
  [[gnu::always_inline]] static V absOf(V x) {
    const Int magnitude = std::numeric_limits<Int>::max();
    return V(I(x) & magnitude);
  }
  [[gnu::always_inline]] static V maxOf(V a, V b) { return a > b ? a : b; }
  // tolerance(t, extent), lane by lane.
  [[gnu::always_inline]] static V tolerance(V t, T extent) {
    const T scale = T(kToleranceUlps) * std::numeric_limits<T>::epsilon();
    return scale * maxOf(absOf(t), extent - V{});
  }
  // detail::spanShort.
  [[gnu::always_inline]] static I spanShort(V t0, V t1, T extent) {
    const V m = maxOf(absOf(t0), absOf(t1));
    const I finite = m < std::numeric_limits<T>::infinity();
    return ~I(t0 < t1) | (finite & I(t1 - t0 <= tolerance(m, extent)));
  }
  // detail::gapClosed.
  [[gnu::always_inline]] static I gapClosed(V a, V b, T extent) {
    const V m = maxOf(absOf(a), absOf(b));
    const I finite = m < std::numeric_limits<T>::infinity();
    return I(b <= a) | (finite & I(b - a <= tolerance(m, extent)));
  }
  // Whether some lane's mask is set: a loop skips its steps once no lane is
  // at them, so its cost follows the longest list, not the capacity (a skip,
  // not a break: with a constant trip count the JIT unrolls the loop).
  [[gnu::always_inline]] static bool any(I mask) {
#if defined(__clang__)
    return __builtin_reduce_or(mask) != 0;
#else
    Int r = 0;
    for (int l = 0; l < W; ++l)
      r |= mask[l];
    return r != 0;
#endif
  }

  // detail::flipTag.
  [[gnu::always_inline]] static I flipTag(I tag) { return tag < 0 ? tag : (tag ^ 1); }

  // Lane l of block[index[l]] (an index outside [0, cap) reads position 0).
  [[gnu::always_inline]] static V fetch(const T *block, I index, int cap) {
    V r = loadV(block);
CSGC_UNROLL
    for (int p = 1; p < cap; ++p)
      r = index == p ? loadV(block + p * W) : r;
    return r;
  }
  [[gnu::always_inline]] static I fetch(const Int *block, I index, int cap) {
    I r = loadI(block);
CSGC_UNROLL
    for (int p = 1; p < cap; ++p)
      r = index == p ? loadI(block + p * W) : r;
    return r;
  }

  // Every position zero: nothing a select reads is left uninitialized.
  // (One memset of the four blocks: a loop here would be unrolled by the
  // bitcode's compile, for unknown caps, and then never fully.)
  [[gnu::always_inline]] static void clear(const List &s) {
    __builtin_memset(s.t0, 0, size_t(bytes(s.cap)));
  }

  // detail::push for the lanes in `active`, where no lane's count exceeds
  // `most` (a constant bound: positions past it are not touched); lastT1
  // holds the t1 of each lane's last span (where the count is not 0).
  // With `ties`, detail::push's union rule: an equal end keeps the lower tag.
  [[gnu::always_inline]] static void push(const List &out, I &n, V &lastT1, I active, V t0, I tag0, V t1, I tag1,
                                          T extent, int most, bool ties = false) {
    const I keep = active & ~spanShort(t0, t1, extent);
    const I last = sub(n, splatI(1));
    const I closed = I(n > 0) & gapClosed(lastT1, t0, extent);
    const I extend = keep & closed & I(t1 > lastT1);
    const I tie = ties ? keep & closed & I(t1 == lastT1) : I{};
    const I append = keep & ~closed;
    lastT1 = (extend | append) ? t1 : lastT1;
    const int positions = most < out.cap ? most + 1 : out.cap;
CSGC_UNROLL
    for (int p = 0; p < positions; ++p) {
      const I atLast = extend & I(last == p), atNew = append & I(n == p);
      T *t0p = out.t0 + p * W, *t1p = out.t1 + p * W;
      Int *g0p = out.tag0 + p * W, *g1p = out.tag1 + p * W;
      store(t0p, atNew ? t0 : loadV(t0p));
      store(g0p, atNew ? tag0 : loadI(g0p));
      store(t1p, (atNew | atLast) ? t1 : loadV(t1p));
      const I g1 = loadI(g1p);
      const I lower = ties ? tie & I(last == p) & I(tag1 < g1) : I{};
      store(g1p, (atNew | atLast | lower) ? tag1 : g1);
    }
    n = sub(n, append); // + 1 where appended
  }


  // spanUnion lane by lane: a and b into out (cap at least a.cap + b.cap).
  [[gnu::always_inline]] static void unite(const List &a, I na, const List &b, I nb, const List &out, I &n,
                                           T extent) {
    clear(out);
    I i{}, j{};
    V last{};
    n = I{};
    // Each step takes one span: after `step` steps i, j and n are at most step.
CSGC_UNROLL
    for (int step = 0; step < a.cap + b.cap; ++step) {
      const int ca = step < a.cap ? step + 1 : a.cap, cb = step < b.cap ? step + 1 : b.cap;
      const I moreA = i < na, moreB = j < nb;
      const I active = moreA | moreB;
      if (!any(active))
        continue;
      const V a0 = fetch(a.t0, i, ca), b0 = fetch(b.t0, j, cb);
      const I ga0 = fetch(a.tag0, i, ca), gb0 = fetch(b.tag0, j, cb);
      const I takeA = ~moreB | (moreA & (I(a0 < b0) | (I(a0 == b0) & I(ga0 <= gb0))));
      const auto t1 = takeA ? fetch(a.t1, i, ca) : fetch(b.t1, j, cb);
      const I g0 = takeA ? ga0 : gb0;
      const I g1 = takeA ? fetch(a.tag1, i, ca) : fetch(b.tag1, j, cb);
      push(out, n, last, active, takeA ? a0 : b0, g0, t1, g1, extent, step, true);
      i = sub(i, active & takeA);
      j = sub(j, active & ~takeA);
    }
  }

  // spanIntersection lane by lane (out's cap at least a.cap + b.cap - 1).
  [[gnu::always_inline]] static void intersect(const List &a, I na, const List &b, I nb, const List &out, I &n,
                                               T extent) {
    clear(out);
    I i{}, j{};
    V last{};
    n = I{};
    // Each step moves i or j on: after `step` steps i, j and n are at most step.
CSGC_UNROLL
    for (int step = 0; step + 1 < a.cap + b.cap; ++step) {
      const int ca = step < a.cap ? step + 1 : a.cap, cb = step < b.cap ? step + 1 : b.cap;
      const I active = (i < na) & (j < nb);
      if (!any(active))
        continue;
      const V a0 = fetch(a.t0, i, ca), b0 = fetch(b.t0, j, cb);
      const V a1 = fetch(a.t1, i, ca), b1 = fetch(b.t1, j, cb);
      const I aStarts = a0 >= b0, aEnds = a1 <= b1;
      const V t0 = aStarts ? a0 : b0, t1 = aEnds ? a1 : b1;
      const I g0 = aStarts ? fetch(a.tag0, i, ca) : fetch(b.tag0, j, cb);
      const I g1 = aEnds ? fetch(a.tag1, i, ca) : fetch(b.tag1, j, cb);
      push(out, n, last, active & I(t0 < t1), t0, g0, t1, g1, extent, step);
      i = sub(i, active & aEnds);
      j = sub(j, active & ~aEnds);
    }
  }

  // spanDifference lane by lane: a minus b (out's cap at least a.cap + b.cap).
  [[gnu::always_inline]] static void subtract(const List &a, I na, const List &b, I nb, const List &out, I &n,
                                              T extent) {
    clear(out);
    I j{};
    V last{};
    n = I{};
    int pushes = 0; // so far, a bound on n
CSGC_UNROLL
    for (int i = 0; i < a.cap; ++i) {
      const I activeA = i < na;
      if (!any(activeA))
        continue;
      V t0 = loadV(a.t0 + i * W);
      const V t1 = loadV(a.t1 + i * W);
      I g0 = loadI(a.tag0 + i * W);
      const I g1 = loadI(a.tag1 + i * W);
      // b spans wholly before this a span (once a lane stops, it stays).
CSGC_UNROLL
      for (int s = 0; s < b.cap; ++s) {
        const I skip = activeA & (j < nb) & I(fetch(b.t1, j, b.cap) < t0);
        if (!any(skip))
          continue;
        j = sub(j, skip);
      }
      I running = activeA, left = activeA;
CSGC_UNROLL
      for (int s = 0; s < b.cap; ++s) {
        const I k = add(j, splatI(s));
        const V b0 = fetch(b.t0, k, b.cap), b1 = fetch(b.t1, k, b.cap);
        running &= (k < nb) & I(b0 <= t1);
        if (!any(running))
          continue;
        push(out, n, last, running & I(b0 > t0), t0, g0, b0, flipTag(fetch(b.tag0, k, b.cap)), extent, pushes++);
        const I stop = running & I(b1 >= t1);
        left &= ~stop;
        running &= ~stop;
        const I moves = running & I(b1 > t0);
        t0 = moves ? b1 : t0;
        g0 = moves ? flipTag(fetch(b.tag1, k, b.cap)) : g0;
      }
      push(out, n, last, left, t0, g0, t1, g1, extent, pushes++);
    }
  }

  // firstCrossing lane by lane: t, tag and entering of each lane.
  [[gnu::always_inline]] static void first(const List &s, I n, T tmin, T extent, T *tOut, int32_t *tagOut,
                                           int32_t *enteringOut) {
    const T inf = std::numeric_limits<T>::infinity();
    const T limit = tmin - kernels::tolerance<T>(tmin, extent);
    V t = V{} + inf;
    I tag = splatI(-1), entering{}, done{};
CSGC_UNROLL
    for (int p = 0; p < s.cap; ++p) {
      const V t0 = loadV(s.t0 + p * W), t1 = loadV(s.t1 + p * W);
      const I live = ~done & I(n > p);
      if (!any(live))
        continue;
      const I enters = live & I(t0 >= limit) & I(t0 > -inf);
      const I exits = live & ~enters & I(t1 >= limit) & I(t1 < inf);
      const I ends = live & ~enters & ~exits & I(t1 >= limit); // an end at +inf: nothing further
      t = enters ? (t0 > tmin ? t0 : tmin - V{}) : t; // (tmin itself, as firstCrossing: -0 too)
      t = exits ? (t1 > tmin ? t1 : tmin - V{}) : t;
      tag = enters ? loadI(s.tag0 + p * W) : tag;
      tag = exits ? loadI(s.tag1 + p * W) : tag;
      entering = enters ? splatI(1) : entering;
      done |= enters | exits | ends;
    }
    store(tOut, t);
CSGC_UNROLL
    for (int l = 0; l < W; ++l) {
      tagOut[l] = int32_t(tag[l]);
      enteringOut[l] = int32_t(entering[l]);
    }
  }

  // A leaf's spans for the packet from the batch arrays of prepare_packet
  // (lane l at index l, the count 0 or 1): the lanes outside `lanes` (bit l)
  // get no span, and nothing of theirs is read.
  [[gnu::always_inline]] static void leaf(const T *t0, const T *t1, const int32_t *tag0, const int32_t *tag1,
                                          const int32_t *count, uint32_t lanes, const List &out, I &n) {
    I in, g0, g1, c;
CSGC_UNROLL
    for (int l = 0; l < W; ++l) {
      in[l] = (lanes >> l) & 1u ? -1 : 0;
      g0[l] = tag0[l];
      g1[l] = tag1[l];
      c[l] = count[l];
    }
    store(out.t0, in ? loadV(t0) : V{});
    store(out.t1, in ? loadV(t1) : V{});
    store(out.tag0, in ? g0 : I{});
    store(out.tag1, in ? g1 : I{});
    n = in ? c : I{};
  }
};

} // namespace csgc::kernels

#undef CSGC_UNROLL
#pragma GCC diagnostic pop
