// rays.h: the ray sets `csgc bench` measures on, and their reference answers.
//
// Each scene gets four families of rays (a quarter each): camera rays that
// frame the scene, random rays through its finite region, rays that start
// inside its solids, and grazing rays (aimed at a reference hit point almost
// along its tangent plane). Every ray is made in double; the float methods
// get the same rays rounded to float, with their own reference computed on
// the rounded values, so input rounding is never counted as engine error.
//
// The reference is Interpreter<long double> on the exact binary inputs.
//
// Well-conditioned rays (the rule that error figures use, NUMERICS.md
// "Measuring error"): a ray is well-conditioned at scale delta when
//   (1) on a hit, the angle between the ray and the surface is not tiny:
//       |n . d| >= kMinCosine |d|, and
//   (2) shifting its origin by delta * extent along four directions
//       perpendicular to d changes neither hit/miss nor t by more than
//       kMaxGrowth * delta * extent (so it is not at a silhouette, an edge
//       where t jumps, a tangency, or on a surface it starts from).
// delta is kDeltaF64 for double rays and kDeltaF32 for float rays (about a
// hundred ulps of each, so honest rounding cannot flip such a ray).
#pragma once

#include "compiler/ir/scene_ir.h"

#include <cstdint>
#include <vector>

namespace csgc::bench {

constexpr double kMinCosine = 1e-3;
constexpr double kMaxGrowth = 1e3;
constexpr double kDeltaF64 = 1e-9;
constexpr double kDeltaF32 = 1e-5;

enum class RayFamily : uint8_t { Camera, Random, Inside, Grazing };
const char *familyName(RayFamily f);

template <class T> struct RaySet {
  std::vector<T> o, d; // 3 per ray
  std::size_t size() const { return o.size() / 3; }
};

struct Reference {
  std::vector<long double> t;   // phi with tmin = 0 (+inf on a miss)
  std::vector<uint8_t> good;    // well-conditioned (rule above)
};

struct RaySuite {
  RaySet<double> rays64;
  RaySet<float> rays32; // rays64 rounded to float
  std::vector<RayFamily> family;
  Reference ref64, ref32;
  double extent = 1;
  double center[3] = {0, 0, 0};
  double radius = 1; // of a ball around the finite region
};

// Builds n rays (seeded, reproducible) and their references, using `threads`
// worker threads (0: all).
RaySuite makeRaySuite(const ir::Scene &scene, int n, uint64_t seed, int threads);

} // namespace csgc::bench
