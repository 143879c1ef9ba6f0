// queries.cpp: formatting query answers.
#include "repl/queries.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace csgc::repl {
namespace {

template <class T> std::string shortest(T v) {
  if (std::isnan(v))
    return "nan";
  if (std::isinf(v))
    return v > 0 ? "inf" : "-inf";
  if (v == 0)
    return "0";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

template <class T> std::string triple(const T v[3]) {
  return "(" + formatNumber(v[0]) + ", " + formatNumber(v[1]) + ", " + formatNumber(v[2]) + ")";
}

// Both precisions' crossings, read into one shape.
template <class T> struct Crossing {
  T t;
  T normal[3];
  int leaf;
  bool entering;
};

std::vector<Crossing<double>> crossingsOf(const csgc_scene &s, const double o[3], const double d[3]) {
  std::vector<csgc_crossing_f64> buf(std::max(1, s.max_crossings));
  int n = s.crossings_f64(s.self, o, d, 0.0, buf.data(), static_cast<int32_t>(buf.size()));
  std::vector<Crossing<double>> out;
  for (int i = 0; i < n && i < static_cast<int>(buf.size()); ++i)
    out.push_back({buf[i].t, {buf[i].normal[0], buf[i].normal[1], buf[i].normal[2]}, buf[i].leaf,
                   buf[i].entering != 0});
  return out;
}

std::vector<Crossing<float>> crossingsOf(const csgc_scene &s, const float o[3], const float d[3]) {
  std::vector<csgc_crossing_f32> buf(std::max(1, s.max_crossings));
  int n = s.crossings_f32(s.self, o, d, 0.0f, buf.data(), static_cast<int32_t>(buf.size()));
  std::vector<Crossing<float>> out;
  for (int i = 0; i < n && i < static_cast<int>(buf.size()); ++i)
    out.push_back({buf[i].t, {buf[i].normal[0], buf[i].normal[1], buf[i].normal[2]}, buf[i].leaf,
                   buf[i].entering != 0});
  return out;
}

template <class T>
std::string crossingLine(const Crossing<T> &c, const T o[3], const T d[3], const LeafLabel &label) {
  T point[3] = {o[0] + c.t * d[0], o[1] + c.t * d[1], o[2] + c.t * d[2]};
  std::string line = "t=" + formatNumber(c.t) + " point=" + triple(point) + " normal=" + triple(c.normal);
  line += c.entering ? " entering" : " leaving";
  line += " leaf=" + label(c.leaf);
  return line;
}

} // namespace

std::string formatNumber(double v) { return shortest(v); }
std::string formatNumber(float v) { return shortest(v); }
std::string formatNumber(long double v) { return shortest(v); }

template <class T> bool normalizeDirection(T d[3]) {
  T m = std::max({std::fabs(d[0]), std::fabs(d[1]), std::fabs(d[2])});
  if (!(m > 0) || !std::isfinite(m))
    return false;
  for (int i = 0; i < 3; ++i)
    d[i] /= m;
  T len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (int i = 0; i < 3; ++i)
    d[i] /= len;
  return true;
}

template <class T>
std::string rayAnswer(const csgc_scene &scene, const T o[3], const T d[3], bool all, const LeafLabel &label) {
  std::vector<Crossing<T>> crossings = crossingsOf(scene, o, d);
  if (!all)
    return crossings.empty() ? "t=inf\n" : crossingLine(crossings[0], o, d, label) + "\n";
  std::string out = "crossings=" + std::to_string(crossings.size()) + "\n";
  for (const Crossing<T> &c : crossings)
    out += "  " + crossingLine(c, o, d, label) + "\n";
  return out;
}

std::string insideAnswer(bool inside, const std::vector<int> &leaves, const LeafLabel &label) {
  std::string out = inside ? "inside leaves: " : "outside leaves: ";
  if (leaves.empty())
    out += "none";
  for (size_t i = 0; i < leaves.size(); ++i)
    out += (i ? ", " : "") + label(leaves[i]);
  return out + "\n";
}

std::string boundsAnswer(const csgc_scene &scene) {
  if (scene.bounds_lo[0] > scene.bounds_hi[0] || scene.bounds_lo[1] > scene.bounds_hi[1] ||
      scene.bounds_lo[2] > scene.bounds_hi[2])
    return "bounds empty\n";
  return "bounds lo=" + triple(scene.bounds_lo) + " hi=" + triple(scene.bounds_hi) + "\n";
}

template bool normalizeDirection<float>(float[3]);
template bool normalizeDirection<double>(double[3]);
template std::string rayAnswer<float>(const csgc_scene &, const float[3], const float[3], bool,
                                      const LeafLabel &);
template std::string rayAnswer<double>(const csgc_scene &, const double[3], const double[3], bool,
                                       const LeafLabel &);

} // namespace csgc::repl
