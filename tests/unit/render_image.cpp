// render_image.cpp: pictures of the mock scene (masks, depth, light, shadow).
#include "render/shade.h"
#include "tests/unit/render_support.h"

#include <cmath>
#include <cstring>

using namespace csgc::render;
using namespace csgc::render::test;

namespace {

Frame render(const SceneView &view, const RenderOptions &opt) {
  Frame f;
  std::string error;
  INFO(error);
  REQUIRE(renderFrame(view, opt, f, nullptr, &error));
  return f;
}

RenderOptions frontView(int w, int h) {
  RenderOptions opt;
  opt.width = w;
  opt.height = h;
  opt.eye = Vec3{0, -5, 0};
  opt.lookAt = Vec3{0, 0, 0};
  return opt;
}

} // namespace

TEST_CASE("render mask: orthographic sphere", "[render]") {
  MockScene m;
  m.build();
  RenderOptions opt = frontView(24, 12);
  opt.orthoHeight = 3;
  checkMask(asciiMask(render(viewOf(m), opt)),
            "........................\n"
            "........................\n"
            "..........####..........\n"
            ".........######.........\n"
            "........########........\n"
            "........########........\n"
            "........########........\n"
            "........########........\n"
            ".........######.........\n"
            "..........####..........\n"
            "........................\n"
            "........................\n");
}

TEST_CASE("render mask: sphere on a ground plane in perspective", "[render]") {
  MockScene m;
  m.hasPlane = true;
  m.build();
  RenderOptions opt = frontView(24, 12);
  opt.eye = Vec3{0, -6, 1};
  opt.lookAt = Vec3{0, 0, -0.5};
  checkMask(asciiMask(render(viewOf(m), opt)),
            "........................\n"
            "........................\n"
            "==========####==========\n"
            "=========######=========\n"
            "=========######=========\n"
            "=========######=========\n"
            "==========####==========\n"
            "========================\n"
            "========================\n"
            "========================\n"
            "========================\n"
            "========================\n");
}

TEST_CASE("render depth: the AOV is float(f64 phi) of each pixel's centre ray", "[render]") {
  MockScene m;
  m.hasPlane = true;
  m.build();
  SceneView view = viewOf(m);
  RenderOptions opt = frontView(64, 48);
  opt.eye = Vec3{2.5, -4, 1.5};
  opt.lookAt = Vec3{0, 0, 0.8}; // the horizon in view: misses above it
  Frame f = render(view, opt);
  Camera cam;
  REQUIRE(makeCamera(view, opt, cam, nullptr));
  int hits = 0, misses = 0, mismatches = 0;
  for (int j = 0; j < f.h; ++j)
    for (int i = 0; i < f.w; ++i) {
      double o[3], d[3];
      cameraRay(cam, i, j, o, d);
      float expected = float(m.table.phi_f64(m.table.self, o, d, 0.0));
      float got = f.depth[size_t(j) * f.w + i];
      if (std::memcmp(&expected, &got, sizeof got) != 0) ++mismatches;
      (std::isinf(got) ? misses : hits)++;
    }
  CHECK(mismatches == 0);
  CHECK(hits > 100);
  CHECK(misses > 100);
}

TEST_CASE("render silhouette: a sphere covers its expected share of the frame", "[render]") {
  MockScene m;
  m.build();
  SceneView view = viewOf(m);
  RenderOptions opt = frontView(400, 400);
  opt.fovDeg = 40;
  auto coverage = [&](const RenderOptions &o) {
    Frame f = render(view, o);
    size_t hit = 0;
    for (int32_t leaf : f.leaf) hit += leaf >= 0;
    return double(hit) / f.leaf.size();
  };
  // Perspective: the cone of half-angle asin(r/5) meets the image plane (at
  // distance 1) in a disc of radius tan of that angle.
  double alpha = std::asin(1.0 / 5), half = std::tan(20 * M_PI / 180);
  double expected = M_PI * std::tan(alpha) * std::tan(alpha) / (4 * half * half);
  CHECK(coverage(opt) == Approx(expected).epsilon(0.01));
  // Orthographic: a unit disc in a 4 x 4 view.
  opt.orthoHeight = 4;
  CHECK(coverage(opt) == Approx(M_PI / 16).epsilon(0.01));
}

TEST_CASE("render light: the pixel facing the key light is the brightest", "[render]") {
  MockScene m;
  m.build();
  SceneView view = viewOf(m);
  RenderOptions opt = frontView(200, 200);
  opt.fovDeg = 30;
  Frame f = render(view, opt);
  Camera cam;
  REQUIRE(makeCamera(view, opt, cam, nullptr));
  Lighting light = lightingFor(cam);
  int best = -1;
  double bestY = -1;
  for (int j = 0; j < f.h; ++j)
    for (int i = 0; i < f.w; ++i) {
      if (f.leaf[size_t(j) * f.w + i] < 0) continue;
      double y = luminance(f, i, j);
      if (y > bestY) bestY = y, best = j * f.w + i;
    }
  REQUIRE(best >= 0);
  Vec3 n{f.normals[3 * best], f.normals[3 * best + 1], f.normals[3 * best + 2]};
  // The highlight pulls the maximum a little toward the viewer; within 20 degrees.
  CHECK(dot(n, light.key) > std::cos(20 * M_PI / 180));
  // And the hit pixel facing most away from the light is much darker.
  int worst = -1;
  double worstDot = 2;
  for (size_t k = 0; k < f.leaf.size(); ++k) {
    if (f.leaf[k] < 0) continue;
    double c = f.normals[3 * k] * light.key[0] + f.normals[3 * k + 1] * light.key[1] +
               f.normals[3 * k + 2] * light.key[2];
    if (c < worstDot) worstDot = c, worst = int(k);
  }
  REQUIRE(worst >= 0);
  CHECK(luminance(f, worst % f.w, worst / f.w) < 0.4 * bestY);
}

TEST_CASE("render shadow: the ball's shadow on the ground is darker than lit ground", "[render]") {
  MockScene m;
  m.hasPlane = true; // ground: the solid z <= -1
  m.build();
  SceneView view = viewOf(m);
  RenderOptions opt = frontView(240, 180);
  opt.eye = Vec3{0, -0.5, 12}; // from above, so the shadow is not behind the ball
  opt.lookAt = Vec3{0, 0, -1};
  Frame f = render(view, opt);
  Camera cam;
  REQUIRE(makeCamera(view, opt, cam, nullptr));
  Lighting light = lightingFor(cam);
  REQUIRE(light.key[2] > 0.2);
  // The centre of the shadow: from the ball's centre against the light, down to z = -1.
  Vec3 shadowed = (-1 / light.key[2]) * light.key;
  Vec3 side = normalize(Vec3{-light.key[1], light.key[0], 0});
  Vec3 lit = shadowed + 2.5 * side;
  auto groundPixel = [&](const Vec3 &p, int &i, int &j) {
    double x, y;
    REQUIRE(projectPoint(cam, p, x, y));
    i = int(x);
    j = int(y);
    REQUIRE(i >= 0);
    REQUIRE(i < f.w);
    REQUIRE(j >= 0);
    REQUIRE(j < f.h);
    CHECK(f.leaf[size_t(j) * f.w + i] == 1); // really the ground, not the ball
  };
  int si, sj, li, lj;
  groundPixel(shadowed, si, sj);
  groundPixel(lit, li, lj);
  INFO("shadowed " << luminance(f, si, sj) << " lit " << luminance(f, li, lj));
  CHECK(luminance(f, si, sj) < 0.6 * luminance(f, li, lj));
}

TEST_CASE("render packets: the packet path is used and equals the scalar path", "[render]") {
  // (The mock's packets: 8 f32 lanes, 4 f64. One sample per pixel: blocks of
  // 4 x 2 pixels; four: 2 x 1; the f64 AOVs of pixel centres 2 x 2 either
  // way. The scalar path traces rows.)
  const int spp = GENERATE(1, 4);
  INFO("spp " << spp);
  MockScene m;
  m.hasPlane = true;
  m.build(true);
  SceneView view = viewOf(m);
  RenderOptions opt = frontView(50, 30);
  opt.eye = Vec3{3, -7, 4};
  opt.spp = spp;
  Frame packets = render(view, opt);
  CHECK(m.packetCalls > 0);
  CHECK(m.scalarCalls == 0);
  m.resetCounts();
  m.build(false);
  Frame scalar = render(view, opt);
  CHECK(m.packetCalls == 0);
  CHECK(m.scalarCalls > 0);
  CHECK(packets.rgb == scalar.rgb);
  CHECK(packets.depth == scalar.depth);
}

TEST_CASE("render determinism: thread count and precision choices", "[render]") {
  MockScene m;
  m.hasPlane = true;
  m.build();
  SceneView view = viewOf(m);
  RenderOptions opt = frontView(70, 40);
  opt.eye = Vec3{3, -7, 4};
  opt.spp = 5; // not a square: Latin-hypercube samples
  opt.threads = 1;
  Frame one = render(view, opt);
  opt.threads = 2;
  Frame two = render(view, opt);
  CHECK(one.rgb == two.rgb);
  opt.precision = Precision::F64;
  Frame wide = render(view, opt);
  CHECK(wide.depth == one.depth); // AOVs are f64 either way
  double diff = 0;
  for (size_t k = 0; k < one.rgb.size(); ++k) diff = std::max(diff, double(std::fabs(one.rgb[k] - wide.rgb[k])));
  CHECK(diff < 0.5); // same picture up to edge samples
}

TEST_CASE("render stats: rays are counted by kind", "[render]") {
  MockScene m;
  m.hasPlane = true;
  m.build();
  RenderOptions opt = frontView(20, 10);
  opt.eye = Vec3{3, -7, 4};
  opt.spp = 4;
  Frame f;
  RenderStats stats;
  std::string error;
  REQUIRE(renderFrame(viewOf(m), opt, f, &stats, &error, /*withAovs=*/true));
  CHECK(stats.cameraRays == 20 * 10 * 4 + 20 * 10);
  CHECK(stats.shadowRays > 0);
  CHECK(stats.shadowRays <= 20 * 10 * 4);
  CHECK(stats.traceSeconds >= 0);
}

TEST_CASE("render empty and unbounded scenes still give a picture", "[render]") {
  MockScene m;
  m.hasSphere = false;
  m.build();
  RenderOptions opt = frontView(32, 16);
  opt.eye.reset();
  opt.lookAt.reset();
  Frame empty = render(viewOf(m), opt);
  for (int32_t leaf : empty.leaf) CHECK(leaf == -1);
  CHECK(empty.rgb[0] > 0); // the background

  m.hasPlane = true;
  m.planeNormal = {0, 0, 1}; // the solid above z = -1: seen from below
  m.build();
  Frame plane = render(viewOf(m), opt);
  size_t hits = 0;
  for (int32_t leaf : plane.leaf) hits += leaf >= 0;
  CHECK(hits > 0);
}

TEST_CASE("render colour: color() tints its leaf, alpha blends to the background", "[render]") {
  MockScene m;
  m.build();
  SceneView view = viewOf(m);
  view.leafHasColor[0] = true;
  view.leafColors[0] = Rgba{0.1f, 0.2f, 0.9f, 1.0f};
  RenderOptions opt = frontView(21, 21);
  opt.orthoHeight = 3;
  Frame blue = render(view, opt);
  const float *c = &blue.rgb[3 * (10 * 21 + 10)];
  CHECK(c[2] > 2 * c[0]);
  view.leafColors[0].a = 0;
  Frame clear = render(view, opt);
  m.hasSphere = false;
  m.build();
  Frame none = render(view, opt);
  CHECK(clear.rgb == none.rgb);
}

TEST_CASE("render culling: tiles outside every culling box are background, the picture unchanged",
          "[render]") {
  MockScene m;
  m.build();
  RenderOptions opt = frontView(96, 64);
  opt.fovDeg = 60;
  SceneView plain = viewOf(m); // culls by the table's bounds (the ball's box)
  SceneView none = viewOf(m);
  none.cullBoxes.push_back({{-100, -100, -100}, {100, 100, 100}}); // holds everything: culls nothing
  SceneView tight = viewOf(m);
  tight.cullBoxes.push_back({{-1, -1, -1}, {1, 1, 1}});
  Frame a, b, c;
  RenderStats sa, sb, sc;
  std::string error;
  REQUIRE(renderFrame(plain, opt, a, &sa, &error));
  REQUIRE(renderFrame(none, opt, b, &sb, &error));
  REQUIRE(renderFrame(tight, opt, c, &sc, &error));
  CHECK(sb.culledRays == 0);
  CHECK(sa.culledRays > 0);
  CHECK(sc.culledRays == sa.culledRays);
  CHECK(sa.cameraRays == sb.cameraRays);
  CHECK(a.rgb == b.rgb); // culling changes no pixel
  CHECK(c.rgb == b.rgb);
  // A culling box that misses the ball removes it from the picture: the
  // boxes are trusted to hold the solid (the driver takes them from the IR).
  SceneView wrong = viewOf(m);
  wrong.cullBoxes.push_back({{5, 5, 5}, {6, 6, 6}});
  Frame w;
  REQUIRE(renderFrame(wrong, opt, w, nullptr, &error));
  CHECK(w.rgb != b.rgb);
}
