// bench.h: speed against error for one scene (`csgc bench`).
//
// Methods: the JIT's phi in f64 and f32, scalar and packet; the interpreter
// in f64 and f32; sphere tracing on the JIT-compiled min/max distance bound
// at thresholds 1e-2 .. 1e-6 of the scene's extent. Each is timed on one
// thread and on all threads (oneTBB) and compared with the long double
// reference on the well-conditioned rays of bench/rays.h.
#pragma once

#include "compiler/ir/scene_ir.h"

#include <cstdint>
#include <string>
#include <vector>

namespace csgc::bench {

struct BenchOptions {
  int rays = 20000;
  int threads = 0;         // 0: all hardware threads
  uint64_t seed = 1;
  double minSeconds = 0.1; // each timing repeats the ray set until this long
  bool sphereTracing = true;
  bool fma = false;        // JitOptions::fma for the JIT methods
};

struct MethodResult {
  std::string name;
  std::string precision; // "f64" / "f32"
  double raysPerS1t = 0, raysPerS = 0;
  double errMedian = 0, errP99 = 0, errMax = 0; // |t - t_ref| / extent
  double errMaxRel = 0;  // max of |t - t_ref| / max(|t_ref|, extent) (NUMERICS.md's measure)
  long long worstRay = -1; // the ray of errMax
  double worstT = 0, worstRef = 0;
  std::string worstFamily;
  double hitmiss = 0;    // disagreements / well-conditioned rays
  long long nan = 0;     // over all rays
  long long compared = 0; // well-conditioned rays both hit (error sample size)
  double stepsPerRay = 0; // sphere tracing: distance evaluations per ray
  long long capped = 0;   // sphere tracing: rays that hit the iteration cap
};

struct SceneResult {
  std::string name;
  int leaves = 0, parts = 0, nodes = 0;
  long long rays = 0;
  long long good64 = 0, good32 = 0; // well-conditioned rays
  double extent = 1;
  // "Model only what a scene needs"
  long long objectBytes = -1; // jit::writeObject, both precisions, all entry points
  double compileMs = 0;       // JIT compile time of the ray functions
  double leavesPerRay = 0, boxesPerRay = 0, partsPerRay = 0; // the interpreter's walk
  double specializationGain = 0; // jit-f64 rays/s over interp-f64 rays/s (one thread)
  std::vector<MethodResult> methods;
  std::vector<std::string> notes; // methods that could not run, and why
};

// Runs every method on the scene; false and *error when nothing could run.
bool benchScene(const ir::Scene &scene, const BenchOptions &opt, SceneResult &out, std::string *error);

// The human table, and the JSON of `--json` ({"scenes": [...]}).
std::string formatTable(const std::vector<SceneResult> &scenes);
std::string formatLegend(); // what the error columns mean, printed once after the tables
std::string toJson(const std::vector<SceneResult> &scenes, const BenchOptions &opt);

} // namespace csgc::bench
