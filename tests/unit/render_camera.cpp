// render_camera.cpp: the camera model, framing, flags and stats text.
#include "render/cli.h"
#include "tests/unit/render_support.h"

#include <algorithm>
#include <cmath>

using namespace csgc::render;
using namespace csgc::render::test;

namespace {

Camera cameraFor(const SceneView &view, const RenderOptions &opt) {
  Camera cam;
  std::string error;
  REQUIRE(makeCamera(view, opt, cam, &error));
  return cam;
}

} // namespace

TEST_CASE("render camera: perspective rays follow the documented formula", "[render]") {
  MockScene m;
  m.build();
  RenderOptions opt;
  opt.width = 40;
  opt.height = 20;
  opt.eye = Vec3{0, -5, 0};
  opt.lookAt = Vec3{0, 0, 0};
  opt.fovDeg = 60;
  Camera cam = cameraFor(viewOf(m), opt);
  CHECK(cam.forward == Vec3{0, 1, 0});
  CHECK(cam.right == Vec3{1, 0, 0});
  CHECK(cam.up == Vec3{0, 0, 1});

  // Pixel (0, 0): top-left; its direction by the formula, computed here.
  double o[3], d[3];
  cameraRay(cam, 0, 0, o, d);
  double th = std::tan(M_PI / 6), aspect = 2.0;
  double sx = 2 * 0.5 / 40 - 1, sy = 1 - 2 * 0.5 / 20;
  Vec3 v{sx * th * aspect, 1, sy * th};
  double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  CHECK(o[0] == 0);
  CHECK(o[1] == -5);
  CHECK(d[0] == Approx(v[0] / len).epsilon(1e-15));
  CHECK(d[1] == Approx(v[1] / len).epsilon(1e-15));
  CHECK(d[2] == Approx(v[2] / len).epsilon(1e-15));
  CHECK(d[0] < 0);
  CHECK(d[2] > 0); // up and to the left

  // Bottom-right pixel mirrors it.
  double o2[3], d2[3];
  cameraRay(cam, 39, 19, o2, d2);
  CHECK(d2[0] == Approx(-d[0]));
  CHECK(d2[2] == Approx(-d[2]));
}

TEST_CASE("render camera: orthographic origins span height x height*W/H", "[render]") {
  MockScene m;
  m.build();
  RenderOptions opt;
  opt.width = 30;
  opt.height = 10;
  opt.eye = Vec3{1, 2, 3};
  opt.lookAt = Vec3{1, 2, 0}; // looking down -z
  opt.up = {0, 1, 0};
  opt.orthoHeight = 4;
  Camera cam = cameraFor(viewOf(m), opt);
  double o[3], d[3];
  cameraRayAt(cam, 0, 0, o, d); // the top-left corner of the view
  CHECK(d[0] == 0);
  CHECK(d[1] == 0);
  CHECK(d[2] == -1);
  // f = -z, up = +y: r = f x up = +x; width 12, height 4.
  CHECK(o[0] == Approx(1 - 6));
  CHECK(o[1] == Approx(2 + 2));
  CHECK(o[2] == 3);
  double x, y;
  REQUIRE(projectPoint(cam, {1 + 6, 2 - 2, -10}, x, y));
  CHECK(x == Approx(30));
  CHECK(y == Approx(10));
}

TEST_CASE("render camera: up parallel to the view direction still gives a basis", "[render]") {
  MockScene m;
  m.build();
  RenderOptions opt;
  opt.eye = Vec3{0, 0, 10};
  opt.lookAt = Vec3{0, 0, 0};
  Camera cam = cameraFor(viewOf(m), opt);
  CHECK(std::isfinite(cam.right[0]));
  CHECK(dot(cam.right, cam.right) == Approx(1));
  CHECK(std::fabs(dot(cam.right, cam.forward)) < 1e-12);
}

TEST_CASE("render camera: bad options are errors", "[render]") {
  MockScene m;
  m.build();
  SceneView view = viewOf(m);
  Camera cam;
  std::string error;
  RenderOptions opt;
  opt.eye = opt.lookAt = Vec3{1, 1, 1};
  CHECK_FALSE(makeCamera(view, opt, cam, &error));
  CHECK(error == "eye and look-at point coincide");
  opt = RenderOptions{};
  opt.fovDeg = 180;
  CHECK_FALSE(makeCamera(view, opt, cam, &error));
  CHECK(error.find("field of view") != std::string::npos);
  opt = RenderOptions{};
  opt.width = 0;
  CHECK_FALSE(makeCamera(view, opt, cam, &error));
}

TEST_CASE("render framing: the finite part is in view and the eye outside", "[render]") {
  MockScene m;
  m.centre = {10, 20, 5};
  m.radius = 2;
  m.build();
  SceneView view = viewOf(m);
  RenderOptions opt;
  opt.width = 160;
  opt.height = 120;
  Camera cam = cameraFor(view, opt);
  // Three-quarter view from +x, -y, +z of the centre.
  Vec3 rel = cam.eye - Vec3{10, 20, 5};
  CHECK(rel[0] > 0);
  CHECK(rel[1] < 0);
  CHECK(rel[2] > 0);
  // Every corner of the box projects inside the frame.
  for (int c = 0; c < 8; ++c) {
    Vec3 q{c & 1 ? 12.0 : 8.0, c & 2 ? 22.0 : 18.0, c & 4 ? 7.0 : 3.0};
    double x, y;
    REQUIRE(projectPoint(cam, q, x, y));
    CHECK(x > 0);
    CHECK(x < 160);
    CHECK(y > 0);
    CHECK(y < 120);
  }
}

TEST_CASE("render framing: an unbounded scene gets the default region about its anchors", "[render]") {
  MockScene m;
  m.hasSphere = false;
  m.hasPlane = true;
  m.planePoint = {3, 4, 5};
  m.planeNormal = {0, 0, 1}; // the solid is above z = 5: the eye must go below
  m.build();
  SceneView view = viewOf(m);
  Vec3 lo, hi;
  framingRegion(view, lo, hi);
  CHECK(lo == Vec3{-2, -1, 0});
  CHECK(hi == Vec3{8, 9, 10});
  RenderOptions opt;
  Camera cam = cameraFor(view, opt);
  CHECK(cam.eye[2] < 5);

  m.planeNormal = {0, 0, -1}; // solid below: the usual view from above
  m.build();
  cam = cameraFor(view, opt);
  CHECK(cam.eye[2] > 5);
}

TEST_CASE("render cli: flags fill the options", "[render]") {
  CLI::App app;
  RenderOptions opt;
  addRenderOptions(app, opt);
  app.parse("--size 320x200 --camera=1,2,3,0,0,0.5 --fov 30 --spp 4 -o out.png --depth d.exr --stats",
            false);
  CHECK(opt.width == 320);
  CHECK(opt.height == 200);
  REQUIRE(opt.eye);
  CHECK(*opt.eye == Vec3{1, 2, 3});
  CHECK(*opt.lookAt == Vec3{0, 0, 0.5});
  CHECK(opt.fovDeg == 30);
  CHECK(opt.spp == 4);
  CHECK(opt.output == "out.png");
  CHECK(opt.depthPath == "d.exr");
  CHECK(opt.stats);
  CHECK_FALSE(opt.orthoHeight);

  CLI::App app2;
  RenderOptions opt2;
  addRenderOptions(app2, opt2);
  app2.parse("--eye 1,0,0 --look-at 0,0,0 --up 0,1,0 --ortho 5 --precision f64 --quiet", false);
  CHECK(*opt2.orthoHeight == 5);
  CHECK(opt2.up == Vec3{0, 1, 0});
  CHECK(opt2.precision == Precision::F64);
  CHECK(opt2.quiet);
}

TEST_CASE("render cli: malformed values fail the parse", "[render]") {
  for (const char *args : {"--size 320", "--size 0x10", "--eye 1,2", "--camera=1,2,3", "--eye 1,2,x",
                           "--spp 0", "--precision f16"}) {
    CLI::App app;
    RenderOptions opt;
    addRenderOptions(app, opt);
    INFO(args);
    CHECK_THROWS_AS(app.parse(args, false), CLI::ParseError);
  }
}

TEST_CASE("render stats: stable key-value lines", "[render]") {
  RenderStats s;
  s.traceSeconds = 0.5;
  s.cameraRays = 1000;
  s.shadowRays = 500;
  s.width = 10;
  s.height = 100;
  s.spp = 1;
  s.threads = 2;
  std::string text = formatStats(s);
  CHECK(text.find("camera_rays: 1000\n") != std::string::npos);
  CHECK(text.find("shadow_rays: 500\n") != std::string::npos);
  CHECK(text.find("rays_per_second: 3000\n") != std::string::npos);
  CHECK(text.find("trace_seconds: 0.500000\n") != std::string::npos);
  CHECK(text.find("image: 10x100\n") != std::string::npos);

  std::string bar = formatProgress(0.25, 1.0, 8);
  CHECK(bar == "\r[==      ]  25% eta 3.0s");
}

TEST_CASE("render camera: a tile's frustum misses only boxes no ray of it meets", "[render]") {
  MockScene m;
  m.build();
  for (bool ortho : {false, true}) {
    INFO("ortho " << ortho);
    RenderOptions opt;
    opt.width = 64;
    opt.height = 48;
    opt.eye = Vec3{0, -10, 0};
    opt.lookAt = Vec3{0, 0, 0};
    if (ortho) opt.orthoHeight = 4;
    Camera cam = cameraFor(viewOf(m), opt);
    const double lo[3] = {-0.5, -0.5, -0.5}, hi[3] = {0.5, 0.5, 0.5};
    // The box at the centre: the central tile sees it, a corner tile does not.
    CHECK_FALSE(rectangleMissesBox(cam, 24, 16, 40, 32, lo, hi));
    CHECK(rectangleMissesBox(cam, 0, 0, 16, 16, lo, hi));
    // Brute force over each tile: culled means no sample ray meets the box.
    for (int ty = 0; ty < 48; ty += 16)
      for (int tx = 0; tx < 64; tx += 16) {
        if (!rectangleMissesBox(cam, tx, ty, tx + 16, ty + 16, lo, hi)) continue;
        for (double y = ty; y <= ty + 16; y += 0.5)
          for (double x = tx; x <= tx + 16; x += 0.5) {
            double o[3], d[3];
            cameraRayAt(cam, x, y, o, d);
            double t0 = -1e300, t1 = 1e300;
            for (int k = 0; k < 3; ++k) {
              if (d[k] == 0) {
                if (o[k] < lo[k] || o[k] > hi[k]) t0 = 1, t1 = 0;
                continue;
              }
              double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
              t0 = std::max(t0, std::min(a, b));
              t1 = std::min(t1, std::max(a, b));
            }
            CHECK_FALSE((t0 <= t1 && t1 >= 0));
          }
      }
    // Behind the eye: culled everywhere in perspective.
    const double blo[3] = {-0.5, -20.5, -0.5}, bhi[3] = {0.5, -19.5, 0.5};
    if (!ortho) CHECK(rectangleMissesBox(cam, 0, 0, 64, 48, blo, bhi));
    // An unbounded box is never culled.
    const double ulo[3] = {-INFINITY, 5, 5}, uhi[3] = {INFINITY, 6, 6};
    CHECK_FALSE(rectangleMissesBox(cam, 0, 0, 16, 16, ulo, uhi));
  }
}

TEST_CASE("render tiles: a packet's pixels are a block of the tile", "[render]") {
  struct Case {
    int perPacket, bw, bh;
  };
  for (Case c : {Case{16, 4, 4}, Case{8, 4, 2}, Case{4, 2, 2}, Case{2, 2, 1}, Case{1, 1, 1}, Case{12, 4, 2}}) {
    INFO("pixels per packet " << c.perPacket);
    // A whole tile: every run of bw * bh pixels fills one bw x bh block.
    std::vector<Pixel> order;
    tilePixelOrder(32, 16, 48, 32, c.perPacket, order);
    REQUIRE(order.size() == 256);
    const size_t block = size_t(c.bw) * size_t(c.bh);
    for (size_t first = 0; first < order.size(); first += block) {
      int iLo = order[first].i, jLo = order[first].j;
      CHECK(iLo % c.bw == 0);
      CHECK(jLo % c.bh == 0);
      for (size_t k = first; k < first + block; ++k) {
        CHECK(order[k].i - iLo == int(k - first) % c.bw);
        CHECK(order[k].j - jLo == int(k - first) / c.bw);
      }
    }
    // Cut tiles at the image's edges: each pixel once.
    for (auto [w, h] : {std::pair{5, 3}, std::pair{16, 1}, std::pair{1, 16}, std::pair{7, 9}}) {
      tilePixelOrder(10, 20, 10 + w, 20 + h, c.perPacket, order);
      REQUIRE(order.size() == size_t(w) * size_t(h));
      std::vector<int> seen(size_t(w) * size_t(h), 0);
      for (const Pixel &p : order) {
        REQUIRE((p.i >= 10 && p.i < 10 + w && p.j >= 20 && p.j < 20 + h));
        ++seen[size_t(p.j - 20) * size_t(w) + size_t(p.i - 10)];
      }
      CHECK(std::all_of(seen.begin(), seen.end(), [](int s) { return s == 1; }));
    }
  }
}
