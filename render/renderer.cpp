// renderer.cpp: tiles of packets through the table, shaded in parallel.
//
// Per 16x16 tile: a tile whose frustum misses the scene's bounding box is
// background (its rays answered by that test). In any other tile every
// sample's camera ray is traced in packets (shading precision; a packet's
// pixels are a block of the tile, tilePixelOrder), the lit hits
// send shadow rays toward the key light in packets (phi, any crossing means
// shadow: the light is directional), and the samples are shaded and averaged. The AOVs take the pixel-centre rays once more
// through the f64 hit packets, so the depth image holds float(t) of exactly
// the ray `csgc query` answers for that pixel.
#include "render/renderer.h"

#include "render/camera.h"
#include "render/shade.h"
#include "render/trace.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <type_traits>
#include <chrono>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <mutex>
#include <optional>
#include <vector>

namespace csgc::render {

namespace {

constexpr int kTile = 16;
constexpr int kMaxSpp = 4096;
using Clock = std::chrono::steady_clock;

uint64_t splitmix64(uint64_t &state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double uniform01(uint64_t &state) { return double(splitmix64(state) >> 11) * 0x1.0p-53; }

// Sample positions inside pixel (i, j), in pixel units. One sample is the
// pixel centre; k*k samples are jittered on a k x k grid; any other count is
// jittered Latin-hypercube (stratified in x and in y). Seeded by the pixel,
// so pictures do not depend on the thread count or the tile order.
void samplePositions(int i, int j, int width, int spp, std::vector<double> &xy) {
  xy.resize(2 * size_t(spp));
  if (spp == 1) {
    xy[0] = i + 0.5;
    xy[1] = j + 0.5;
    return;
  }
  uint64_t state = (uint64_t(j) * uint64_t(width) + uint64_t(i)) * 0xD1B54A32D192ED03ull + 1;
  int k = int(std::lround(std::sqrt(double(spp))));
  if (k * k == spp) {
    for (int s = 0; s < spp; ++s) {
      xy[2 * s] = i + ((s % k) + uniform01(state)) / k;
      xy[2 * s + 1] = j + ((s / k) + uniform01(state)) / k;
    }
    return;
  }
  std::vector<int> perm(spp);
  for (int s = 0; s < spp; ++s) perm[s] = s;
  for (int s = spp - 1; s > 0; --s) std::swap(perm[s], perm[splitmix64(state) % uint64_t(s + 1)]);
  for (int s = 0; s < spp; ++s) {
    xy[2 * s] = i + (s + uniform01(state)) / spp;
    xy[2 * s + 1] = j + (perm[s] + uniform01(state)) / spp;
  }
}

std::atomic<uint64_t> renderCount{0}; // numbers the renders, for TileScratch

struct Job {
  const SceneView *view;
  const Camera *cam;
  Lighting light;
  int spp;
  bool color, aovs;
  double extent;
  Frame *out;
  std::atomic<uint64_t> cameraRays{0}, shadowRays{0}, culledRays{0};
  // Linear albedo and alpha per leaf (colour() or the default material),
  // converted from sRGB once; index leafCount is the default.
  std::vector<Vec3> albedo;
  std::vector<double> alpha;
  uint64_t generation = ++renderCount;

  void setMaterials(const SceneView &v, size_t leafCount) {
    albedo.assign(leafCount + 1, defaultAlbedo());
    alpha.assign(leafCount + 1, 1.0);
    for (size_t leaf = 0; leaf < leafCount; ++leaf) {
      if (leaf < v.leafColors.size() && leaf < v.leafHasColor.size() && v.leafHasColor[leaf]) {
        const Rgba &c = v.leafColors[leaf];
        alpha[leaf] = std::clamp(double(c.a), 0.0, 1.0);
        albedo[leaf] = {srgbToLinear(c.r), srgbToLinear(c.g), srgbToLinear(c.b)};
      }
    }
  }
  size_t material(int32_t leaf) const {
    return leaf >= 0 && size_t(leaf) + 1 < albedo.size() ? size_t(leaf) : albedo.size() - 1;
  }
};

// One thread's buffers for its tiles, reused from tile to tile (no
// allocation or clearing per tile once they have grown).
template <class T> struct TileScratch {
  std::vector<Ray> rays, shadow;
  std::vector<double> sampleY, xy, shadowT, lit;
  std::vector<Hit> hits;
  std::vector<Vec3> normal;
  std::vector<size_t> shadowOf;
  std::vector<Pixel> order;
  std::optional<Tracer<T>> tracer;
  uint64_t generation = 0;

  // The tracer of this render (a new one per render: its table may differ).
  Tracer<T> &tracerFor(const csgc_scene *s, uint64_t renderGeneration) {
    if (!tracer || generation != renderGeneration) {
      tracer.emplace(s);
      generation = renderGeneration;
    }
    return *tracer;
  }
};


void backgroundSamples(Job &job, int x0, int y0, int x1, int y1);

// A tile whose frustum misses the scene's bounds shows only background: its
// camera rays are answered by that test (counted as culled) and no shadow
// ray starts there. The same sample positions as shadeTile's, so a culled
// tile is the picture a traced one would be.
void backgroundTile(Job &job, int x0, int y0, int x1, int y1) {
  const Camera &cam = *job.cam;
  if (job.spp == 1) { // one sample at each pixel's centre: one colour per row
    for (int j = y0; j < y1; ++j) {
      const Vec3 bg = background(j + 0.5, cam.height);
      const float c[3] = {float(bg[0]), float(bg[1]), float(bg[2])};
      float *px = &job.out->rgb[3 * (size_t(j) * cam.width + x0)];
      for (int i = x0; i < x1; ++i, px += 3) std::copy(c, c + 3, px);
    }
  } else {
    backgroundSamples(job, x0, y0, x1, y1);
  }
  uint64_t n = uint64_t(x1 - x0) * uint64_t(y1 - y0) * uint64_t(job.spp);
  job.cameraRays += n;
  job.culledRays += n;
}

// backgroundTile for several samples per pixel, at shadeTile's positions.
void backgroundSamples(Job &job, int x0, int y0, int x1, int y1) {
  const Camera &cam = *job.cam;
  static thread_local std::vector<double> xy;
  for (int j = y0; j < y1; ++j)
    for (int i = x0; i < x1; ++i) {
      samplePositions(i, j, cam.width, job.spp, xy);
      Vec3 sum{0, 0, 0};
      for (int s = 0; s < job.spp; ++s) sum = sum + background(xy[2 * s + 1], cam.height);
      float *px = &job.out->rgb[3 * (size_t(j) * cam.width + i)];
      for (int c = 0; c < 3; ++c) px[c] = float(sum[c] / job.spp);
    }
}

// Whether no camera ray of the tile can meet the scene: it misses every
// culling box of the view (or the table's bounds when the view has none).
bool tileShowsNothing(const SceneView &view, const Camera &cam, int x0, int y0, int x1, int y1) {
  const TileFrustum frustum(cam, x0, y0, x1, y1);
  if (view.cullBoxes.empty()) return frustum.misses(view.scene->bounds_lo, view.scene->bounds_hi);
  for (const SceneView::Box &b : view.cullBoxes)
    if (!frustum.misses(b.lo.data(), b.hi.data())) return false;
  return true;
}

template <class T> void shadeTile(Job &job, int x0, int y0, int x1, int y1) {
  const csgc_scene *scene = job.view->scene;
  const Camera &cam = *job.cam;
  const int spp = job.spp;
  const size_t pixels = size_t(x1 - x0) * size_t(y1 - y0);
  static thread_local TileScratch<T> scratch;
  TileScratch<T> &sc = scratch;
  std::vector<Ray> &rays = sc.rays;
  std::vector<double> &sampleY = sc.sampleY, &xy = sc.xy;
  rays.resize(pixels * spp);
  // Pixels in blocks as large as a packet's share of them (a pixel's samples
  // go together): a block's rays part later than a row's.
  const int width = std::is_same_v<T, float> ? scene->packet_width_f32 : scene->packet_width_f64;
  std::vector<Pixel> &order = sc.order;
  tilePixelOrder(x0, y0, x1, y1, std::max(1, width / spp), order);
  const CameraRays camRays(cam);
  size_t n = 0;
  if (spp == 1) { // samplePositions' one sample: the pixel centre
    for (const Pixel &p : order) {
      camRays.at(p.i + 0.5, p.j + 0.5, rays[n].o, rays[n].d);
      ++n;
    }
  } else {
    sampleY.resize(rays.size());
    for (const Pixel &p : order) {
      samplePositions(p.i, p.j, cam.width, spp, xy);
      for (int s = 0; s < spp; ++s, ++n) {
        camRays.at(xy[2 * s], xy[2 * s + 1], rays[n].o, rays[n].d);
        sampleY[n] = xy[2 * s + 1];
      }
    }
  }

  Tracer<T> &tracer = sc.tracerFor(scene, job.generation);
  std::vector<Hit> &hits = sc.hits;
  hits.resize(n);
  tracer.hit(rays.data(), n, T(0), hits.data());

  // Shadow rays from the lit side of every hit.
  const double machineEps = std::numeric_limits<T>::epsilon();
  std::vector<Vec3> &normal = sc.normal;
  std::vector<Ray> &shadow = sc.shadow;
  std::vector<size_t> &shadowOf = sc.shadowOf;
  normal.resize(n);
  shadow.resize(n); // at most one shadow ray per sample; `lights` of them used
  shadowOf.resize(n);
  size_t lights = 0;
  for (size_t k = 0; k < n; ++k) {
    if (hits[k].leaf < 0) continue;
    Vec3 nrm{hits[k].n[0], hits[k].n[1], hits[k].n[2]};
    double len2 = dot(nrm, nrm);
    nrm = len2 > 0 && std::isfinite(len2) ? normalize(nrm) : Vec3{-rays[k].d[0], -rays[k].d[1], -rays[k].d[2]};
    Vec3 d{rays[k].d[0], rays[k].d[1], rays[k].d[2]};
    if (dot(nrm, d) > 0) nrm = -1.0 * nrm; // seen from inside: shade the side we see
    normal[k] = nrm;
    if (dot(nrm, job.light.key) <= 0) continue;
    Vec3 p{rays[k].o[0] + hits[k].t * d[0], rays[k].o[1] + hits[k].t * d[1],
           rays[k].o[2] + hits[k].t * d[2]};
    double eps = shadowOffset(p, job.extent, hits[k].t, machineEps);
    Ray &r = shadow[lights];
    for (int c = 0; c < 3; ++c) {
      r.o[c] = p[c] + eps * nrm[c];
      r.d[c] = job.light.key[c];
    }
    shadowOf[lights++] = k;
  }
  std::vector<double> &shadowT = sc.shadowT, &lit = sc.lit;
  shadowT.resize(lights);
  tracer.phi(shadow.data(), lights, T(0), shadowT.data());
  lit.assign(n, 0.0);
  for (size_t s = 0; s < lights; ++s) lit[shadowOf[s]] = std::isinf(shadowT[s]) ? 1.0 : 0.0;

  // Shade and average the samples of each pixel.
  n = 0;
  for (const Pixel &p : order) {
    auto backgroundOf = [&](size_t k) { // (the one sample's: the pixel centre's)
      return background(spp == 1 ? p.j + 0.5 : sampleY[k], cam.height);
    };
    Vec3 sum{0, 0, 0};
    for (int s = 0; s < spp; ++s, ++n) {
      if (hits[n].leaf < 0) {
        sum = sum + backgroundOf(n);
        continue;
      }
      size_t m = job.material(hits[n].leaf);
      double alpha = job.alpha[m];
      Vec3 d{rays[n].d[0], rays[n].d[1], rays[n].d[2]};
      Vec3 c = shadeSurface(job.light, job.albedo[m], normal[n], d, lit[n]);
      sum = sum + (alpha < 1 ? alpha * c + (1 - alpha) * backgroundOf(n) : c);
    }
    float *px = &job.out->rgb[3 * (size_t(p.j) * cam.width + p.i)];
    for (int c = 0; c < 3; ++c) px[c] = float(sum[c] / spp);
  }
  job.cameraRays += n;
  job.shadowRays += lights;
}

void aovTile(Job &job, int x0, int y0, int x1, int y1) {
  const Camera &cam = *job.cam;
  std::vector<Pixel> order; // (as shadeTile's, for the f64 packets)
  tilePixelOrder(x0, y0, x1, y1, std::max(1, job.view->scene->packet_width_f64), order);
  std::vector<Ray> rays(order.size());
  for (size_t k = 0; k < order.size(); ++k)
    cameraRay(cam, order[k].i, order[k].j, rays[k].o, rays[k].d);
  Tracer<double> tracer(job.view->scene);
  std::vector<Hit> hits(rays.size());
  tracer.hit(rays.data(), rays.size(), 0.0, hits.data());
  Frame &f = *job.out;
  for (size_t k = 0; k < order.size(); ++k) {
    size_t px = size_t(order[k].j) * cam.width + order[k].i;
    f.depth[px] = float(hits[k].t);
    f.leaf[px] = hits[k].leaf;
    for (int c = 0; c < 3; ++c) f.normals[3 * px + c] = float(hits[k].n[c]);
  }
  job.cameraRays += rays.size();
}

// Starts oneTBB's worker threads before the clock: the first parallel loop
// of a process creates them, which takes milliseconds that are not tracing
// (a long-lived process, the REPL say, pays it once). Each of `threads`
// tasks waits, at most a millisecond, until all have started.
void startWorkers(int threads) {
  if (threads < 2) return;
  std::atomic<int> started{0};
  tbb::parallel_for(0, threads, [&](int) {
    ++started;
    auto until = Clock::now() + std::chrono::milliseconds(1);
    while (started.load() < threads && Clock::now() < until) std::this_thread::yield();
  });
}

bool hasF32(const csgc_scene *s) {
  bool hit = (s->packet_width_f32 > 0 && s->hit_packet_f32) || s->hit_f32;
  bool phi = (s->packet_width_f32 > 0 && s->phi_packet_f32) || s->phi_f32;
  return hit && phi;
}
bool hasF64(const csgc_scene *s) {
  bool hit = (s->packet_width_f64 > 0 && s->hit_packet_f64) || s->hit_f64;
  bool phi = (s->packet_width_f64 > 0 && s->phi_packet_f64) || s->phi_f64;
  return hit && phi;
}

} // namespace

bool renderFrame(const SceneView &view, const RenderOptions &opt, Frame &out, RenderStats *stats,
                 std::string *error, bool withAovs, bool withColor) {
  auto fail = [&](std::string msg) {
    if (error) *error = std::move(msg);
    return false;
  };
  if (!view.scene) return fail("no scene to render");
  if (opt.spp < 1 || opt.spp > kMaxSpp)
    return fail(fmt::format("samples per pixel must be between 1 and {}", kMaxSpp));
  if (opt.threads < 0) return fail("thread count must not be negative");
  const csgc_scene *scene = view.scene;
  if (!hasF64(scene)) return fail("internal error: the scene table has no f64 hit or phi entry point");
  bool useF32 = opt.precision == Precision::F32 && hasF32(scene);
  Camera cam;
  if (!makeCamera(view, opt, cam, error)) return false;

  bool aovs = withAovs || !opt.depthPath.empty() || !opt.normalsPath.empty() ||
              !opt.leafIdsPath.empty();
  size_t pixels = size_t(cam.width) * size_t(cam.height);
  out.w = cam.width;
  out.h = cam.height;
  out.rgb.assign(withColor ? 3 * pixels : 0, 0.0f);
  out.depth.assign(aovs ? pixels : 0, std::numeric_limits<float>::infinity());
  out.normals.assign(aovs ? 3 * pixels : 0, 0.0f);
  out.leaf.assign(aovs ? pixels : 0, -1);

  Job job;
  job.view = &view;
  job.cam = &cam;
  job.light = lightingFor(cam);
  job.spp = opt.spp;
  job.color = withColor;
  job.aovs = aovs;
  job.extent = std::isfinite(scene->extent) && scene->extent > 0 ? scene->extent : 1.0;
  job.out = &out;
  job.setMaterials(view, size_t(std::max(0, scene->leaf_count)));

  std::optional<tbb::global_control> limit;
  if (opt.threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, size_t(opt.threads));
  int threads = tbb::this_task_arena::max_concurrency();
  if (opt.threads > 0) threads = std::min(threads, opt.threads);

  startWorkers(threads);

  int tilesX = (cam.width + kTile - 1) / kTile, tilesY = (cam.height + kTile - 1) / kTile;
  int tiles = tilesX * tilesY;
  std::atomic<int> done{0};
  std::mutex progressMutex;
  auto start = Clock::now();
  auto lastReport = start;
  auto seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };

  tbb::parallel_for(tbb::blocked_range<int>(0, tiles, 1), [&](const tbb::blocked_range<int> &range) {
    for (int t = range.begin(); t != range.end(); ++t) {
      int x0 = (t % tilesX) * kTile, y0 = (t / tilesX) * kTile;
      int x1 = std::min(x0 + kTile, cam.width), y1 = std::min(y0 + kTile, cam.height);
      if (withColor && tileShowsNothing(view, cam, x0, y0, x1, y1)) {
        backgroundTile(job, x0, y0, x1, y1);
      } else if (withColor) {
        if (useF32) shadeTile<float>(job, x0, y0, x1, y1);
        else shadeTile<double>(job, x0, y0, x1, y1);
      }
      if (aovs) aovTile(job, x0, y0, x1, y1);
      int finished = ++done;
      if (opt.onProgress && finished < tiles) {
        std::unique_lock lock(progressMutex, std::try_to_lock);
        auto now = Clock::now();
        if (lock.owns_lock() && seconds(now - lastReport) >= 0.05) {
          lastReport = now;
          opt.onProgress(double(finished) / tiles, seconds(now - start));
        }
      }
    }
  });
  double elapsed = seconds(Clock::now() - start);
  if (opt.onProgress) opt.onProgress(1.0, elapsed);

  if (stats) {
    stats->traceSeconds = elapsed;
    stats->cameraRays = job.cameraRays;
    stats->culledRays = job.culledRays;
    stats->shadowRays = job.shadowRays;
    stats->width = cam.width;
    stats->height = cam.height;
    stats->spp = opt.spp;
    stats->threads = threads;
  }
  return true;
}

std::string formatStats(const RenderStats &s) {
  uint64_t total = s.cameraRays + s.shadowRays;
  double perSecond = s.traceSeconds > 0 ? double(total) / s.traceSeconds : 0;
  std::string text;
  text += fmt::format("image: {}x{}\n", s.width, s.height);
  text += fmt::format("samples_per_pixel: {}\n", s.spp);
  text += fmt::format("threads: {}\n", s.threads);
  text += fmt::format("trace_seconds: {:.6f}\n", s.traceSeconds);
  text += fmt::format("camera_rays: {}\n", s.cameraRays);
  text += fmt::format("camera_rays_culled: {}\n", s.culledRays);
  text += fmt::format("shadow_rays: {}\n", s.shadowRays);
  text += fmt::format("rays_total: {}\n", total);
  text += fmt::format("rays_per_second: {:.0f}\n", perSecond);
  return text;
}

std::string formatProgress(double fraction, double elapsed, int barWidth) {
  fraction = std::clamp(fraction, 0.0, 1.0);
  int filled = int(fraction * barWidth);
  std::string bar(size_t(filled), '=');
  bar.resize(size_t(barWidth), ' ');
  if (fraction >= 1) return fmt::format("\r[{}] 100% {:.1f}s", bar, elapsed);
  std::string eta = fraction > 0 ? fmt::format("eta {:.1f}s", elapsed * (1 - fraction) / fraction)
                                 : std::string("eta ?");
  return fmt::format("\r[{}] {:3d}% {}", bar, int(fraction * 100), eta);
}

} // namespace csgc::render
