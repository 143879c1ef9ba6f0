// renderer.h: pictures of a scene through the C ABI table (runtime/csgc.h).
//
// The renderer knows nothing of LLVM or the IR: it calls the packet entry
// points of a filled `csgc_scene` and takes everything else (colours, the
// finite part of the scene, anchors of unbounded leaves) as plain data in a
// SceneView. The camera model is documented in render/camera.h; tests compare
// its rays with `csgc query` answers, so it is computed in double exactly as
// written there.
#pragma once

#include "runtime/csgc.h"

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace csgc::render {

using Vec3 = std::array<double, 3>;

// sRGB-encoded colour as color() gives it; a < 1 blends toward the background.
struct Rgba {
  float r = 0, g = 0, b = 0, a = 1;
};

// What the renderer knows of a scene.
struct SceneView {
  const csgc_scene *scene = nullptr; // the compiled function table
  std::vector<Rgba> leafColors;      // per leaf id (may be shorter than leaf_count)
  std::vector<bool> leafHasColor;    // per leaf id: false -> the default material
  // The finite part of the scene, for framing; +-inf allowed per axis, lo > hi
  // when there is no finite part at all.
  double boundsLo[3] = {0, 0, 0};
  double boundsHi[3] = {-1, -1, -1};
  // Points of unbounded leaves (plane point, cone apex, cylinder axis point):
  // the default region frames them when an axis has no finite extent.
  std::vector<Vec3> anchors;
  // Finite boxes whose union holds the whole solid (e.g. the boxes of the
  // root union's children), for skipping tiles that show none of them;
  // empty: the table's bounds serve.
  struct Box {
    Vec3 lo, hi;
  };
  std::vector<Box> cullBoxes;
};

enum class Precision { F32, F64 };

struct RenderOptions {
  int width = 800, height = 600;
  std::optional<Vec3> eye, lookAt; // missing ones are chosen by framing
  Vec3 up{0, 0, 1};
  double fovDeg = 40;                 // vertical, perspective only
  std::optional<double> orthoHeight;  // set: orthographic with this view height
  int spp = 1;                        // samples per pixel (1: the pixel centre)
  int threads = 0;                    // 0: all hardware threads
  Precision precision = Precision::F32; // of the shading rays (AOVs are always f64)
  bool stats = false, quiet = false, progress = true; // for the driver
  std::string output, depthPath, normalsPath, leafIdsPath;
  // Called as tiles finish (serialized, from worker threads, at most every
  // ~50 ms, and once with fraction 1 at the end); the driver draws the bar.
  std::function<void(double fraction, double elapsedSeconds)> onProgress;
  // Called with each temporary image file before it is created (live = true)
  // and after it was renamed into place or removed (live = false), so that
  // the driver can remove the live ones when an interrupt ends the process.
  std::function<void(const std::string &path, bool live)> onTemporary;
};

struct RenderStats {
  double traceSeconds = 0; // tracing and shading only: no parse, compile or image writing
  uint64_t cameraRays = 0; // shading samples plus the f64 centre rays of the AOVs
  uint64_t shadowRays = 0;
  uint64_t culledRays = 0; // of the camera rays: those of tiles whose frustum misses the scene's box
  int width = 0, height = 0, spp = 0, threads = 0;
};

// Stable `key: value` lines (trace_seconds, camera_rays, shadow_rays,
// rays_per_second, ...), each ending in a newline.
std::string formatStats(const RenderStats &stats);

// One progress line for a terminal: "\r[=====     ]  45% eta 3.2s"; at fraction 1
// "\r[...] 100% 4.1s" (the caller ends the line).
std::string formatProgress(double fraction, double elapsedSeconds, int barWidth = 30);

// In-memory result. rgb is linear (not sRGB-encoded), row-major from the top
// left, 3 floats a pixel. depth/normals/leaf are filled only when wanted
// (renderFrame's `aovs` or the option paths): depth = t of the centre ray
// (inf on a miss), normals 3 floats a pixel (0 on a miss), leaf -1 on a miss.
struct Frame {
  int w = 0, h = 0;
  std::vector<float> rgb, depth, normals;
  std::vector<int32_t> leaf;
};

// Renders into memory. AOVs are computed when `withAovs` is true or when the
// options name an AOV file; shading is skipped when `withColor` is false.
bool renderFrame(const SceneView &view, const RenderOptions &opt, Frame &out,
                 RenderStats *stats, std::string *error, bool withAovs = true,
                 bool withColor = true);

// Checks every requested output (known extension, a format that can hold the
// data, an existing writable directory, no path twice) without rendering.
bool validateOutputs(const RenderOptions &opt, std::string *error);

// Validates the outputs first (an error leaves no work done and no file),
// renders, writes every requested image to a temporary file in its directory
// and renames them into place only when all were written.
bool renderToFiles(const SceneView &view, const RenderOptions &opt, RenderStats *stats,
                   std::string *error);

} // namespace csgc::render
