// host_kernels.cpp: the table-union walks compiled into this program, for
// the JIT (host_kernels.h). The same source as the kernel bitcode's, with
// the same IEEE rules (no contraction), so the answers are the same.
#include "compiler/jit/host_kernels.h"

#include "runtime/kernels/table_abi.h"

using namespace csgc::kernels;

CSGC_TABLE_WALKS(double, f64)
CSGC_TABLE_WALKS(float, f32)

namespace csgc::jit {

const std::vector<HostKernel> &hostKernels() {
  static const std::vector<HostKernel> all = {
#define CSGC_HOST_KERNEL(name) {#name, reinterpret_cast<void *>(&name)}
      CSGC_HOST_KERNEL(csgc_k_table_spheres_f64),       CSGC_HOST_KERNEL(csgc_k_table_polys_f64),
      CSGC_HOST_KERNEL(csgc_k_table_first_spheres_f64), CSGC_HOST_KERNEL(csgc_k_table_first_polys_f64),
      CSGC_HOST_KERNEL(csgc_k_table_spheres_f32),       CSGC_HOST_KERNEL(csgc_k_table_polys_f32),
      CSGC_HOST_KERNEL(csgc_k_table_first_spheres_f32), CSGC_HOST_KERNEL(csgc_k_table_first_polys_f32),
#undef CSGC_HOST_KERNEL
  };
  return all;
}

} // namespace csgc::jit
