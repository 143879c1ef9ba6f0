// table_packet.h: a packet of W rays through a scene that is one table union.
//
// The packet entry points of such a scene (phi_packet, hit_packet) walk the
// union's wide BVH once for all W lanes instead of once per lane: a node's
// four child boxes are tested against every lane at once (vectors of W
// lanes; an item's box by the same operations lane by lane as
// wideIntervals(), so the same intervals; a node's box, where the root box
// is bounded, by a cheaper test whose intervals contain those:
// PacketLines::bound()), a child is visited by the lanes whose lines meet
// its box (a ball by all of them at once: packetSphere(), sphereInterval()'s
// roots), and the children are taken nearest first (by the first lane that
// meets them). Each lane keeps its own merged spans and crossing and its own
// pruning: a node or item is put aside for the lanes whose crossing it
// starts past (by more than twice the tolerance) and taken back for those
// whose crossing moves past it, as tableWalk() does for one line. So each
// lane visits every child that its own walk would not have put aside for
// good (and perhaps a few more nodes, whose items start past its crossing),
// and merges them into the same union: the answers are tableFirst()'s, lane
// by lane (tests check them bit for bit). Lines that need the general box
// test (a zero or overflowing reciprocal), and lanes that need more room
// than the packet walk has (kPacketStack, kPacketAside, kPacketSpans), are
// left to tableFirst(), in the caller's scratch (tableFirstScratchBytes()).
#pragma once

#include "runtime/kernels/kernels_isa.h"
#include "runtime/kernels/table_union.h"

#include <cstdint>
#include <cstring>
#include <limits>

namespace csgc::kernels::inline CSGC_KERNELS_ISA {

// W lines (LineBoxes, none general) side by side, and one box tested
// against all of them: intervals() is LineBoxes::interval lane by lane (the
// same operations as wideIntervals(), in vectors of W lanes), or, once
// bound() has given each lane one widening for every box within a root box,
// a looser interval that contains it.
template <class T, int W> struct PacketLines {
  static_assert(W >= 1 && W <= 32, "lanes are bits of a 32-bit mask");
  typedef T V __attribute__((vector_size(W * sizeof(T))));
  using Int = std::conditional_t<sizeof(T) == 4, int32_t, int64_t>;
  typedef Int I __attribute__((vector_size(W * sizeof(T))));
  V o[3], inv[3], pad[3];
  I pos[3]; // -1 where the near plane is lo (d[k] > 0)
  bool padded = false; // every lane's boxes widened by its pad (a frame)
  bool bounded = false; // widen every box's interval by `widening` (bound())
  V widening;

  // LineBoxes::interval widens a box's slab interval [tn, tf] by 2 gamma(3)
  // max(|tn|, |tf|), the bound on its rounding error (bvh.h): each end's
  // error is at most gamma(3) times its own size (pbrt). Where the line
  // meets a box, both ends are points of the box, so any bound on |t| over
  // the box serves as well: here, one per lane for every box within `box`
  // (lo, hi; each widened by the lane's pad), (|o - c|_1 + h1) / |d|_inf
  // with c its centre and h1 its half extents' sum (1 / |d|_inf is the
  // least |inv[k]|), rounded up. A box the line meets is met, with an
  // interval that contains interval()'s; one it misses may be met (a
  // walk visits it for nothing). Saves the per-box |tn|, |tf| and their max
  // (a fifth of a box test). Only where every lane in `lanes` has a finite
  // bound (a bounded root box, no overflow); else intervals() stays exact.
  void bound(const T box[6], uint32_t lanes) {
    const T u = std::numeric_limits<T>::epsilon() / 2;
    const T slack = 2 * (3 * u / (1 - 3 * u));
    V r = V{}, least = V{} + std::numeric_limits<T>::infinity();
    for (int k = 0; k < 3; ++k) {
      const T c = box[k] / 2 + box[3 + k] / 2, h = box[3 + k] / 2 - box[k] / 2;
      const V g = o[k] - c, a = inv[k] > -inv[k] ? inv[k] : -inv[k];
      r += (g > -g ? g : -g) + (h + (pad[k] > -pad[k] ? pad[k] : -pad[k]));
      least = least < a ? least : a;
    }
    widening = slack * (r * least) * (1 + 32 * u);
    bounded = (bits(widening < std::numeric_limits<T>::infinity()) & lanes) == lanes;
  }

  // Lane l: `line` (not general), widened or not like every other lane.
  void set(int l, const LineBoxes<T> &line) {
    padded = line.padded;
    for (int k = 0; k < 3; ++k) {
      o[k][l] = line.o[k];
      inv[k][l] = line.inv[k];
      pad[k][l] = line.padded ? line.pad[k] : T(0);
      pos[k][l] = line.nearPlane[k] < 3 ? -1 : 0;
    }
  }

  // Bit l set when lane l's line meets the box [lo, hi] with tFar >= wlo;
  // tNear, tFar its interval: interval()'s, or with `loose` (and bound()
  // done) one that contains it.
  [[gnu::always_inline]] uint32_t intervals(const T lo[3], const T hi[3], T wlo, V &tNear, V &tFar,
                                            bool loose = false) const {
    const T inf = std::numeric_limits<T>::infinity();
    const T u = std::numeric_limits<T>::epsilon() / 2;
    const T slack = 2 * (3 * u / (1 - 3 * u));
    V tn = V{} - inf, tf = V{} + inf;
    for (int k = 0; k < 3; ++k) {
      // (s - V{} splats s: x - +0 is x for every x, so the compilers drop
      // the subtraction; V{} + s costs an addition per end and box, and turns
      // a -0 bound into +0.)
      const V l = lo[k] - V{}, h = hi[k] - V{};
      V nearSide = pos[k] != 0 ? l : h, farSide = pos[k] != 0 ? h : l;
      if (padded) {
        const V padNear = pos[k] != 0 ? -pad[k] : pad[k];
        nearSide = nearSide + padNear;
        farSide = farSide - padNear;
      }
      const V t0 = (nearSide - o[k]) * inv[k], t1 = (farSide - o[k]) * inv[k];
      tn = tn > t0 ? tn : t0;
      tf = tf < t1 ? tf : t1;
    }
    if (loose && bounded) {
      tNear = tn - widening;
      tFar = tf + widening;
    } else {
      const V an = tn > -tn ? tn : -tn, af = tf > -tf ? tf : -tf;
      const V m = an > af ? an : af;
      const V w = V(I(slack * m) & I(m < inf));
      tNear = tn - w;
      tFar = tf + w;
    }
    return bits((tNear <= tFar) & (tFar >= wlo));
  }

  // Bit l of the result: lane l of a comparison's result.
  [[gnu::always_inline]] static uint32_t bits(I lanes) {
#if defined(__clang__) && __clang_major__ >= 18 // (vectors of bool)
    typedef bool B __attribute__((ext_vector_type(W)));
    const B b = __builtin_convertvector(lanes, B);
    if constexpr (W <= 8) {
      uint8_t m;
      __builtin_memcpy(&m, &b, 1);
      return m & ((1u << W) - 1);
    } else if constexpr (W <= 16) {
      uint16_t m;
      __builtin_memcpy(&m, &b, 2);
      return m;
    } else {
      uint32_t m;
      __builtin_memcpy(&m, &b, 4);
      return m;
    }
#else
    uint32_t mask = 0;
    for (int l = 0; l < W; ++l)
      mask |= uint32_t(lanes[l] & 1) << l;
    return mask;
#endif
  }
};

// detail::stableRoots(a, b, c, sqrt(term)) lane by lane: q = -(b +
// copysign(sqrt(term), b)), the roots c / q and q / a, a double root at 0
// where q is 0.
template <class T, int W>
[[gnu::always_inline]] inline void packetRoots(const typename PacketLines<T, W>::V &a,
                                               const typename PacketLines<T, W>::V &b,
                                               const typename PacketLines<T, W>::V &c,
                                               const typename PacketLines<T, W>::V &term,
                                               typename PacketLines<T, W>::V &t0, typename PacketLines<T, W>::V &t1) {
  using V = typename PacketLines<T, W>::V;
  using I = typename PacketLines<T, W>::I;
  using Int = typename PacketLines<T, W>::Int;
  V root;
#if defined(__clang__) && __clang_major__ >= 18
  root = __builtin_elementwise_sqrt(term);
#else
  for (int l = 0; l < W; ++l)
    root[l] = std::sqrt(term[l]);
#endif
  const I sign = I{} + Int(Int(1) << (8 * sizeof(T) - 1));
  const V q = -(b + V((I(root) & ~sign) | (I(b) & sign)));
  const V r0 = c / q, r1 = q / a;
  const I zero = q == 0;
  t0 = zero != 0 ? V{} : (r0 < r1 ? r0 : r1);
  t1 = zero != 0 ? V{} : (r0 > r1 ? r0 : r1);
}

// sphereInterval() of the ball (c, r) for every lane's line (o[k], d[k]: the
// lanes' coordinates) at once, with the same operations lane by lane, so the
// same roots: the lanes whose line meets the ball, in a vector mask.
template <class T, int W>
[[gnu::always_inline]] inline typename PacketLines<T, W>::I
packetBall(const typename PacketLines<T, W>::V o[3], const typename PacketLines<T, W>::V d[3], T cx, T cy, T cz, T r,
           typename PacketLines<T, W>::V &t0, typename PacketLines<T, W>::V &t1) {
  using Lines = PacketLines<T, W>;
  using V = typename Lines::V;
  using I = typename Lines::I;
  const V f0 = o[0] - cx, f1 = o[1] - cy, f2 = o[2] - cz;
  const V dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  const V b = f0 * d[0] + f1 * d[1] + f2 * d[2];
  const V k = b / dd;
  const V g0 = f0 - k * d[0], g1 = f1 - k * d[1], g2 = f2 - k * d[2];
  const V disc = r * r - (g0 * g0 + g1 * g1 + g2 * g2);
  const I met = disc >= 0;
  const V c = (f0 * f0 + f1 * f1 + f2 * f2) - r * r;
  packetRoots<T, W>(dd, b, c, dd * disc, t0, t1);
  return met;
}
// The same, as bit l set where lane l's line meets the ball.
template <class T, int W>
[[gnu::always_inline]] inline uint32_t packetSphere(const typename PacketLines<T, W>::V o[3],
                                                    const typename PacketLines<T, W>::V d[3], T cx, T cy, T cz, T r,
                                                    typename PacketLines<T, W>::V &t0,
                                                    typename PacketLines<T, W>::V &t1) {
  return PacketLines<T, W>::bits(packetBall<T, W>(o, d, cx, cy, cz, r, t0, t1));
}

// W lanes' spans of a convex child being formed, as convexBegin and
// convexAdd form one (t0, t1, tag0, tag1 lane by lane), and the lanes none
// of whose parts missed yet.
template <class T, int W> struct PacketConvex {
  using V = typename PacketLines<T, W>::V;
  using I = typename PacketLines<T, W>::I;
  using Int = typename PacketLines<T, W>::Int;
  V t0 = V{} - std::numeric_limits<T>::infinity(), t1 = V{} + std::numeric_limits<T>::infinity();
  I tag0 = I{} - 1, tag1 = I{} - 1, alive = I{} - 1;

  // convexAdd of [a, b] (lanes where ok is 0 missed: setMiss's interval).
  [[gnu::always_inline]] void add(V a, V b, const I &ok, Int tag) {
    const T inf = std::numeric_limits<T>::infinity();
    a = ok != 0 ? a : V{} + inf;
    b = ok != 0 ? b : V{} - inf;
    alive &= ok;
    const I enter = a > t0, exit = b < t1;
    t0 = enter != 0 ? a : t0;
    tag0 = enter != 0 ? I{} + tag : tag0;
    t1 = exit != 0 ? b : t1;
    tag1 = exit != 0 ? I{} + tag : tag1;
  }
  // halfSpaceFrom(nd, dist) and convexAdd of its interval, lane by lane.
  [[gnu::always_inline]] void addHalfSpace(const V &nd, const V &dist, Int tag) {
    const T inf = std::numeric_limits<T>::infinity();
    const I zero = nd == 0, up = nd > 0, inside = dist >= 0;
    const V q = dist / nd;
    V a = up != 0 ? V{} - inf : q, b = up != 0 ? q : V{} + inf;
    a = zero != 0 ? (inside != 0 ? V{} - inf : V{} + inf) : a;
    b = zero != 0 ? (inside != 0 ? V{} + inf : V{} - inf) : b;
    add(a, b, zero != 0 ? inside : I(a < b), tag);
  }
  // Half-space parts [first, end) of the table, as addHalfSpaces() adds
  // them; false once no lane of `lanes` is alive.
  [[gnu::always_inline]] bool addHalfSpaces(const TableUnion<T> &u, int32_t first, int32_t end, const V o[3],
                                            const V d[3], uint32_t lanes) {
    for (int32_t k = first; k < end; ++k) {
      const TablePart<T> &p = u.parts[k];
      const Int tag = 2 * (u.firstPart + k);
      const V nd = p.a[0] * d[0] + p.a[1] * d[1] + p.a[2] * d[2];
      const V no = p.a[0] * o[0] + p.a[1] * o[1] + p.a[2] * o[2];
      addHalfSpace(nd, p.s - no, tag);
      if (p.pairNext) { // the opposite half-space of a slab: -nd and s' + n.o
        addHalfSpace(-nd, u.parts[k + 1].s + no, tag + 2);
        ++k;
      }
      if ((PacketLines<T, W>::bits(alive) & lanes) == 0)
        return false;
    }
    return true;
  }
  // convexEnd (not detail::spanShort): the lanes of `lanes` whose span is
  // solid.
  [[gnu::always_inline]] uint32_t end(uint32_t lanes, T extent) const {
    const T inf = std::numeric_limits<T>::infinity();
    const V a0 = t0 > -t0 ? t0 : -t0, a1 = t1 > -t1 ? t1 : -t1;
    const V m = a0 > a1 ? a0 : a1;
    const V tol = T(kToleranceUlps) * std::numeric_limits<T>::epsilon() * (m > extent ? m : extent - V{});
    const I isShort = !(t0 < t1) | ((m < inf) & (t1 - t0 <= tol));
    return PacketLines<T, W>::bits(alive & ~isShort) & lanes;
  }
};

// detail::polySpan() of a child made of half-spaces for every lane's line
// at once, with the same operations lane by lane (halfSpaceFrom's cases as
// selects, convexAdd's as blends), so the same span: bit l of the result
// set where lane l's line meets the child (of the lanes in `lanes`), its
// span then s.t0[l], s.t1[l], s.tag0[l], s.tag1[l].
template <class T, int W>
[[gnu::always_inline]] inline uint32_t packetPoly(const TableUnion<T> &u, const TablePoly &item,
                                                  const typename PacketLines<T, W>::V o[3],
                                                  const typename PacketLines<T, W>::V d[3], uint32_t lanes, T extent,
                                                  PacketConvex<T, W> &s) {
  if (!s.addHalfSpaces(u, item.part, item.part + item.count, o, d, lanes))
    return 0;
  return s.end(lanes, extent);
}

// cylinderInterval() of the infinite cylinder through p along the unit u,
// radius r, for every lane's line at once, with the same operations lane by
// lane: the lanes whose line meets it (in a vector mask), [t0, t1] there.
template <class T, int W>
[[gnu::always_inline]] inline typename PacketLines<T, W>::I
packetCylinder(const typename PacketLines<T, W>::V o[3], const typename PacketLines<T, W>::V d[3], const T p[3],
               const T u[3], T r, typename PacketLines<T, W>::V &t0, typename PacketLines<T, W>::V &t1) {
  using Lines = PacketLines<T, W>;
  using V = typename Lines::V;
  using I = typename Lines::I;
  const T inf = std::numeric_limits<T>::infinity();
  const V f0 = o[0] - p[0], f1 = o[1] - p[1], f2 = o[2] - p[2];
  const V du = d[0] * u[0] + d[1] * u[1] + d[2] * u[2], fu = f0 * u[0] + f1 * u[1] + f2 * u[2];
  const V dp0 = d[0] - du * u[0], dp1 = d[1] - du * u[1], dp2 = d[2] - du * u[2];
  const V fp0 = f0 - fu * u[0], fp1 = f1 - fu * u[1], fp2 = f2 - fu * u[2];
  const V a = dp0 * dp0 + dp1 * dp1 + dp2 * dp2;
  const V c = (fp0 * fp0 + fp1 * fp1 + fp2 * fp2) - r * r;
  const V b = fp0 * dp0 + fp1 * dp1 + fp2 * dp2;
  const V k = b / a;
  const V g0 = fp0 - k * dp0, g1 = fp1 - k * dp1, g2 = fp2 - k * dp2;
  const V disc = r * r - (g0 * g0 + g1 * g1 + g2 * g2);
  packetRoots<T, W>(a, b, c, a * disc, t0, t1);
  const I parallel = a == 0; // the whole line or nothing
  t0 = parallel != 0 ? V{} - inf : t0;
  t1 = parallel != 0 ? V{} + inf : t1;
  return parallel != 0 ? I(c <= 0) : I(disc >= 0);
}

// detail::mixedSpan() for every lane's line at once (a mapped child's lane
// by lane): a child of half-spaces as packetPoly() forms it; else its ball
// by packetBall(), its cylinder by packetCylinder() or a cone's nappe lane
// by lane (coneInterval), then its half-spaces as packetPoly() adds them;
// the lanes of `lanes` that meet it.
template <class T, int W>
[[gnu::always_inline]] inline uint32_t packetMixed(const TableUnion<T> &u, const TablePoly &item, const T o[W][3],
                                                   const T d[W][3], const typename PacketLines<T, W>::V wo[3],
                                                   const typename PacketLines<T, W>::V wd[3], uint32_t lanes, T extent,
                                                   PacketConvex<T, W> &s) {
  using Lines = PacketLines<T, W>;
  using V = typename Lines::V;
  using I = typename Lines::I;
  const TablePart<T> &c = u.parts[item.part];
  const TableAxis<T> &x = u.axes[item.part];
  if (x.map >= 0) { // a child in a frame of its own: lane by lane
    uint32_t met = 0;
    for (uint32_t m = lanes; m; m &= m - 1) {
      const int l = __builtin_ctz(m);
      Span<T> span;
      if (!detail::mixedSpan(u, item, o[l], d[l], extent, span))
        continue;
      s.t0[l] = span.t0;
      s.t1[l] = span.t1;
      s.tag0[l] = span.tag0;
      s.tag1[l] = span.tag1;
      met |= 1u << l;
    }
    return met;
  }
  if (x.kind == kPartHalfSpace)
    return packetPoly<T, W>(u, item, wo, wd, lanes, extent, s);
  V t0 = V{}, t1 = V{};
  I met = I{};
  if (x.kind == kPartSphere) {
    met = packetBall<T, W>(wo, wd, c.a[0], c.a[1], c.a[2], c.s, t0, t1);
  } else if (x.kind == kPartCone) {
    for (uint32_t m = lanes; m; m &= m - 1) {
      const int l = __builtin_ctz(m);
      T a, b;
      met[l] = coneInterval(o[l], d[l], c.a[0], c.a[1], c.a[2], x.b[0], x.b[1], x.b[2], c.s, x.sinA, a, b) ? -1 : 0;
      t0[l] = a;
      t1[l] = b;
    }
  } else {
    met = packetCylinder<T, W>(wo, wd, c.a, x.b, c.s, t0, t1);
  }
  s.add(t0, t1, met, 2 * (u.firstPart + item.part));
  if ((Lines::bits(s.alive) & lanes) == 0)
    return 0;
  if (!s.addHalfSpaces(u, item.part + 1, item.part + item.count, wo, wd, lanes))
    return 0;
  return s.end(lanes, extent);
}

template <class T, int W> struct PacketEntry {
  typename PacketLines<T, W>::V tNear; // by lane; read only for lanes in `lanes`
  int32_t node;                        // >= 0: a BVH node; < 0: item -node - 1
  uint32_t lanes;
};

// Room in the packet walk, per packet: its stack, the entries put aside, and
// each lane's merged spans. A lane that needs more (a line that meets
// unusually many children) is left to tableFirst(), which has room for any.
constexpr int32_t kPacketStack = 64, kPacketAside = 32, kPacketSpans = 16;

// tableFirst() for the lanes the packet walk leaves: one call (the JIT keeps
// what the source marks noinline), not a copy inlined at each of its call
// sites, which made the walk's code nine times larger and its -O3 compile
// four to six times longer.
template <class T, int32_t Kind>
[[gnu::noinline]] T tableFirstLane(const TableUnion<T> &u, const T o[3], const T d[3], T tmin, T extent,
                                   int32_t *tag, int32_t *entering, void *scratch) {
  return tableFirst<T, Kind>(u, o, d, tmin, extent, tag, entering, scratch);
}

template <class T, int32_t Kind, int W>
void tablePacketFirst(const TableUnion<T> &u, const T *rays, T tmin, T extent, T *tOut, int32_t *tagOut,
                      int32_t *enteringOut, void *scratch) {
  using Lines = PacketLines<T, W>;
  using V = typename Lines::V;
  using Entry = PacketEntry<T, W>;
  const T inf = std::numeric_limits<T>::infinity();
  const uint32_t all = W == 32 ? ~0u : (1u << W) - 1;

  // Each lane's line: in the world (its children's spans) and where the
  // boxes are (the frame, if any).
  T o[W][3], d[W][3];
  for (int l = 0; l < W; ++l)
    for (int k = 0; k < 3; ++k) {
      o[l][k] = rays[k * W + l];
      d[l][k] = rays[(3 + k) * W + l];
    }
  V wo[3], wd[3]; // the same lines, lane by lane in vectors
  for (int k = 0; k < 3; ++k) {
    std::memcpy(&wo[k], rays + k * W, sizeof(V));
    std::memcpy(&wd[k], rays + (3 + k) * W, sizeof(V));
  }
  // Lines that part soon share few boxes, and a walk for all of them costs
  // more than one per lane: packets whose lines are not within about 18
  // degrees and an eighth of the scene's extent of the first one (camera
  // and shadow rays of neighbouring pixels are) go lane by lane.
  {
    V dot = V{}, dd = V{}, apart = V{};
    for (int k = 0; k < 3; ++k) {
      dot += wd[k] * d[0][k];
      dd += wd[k] * wd[k];
      const V gap = wo[k] - o[0][k];
      apart = apart > gap ? apart : gap;
      apart = apart > -gap ? apart : -gap;
    }
    const T d0 = d[0][0] * d[0][0] + d[0][1] * d[0][1] + d[0][2] * d[0][2];
    if (Lines::bits((dot > 0) & (dot * dot >= T(0.9) * dd * d0) & (apart <= extent / 8)) != all) {
      for (int l = 0; l < W; ++l)
        tOut[l] = tableFirstLane<T, Kind>(u, o[l], d[l], tmin, extent, &tagOut[l], &enteringOut[l], scratch);
      return;
    }
  }
  Lines lines;
  uint32_t packet = 0; // lanes walked together; the others by tableFirst()
  if (!u.frame) {
    // As LineBoxes forms each lane's line, for all lanes at once.
    using I = typename Lines::I;
    I general = I{};
    for (int k = 0; k < 3; ++k) {
      lines.o[k] = wo[k];
      lines.inv[k] = T(1) / wd[k];
      lines.pad[k] = V{};
      lines.pos[k] = wd[k] > 0;
      const V a = lines.inv[k] > -lines.inv[k] ? lines.inv[k] : -lines.inv[k];
      general = general | (wd[k] == 0) | !(a < inf);
    }
    packet = ~Lines::bits(general) & all;
  } else {
    for (int l = 0; l < W; ++l) {
      T fo[3], fd[3], finv[3], pad[3];
      mapLineToFrame(u.frame->r, u.frame->abs, u.frame->c, u.frame->h1, o[l], d[l], fo, fd, finv, pad);
      LineBoxes<T> line(fo, fd, finv);
      line.widen(pad);
      bool general = line.general;
      for (int k = 0; k < 3; ++k)
        general = general || !(pad[k] < inf);
      lines.set(l, line);
      packet |= uint32_t(!general) << l;
    }
  }
  const T wlo = tmin - 2 * tolerance(tmin, extent);

  // Each lane's merged spans (ping-pong) and its crossing so far.
  Span<T> spans[W][2][kPacketSpans];
  Span<T> *acc[W], *tmp[W];
  int32_t accN[W];
  V best = V{} + inf;
  for (int l = 0; l < W; ++l) {
    acc[l] = spans[l][0];
    tmp[l] = spans[l][1];
    accN[l] = 0;
  }
  uint32_t found = 0; // lanes with a finite crossing so far
  // Lanes walked here: packet, less those that run out of room.
  uint32_t walking = tableStackEntries(u.depth) + 1 <= size_t(kPacketStack) ? packet : 0;

  // The lanes of `lanes` for which an entry met at tNear lies past the
  // crossing: tableWalk's pruned(), lane by lane (the same operations:
  // tolerance(max(|best|, |tNear|), extent)).
  auto prunedLanes = [&](uint32_t lanes, const V &tNear) CSGC_INLINE {
    if (!(lanes & found))
      return 0u;
    const V ab = best > -best ? best : -best, at = tNear > -tNear ? tNear : -tNear;
    const V big = ab > at ? ab : at;
    const V tol = T(kToleranceUlps) * std::numeric_limits<T>::epsilon() * (big > extent ? big : extent - V{});
    return lanes & found & Lines::bits((tNear > best) & (tNear - best > 2 * tol));
  };
  // tableWalk's visitItem() for lane l, once its span s is known.
  auto merge = [&](int l, const Span<T> &s) CSGC_INLINE {
    if (accN[l] + 1 > kPacketSpans) {
      walking &= ~(1u << l);
      return;
    }
    accN[l] = spanUnion<T>(acc[l], accN[l], &s, 1, tmp[l], extent);
    std::swap(acc[l], tmp[l]);
    int32_t tag, entering;
    best[l] = firstCrossing<T>(acc[l], accN[l], tmin, extent, &tag, &entering);
    found = (found & ~(1u << l)) | uint32_t(best[l] < inf) << l;
  };

  Entry stack[kPacketStack], aside[kPacketAside];
  int32_t top = 0, asideN = 0;
  if (walking && u.nodeCount > 0) {
    V tn, tf;
    const uint32_t met = lines.intervals(u.box, u.box + 3, wlo, tn, tf) & walking;
    if (met) {
      stack[top].node = 0;
      stack[top].lanes = met;
      stack[top++].tNear = tn;
      lines.bound(u.box, packet); // (not for packets that miss the scene)
    }
  }
  for (;;) {
    if (top == 0) {
      // An entry put aside, for the lanes whose crossing moved past it.
      for (int32_t a = 0; a < asideN && top == 0;) {
        Entry &e = aside[a];
        e.lanes &= walking;
        const uint32_t back = e.lanes & ~prunedLanes(e.lanes, e.tNear);
        if (back) {
          stack[top] = e;
          stack[top++].lanes = back;
          e.lanes &= ~back;
        }
        if (e.lanes == 0)
          e = aside[--asideN];
        else
          ++a;
      }
      if (top == 0)
        break;
    }
    const Entry e = stack[--top];
    const uint32_t lanes = e.lanes & walking;
    const uint32_t past = prunedLanes(lanes, e.tNear), live = lanes & ~past;
    if (past) {
      if (asideN == kPacketAside) {
        walking &= ~past;
      } else {
        aside[asideN] = e;
        aside[asideN++].lanes = past;
      }
    }
    if (!live)
      continue;
    if (e.node < 0) { // an item: its span for each live lane (packetSphere, packetPoly, packetMixed)
      const int32_t k = -e.node - 1;
      if constexpr (Kind == kTableSpheres) {
        const TableSphere<T> &ball = static_cast<const TableSphere<T> *>(u.items)[k];
        V t0, t1;
        const uint32_t met = packetSphere<T, W>(wo, wd, ball.c[0], ball.c[1], ball.c[2], ball.r, t0, t1) & live;
        for (uint32_t m = met; m; m &= m - 1) {
          const int l = __builtin_ctz(m);
          Span<T> s;
          convexBegin(s);
          convexAdd(s, t0[l], t1[l], 2 * (u.firstPart + ball.part));
          if (convexEnd(s, extent))
            merge(l, s);
        }
      } else {
        PacketConvex<T, W> s;
        uint32_t met;
        if constexpr (Kind == kTablePolys)
          met = packetPoly<T, W>(u, static_cast<const TablePoly *>(u.items)[k], wo, wd, live, extent, s);
        else
          met = packetMixed<T, W>(u, static_cast<const TablePoly *>(u.items)[k], o, d, wo, wd, live, extent, s);
        for (uint32_t m = met; m; m &= m - 1) {
          const int l = __builtin_ctz(m);
          merge(l, Span<T>{s.t0[l], s.t1[l], int32_t(s.tag0[l]), int32_t(s.tag1[l])});
        }
      }
      continue;
    }
    // The children the live lanes meet, nearest (by the first of those
    // lanes: the order does not change the answers) popped first.
    const TableNode<T> &n = u.nodes[e.node];
    T key[kTableArity];
    int met = 0;
    // All four boxes first, four independent chains of vector operations
    // (a box past count is empty, lo = +inf and hi = -inf: a miss), then
    // the pushes: 1.01x, 1.05x and 1.10x the rate of a test and a push per
    // child at 100, 1e4 and 1e5 spheres (tools/packet_ab.sh, -O3 code).
    uint32_t ins[kTableArity];
    V tns[kTableArity];
    for (int j = 0; j < kTableArity; ++j) {
      const T lo[3] = {n.boxes.lo[0][j], n.boxes.lo[1][j], n.boxes.lo[2][j]};
      const T hi[3] = {n.boxes.hi[0][j], n.boxes.hi[1][j], n.boxes.hi[2][j]};
      V tf;
      // (Items by interval() itself, as tableWalk() tests them: the spans
      // each lane forms are those of the items its own walk would meet.)
      ins[j] = lines.intervals(lo, hi, wlo, tns[j], tf, n.child[j] >= 0) & live;
    }
    for (int j = 0; j < kTableArity; ++j) {
      const uint32_t in = ins[j];
      if (!in)
        continue;
      const T nearest = tns[j][__builtin_ctz(in)];
      int at = met++; // insertion above top by decreasing key: the nearest last, popped first
      while (at > 0 && key[at - 1] < nearest) {
        stack[top + at] = stack[top + at - 1];
        key[at] = key[at - 1];
        --at;
      }
      stack[top + at].node = n.child[j];
      stack[top + at].lanes = in;
      stack[top + at].tNear = tns[j];
      key[at] = nearest;
    }
    // (The stack has room for what a walk of the tree's depth pushes, plus
    // the entry taken back.)
    top += met;
  }
  for (int l = 0; l < W; ++l) {
    if (!(walking >> l & 1)) {
      tOut[l] = tableFirstLane<T, Kind>(u, o[l], d[l], tmin, extent, &tagOut[l], &enteringOut[l], scratch);
    } else if (accN[l] == 0) {
      tOut[l] = inf;
      tagOut[l] = -1;
      enteringOut[l] = 0;
    } else {
      tOut[l] = firstCrossing<T>(acc[l], accN[l], tmin, extent, &tagOut[l], &enteringOut[l]);
    }
  }
}

} // namespace csgc::kernels
