// interp_backend.cpp: C ABI entry points that forward to the interpreter.
#include "compiler/interp/interp_backend.h"

#include "compiler/interp/interpreter.h"

#include <limits>
#include <vector>

namespace csgc {

namespace {

class InterpBackend final : public Backend {
public:
  InterpBackend(const ir::Scene &scene, int widthF64, int widthF32);
  const csgc_scene &table() const override { return table_; }
  const char *name() const override { return "interp"; }

  Interpreter<float> f32;
  Interpreter<double> f64;
  int widthF64, widthF32; // the packets' lanes

private:
  csgc_scene table_{};
};

// Precision-dependent pieces of the ABI, so each entry point is written once.
template <class T> struct Abi;
template <> struct Abi<double> {
  using Hit = csgc_hit_f64;
  using Crossing = csgc_crossing_f64;
  static const Interpreter<double> &interp(const void *self) {
    return static_cast<const InterpBackend *>(self)->f64;
  }
  static int width(const void *self) { return static_cast<const InterpBackend *>(self)->widthF64; }
};
template <> struct Abi<float> {
  using Hit = csgc_hit_f32;
  using Crossing = csgc_crossing_f32;
  static const Interpreter<float> &interp(const void *self) {
    return static_cast<const InterpBackend *>(self)->f32;
  }
  static int width(const void *self) { return static_cast<const InterpBackend *>(self)->widthF32; }
};

template <class T> T phiEntry(const void *self, const T o[3], const T d[3], T tmin) {
  return Abi<T>::interp(self).phi(o, d, tmin);
}

template <class T>
int32_t hitEntry(const void *self, const T o[3], const T d[3], T tmin, typename Abi<T>::Hit *out) {
  RayHit<T> h = Abi<T>::interp(self).hit(o, d, tmin);
  out->t = h.t;
  for (int k = 0; k < 3; ++k)
    out->normal[k] = h.normal[k];
  out->leaf = h.leaf;
  return h.leaf >= 0 ? 1 : 0;
}

template <class T>
int32_t crossingsEntry(const void *self, const T o[3], const T d[3], T tmin,
                       typename Abi<T>::Crossing *out, int32_t capacity) {
  static thread_local std::vector<RayHit<T>> hits;
  Abi<T>::interp(self).crossings(o, d, tmin, hits);
  const int32_t n = static_cast<int32_t>(hits.size());
  for (int32_t i = 0; i < n && i < capacity; ++i) {
    out[i].t = hits[i].t;
    for (int k = 0; k < 3; ++k)
      out[i].normal[k] = hits[i].normal[k];
    out[i].leaf = hits[i].leaf;
    out[i].entering = hits[i].entering ? 1 : 0;
  }
  return n;
}

template <class T> void loadLane(const T *rays, int W, int lane, T o[3], T d[3]) {
  for (int k = 0; k < 3; ++k) {
    o[k] = rays[k * W + lane];
    d[k] = rays[(3 + k) * W + lane];
  }
}

template <class T> void phiPacketEntry(const void *self, const T *rays, T tmin, T *t_out) {
  const int W = Abi<T>::width(self);
  for (int lane = 0; lane < W; ++lane) {
    T o[3], d[3];
    loadLane(rays, W, lane, o, d);
    t_out[lane] = Abi<T>::interp(self).phi(o, d, tmin);
  }
}

template <class T>
void hitPacketEntry(const void *self, const T *rays, T tmin, T *out, int32_t *leaf_out) {
  const int W = Abi<T>::width(self);
  for (int lane = 0; lane < W; ++lane) {
    T o[3], d[3];
    loadLane(rays, W, lane, o, d);
    RayHit<T> h = Abi<T>::interp(self).hit(o, d, tmin);
    out[lane] = h.t;
    for (int k = 0; k < 3; ++k)
      out[(1 + k) * W + lane] = h.normal[k];
    leaf_out[lane] = h.leaf;
  }
}

InterpBackend::InterpBackend(const ir::Scene &scene, int wF64, int wF32)
    : f32(scene), f64(scene), widthF64(wF64), widthF32(wF32) {
  table_.self = this;
  table_.leaf_count = static_cast<int32_t>(scene.leaves.size());
  table_.max_crossings = scene.maxCrossings();
  table_.packet_width_f64 = widthF64;
  table_.packet_width_f32 = widthF32;
  for (int k = 0; k < 3; ++k) {
    table_.bounds_lo[k] = static_cast<double>(scene.bounds.lo[k]);
    table_.bounds_hi[k] = static_cast<double>(scene.bounds.hi[k]);
  }
  table_.extent = static_cast<double>(scene.extent);
  table_.phi_f64 = phiEntry<double>;
  table_.hit_f64 = hitEntry<double>;
  table_.crossings_f64 = crossingsEntry<double>;
  table_.phi_packet_f64 = phiPacketEntry<double>;
  table_.hit_packet_f64 = hitPacketEntry<double>;
  table_.phi_f32 = phiEntry<float>;
  table_.hit_f32 = hitEntry<float>;
  table_.crossings_f32 = crossingsEntry<float>;
  table_.phi_packet_f32 = phiPacketEntry<float>;
  table_.hit_packet_f32 = hitPacketEntry<float>;
}

} // namespace

std::unique_ptr<Backend> makeInterpreterBackend(const ir::Scene &scene, int widthF64, int widthF32) {
  return std::make_unique<InterpBackend>(scene, widthF64, widthF32);
}

} // namespace csgc
