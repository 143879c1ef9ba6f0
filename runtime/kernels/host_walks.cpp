// host_walks.cpp: the table-union walks (table_abi.h) compiled into csgc for
// its JIT (compiler/jit/host_kernels.h), and their list.
//
// Built by the same clang++ as the kernel bitcode (runtime/CMakeLists.txt),
// with the same IEEE rules (no contraction), so the answers are the
// bitcode's; GCC's code for the walk ran 2-3 times slower (it keeps the
// state its helper lambdas share in memory).
#include "runtime/kernels/table_abi.h"

using namespace csgc::kernels;

CSGC_TABLE_WALKS(double, f64)
CSGC_TABLE_WALKS(float, f32)
// The packet walks of hosts with neither AVX2 nor AVX-512 (SSE2 widths;
// the wider ones in host_packets.cpp, compiled for their instruction sets).
CSGC_TABLE_PACKET(double, f64, 2)
CSGC_TABLE_PACKET(float, f32, 4)

// Every walk of one kind of table, for the list.
#define CSGC_HOST_WALKS_OF(name)                                                                    \
  CSGC_HOST_WALK(csgc_k_table_##name##_f64), CSGC_HOST_WALK(csgc_k_table_first_##name##_f64),       \
      CSGC_HOST_WALK(csgc_k_table_crossings_##name##_f64), CSGC_HOST_WALK(csgc_k_table_##name##_f32), \
      CSGC_HOST_WALK(csgc_k_table_first_##name##_f32), CSGC_HOST_WALK(csgc_k_table_crossings_##name##_f32), \
      CSGC_HOST_WALK(csgc_k_table_packet_##name##_w2_f64), CSGC_HOST_WALK(csgc_k_table_packet_##name##_w4_f32)

extern "C" {
extern const csgc_host_walk csgc_host_walks[] = {
    CSGC_HOST_WALKS_OF(spheres),
    CSGC_HOST_WALKS_OF(polys),
    CSGC_HOST_WALKS_OF(mixed),
};
extern const int csgc_host_walk_count = sizeof csgc_host_walks / sizeof csgc_host_walks[0];
}
