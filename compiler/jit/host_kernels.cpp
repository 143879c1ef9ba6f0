// host_kernels.cpp: the list of host_kernels.h, from runtime/kernels/host_walks.cpp
// and host_packets.cpp.
#include "compiler/jit/host_kernels.h"

#include "runtime/kernels/table_abi.h"

namespace csgc::jit {

const std::vector<HostKernel> &hostKernels() {
  static const std::vector<HostKernel> all = [] {
    std::vector<HostKernel> v;
    auto add = [&](const csgc_host_walk *walks, int count) {
      for (int i = 0; i < count; ++i)
        v.push_back({walks[i].name, walks[i].address});
    };
    add(csgc_host_walks, csgc_host_walk_count);
    // (Each width's walk is declared only by modules for hosts with its
    // instruction set: jit::packetWidths.)
    add(csgc_host_packets_avx2, csgc_host_packets_avx2_count);
    add(csgc_host_packets_avx512, csgc_host_packets_avx512_count);
    return v;
  }();
  return all;
}

} // namespace csgc::jit
