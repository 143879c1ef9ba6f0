// host_kernels.h: kernels the JIT links to this program's own copy of.
//
// The table-union walks (runtime/kernels/table_abi.h), one ray's and a
// packet's, are large and do not depend on the scene (its tables are their
// data), so a tier-0 JIT module (JitOptions::tiered) declares them and ORC
// resolves them to the functions compiled into csgc (runtime/kernels/
// host_walks.cpp; the packet widths of AVX2 and AVX-512 hosts in
// host_packets.cpp, each built for its instruction set), instead of
// compiling them again for every scene, at -O0. Optimized modules and
// object files compile their own copy from the kernel bitcode: specialized
// to the scene's tables and the target CPU, it runs 1.3-1.5x faster. No
// LLVM header here.
#pragma once

#include <string_view>
#include <vector>

namespace csgc::jit {

struct HostKernel {
  std::string_view name;
  void *address;
};
const std::vector<HostKernel> &hostKernels();

} // namespace csgc::jit
