// trace.h: batches of rays through the scene table's packet entry points.
//
// The renderer thinks in double rays; a Tracer packs them W at a time into
// the SoA layout of runtime/csgc.h in the chosen precision (W from the table)
// and falls back to the scalar entry points when a table has no packet form.
// A short last packet is padded with copies of its last ray, so every lane
// holds a valid ray and no lane can produce a NaN the caller has to ignore.
#pragma once

#include "runtime/csgc.h"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace csgc::render {

struct Ray {
  double o[3], d[3];
};

struct Hit {
  double t;    // +inf on a miss
  double n[3]; // outward unit normal (0 on a miss)
  int32_t leaf; // -1 on a miss
};

// Counts what the table was asked, for RenderStats and for tests that check
// the packet path is the one used.
struct TraceCounts {
  uint64_t packetCalls = 0, scalarCalls = 0;
};

template <class T> class Tracer {
public:
  explicit Tracer(const csgc_scene *scene);
  // hits[k] for rays[k], k < n; crossings count from tmin.
  void hit(const Ray *rays, size_t n, T tmin, Hit *hits);
  // t of the first crossing (inf on a miss) for rays[k], k < n.
  void phi(const Ray *rays, size_t n, T tmin, double *t);
  const TraceCounts &counts() const { return counts_; }
  int width() const { return width_; }

private:
  void pack(const Ray *rays, size_t n, size_t first);
  const csgc_scene *scene_;
  int width_;
  bool packetHit_, packetPhi_;
  std::vector<T> soa_, out_;
  std::vector<int32_t> leaf_;
  TraceCounts counts_;
};

extern template class Tracer<float>;
extern template class Tracer<double>;

} // namespace csgc::render
