// bitcode.cpp: the shared kernels as plain C functions, for the JIT.
//
// Not compiled into any library: the build runs clang++ on this file to make
// LLVM bitcode (twice: FMA contraction off, and on for the FMA mode), embeds
// the bitcode into the JIT, and the code generator calls these wrappers with
// the scene's parameters as constants. Every wrapper only forwards to the
// templates of kernels.h, so the JIT's numerics are the interpreter's.
//
// Plain scalar arguments and int32_t results (no bool, no references) keep
// the generated calls trivial to emit; spans travel as untyped pointers to
// Span<T> arrays that the generated code allocates on its stack. The kernels
// use no intrinsics of any instruction set: the bitcode serves any target.
#include "runtime/kernels/kernels.h"
#include "runtime/kernels/table_abi.h"
#include "runtime/kernels/table_packet.h"
#include "runtime/kernels/span_packet.h"

#include <cmath>
#include <limits>

using namespace csgc::kernels;

namespace {

// The crossings of a span list (forEachCrossing) into ts, tags, entering.
template <class T>
int32_t crossingList(const Span<T> *s, int32_t n, T tmin, T extent, T *ts, int32_t *tags,
                     int32_t *entering) {
  int32_t count = 0;
  forEachCrossing<T>(s, n, tmin, extent, [&](T t, int32_t tag, int32_t enter) {
    ts[count] = t > tmin ? t : tmin;
    tags[count] = tag;
    entering[count] = enter;
    ++count;
  });
  return count;
}

} // namespace

#define CSGC_KERNELS(T, S)                                                                    \
  extern "C" int32_t csgc_k_halfspace_##S(const T *o, const T *d, T nx, T ny, T nz, T s,      \
                                          T *t0, T *t1) {                                     \
    return halfSpaceInterval<T>(o, d, nx, ny, nz, s, *t0, *t1) ? 1 : 0;                       \
  }                                                                                           \
  extern "C" int32_t csgc_k_halfspace_from_##S(T nd, T dist, T *t0, T *t1) {                 \
    return halfSpaceFrom<T>(nd, dist, *t0, *t1) ? 1 : 0;                                      \
  }                                                                                           \
  extern "C" int32_t csgc_k_sphere_##S(const T *o, const T *d, T cx, T cy, T cz, T r, T *t0,  \
                                       T *t1) {                                               \
    return sphereInterval<T>(o, d, cx, cy, cz, r, *t0, *t1) ? 1 : 0;                          \
  }                                                                                           \
  extern "C" int32_t csgc_k_cone_##S(const T *o, const T *d, T ax, T ay, T az, T ux, T uy,    \
                                     T uz, T cosA, T sinA, T *t0, T *t1) {                    \
    return coneInterval<T>(o, d, ax, ay, az, ux, uy, uz, cosA, sinA, *t0, *t1) ? 1 : 0;       \
  }                                                                                           \
  extern "C" int32_t csgc_k_cylinder_##S(const T *o, const T *d, T px, T py, T pz, T ux,      \
                                         T uy, T uz, T r, T *t0, T *t1) {                     \
    return cylinderInterval<T>(o, d, px, py, pz, ux, uy, uz, r, *t0, *t1) ? 1 : 0;            \
  }                                                                                           \
  extern "C" void csgc_k_halfspace_normal_##S(const T *x, T nx, T ny, T nz, T *n) {           \
    (void)x;                                                                                  \
    halfSpaceNormal<T>(nx, ny, nz, n);                                                        \
  }                                                                                           \
  extern "C" void csgc_k_sphere_normal_##S(const T *x, T cx, T cy, T cz, T *n) {              \
    sphereNormal<T>(x, cx, cy, cz, n);                                                        \
  }                                                                                           \
  extern "C" void csgc_k_cone_normal_##S(const T *x, T ax, T ay, T az, T ux, T uy, T uz,      \
                                         T cosA, T sinA, T *n) {                              \
    coneNormal<T>(x, ax, ay, az, ux, uy, uz, cosA, sinA, n);                                  \
  }                                                                                           \
  extern "C" void csgc_k_cylinder_normal_##S(const T *x, T px, T py, T pz, T ux, T uy, T uz,  \
                                             T *n) {                                          \
    cylinderNormal<T>(x, px, py, pz, ux, uy, uz, n);                                          \
  }                                                                                           \
  extern "C" void csgc_k_convex_begin_##S(void *s) { convexBegin<T>(*static_cast<Span<T> *>(s)); } \
  extern "C" void csgc_k_convex_add_##S(void *s, T t0, T t1, int32_t tag) {                   \
    convexAdd<T>(*static_cast<Span<T> *>(s), t0, t1, tag);                                    \
  }                                                                                           \
  extern "C" int32_t csgc_k_convex_end_##S(const void *s, T extent) {                         \
    return convexEnd<T>(*static_cast<const Span<T> *>(s), extent) ? 1 : 0;                    \
  }                                                                                           \
  extern "C" int32_t csgc_k_union_##S(const void *a, int32_t na, const void *b, int32_t nb,   \
                                      void *out, T extent) {                                  \
    return spanUnion<T>(static_cast<const Span<T> *>(a), na, static_cast<const Span<T> *>(b), \
                        nb, static_cast<Span<T> *>(out), extent);                             \
  }                                                                                           \
  extern "C" int32_t csgc_k_intersection_##S(const void *a, int32_t na, const void *b,        \
                                             int32_t nb, void *out, T extent) {               \
    return spanIntersection<T>(static_cast<const Span<T> *>(a), na,                           \
                               static_cast<const Span<T> *>(b), nb,                           \
                               static_cast<Span<T> *>(out), extent);                          \
  }                                                                                           \
  extern "C" int32_t csgc_k_difference_##S(const void *a, int32_t na, const void *b,          \
                                           int32_t nb, void *out, T extent) {                 \
    return spanDifference<T>(static_cast<const Span<T> *>(a), na,                             \
                             static_cast<const Span<T> *>(b), nb,                             \
                             static_cast<Span<T> *>(out), extent);                            \
  }                                                                                           \
  extern "C" T csgc_k_first_crossing_##S(const void *s, int32_t n, T tmin, T extent,          \
                                         int32_t *tag, int32_t *entering) {                   \
    return firstCrossing<T>(static_cast<const Span<T> *>(s), n, tmin, extent, tag, entering); \
  }                                                                                           \
  extern "C" int32_t csgc_k_past_crossing_##S(T best, T tNear, T extent) {                   \
    return pastCrossing<T>(best, tNear, extent) ? 1 : 0;                                      \
  }                                                                                           \
  extern "C" int32_t csgc_k_crossing_list_##S(const void *s, int32_t n, T tmin, T extent,     \
                                              T *ts, int32_t *tags, int32_t *entering) {      \
    return crossingList<T>(static_cast<const Span<T> *>(s), n, tmin, extent, ts, tags,        \
                           entering);                                                         \
  }

// Unions emitted as tables (table_union.h, table_abi.h): `u` is a
// TableUnion<T>; and the windowed first crossing of a scene with a table
// below its root (`eval` is the scene's evaluation).
#define CSGC_TABLE_KERNELS(T, S)                                                              \
  CSGC_TABLE_WALKS(T, S)                                                                      \
  extern "C" T csgc_k_windowed_first_##S(void *eval, const T *o, const T *d, void *spans, T tmin, \
                                         T extent, const T *rootBox, const void *hull,         \
                                         int32_t *tag, int32_t *entering) {                    \
    return windowedFirst<T>(reinterpret_cast<WindowedEval<T>>(eval), o, d,                     \
                            static_cast<Span<T> *>(spans), tmin, extent, rootBox,              \
                            static_cast<const Span<T> *>(hull), tag, entering);                \
  }                                                                                           \
  extern "C" int32_t csgc_k_table_normal_##S(const void *u, int32_t k, const T *x, T *n) {      \
    return tableNormal<T>(*static_cast<const TableUnion<T> *>(u), k, x, n);                    \
  }

// The booleans and the first crossing of small scenes' packets
// (span_packet.h): csgc_k_packet_<op>_w<W>_<precision>. Lists are
// PacketSpans<T, W>::List blocks at `base` with `cap` positions, counts are
// W integers as wide as T; the capacities are constants at every call.
#define CSGC_SPAN_PACKET(T, S, W)                                                             \
  extern "C" void csgc_k_packet_leaf_w##W##_##S(const T *t0, const T *t1, const int32_t *tag0,  \
                                                const int32_t *tag1, const int32_t *count,     \
                                                uint32_t lanes, void *out, void *n) {           \
    using P = PacketSpans<T, W>;                                                              \
    typename P::I c;                                                                          \
    P::leaf(t0, t1, tag0, tag1, count, lanes, P::at(out, 1), c);                     \
    P::store(static_cast<typename P::Int *>(n), c);                                           \
  }                                                                                           \
  CSGC_SPAN_PACKET_OP(T, S, W, union, unite)                                            \
  CSGC_SPAN_PACKET_OP(T, S, W, intersection, intersect)                              \
  CSGC_SPAN_PACKET_OP(T, S, W, difference, subtract)                                  \
  extern "C" void csgc_k_packet_first_w##W##_##S(void *s, int32_t cap, const void *n, T tmin,   \
                                                 T extent, T *t, int32_t *tag, int32_t *entering) { \
    using P = PacketSpans<T, W>;                                                              \
    P::first(P::at(s, cap), P::loadI(static_cast<const typename P::Int *>(n)), tmin, extent, t, tag, \
             entering);                                                                       \
  }
#define CSGC_SPAN_PACKET_OP(T, S, W, name, op)                                                \
  extern "C" void csgc_k_packet_##name##_w##W##_##S(void *a, int32_t capA, const void *na, void *b, \
                                                    int32_t capB, const void *nb, void *out,   \
                                                    int32_t capOut, void *n, T extent) {       \
    using P = PacketSpans<T, W>;                                                              \
    using Int = typename P::Int;                                                              \
    typename P::I count;                                                                      \
    P::op(P::at(a, capA), P::loadI(static_cast<const Int *>(na)), P::at(b, capB),             \
          P::loadI(static_cast<const Int *>(nb)), P::at(out, capOut), count, extent);         \
    P::store(static_cast<Int *>(n), count);                                                   \
  }

CSGC_KERNELS(double, f64)
CSGC_KERNELS(float, f32)
CSGC_TABLE_KERNELS(double, f64)
CSGC_TABLE_KERNELS(float, f32)
CSGC_TABLE_PACKET(double, f64, 2)
CSGC_TABLE_PACKET(double, f64, 4)
CSGC_TABLE_PACKET(double, f64, 8)
CSGC_TABLE_PACKET(float, f32, 4)
CSGC_TABLE_PACKET(float, f32, 8)
CSGC_TABLE_PACKET(float, f32, 16)
CSGC_SPAN_PACKET(double, f64, 2)
CSGC_SPAN_PACKET(double, f64, 4)
CSGC_SPAN_PACKET(double, f64, 8)
CSGC_SPAN_PACKET(float, f32, 4)
CSGC_SPAN_PACKET(float, f32, 8)
CSGC_SPAN_PACKET(float, f32, 16)
