// trace.cpp: packing double rays into the table's packets.
#include "render/trace.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>

namespace csgc::render {

namespace {

template <class T> int packetWidth(const csgc_scene *s) {
  return std::is_same_v<T, float> ? s->packet_width_f32 : s->packet_width_f64;
}

template <class T> auto packetHitFn(const csgc_scene *s) {
  if constexpr (std::is_same_v<T, float>) return s->hit_packet_f32;
  else return s->hit_packet_f64;
}
template <class T> auto packetPhiFn(const csgc_scene *s) {
  if constexpr (std::is_same_v<T, float>) return s->phi_packet_f32;
  else return s->phi_packet_f64;
}

// A backend that returns NaN breaks its contract; the picture shows a miss.
double sanitize(double t) { return std::isnan(t) ? std::numeric_limits<double>::infinity() : t; }

Hit missHit() {
  return Hit{std::numeric_limits<double>::infinity(), {0, 0, 0}, -1};
}

} // namespace

template <class T> Tracer<T>::Tracer(const csgc_scene *scene) : scene_(scene) {
  int w = packetWidth<T>(scene);
  packetHit_ = w > 0 && packetHitFn<T>(scene) != nullptr;
  packetPhi_ = w > 0 && packetPhiFn<T>(scene) != nullptr;
  width_ = w > 0 ? w : 1;
  soa_.resize(6 * size_t(width_));
  out_.resize(4 * size_t(width_));
  leaf_.resize(width_);
}

template <class T> void Tracer<T>::pack(const Ray *rays, size_t n, size_t first) {
  size_t W = size_t(width_);
  for (size_t lane = 0; lane < W; ++lane) {
    const Ray &r = rays[std::min(first + lane, n - 1)];
    for (int k = 0; k < 3; ++k) {
      soa_[k * W + lane] = T(r.o[k]);
      soa_[(3 + k) * W + lane] = T(r.d[k]);
    }
  }
}

template <class T> void Tracer<T>::hit(const Ray *rays, size_t n, T tmin, Hit *hits) {
  if (n == 0) return;
  if (packetHit_) {
    size_t W = size_t(width_);
    auto fn = packetHitFn<T>(scene_);
    for (size_t first = 0; first < n; first += W) {
      pack(rays, n, first);
      fn(scene_->self, soa_.data(), tmin, out_.data(), leaf_.data());
      ++counts_.packetCalls;
      for (size_t lane = 0; lane < W && first + lane < n; ++lane) {
        Hit &h = hits[first + lane];
        h.t = sanitize(double(out_[lane]));
        h.leaf = leaf_[lane];
        for (int k = 0; k < 3; ++k) h.n[k] = double(out_[(1 + k) * W + lane]);
        if (h.leaf < 0 || std::isinf(h.t)) h = missHit();
      }
    }
    return;
  }
  for (size_t k = 0; k < n; ++k) {
    T o[3], d[3];
    for (int c = 0; c < 3; ++c) {
      o[c] = T(rays[k].o[c]);
      d[c] = T(rays[k].d[c]);
    }
    ++counts_.scalarCalls;
    Hit &h = hits[k];
    if constexpr (std::is_same_v<T, float>) {
      csgc_hit_f32 out{};
      int32_t got = scene_->hit_f32(scene_->self, o, d, tmin, &out);
      h = Hit{sanitize(out.t), {out.normal[0], out.normal[1], out.normal[2]}, out.leaf};
      if (!got) h = missHit();
    } else {
      csgc_hit_f64 out{};
      int32_t got = scene_->hit_f64(scene_->self, o, d, tmin, &out);
      h = Hit{sanitize(out.t), {out.normal[0], out.normal[1], out.normal[2]}, out.leaf};
      if (!got) h = missHit();
    }
    if (h.leaf < 0 || std::isinf(h.t)) h = missHit();
  }
}

template <class T> void Tracer<T>::phi(const Ray *rays, size_t n, T tmin, double *t) {
  if (n == 0) return;
  if (packetPhi_) {
    size_t W = size_t(width_);
    auto fn = packetPhiFn<T>(scene_);
    for (size_t first = 0; first < n; first += W) {
      pack(rays, n, first);
      fn(scene_->self, soa_.data(), tmin, out_.data());
      ++counts_.packetCalls;
      for (size_t lane = 0; lane < W && first + lane < n; ++lane)
        t[first + lane] = sanitize(double(out_[lane]));
    }
    return;
  }
  for (size_t k = 0; k < n; ++k) {
    T o[3], d[3];
    for (int c = 0; c < 3; ++c) {
      o[c] = T(rays[k].o[c]);
      d[c] = T(rays[k].d[c]);
    }
    ++counts_.scalarCalls;
    if constexpr (std::is_same_v<T, float>) t[k] = sanitize(scene_->phi_f32(scene_->self, o, d, tmin));
    else t[k] = sanitize(scene_->phi_f64(scene_->self, o, d, tmin));
  }
}

template class Tracer<float>;
template class Tracer<double>;

} // namespace csgc::render
