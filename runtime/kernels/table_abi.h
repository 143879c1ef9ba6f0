// table_abi.h: the table-union walks (table_union.h, table_packet.h) as C
// functions.
//
// The kernel bitcode (bitcode.cpp) defines them for generated code, which
// calls them with a constant TableUnion<T> `u`; the JIT instead resolves
// them to the same functions compiled into the host (compiler/jit/
// host_kernels.cpp), so that a scene's module does not recompile them.
#pragma once

#include "runtime/csgc.h"
#include "runtime/kernels/table_packet.h"
#include "runtime/kernels/table_union.h"

#include <cstddef>
#include <cstdint>

// tableCrossings() writes the caller's csgc_crossing_f32 / _f64 records.
#define CSGC_SAME_CROSSING(T, C)                                                                 \
  static_assert(sizeof(csgc::kernels::TableCrossing<T>) == sizeof(C) &&                           \
                offsetof(csgc::kernels::TableCrossing<T>, normal) == offsetof(C, normal) &&       \
                offsetof(csgc::kernels::TableCrossing<T>, leaf) == offsetof(C, leaf) &&           \
                offsetof(csgc::kernels::TableCrossing<T>, entering) == offsetof(C, entering));
CSGC_SAME_CROSSING(float, csgc_crossing_f32)
CSGC_SAME_CROSSING(double, csgc_crossing_f64)
#undef CSGC_SAME_CROSSING

// The walks of one kind of table (table_union.h's TableKind), named
// csgc_k_table_<kind>_<precision> and so on.
#define CSGC_TABLE_WALKS_OF(T, S, name, Kind)                                                 \
  extern "C" int32_t csgc_k_table_##name##_##S(const void *u, const T *o, const T *d, T tmin,  \
                                               int32_t firstOnly, T wlo, T whi, T extent,      \
                                               void *out, void *scratch) {                     \
    return tableUnion<T, Kind>(*static_cast<const TableUnion<T> *>(u), o, d, tmin, firstOnly != 0, \
                               wlo, whi, extent, static_cast<Span<T> *>(out), scratch);       \
  }                                                                                           \
  extern "C" T csgc_k_table_first_##name##_##S(const void *u, const T *o, const T *d, T tmin,  \
                                               T extent, int32_t *tag, int32_t *entering,      \
                                               void *scratch) {                                \
    return tableFirst<T, Kind>(*static_cast<const TableUnion<T> *>(u), o, d, tmin, extent, tag,  \
                               entering, scratch);                                            \
  }                                                                                           \
  extern "C" int32_t csgc_k_table_crossings_##name##_##S(const void *u, const T *o, const T *d, \
                                                         T tmin, T extent, void *out,         \
                                                         int32_t cap, void *scratch) {        \
    return tableCrossings<T, Kind>(*static_cast<const TableUnion<T> *>(u), o, d, tmin, extent,  \
                                   static_cast<TableCrossing<T> *>(out), cap, scratch);       \
  }
#define CSGC_TABLE_WALKS(T, S)                                                                \
  CSGC_TABLE_WALKS_OF(T, S, spheres, kTableSpheres)                                           \
  CSGC_TABLE_WALKS_OF(T, S, polys, kTablePolys)                                               \
  CSGC_TABLE_WALKS_OF(T, S, mixed, kTableMixed)

// A packet of W lanes through a scene that is one table union
// (table_packet.h): csgc_k_table_packet_<kind>_w<W>_<precision>.
#define CSGC_TABLE_PACKET_OF(T, S, W, name, Kind)                                             \
  extern "C" void csgc_k_table_packet_##name##_w##W##_##S(const void *u, const T *rays, T tmin, \
                                                          T extent, T *t, int32_t *tag,        \
                                                          int32_t *entering, void *scratch) {  \
    tablePacketFirst<T, Kind, W>(*static_cast<const TableUnion<T> *>(u), rays, tmin, extent, t, tag, \
                                 entering, scratch);                                          \
  }
#define CSGC_TABLE_PACKET(T, S, W)                                                            \
  CSGC_TABLE_PACKET_OF(T, S, W, spheres, kTableSpheres)                                       \
  CSGC_TABLE_PACKET_OF(T, S, W, polys, kTablePolys)                                           \
  CSGC_TABLE_PACKET_OF(T, S, W, mixed, kTableMixed)

// The walks compiled into csgc (host_walks.cpp, and host_packets.cpp for
// the packet widths of AVX2 and AVX-512 hosts), by name, for the JIT.
extern "C" {
struct csgc_host_walk {
  const char *name;
  void *address;
};
#define CSGC_HOST_WALK(name) {#name, reinterpret_cast<void *>(&name)} // a list's entry
extern const csgc_host_walk csgc_host_walks[];
extern const int csgc_host_walk_count;
extern const csgc_host_walk csgc_host_packets_avx2[];
extern const int csgc_host_packets_avx2_count;
extern const csgc_host_walk csgc_host_packets_avx512[];
extern const int csgc_host_packets_avx512_count;
}
