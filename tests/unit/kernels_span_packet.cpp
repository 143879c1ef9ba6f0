// The packet span booleans (runtime/kernels/span_packet.h) against the scalar
// kernels of spans.h, lane by lane and bit for bit.
#include "runtime/kernels/kernels.h"
#include "runtime/kernels/span_packet.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

using namespace csgc::kernels;

// The kernels' vectors of 16 floats and 8 doubles pass by value between the
// inlined helpers of this file only: GCC's note that their ABI differs with
// AVX-512 enabled concerns calls between files built with and without it.
#pragma GCC diagnostic ignored "-Wpsabi"

namespace {

template <class T> bool sameBits(T a, T b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Random regularized span lists of at most `cap` spans: singletons folded
// through spanUnion (so merged where they touch), their ends on a coarse grid
// with offsets about the tolerance (ties, gaps and spans on both sides of
// it), some ends infinite (tag -1), tags distinct per end.
template <class T> struct ListMaker {
  std::mt19937 rng{7};
  T extent = 2;
  int nextTag = 0;

  T end() {
    const T tol = tolerance<T>(T(1), extent);
    const T grid = T(int(rng() % 17) - 8) / 4;
    switch (rng() % 6) {
    case 0: return grid + tol * T(int(rng() % 5) - 2) / 2; // within or about the tolerance
    case 1: return grid + tol * T(int(rng() % 9) - 4) * 4;
    default: return grid;
    }
  }

  std::vector<Span<T>> list(int cap) {
    const T inf = std::numeric_limits<T>::infinity();
    std::vector<Span<T>> acc;
    const int count = int(rng() % (cap + 1));
    for (int s = 0; s < count; ++s) {
      T a = end(), b = end();
      if (b < a)
        std::swap(a, b);
      if (rng() % 9 == 0)
        a = -inf;
      if (rng() % 9 == 0)
        b = inf;
      const Span<T> one{a, b, std::isinf(a) ? -1 : nextTag++, std::isinf(b) ? -1 : nextTag++};
      if (detail::spanShort(a, b, extent))
        continue; // what convexEnd drops
      std::vector<Span<T>> out(acc.size() + 1);
      out.resize(spanUnion<T>(acc.data(), int32_t(acc.size()), &one, 1, out.data(), extent));
      acc = out;
    }
    return acc;
  }
};

template <class T, int W> struct Packet {
  using P = PacketSpans<T, W>;
  std::vector<T> storage;
  typename P::List list;
  typename P::I n{};

  explicit Packet(int cap) : storage(4 * cap * W, T(0)) { list = P::at(storage.data(), cap); }
  void set(int l, const std::vector<Span<T>> &s) {
    for (size_t p = 0; p < s.size(); ++p) {
      list.t0[p * W + l] = s[p].t0;
      list.t1[p * W + l] = s[p].t1;
      list.tag0[p * W + l] = s[p].tag0;
      list.tag1[p * W + l] = s[p].tag1;
    }
    n[l] = typename P::Int(s.size());
  }
  // Lane l's list equals `want`, bit for bit.
  bool laneIs(int l, const std::vector<Span<T>> &want) const {
    if (n[l] != typename P::Int(want.size()))
      return false;
    for (size_t p = 0; p < want.size(); ++p)
      if (!sameBits(list.t0[p * W + l], want[p].t0) || !sameBits(list.t1[p * W + l], want[p].t1) ||
          list.tag0[p * W + l] != want[p].tag0 || list.tag1[p * W + l] != want[p].tag1)
        return false;
    return true;
  }
};

template <class T, int W> void checkLanes(int capA, int capB, int &checked, int &differing, int &nonEmpty) {
  ListMaker<T> make;
  make.rng.seed(unsigned(31 * capA + capB));
  const T inf = std::numeric_limits<T>::infinity();
  for (int round = 0; round < 300; ++round) {
    Packet<T, W> a(capA), b(capB);
    std::vector<std::vector<Span<T>>> la(W), lb(W);
    for (int l = 0; l < W; ++l) {
      la[l] = make.list(capA);
      lb[l] = make.list(capB);
      a.set(l, la[l]);
      b.set(l, lb[l]);
    }
    for (int op = 0; op < 3; ++op) {
      const int cap = op == 1 ? capA + capB - 1 : capA + capB;
      Packet<T, W> out(cap);
      using P = PacketSpans<T, W>;
      if (op == 0)
        P::unite(a.list, a.n, b.list, b.n, out.list, out.n, make.extent);
      else if (op == 1)
        P::intersect(a.list, a.n, b.list, b.n, out.list, out.n, make.extent);
      else
        P::subtract(a.list, a.n, b.list, b.n, out.list, out.n, make.extent);
      // (-0: the crossing at a span that starts before it is tmin itself,
      // sign and all.)
      const T tmins[] = {-inf, make.end(), make.end(), T(0), -T(0)};
      const T tmin = tmins[round % 5];
      T t[W];
      int32_t tag[W], entering[W];
      P::first(out.list, out.n, tmin, make.extent, t, tag, entering);
      for (int l = 0; l < W; ++l) {
        std::vector<Span<T>> want(capA + capB + 1);
        const int32_t na = int32_t(la[l].size()), nb = int32_t(lb[l].size());
        int32_t n = op == 0   ? spanUnion<T>(la[l].data(), na, lb[l].data(), nb, want.data(), make.extent)
                    : op == 1 ? spanIntersection<T>(la[l].data(), na, lb[l].data(), nb, want.data(), make.extent)
                              : spanDifference<T>(la[l].data(), na, lb[l].data(), nb, want.data(), make.extent);
        want.resize(n);
        int32_t wantTag = 0, wantEntering = 0;
        const T wantT = firstCrossing<T>(want.data(), n, tmin, make.extent, &wantTag, &wantEntering);
        ++checked;
        nonEmpty += n > 0;
        if (!out.laneIs(l, want) || !sameBits(t[l], wantT) || tag[l] != wantTag || entering[l] != wantEntering)
          ++differing;
      }
    }
  }
}

} // namespace

TEMPLATE_TEST_CASE("kernels: packet span booleans give the scalar kernels' lists lane by lane", "[kernels]", float,
                   double) {
  // span_packet.h's union, intersection, difference and first crossing on
  // W lanes of random regularized lists (ties, ends within and about the
  // tolerance, infinite ends, empty lists) against spanUnion,
  // spanIntersection, spanDifference and firstCrossing on each lane: the
  // same count, ends (bit for bit), tags and crossing.
  using T = TestType;
  int checked = 0, differing = 0, nonEmpty = 0;
  const int caps[][2] = {{1, 1}, {1, 3}, {3, 1}, {2, 2}, {4, 3}};
  for (const auto &c : caps) {
    checkLanes<T, 16 / (sizeof(T) / 4)>(c[0], c[1], checked, differing, nonEmpty); // AVX-512's widths
    checkLanes<T, 4>(c[0], c[1], checked, differing, nonEmpty);
  }
  CHECK(checked > 50000);
  CHECK(nonEmpty > checked / 2);
  CHECK(differing == 0);
}
