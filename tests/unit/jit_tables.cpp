// jit_tables.cpp: the table-union kernel (runtime/kernels/table_union.h) on
// the tables the code generator emits (compiler/jit/tables.h).
#include "compiler/ir/bvh.h"
#include "compiler/jit/tables.h"
#include "scene_builder.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace csgc;
using namespace csgc::test;

TEMPLATE_TEST_CASE("kernels: a table walk whose buffers grow gives the spans of one that never does", "[kernels]",
                   float, double) {
  using T = TestType;
  // 120 balls in a row along x, some overlapping: a line along the row meets
  // all of them, far more than the one-span buffers below hold.
  SceneBuilder b;
  std::vector<int> balls;
  for (int i = 0; i < 120; ++i)
    balls.push_back(b.sphere({0.1 * i, 0.003 * (i % 5), 0}, i % 4 ? 0.04 : 0.07));
  b.unite(balls);
  ir::Scene scene = b.finish(-1, "row of balls");
  ir::buildBvhs(scene);
  REQUIRE(jit::tableKind(scene, scene.root) == kernels::kTableSpheres);
  const jit::TableData<T> data = jit::buildTable<T>(scene, scene.root);
  const kernels::TableUnion<T> u{data.nodes.data(), data.spheres.data(), data.parts.data(), nullptr, data.box,
                                 data.kind, int32_t(data.nodes.size()), int32_t(data.spheres.size()),
                                 data.depth, data.firstPart, int32_t(data.parts.size()), nullptr, nullptr};
  const T extent = static_cast<T>(scene.extent);
  std::vector<unsigned char> full(data.scratchBytes()), first(kernels::tableFirstScratchBytes<T>(data.depth));
  std::vector<kernels::Span<T>> out(data.spheres.size());
  for (T y : {T(0), T(0.002), T(0.03)})
    for (T tmin : {T(0), T(1), T(5.05)}) {
      INFO("y " << y << " tmin " << tmin);
      const T o[3] = {-1, y, 0}, d[3] = {1, 0, 0};
      for (bool firstOnly : {false, true}) {
        const int32_t n = kernels::tableUnion<T, kernels::kTableSpheres>(u, o, d, tmin, firstOnly, -INFINITY,
                                                                         INFINITY, extent, out.data(), full.data());
        // The same walk from buffers of one span and one entry, grown on the heap.
        std::vector<kernels::TableEntry<T>> stack(kernels::tableStackEntries(data.depth));
        kernels::Span<T> a[1], t[1];
        kernels::TableEntry<T> e[1];
        kernels::TableBuffers<T> small(a, t, 1, e, 1);
        int32_t m = 0;
        REQUIRE(kernels::tableWalk<T, kernels::kTableSpheres>(u, o, d, tmin, firstOnly, -INFINITY, INFINITY, extent,
                                                              stack.data(), small, m));
        CHECK(small.heap != nullptr);
        if (!firstOnly) { // gathered, not yet merged: merge as tableUnion does
          std::sort(small.acc, small.acc + m, [](const kernels::Span<T> &p, const kernels::Span<T> &q) {
            return p.t0 < q.t0 || (p.t0 == q.t0 && p.tag0 < q.tag0);
          });
          std::vector<kernels::Span<T>> merged(m);
          m = kernels::spanUnion<T>(small.acc, m, nullptr, 0, merged.data(), extent);
          std::copy(merged.begin(), merged.begin() + m, small.acc);
        }
        REQUIRE(m == n);
        for (int32_t k = 0; k < n; ++k) {
          CHECK(small.acc[k].t0 == out[k].t0);
          CHECK(small.acc[k].t1 == out[k].t1);
          CHECK(small.acc[k].tag0 == out[k].tag0);
        }
        if (!firstOnly)
          CHECK(n > 40); // the row's balls, merged where they overlap
      }
      // tableFirst (small stack buffers) finds the crossing of the full walk.
      int32_t tag = 0, entering = 0, tagFull = 0, enteringFull = 0;
      const T t = kernels::tableFirst<T, kernels::kTableSpheres>(u, o, d, tmin, extent, &tag, &entering, first.data());
      const int32_t n = kernels::tableUnion<T, kernels::kTableSpheres>(u, o, d, tmin, false, -INFINITY, INFINITY,
                                                                       extent, out.data(), full.data());
      CHECK(t == kernels::firstCrossing<T>(out.data(), n, tmin, extent, &tagFull, &enteringFull));
      CHECK(tag == tagFull);
      CHECK(entering == enteringFull);
    }
}
