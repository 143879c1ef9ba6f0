// render_support.h: helpers shared by the renderer's tests.
#pragma once

#include "render/camera.h"
#include "render/renderer.h"
#include "tests/unit/render_mock.h"

#include <catch2/catch.hpp>

#include <sstream>
#include <string>
#include <vector>

namespace csgc::render::test {

// The view of a mock: the ball is the finite part, the plane an anchor.
inline SceneView viewOf(const MockScene &m) {
  SceneView v;
  v.scene = &m.table;
  for (int k = 0; k < 3; ++k) {
    v.boundsLo[k] = m.hasSphere ? m.centre[k] - m.radius : 1;
    v.boundsHi[k] = m.hasSphere ? m.centre[k] + m.radius : -1;
  }
  if (m.hasPlane) v.anchors.push_back(m.planePoint);
  v.leafColors.resize(2);
  v.leafHasColor.assign(2, false);
  return v;
}

// '#' where the centre ray hits leaf 0, '=' leaf 1, '.' a miss; one line a row.
inline std::string asciiMask(const Frame &f) {
  std::string s;
  for (int j = 0; j < f.h; ++j) {
    for (int i = 0; i < f.w; ++i) {
      int32_t leaf = f.leaf[size_t(j) * f.w + i];
      s += leaf < 0 ? '.' : leaf == 0 ? '#' : '=';
    }
    s += '\n';
  }
  return s;
}

// Compares masks as text; on a mismatch prints both line by line.
inline void checkMask(const std::string &actual, const std::string &expected) {
  if (actual == expected) {
    SUCCEED();
    return;
  }
  std::istringstream a(actual), e(expected);
  std::string la, le, diff = "mask differs (- expected, + actual):\n";
  while (true) {
    bool ga = bool(std::getline(a, la)), ge = bool(std::getline(e, le));
    if (!ga && !ge) break;
    if (ga && ge && la == le) diff += "  " + la + "\n";
    else {
      if (ge) diff += "- " + le + "\n";
      if (ga) diff += "+ " + la + "\n";
    }
  }
  FAIL_CHECK(diff);
}

inline double luminance(const Frame &f, int i, int j) {
  const float *p = &f.rgb[3 * (size_t(j) * f.w + i)];
  return 0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2];
}

} // namespace csgc::render::test
