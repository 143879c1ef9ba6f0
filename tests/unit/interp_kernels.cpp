// interp_kernels.cpp: the shared kernels on their own, in all three
// precisions: span algebra and its regularization (both sides of the
// tolerance), first crossings, the box cull and the half-space edge cases.
#include "runtime/kernels/bvh.h"
#include "runtime/kernels/kernels.h"
#include "runtime/kernels/table_packet.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace csgc::kernels;

namespace {

template <class T> Span<T> sp(T t0, T t1, int32_t tag0 = 0, int32_t tag1 = 0) { return {t0, t1, tag0, tag1}; }

template <class T> std::vector<Span<T>> run(int op, std::vector<Span<T>> a, std::vector<Span<T>> b, T extent = 1) {
  std::vector<Span<T>> out(a.size() + b.size() + 1);
  int32_t n = 0;
  const int32_t na = static_cast<int32_t>(a.size()), nb = static_cast<int32_t>(b.size());
  if (op == 0)
    n = spanUnion(a.data(), na, b.data(), nb, out.data(), extent);
  else if (op == 1)
    n = spanIntersection(a.data(), na, b.data(), nb, out.data(), extent);
  else
    n = spanDifference(a.data(), na, b.data(), nb, out.data(), extent);
  out.resize(n);
  return out;
}
enum { U = 0, I = 1, D = 2 };

} // namespace

TEMPLATE_TEST_CASE("kernels: span algebra", "[kernels]", float, double, long double) {
  using T = TestType;
  const T inf = std::numeric_limits<T>::infinity();
  SECTION("union merges overlaps and keeps the outer tags") {
    auto r = run<T>(U, {sp<T>(0, 2, 1, 2), sp<T>(5, 6, 3, 4)}, {sp<T>(1, 3, 5, 6)});
    REQUIRE(r.size() == 2);
    CHECK(r[0].t0 == 0);
    CHECK(r[0].t1 == 3);
    CHECK(r[0].tag0 == 1);
    CHECK(r[0].tag1 == 6);
    CHECK(r[1].t0 == 5);
  }
  SECTION("union of a span inside another") {
    auto r = run<T>(U, {sp<T>(0, 10, 1, 2)}, {sp<T>(2, 3, 5, 6)});
    REQUIRE(r.size() == 1);
    CHECK(r[0].t1 == 10);
    CHECK(r[0].tag1 == 2);
  }
  SECTION("intersection, two-pointer") {
    auto r = run<T>(I, {sp<T>(0, 2, 1, 2), sp<T>(3, 5, 3, 4)}, {sp<T>(1, 4, 5, 6)});
    REQUIRE(r.size() == 2);
    CHECK(r[0].t0 == 1);
    CHECK(r[0].tag0 == 5);
    CHECK(r[0].t1 == 2);
    CHECK(r[0].tag1 == 2);
    CHECK(r[1].t0 == 3);
    CHECK(r[1].t1 == 4);
    CHECK(r[1].tag1 == 6);
  }
  SECTION("difference flips the tags it takes from b") {
    auto r = run<T>(D, {sp<T>(0, 10, 2, 4)}, {sp<T>(2, 3, 6, 8), sp<T>(5, 12, 10, 12)});
    REQUIRE(r.size() == 2);
    CHECK(r[0].t0 == 0);
    CHECK(r[0].t1 == 2);
    CHECK(r[0].tag1 == 7);
    CHECK(r[1].t0 == 3);
    CHECK(r[1].tag0 == 9);
    CHECK(r[1].t1 == 5);
    CHECK(r[1].tag1 == 11);
  }
  SECTION("difference with b covering a, and across several a spans") {
    CHECK(run<T>(D, {sp<T>(1, 2)}, {sp<T>(0, 3)}).empty());
    auto r = run<T>(D, {sp<T>(0, 2, 2, 2), sp<T>(3, 5, 2, 2)}, {sp<T>(1, 4, 6, 8)});
    REQUIRE(r.size() == 2);
    CHECK(r[0].t1 == 1);
    CHECK(r[1].t0 == 4);
    CHECK(r[1].tag0 == 9);
  }
  SECTION("infinite spans") {
    auto r = run<T>(D, {sp<T>(-inf, inf, -1, -1)}, {sp<T>(1, 2, 4, 6)});
    REQUIRE(r.size() == 2);
    CHECK(r[0].t0 == -inf);
    CHECK(r[0].tag0 == -1);
    CHECK(r[0].tag1 == 5);
    CHECK(r[1].t1 == inf);
    auto u = run<T>(U, {sp<T>(-inf, 0, -1, 2)}, {sp<T>(0, inf, 4, -1)});
    REQUIRE(u.size() == 1);
    CHECK(u[0].t0 == -inf);
    CHECK(u[0].t1 == inf);
    CHECK(run<T>(I, {sp<T>(-inf, 0)}, {sp<T>(1, inf)}).empty());
  }
}

TEMPLATE_TEST_CASE("kernels: regularization on both sides of the tolerance", "[kernels]", float, double,
                   long double) {
  using T = TestType;
  const T extent = 10;
  const T t = 7;
  const T tol = tolerance(t, extent);
  REQUIRE(tol > 0);
  REQUIRE(tol == T(kToleranceUlps) * std::numeric_limits<T>::epsilon() * extent);
  CHECK(tolerance(T(1000), extent) == T(kToleranceUlps) * std::numeric_limits<T>::epsilon() * 1000);
  SECTION("a gap within the tolerance is closed, one of 4x survives") {
    CHECK(run<T>(U, {sp<T>(1, t)}, {sp<T>(t + tol / 2, 9)}, extent).size() == 1);
    CHECK(run<T>(U, {sp<T>(1, t)}, {sp<T>(t + 4 * tol, 9)}, extent).size() == 2);
    // a difference leaving a thin gap
    CHECK(run<T>(D, {sp<T>(1, 9)}, {sp<T>(t, t + tol / 2)}, extent).size() == 1);
    CHECK(run<T>(D, {sp<T>(1, 9)}, {sp<T>(t, t + 4 * tol)}, extent).size() == 2);
  }
  SECTION("a sliver within the tolerance is dropped, one of 4x survives") {
    CHECK(run<T>(I, {sp<T>(1, t)}, {sp<T>(t - tol / 2, 9)}, extent).empty());
    CHECK(run<T>(I, {sp<T>(1, t)}, {sp<T>(t - 4 * tol, 9)}, extent).size() == 1);
    CHECK(run<T>(D, {sp<T>(1, t)}, {sp<T>(1 + tol / 2, 9)}, extent).empty());
    CHECK(run<T>(D, {sp<T>(1, t)}, {sp<T>(1 + 4 * tol, 9)}, extent).size() == 1);
  }
  SECTION("convexEnd drops points and tangent touches") {
    Span<T> s;
    convexBegin(s);
    convexAdd(s, T(2), T(2), 0);
    CHECK_FALSE(convexEnd(s, extent));
    convexBegin(s);
    convexAdd(s, T(2), T(2) + tol / 2, 0);
    CHECK_FALSE(convexEnd(s, extent));
    convexBegin(s);
    convexAdd(s, T(2), T(2) + 4 * tol, 0);
    CHECK(convexEnd(s, extent));
    convexBegin(s);
    CHECK(convexEnd(s, extent)); // the whole line
  }
}

TEMPLATE_TEST_CASE("kernels: a union's spans and tags do not depend on the order of its operands", "[kernels]", float,
                   double, long double) {
  // Children merged in any order (the BVH walks merge them nearest first,
  // the fold in the scene's order, the packets lane by lane) give the same
  // list, tags included: at equal starts and at equal ends the lower tag.
  using T = TestType;
  const T extent = 4, tol = tolerance(T(1), extent);
  SECTION("equal ends: the lower tag, however the union was grouped") {
    const std::vector<Span<T>> a{sp<T>(0, 3, 1, 11)}, b{sp<T>(1, 5, 2, 12)}, c{sp<T>(T(0.5), 5, 3, 13)};
    for (const auto &u : {run<T>(U, run<T>(U, a, b), c), run<T>(U, run<T>(U, a, c), b), run<T>(U, run<T>(U, b, c), a),
                          run<T>(U, c, run<T>(U, b, a))}) {
      REQUIRE(u.size() == 1);
      CHECK(u[0].t0 == 0);
      CHECK(u[0].tag0 == 1);
      CHECK(u[0].t1 == 5);
      CHECK(u[0].tag1 == 12);
    }
  }
  SECTION("equal starts: the lower tag") {
    const std::vector<Span<T>> a{sp<T>(1, 2, 7, 17)}, b{sp<T>(1, 3, 4, 14)};
    for (const auto &u : {run<T>(U, a, b), run<T>(U, b, a)}) {
      REQUIRE(u.size() == 1);
      CHECK(u[0].tag0 == 4);
      CHECK(u[0].tag1 == 14);
    }
  }
  SECTION("random children on a grid (ties everywhere), merged in random orders") {
    std::mt19937 rng(3);
    auto end = [&] { return T(int(rng() % 13) - 6) / 4 + (rng() % 4 == 0 ? tol * T(int(rng() % 5) - 2) / 2 : T(0)); };
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<std::vector<Span<T>>> kids;
      int tag = 0;
      for (int k = 0; k < 6; ++k) {
        T x = end(), y = end();
        if (y < x)
          std::swap(x, y);
        if (detail::spanShort(x, y, extent))
          continue;
        kids.push_back({sp<T>(x, y, tag, tag + 1)});
        tag += 2;
      }
      std::vector<Span<T>> first;
      for (int order = 0; order < 6; ++order) {
        std::shuffle(kids.begin(), kids.end(), rng);
        std::vector<Span<T>> acc;
        for (const auto &k : kids)
          acc = run<T>(U, acc, k, extent);
        if (order == 0) {
          first = acc;
          continue;
        }
        REQUIRE(acc.size() == first.size());
        for (size_t i = 0; i < acc.size(); ++i) {
          CHECK(acc[i].t0 == first[i].t0);
          CHECK(acc[i].t1 == first[i].t1);
          CHECK(acc[i].tag0 == first[i].tag0);
          CHECK(acc[i].tag1 == first[i].tag1);
        }
      }
    }
  }
}

TEMPLATE_TEST_CASE("kernels: convex leaf keeps the winning tags", "[kernels]", float, double, long double) {
  using T = TestType;
  Span<T> s;
  convexBegin(s);
  convexAdd(s, T(1), T(5), 0);
  convexAdd(s, T(2), T(9), 2);
  convexAdd(s, -std::numeric_limits<T>::infinity(), T(4), 4);
  CHECK(s.t0 == 2);
  CHECK(s.tag0 == 2);
  CHECK(s.t1 == 4);
  CHECK(s.tag1 == 4);
  // A missing part (t0 = +inf, t1 = -inf) empties the leaf without a branch.
  T m0, m1;
  const T o[3] = {0, 0, 5}, d[3] = {1, 0, 0};
  CHECK_FALSE(halfSpaceInterval(o, d, T(0), T(0), T(1), T(1), m0, m1));
  convexAdd(s, m0, m1, 6);
  CHECK_FALSE(convexEnd(s, T(1)));
}

TEMPLATE_TEST_CASE("kernels: first crossing", "[kernels]", float, double, long double) {
  using T = TestType;
  const T inf = std::numeric_limits<T>::infinity();
  const T extent = 1;
  std::vector<Span<T>> s{sp<T>(-inf, -1, -1, 2), sp<T>(1, 2, 4, 6), sp<T>(3, inf, 8, -1)};
  int32_t tag = 0, entering = 0;
  CHECK(firstCrossing(s.data(), 3, T(-5), extent, &tag, &entering) == -1);
  CHECK(tag == 2);
  CHECK(entering == 0);
  CHECK(firstCrossing(s.data(), 3, T(0), extent, &tag, &entering) == 1);
  CHECK(entering == 1);
  CHECK(firstCrossing(s.data(), 3, T(1.5), extent, &tag, &entering) == 2);
  CHECK(tag == 6);
  CHECK(firstCrossing(s.data(), 3, T(2.5), extent, &tag, &entering) == 3);
  CHECK(firstCrossing(s.data(), 3, T(4), extent, &tag, &entering) == inf); // infinite ends don't count
  CHECK(tag == -1);
  // Within the tolerance below tmin: counts, reported as tmin.
  const T tol = tolerance(T(2), extent);
  CHECK(firstCrossing(s.data(), 3, T(2) + tol / 2, extent, &tag, &entering) == T(2) + tol / 2);
  CHECK(tag == 6);
  CHECK(firstCrossing(s.data(), 3, T(2) + 4 * tol, extent, &tag, &entering) == 3);
}

TEMPLATE_TEST_CASE("kernels: line against box", "[kernels]", float, double, long double) {
  using T = TestType;
  const T inf = std::numeric_limits<T>::infinity();
  const T lo[3] = {0, 0, 0}, hi[3] = {1, 1, 1};
  const T o[3] = {-1, 0.5, 0.5};
  const T dx[3] = {1, 0, 0}, dxm[3] = {1, -T(0), -T(0)}, dback[3] = {-1, 0, 0};
  CHECK_FALSE(lineMissesBox(o, dx, lo, hi));
  CHECK_FALSE(lineMissesBox(o, dxm, lo, hi));
  CHECK_FALSE(lineMissesBox(o, dback, lo, hi)); // whole line, not a ray
  const T above[3] = {-1, 1.5, 0.5};
  CHECK(lineMissesBox(above, dx, lo, hi));
  CHECK(lineMissesBox(above, dxm, lo, hi));
  // Origin exactly on a slab plane with a zero component: no 0 * inf NaN.
  const T onPlane[3] = {-1, 1, 0};
  CHECK_FALSE(lineMissesBox(onPlane, dx, lo, hi));
  CHECK_FALSE(lineMissesBox(onPlane, dxm, lo, hi));
  // A subnormal component whose reciprocal overflows.
  const T tiny = std::numeric_limits<T>::denorm_min();
  const T dt[3] = {1, -tiny, 0}; // y falls below 1 at once: inside over x in [0, 1]
  CHECK_FALSE(lineMissesBox(onPlane, dt, lo, hi));
  // Unbounded and empty boxes.
  const T ilo[3] = {-inf, -inf, 0}, ihi[3] = {inf, inf, inf};
  const T dz[3] = {0.3, 0.4, -1};
  CHECK_FALSE(lineMissesBox(o, dz, ilo, ihi));
  const T elo[3] = {inf, inf, inf}, ehi[3] = {-inf, -inf, -inf};
  CHECK(lineMissesBox(o, dz, elo, ehi));
  CHECK(lineMissesBox(o, dx, elo, ehi));
  // A diagonal that only grazes the corner (1, 1): kept (conservative).
  const T oc[3] = {0, 2, 0.5}, dc[3] = {1, -1, 0};
  CHECK_FALSE(lineMissesBox(oc, dc, lo, hi));
  const T od[3] = {0, 2.01, 0.5};
  CHECK(lineMissesBox(od, dc, lo, hi));

  // With the reciprocals precomputed: the same answers in every case above.
  auto withInv = [](const T *oo, const T *dd, const T *l, const T *h) {
    const T inv[3] = {T(1) / dd[0], T(1) / dd[1], T(1) / dd[2]};
    return lineMissesBox(oo, dd, l, h, inv);
  };
  CHECK_FALSE(withInv(o, dx, lo, hi));
  CHECK_FALSE(withInv(o, dxm, lo, hi));
  CHECK_FALSE(withInv(o, dback, lo, hi));
  CHECK(withInv(above, dx, lo, hi));
  CHECK(withInv(above, dxm, lo, hi));
  CHECK_FALSE(withInv(onPlane, dx, lo, hi));
  CHECK_FALSE(withInv(onPlane, dxm, lo, hi));
  CHECK_FALSE(withInv(onPlane, dt, lo, hi)); // 1 / -tiny = -inf, and 0 * -inf must not be NaN
  CHECK_FALSE(withInv(o, dz, ilo, ihi));
  CHECK(withInv(o, dz, elo, ehi));
  CHECK(withInv(o, dx, elo, ehi));
  CHECK_FALSE(withInv(oc, dc, lo, hi));
  CHECK(withInv(od, dc, lo, hi));
  // The BVH's interval agrees, with and without reciprocals.
  T n0, f0, n1, f1;
  const T inv[3] = {T(1) / dt[0], T(1) / dt[1], T(1) / dt[2]};
  CHECK(lineBoxInterval(onPlane, dt, lo, hi, n0, f0));
  CHECK(lineBoxInterval(onPlane, dt, lo, hi, n1, f1, inv));
  CHECK(n0 <= T(1));
  CHECK(n1 <= T(1));
  CHECK(f0 >= T(2));
  CHECK(f1 >= T(2));
}

// f(o, d, inv) over lines with directions of zero (both signs), subnormal
// and ordinary components, from origins inside, outside and on the planes of
// the box tests' boxes.
template <class T, class F> void forEachLine(F f) {
  const T tiny = std::numeric_limits<T>::denorm_min();
  const T comps[] = {T(0), -T(0), tiny, -tiny, T(1), T(-1), T(0.37), T(-2.5)};
  const T origins[] = {T(0), T(1), T(-1), T(0.5), T(3)};
  for (T dx : comps)
    for (T dy : comps)
      for (T dz : comps) {
        const T d[3] = {dx, dy, dz};
        if (dx == 0 && dy == 0 && dz == 0)
          continue;
        const T inv[3] = {T(1) / dx, T(1) / dy, T(1) / dz};
        for (T ox : origins)
          for (T oy : origins) {
            const T o[3] = {ox, oy, T(0.5)};
            f(o, d, inv);
          }
      }
}

TEMPLATE_TEST_CASE("kernels: LineBoxes gives lineBoxInterval's and lineMissesBox's answers bit for bit", "[kernels]", float,
                   double, long double) {
  using T = TestType;
  const T inf = std::numeric_limits<T>::infinity();
  // Boxes finite, half-infinite and flat.
  const T boxes[][6] = {{0, 0, 0, 1, 1, 1},       {-1, -1, -1, 1, 1, 1}, {0.5, 0, -inf, 0.5, 2, inf},
                        {-inf, -inf, 0, inf, inf, 1}, {1, 1, 1, 3, 3, 3}};
  int checked = 0, differing = 0;
  forEachLine<T>([&](const T o[3], const T d[3], const T inv[3]) {
    const LineBoxes<T> lines(o, d, inv);
    // Widened boxes (a BVH in a frame): as the box widened by hand.
    LineBoxes<T> wide(o, d, inv);
    const T pad[3] = {T(0.25), T(0), T(1e-3)};
    wide.widen(pad);
    for (const auto &b : boxes) {
      T wb[6];
      for (int k = 0; k < 3; ++k) {
        wb[k] = b[k] - pad[k];
        wb[3 + k] = b[3 + k] + pad[k];
      }
      // line's answers for b against the plain functions' for bb.
      auto check = [&](const LineBoxes<T> &line, const T *bb) {
        T n0 = 0, f0 = 0, n1 = 0, f1 = 0;
        bool a = lineBoxInterval(o, d, bb, bb + 3, n0, f0, inv);
        bool c = line.interval(b, n1, f1);
        ++checked;
        if (lineMissesBox(o, d, bb, bb + 3, inv) != line.misses(b))
          ++differing;
        if (a != c || (a && (!(n0 == n1 || (n0 != n0 && n1 != n1)) || !(f0 == f1 || (f0 != f0 && f1 != f1)))))
          ++differing;
      };
      check(lines, b);
      check(wide, wb);
    }
  });
  CHECK(checked > 10000);
  CHECK(differing == 0);
}

TEMPLATE_TEST_CASE("kernels: a wide node's box tests give LineBoxes::interval's answers box by box", "[kernels]", float,
                   double, long double) {
  using T = TestType;
  constexpr int W = 4;
  const T inf = std::numeric_limits<T>::infinity();
  const T boxes[][6] = {{0, 0, 0, 1, 1, 1},       {-1, -1, -1, 1, 1, 1}, {0.5, 0, -inf, 0.5, 2, inf},
                        {-inf, -inf, 0, inf, inf, 1}, {1, 1, 1, 3, 3, 3}, {-3, 0.25, 0.5, -2, 0.75, 0.625}};
  const T windows[][2] = {{-inf, inf}, {T(0.2), T(1.5)}, {T(-2), T(-0.5)}};
  const int nb = int(std::size(boxes));
  int checked = 0, differing = 0, hits = 0;
  forEachLine<T>([&](const T o[3], const T d[3], const T inv[3]) {
    for (bool padded : {false, true}) {
      LineBoxes<T> line(o, d, inv);
      const T pad[3] = {T(0.25), T(0), T(1e-3)};
      if (padded)
        line.widen(pad);
      // Boxes first .. first + count - 1 in lanes 0 .. count - 1,
      // the rest empty.
      for (int first = 0; first < nb; ++first)
        for (int count = 1; count <= W; ++count) {
          WideBoxes<T, W> wb;
          for (int j = 0; j < W; ++j)
            for (int k = 0; k < 3; ++k) {
              wb.lo[k][j] = j < count ? boxes[(first + j) % nb][k] : inf;
              wb.hi[k][j] = j < count ? boxes[(first + j) % nb][3 + k] : -inf;
            }
          for (const auto &win : windows) {
            T tn[W], tf[W];
            const unsigned mask = wideIntervals<T, W>(line, wb, count, win[0], win[1], tn, tf);
            for (int j = 0; j < W; ++j) {
              ++checked;
              T n = 0, f = 0;
              const bool meets = j < count && line.interval(boxes[(first + j) % nb], n, f) &&
                                 f >= win[0] && n <= win[1];
              hits += meets;
              if (meets != bool(mask >> j & 1) || (meets && (!(n == tn[j]) || !(f == tf[j]))))
                ++differing;
            }
          }
        }
    }
  });
  CHECK(checked > 100000);
  CHECK(hits > checked / 10);
  CHECK(differing == 0);
}

// The lines of forEachLine that are not general (the packets' box tests).
template <class T> struct PacketTestLine {
  T o[3], d[3], inv[3];
};
template <class T> std::vector<PacketTestLine<T>> packetTestLines() {
  std::vector<PacketTestLine<T>> all;
  forEachLine<T>([&](const T o[3], const T d[3], const T inv[3]) {
    if (LineBoxes<T>(o, d, inv).general)
      return;
    PacketTestLine<T> l;
    for (int k = 0; k < 3; ++k)
      l.o[k] = o[k], l.d[k] = d[k], l.inv[k] = inv[k];
    all.push_back(l);
  });
  return all;
}

// Lanes l of `packet`: the lines all[first + l], widened by pad if any
// (line: the same lines one by one).
template <class T, int W>
void setPacket(const std::vector<PacketTestLine<T>> &all, size_t first, const T *pad, std::vector<LineBoxes<T>> &line,
               PacketLines<T, W> &packet) {
  line.clear();
  line.reserve(W);
  for (int l = 0; l < W; ++l) {
    const PacketTestLine<T> &x = all[first + l];
    line.emplace_back(x.o, x.d, x.inv);
    if (pad)
      line.back().widen(pad);
    packet.set(l, line.back());
  }
}

TEMPLATE_TEST_CASE("kernels: a packet's box tests give LineBoxes::interval's answers lane by lane", "[kernels]",
                   float, double) {
  // PacketLines (table_packet.h): W lines of forEachLine (those that are not
  // general; each lane a different one), padded and not, against boxes
  // finite, half-infinite and flat, with windows.
  using T = TestType;
  constexpr int W = 16 / (sizeof(T) / 4) / 1; // the AVX-512 widths: 16 floats, 8 doubles
  const T inf = std::numeric_limits<T>::infinity();
  const T boxes[][6] = {{0, 0, 0, 1, 1, 1},       {-1, -1, -1, 1, 1, 1}, {0.5, 0, -inf, 0.5, 2, inf},
                        {-inf, -inf, 0, inf, inf, 1}, {1, 1, 1, 3, 3, 3}, {-3, 0.25, 0.5, -2, 0.75, 0.625}};
  const T windows[] = {-inf, T(0.2), T(1.5), T(-2)};
  const std::vector<PacketTestLine<T>> all = packetTestLines<T>();
  REQUIRE(all.size() > 1000);
  int checked = 0, differing = 0, hits = 0;
  const T pad[3] = {T(0.25), T(0), T(1e-3)};
  for (bool padded : {false, true})
    for (size_t first = 0; first + W <= all.size(); first += W / 2) {
      PacketLines<T, W> lanes;
      std::vector<LineBoxes<T>> line;
      setPacket(all, first, padded ? pad : nullptr, line, lanes);
      for (const auto &b : boxes)
        for (T wlo : windows) {
          typename PacketLines<T, W>::V tn, tf;
          const uint32_t mask = lanes.intervals(b, b + 3, wlo, tn, tf);
          for (int l = 0; l < W; ++l) {
            ++checked;
            T n = 0, f = 0;
            const bool meets = line[l].interval(b, n, f) && f >= wlo;
            hits += meets;
            if (meets != bool(mask >> l & 1) || (meets && (!(n == tn[l]) || !(f == tf[l]))))
              ++differing;
          }
        }
    }
  CHECK(checked > 50000);
  CHECK(hits > checked / 10);
  CHECK(differing == 0);
}

TEMPLATE_TEST_CASE("kernels: a packet's bounded box tests contain LineBoxes::interval's, widened by at most the bound",
                   "[kernels]", float, double) {
  // PacketLines::bound (table_packet.h): one widening per lane for every box
  // within a root box, from a bound on |t| over the root box. Where a lane's
  // line meets a box (interval()), the loose test meets it too, with an
  // interval that contains interval()'s and is at most the lane's widening
  // wider at each end; the slab ends of every box it meets lie within the
  // bound; and an unbounded root box leaves the tests exact.
  using T = TestType;
  constexpr int W = 16 / (sizeof(T) / 4) / 1;
  const T u = std::numeric_limits<T>::epsilon() / 2;
  const T slack = 2 * (3 * u / (1 - 3 * u));
  const T root[6] = {-3, -1, -1, 3, 3, 3};
  const T boxes[][6] = {{0, 0, 0, 1, 1, 1}, {-1, -1, -1, 1, 1, 1}, {0.5, 0, -1, 0.5, 2, 1},
                        {1, 1, 1, 3, 3, 3}, {-3, 0.25, 0.5, -2, 0.75, 0.625}, {-3, -1, -1, 3, 3, 3}};
  const std::vector<PacketTestLine<T>> all = packetTestLines<T>();
  REQUIRE(all.size() > 1000);
  int checked = 0, hits = 0, missed = 0, outside = 0, tooWide = 0, beyondBound = 0, exactOnes = 0;
  const T pad[3] = {T(0.25), T(0), T(1e-3)};
  const uint32_t lanes = W == 32 ? ~0u : (1u << W) - 1;
  for (bool padded : {false, true})
    for (size_t first = 0; first + W <= all.size(); first += W / 2) {
      PacketLines<T, W> packet;
      std::vector<LineBoxes<T>> line;
      setPacket(all, first, padded ? pad : nullptr, line, packet);
      packet.bound(root, lanes);
      if (!packet.bounded) // (lines from far away: a bound that overflows)
        continue;
      for (int l = 0; l < W; ++l) { // the bound, against one formed in long double
        const PacketTestLine<T> &x = all[first + l];
        long double r = 0, dInf = 0;
        for (int k = 0; k < 3; ++k) {
          const long double c = ((long double)root[k] + root[3 + k]) / 2;
          r += std::fabs(x.o[k] - c) + ((long double)root[3 + k] - root[k]) / 2 + (padded ? pad[k] : 0);
          dInf = std::max(dInf, 1 / std::fabs((long double)x.inv[k]));
        }
        const long double bound = r / dInf;
        CHECK(packet.widening[l] >= slack * bound);
        CHECK(packet.widening[l] <= slack * bound * (1 + 64 * (long double)u));
      }
      for (const auto &b : boxes)
        for (T wlo : {-std::numeric_limits<T>::infinity(), T(0.2), T(-2)}) {
          typename PacketLines<T, W>::V tn, tf;
          const uint32_t mask = packet.intervals(b, b + 3, wlo, tn, tf, true);
          for (int l = 0; l < W; ++l) {
            ++checked;
            T n = 0, f = 0;
            const bool meets = line[l].interval(b, n, f) && f >= wlo;
            hits += meets;
            if (meets && !(mask >> l & 1))
              ++missed;
            if (meets && (!(tn[l] <= n) || !(tf[l] >= f)))
              ++outside;
            if (meets && (n - tn[l] > packet.widening[l] * (1 + 4 * u) || tf[l] - f > packet.widening[l] * (1 + 4 * u)))
              ++tooWide;
            T rn, rf;
            line[l].slabs(b, rn, rf);
            if (mask >> l & 1 && meets && std::max(std::fabs(rn), std::fabs(rf)) > packet.widening[l] / slack)
              ++beyondBound;
          }
        }
    }
  // An unbounded root box: no bound, and intervals() as interval() (the
  // test above).
  {
    PacketLines<T, W> packet;
    for (int l = 0; l < W; ++l)
      packet.set(l, LineBoxes<T>(all[l].o, all[l].d, all[l].inv));
    const T inf = std::numeric_limits<T>::infinity();
    const T open[6] = {-inf, -1, -1, 3, 3, 3};
    packet.bound(open, lanes);
    CHECK_FALSE(packet.bounded);
    typename PacketLines<T, W>::V tn, tf, en, ef;
    const uint32_t loose = packet.intervals(boxes[0], boxes[0] + 3, -inf, tn, tf, true);
    const uint32_t exact = packet.intervals(boxes[0], boxes[0] + 3, -inf, en, ef);
    exactOnes += loose == exact;
    for (int l = 0; l < W; ++l)
      exactOnes += (!(loose >> l & 1) || (tn[l] == en[l] && tf[l] == ef[l]));
  }
  CHECK(checked > 50000);
  CHECK(hits > checked / 10);
  CHECK(missed == 0);
  CHECK(outside == 0);
  CHECK(tooWide == 0);
  CHECK(beyondBound == 0);
  CHECK(exactOnes == W + 1);
}

TEMPLATE_TEST_CASE("kernels: a packet's ball test gives sphereInterval's roots lane by lane", "[kernels]", float,
                   double) {
  // packetSphere (table_packet.h) against sphereInterval, bit for bit:
  // random lines, lines through the centre, tangent (from the tangent point
  // too: a double root at 0), and lines with zero direction components, into
  // balls of several sizes.
  using T = TestType;
  constexpr int W = 16 / (sizeof(T) / 4);
  using V = typename PacketLines<T, W>::V;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2, 2);
  int checked = 0, differing = 0, hits = 0;
  for (int p = 0; p < 3000; ++p) {
    const T c[3] = {T(u(rng)), T(u(rng)), T(u(rng))}, r = T(std::fabs(u(rng)) / 2 + 1e-3);
    V o[3], d[3];
    for (int l = 0; l < W; ++l) {
      T lo[3], ld[3];
      for (int k = 0; k < 3; ++k) {
        lo[k] = T(u(rng));
        ld[k] = T(u(rng));
      }
      switch ((p + l) % 7) {
      case 5: // from the tangent point along the tangent: a double root at 0
        lo[0] = c[0] + r, lo[1] = c[1], lo[2] = c[2];
        ld[0] = 0, ld[1] = T(u(rng)), ld[2] = 0;
        break;
      case 1: // through the centre
        for (int k = 0; k < 3; ++k)
          ld[k] = c[k] - lo[k];
        break;
      case 2: // tangent: offset by r from the centre, across
        lo[0] = c[0] + r, lo[1] = c[1] - 3, lo[2] = c[2];
        ld[0] = 0, ld[1] = 1, ld[2] = 0;
        break;
      case 3: // a zero direction component
        ld[l % 3] = 0;
        break;
      case 4: // the origin at the centre
        for (int k = 0; k < 3; ++k)
          lo[k] = c[k];
        break;
      default:
        break;
      }
      for (int k = 0; k < 3; ++k) {
        o[k][l] = lo[k];
        d[k][l] = ld[k];
      }
    }
    V t0, t1;
    const uint32_t mask = packetSphere<T, W>(o, d, c[0], c[1], c[2], r, t0, t1);
    for (int l = 0; l < W; ++l) {
      const T lo[3] = {o[0][l], o[1][l], o[2][l]}, ld[3] = {d[0][l], d[1][l], d[2][l]};
      T a = 0, b = 0;
      const bool met = sphereInterval<T>(lo, ld, c[0], c[1], c[2], r, a, b);
      ++checked;
      hits += met;
      if (met != bool(mask >> l & 1) || (met && (!(a == t0[l]) || !(b == t1[l]) ||
                                                 std::signbit(a) != std::signbit(t0[l]))))
        ++differing;
    }
  }
  CHECK(checked > 20000);
  CHECK(hits > checked / 4);
  CHECK(differing == 0);
}

TEMPLATE_TEST_CASE("kernels: a slab's second plane from the first one's dot products", "[kernels]", float, double) {
  // For -n, halfSpaceInterval's dot products are exactly -(n.d) and s' + n.o
  // (no contraction): the interpreter forms them once per slab.
  using T = TestType;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  int same = 0, total = 0;
  for (int r = 0; r < 20000; ++r) {
    T o[3], d[3], n[3];
    for (int k = 0; k < 3; ++k) {
      o[k] = T(u(rng));
      d[k] = r % 5 == 0 && k == 2 ? T(0) : T(u(rng));
      n[k] = r % 7 == 0 && k == 0 ? T(0) : T(u(rng));
    }
    const T s2 = T(u(rng));
    T a0, a1, b0, b1;
    bool a = halfSpaceInterval(o, d, -n[0], -n[1], -n[2], s2, a0, a1);
    const T nd = n[0] * d[0] + n[1] * d[1] + n[2] * d[2];
    const T no = n[0] * o[0] + n[1] * o[1] + n[2] * o[2];
    bool b = halfSpaceFrom(-nd, s2 + no, b0, b1);
    ++total;
    same += a == b && a0 == b0 && a1 == b1;
  }
  CHECK(same == total);
}

TEMPLATE_TEST_CASE("kernels: half-space edge cases", "[kernels]", float, double, long double) {
  using T = TestType;
  const T inf = std::numeric_limits<T>::infinity();
  T t0, t1;
  // In the plane z = 0 of {z <= 0} with +0 and -0 direction components and
  // origins at +-1e-30.
  for (T z0 : {T(0), -T(0)}) {
    const T o[3] = {0, 0, 0}, d[3] = {1, 0, z0};
    CHECK(halfSpaceInterval(o, d, T(0), T(0), T(1), T(0), t0, t1));
    CHECK(t0 == -inf);
    CHECK(t1 == inf);
    const T above[3] = {0, 0, T(1e-30)}, below[3] = {0, 0, T(-1e-30)};
    CHECK_FALSE(halfSpaceInterval(above, d, T(0), T(0), T(1), T(0), t0, t1));
    CHECK_FALSE(std::isnan(t0));
    CHECK(halfSpaceInterval(below, d, T(0), T(0), T(1), T(0), t0, t1));
  }
  const T o[3] = {0, 0, 5}, down[3] = {0, 0, -2}, up[3] = {0, 0, 2};
  CHECK(halfSpaceInterval(o, down, T(0), T(0), T(1), T(1), t0, t1));
  CHECK(t0 == 2);
  CHECK(t1 == inf);
  CHECK(halfSpaceInterval(o, up, T(0), T(0), T(1), T(1), t0, t1));
  CHECK(t0 == -inf);
  CHECK(t1 == -2);
}

TEMPLATE_TEST_CASE("kernels: normals", "[kernels]", float, double, long double) {
  using T = TestType;
  T n[3];
  const T x[3] = {3, 4, 7};
  sphereNormal(x, T(0), T(0), T(7), n);
  CHECK(n[0] == Approx(0.6));
  CHECK(n[1] == Approx(0.8));
  cylinderNormal(x, T(0), T(0), T(0), T(0), T(0), T(1), n);
  CHECK(n[0] == Approx(0.6));
  CHECK(n[2] == Approx(0).margin(1e-6));
  const T onAxis[3] = {0, 0, 3};
  cylinderNormal(onAxis, T(0), T(0), T(0), T(0), T(0), T(1), n); // degenerate: still unit
  CHECK(n[0] * n[0] + n[1] * n[1] + n[2] * n[2] == Approx(1));
  CHECK(n[2] == 0);
  const T onCone[3] = {1, 0, 1};
  coneNormal(onCone, T(0), T(0), T(0), T(0), T(0), T(1), T(std::sqrt(0.5L)), T(std::sqrt(0.5L)), n);
  CHECK(n[0] == Approx(std::sqrt(0.5)));
  CHECK(n[2] == Approx(-std::sqrt(0.5)));
  const T apex[3] = {0, 0, 0};
  coneNormal(apex, T(0), T(0), T(0), T(0), T(0), T(1), T(0.5), T(std::sqrt(0.75L)), n);
  CHECK(n[2] == -1);
}
