// fuzz_interp.cpp: any bytes -> pipeline -> the reference interpreter on a few
// fixed rays, in double and long double. Beyond crashes it checks what holds
// for every scene: phi is never NaN and, when finite, is >= tmin; crossings
// come in ascending order.
#include "compiler/interp/interpreter.h"
#include "compiler/pipeline/pipeline.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

// Scenes past this many leaves are valid but make each input slow; the
// compile target covers them.
constexpr size_t kMaxLeaves = 256;

template <class T> void shoot(const csgc::ir::Scene &scene) {
  csgc::Interpreter<T> interp(scene);
  static const double rays[][6] = {
      {0, 0, 10, 0, 0, -1},       {-10, 0.25, 0.5, 1, 0, 0}, {0.5, 0.5, 0.5, 0, 1, 0},
      {3, -7, 2, -0.3, 0.8, -0.1}, {0, 0, 0, 0.6, 0, 0.8},   {1e6, 1e6, 1e6, -1, -1, -1},
  };
  std::vector<csgc::RayHit<T>> hits;
  for (const auto &r : rays) {
    T o[3] = {T(r[0]), T(r[1]), T(r[2])};
    T d[3] = {T(r[3]), T(r[4]), T(r[5])};
    T len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (T &x : d)
      x /= len;
    for (T tmin : {T(0), T(1)}) {
      T t = interp.phi(o, d, tmin);
      if (std::isnan(t) || t < tmin)
        std::abort();
      interp.hit(o, d, tmin);
      interp.crossings(o, d, tmin, hits);
      for (size_t i = 1; i < hits.size(); ++i)
        if (hits[i].t < hits[i - 1].t)
          std::abort();
    }
    interp.inside(o);
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  auto source = std::make_shared<csgc::SourceBuffer>("fuzz.csg", std::string(reinterpret_cast<const char *>(data), size));
  csgc::Compilation c(source);
  csgc::compileSource(c);
  if (!c.scene || c.scene->leaves.size() > kMaxLeaves)
    return 0;
  shoot<double>(*c.scene);
  shoot<long double>(*c.scene);
  return 0;
}
