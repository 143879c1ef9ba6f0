#include "compiler/interp/interp_backend.h"
#include "compiler/jit/jit.h"
#include "jit_scenes.h"
#include "runtime/kernels/kernels.h"
#include <catch2/catch.hpp>
#include <cstdio>
using namespace csgc;
using namespace csgc::test;
TEST_CASE("tmpdebug", "[tmpdebug]") {
  SceneBuilder b;
  b.cone({0, 0, 3}, {0, 0, -1}, 20);
  ir::Scene scene = b.finish();
  std::string error;
  auto j = jit::compileScene(scene, {}, &error);
  auto in = makeInterpreterBackend(scene);
  const ir::Part &p = scene.leaves[0].parts[0];
  std::vector<TestRay> rays = randomRays(300, 7);
  int bad = 0;
  for (auto &r : rays) {
    double t0 = 0, t1 = 0;
    bool ok = kernels::coneInterval<double>(r.o, r.d, (double)p.a[0], (double)p.a[1], (double)p.a[2], (double)p.b[0],
                                            (double)p.b[1], (double)p.b[2], (double)p.s, t0, t1);
    csgc_crossing_f64 cj[4], ci[4];
    int nj = j->table().crossings_f64(nullptr, r.o, r.d, -100, cj, 4);
    int ni = in->table().crossings_f64(in->table().self, r.o, r.d, -100, ci, 4);
    if (nj != ni || (nj > 0 && cj[0].t != ci[0].t)) {
      if (++bad < 5)
        std::printf("ok %d t0 %a t1 %a | interp n %d %a | jit n %d %a\n", ok, t0, t1, ni, ci[0].t, nj, cj[0].t);
    }
  }
  std::printf("bad %d\n", bad);
}
