// backend.h: the interface every evaluation backend implements.
//
// A backend turns an ir::Scene into the C ABI table of runtime/csgc.h. The
// interpreter (compiler/interp) and the LLVM JIT (compiler/jit) both derive
// from this, so tools and tests can hold either without knowing which.
#pragma once

#include "runtime/csgc.h"

namespace csgc {

class Backend {
public:
  virtual ~Backend() = default;
  // Valid as long as the backend lives; `self` points into the backend.
  virtual const csgc_scene &table() const = 0;
  virtual const char *name() const = 0;
};

} // namespace csgc
