// host_packets.cpp: the table packet walks (table_abi.h) of one packet width,
// compiled into csgc for the instruction set that width is for.
//
// The JIT picks its packet width from the host: 8 floats / 4 doubles where
// it has AVX2, 16 / 8 where it has AVX-512 (compiler/jit/jit.cpp). The
// build compiles this file once for each (runtime/CMakeLists.txt: -mavx2
// with CSGC_HOST_PACKETS=8, -mavx512f with 16), so that a tier-0 module's
// packets call a walk built for the host's vectors: the -O0 copy a tier-0
// module would otherwise compile from the bitcode ran about a third as fast
// as the optimized one. Each build puts the kernel templates in a namespace
// of its own (kernels_isa.h), so that none of its instantiations, built for
// wider vectors than some hosts have, stands in for the portable ones.
#include "runtime/kernels/table_abi.h"

using namespace csgc::kernels;

// The walks of W64 doubles and W32 floats, and their list.
#define CSGC_HOST_PACKET_WALKS(list, W64, W32)                                                        \
  CSGC_TABLE_PACKET(double, f64, W64)                                                                 \
  CSGC_TABLE_PACKET(float, f32, W32)                                                                  \
  extern "C" const csgc_host_walk list[] = {                                                          \
      CSGC_HOST_WALK(csgc_k_table_packet_spheres_w##W64##_f64),                                       \
      CSGC_HOST_WALK(csgc_k_table_packet_polys_w##W64##_f64),                                         \
      CSGC_HOST_WALK(csgc_k_table_packet_mixed_w##W64##_f64),                                        \
      CSGC_HOST_WALK(csgc_k_table_packet_spheres_w##W32##_f32),                                       \
      CSGC_HOST_WALK(csgc_k_table_packet_polys_w##W32##_f32),                                         \
      CSGC_HOST_WALK(csgc_k_table_packet_mixed_w##W32##_f32),                                        \
  };                                                                                                  \
  extern "C" const int list##_count = sizeof list / sizeof list[0];

#if CSGC_HOST_PACKETS == 8
CSGC_HOST_PACKET_WALKS(csgc_host_packets_avx2, 4, 8)
#elif CSGC_HOST_PACKETS == 16
CSGC_HOST_PACKET_WALKS(csgc_host_packets_avx512, 8, 16)
#elif CSGC_HOST_PACKETS == 0 // a host that is not x86-64: neither width
extern "C" const csgc_host_walk csgc_host_packets_avx2[] = {{nullptr, nullptr}};
extern "C" const int csgc_host_packets_avx2_count = 0;
extern "C" const csgc_host_walk csgc_host_packets_avx512[] = {{nullptr, nullptr}};
extern "C" const int csgc_host_packets_avx512_count = 0;
#else
#error "CSGC_HOST_PACKETS: 8 (AVX2), 16 (AVX-512) or 0 (neither)"
#endif
