// host_kernels.cpp: the list of host_kernels.h, from runtime/kernels/host_walks.cpp.
#include "compiler/jit/host_kernels.h"

#include "runtime/kernels/table_abi.h"

namespace csgc::jit {

const std::vector<HostKernel> &hostKernels() {
  static const std::vector<HostKernel> all = [] {
    std::vector<HostKernel> v;
    for (int i = 0; i < csgc_host_walk_count; ++i)
      v.push_back({csgc_host_walks[i].name, csgc_host_walks[i].address});
    return v;
  }();
  return all;
}

} // namespace csgc::jit
