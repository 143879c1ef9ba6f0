// render_interp.cpp: the renderer on the reference interpreter's table.
//
// The same ball-on-ground scene as the mock, built as IR and evaluated by the
// interpreter: the masks must agree with the analytic mock's, and the depth
// AOV must be float(phi_f64) of the interpreter on every pixel's centre ray.
#include "compiler/interp/interp_backend.h"
#include "driver/scene_view.h"
#include "tests/unit/render_support.h"
#include "tests/unit/scene_builder.h"

#include <cstring>

using namespace csgc::render;
using namespace csgc::render::test;

namespace {

csgc::ir::Scene ballOnGround() {
  csgc::test::SceneBuilder b;
  int ball = b.sphere({0, 0, 0}, 1);
  int ground = b.halfSpace({0, 0, 1}, -1); // z <= -1
  b.unite({ball, ground});
  csgc::ir::Scene s = b.finish();
  s.leaves[1].unbounded = true;
  s.leaves[1].anchor = {0, 0, -1};
  return s;
}

} // namespace

TEST_CASE("render interp: masks and depth agree with the analytic mock", "[render][interp]") {
  csgc::ir::Scene scene = ballOnGround();
  auto backend = csgc::makeInterpreterBackend(scene);
  REQUIRE(backend);
  const csgc_scene &table = backend->table();
  SceneView view = csgc::driver::sceneView(scene, table);
  CHECK(view.anchors.size() == 1);

  MockScene mock;
  mock.hasPlane = true;
  mock.build();

  RenderOptions opt;
  opt.width = 48;
  opt.height = 24;
  opt.eye = Vec3{2.5, -6, 1.5};
  opt.lookAt = Vec3{0, 0, 0.2};
  Frame interp, analytic;
  std::string error;
  REQUIRE(renderFrame(view, opt, interp, nullptr, &error));
  REQUIRE(renderFrame(viewOf(mock), opt, analytic, nullptr, &error));
  checkMask(asciiMask(interp), asciiMask(analytic));

  Camera cam;
  REQUIRE(makeCamera(view, opt, cam, &error));
  int mismatches = 0, hits = 0;
  for (int j = 0; j < opt.height; ++j)
    for (int i = 0; i < opt.width; ++i) {
      double o[3], d[3];
      cameraRay(cam, i, j, o, d);
      float expected = float(table.phi_f64(table.self, o, d, 0.0));
      float got = interp.depth[size_t(j) * opt.width + i];
      mismatches += std::memcmp(&expected, &got, sizeof got) != 0;
      hits += std::isfinite(got);
    }
  CHECK(mismatches == 0);
  CHECK(hits > 100);
}

TEST_CASE("render interp: automatic framing of an unbounded scene", "[render][interp]") {
  csgc::ir::Scene scene = ballOnGround();
  auto backend = csgc::makeInterpreterBackend(scene);
  SceneView view = csgc::driver::sceneView(scene, backend->table());
  RenderOptions opt;
  opt.width = 64;
  opt.height = 48;
  Frame f;
  std::string error;
  REQUIRE(renderFrame(view, opt, f, nullptr, &error));
  // The ball (leaf 0) is in view and away from the borders.
  size_t ball = 0, border = 0;
  for (int j = 0; j < f.h; ++j)
    for (int i = 0; i < f.w; ++i) {
      bool hit = f.leaf[size_t(j) * f.w + i] == 0;
      ball += hit;
      border += hit && (i == 0 || j == 0 || i == f.w - 1 || j == f.h - 1);
    }
  CHECK(ball > 0.05 * f.w * f.h);
  CHECK(border == 0);
}

TEST_CASE("render interp: the view's culling boxes come from the root union's children", "[render][interp]") {
  {
    csgc::test::SceneBuilder b;
    int a = b.sphere({-8, 0, 0}, 1), c = b.sphere({8, 0, 0}, 1), d = b.box({-1, -1, -1}, {1, 1, 1});
    b.unite({a, c, d});
    csgc::ir::Scene scene = b.finish();
    auto backend = csgc::makeInterpreterBackend(scene);
    SceneView view = csgc::driver::sceneView(scene, backend->table());
    REQUIRE(view.cullBoxes.size() == 3);
    // Each holds its child's box (rounded outwards).
    CHECK(view.cullBoxes[0].lo[0] <= -9);
    CHECK(view.cullBoxes[0].hi[0] >= -7);
    // The tiles between the three objects are skipped, the picture is the same.
    RenderOptions opt;
    opt.width = 256; // the 6-unit gaps span more than a 16-pixel tile
    opt.height = 64;
    opt.eye = Vec3{0, -30, 0};
    opt.fovDeg = 20;
    opt.lookAt = Vec3{0, 0, 0};
    Frame split, whole;
    RenderStats ss, sw;
    std::string error;
    REQUIRE(renderFrame(view, opt, split, &ss, &error));
    SceneView rootOnly = view;
    rootOnly.cullBoxes.clear();
    REQUIRE(renderFrame(rootOnly, opt, whole, &sw, &error));
    CHECK(split.rgb == whole.rgb);
    CHECK(ss.culledRays > sw.culledRays);
  }
  {
    // An unbounded root (a ground plane): nothing to cull by.
    csgc::ir::Scene scene = ballOnGround();
    auto backend = csgc::makeInterpreterBackend(scene);
    SceneView view = csgc::driver::sceneView(scene, backend->table());
    CHECK(view.cullBoxes.empty());
  }
}
