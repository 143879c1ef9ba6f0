// host_kernels.h: kernels the JIT links to this program's own copy of.
//
// The table-union walks (runtime/kernels/table_abi.h) are large and do not
// depend on the scene (its tables are their data), so a JIT module declares
// them and ORC resolves them to the functions compiled into csgc, instead of
// optimizing and compiling them again for every scene. Object files carry
// their own copy (from the kernel bitcode). No LLVM header here.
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
