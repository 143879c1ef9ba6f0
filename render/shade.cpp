// shade.cpp: the lighting model of shade.h.
#include "render/shade.h"

#include <algorithm>
#include <cmath>

namespace csgc::render {

Lighting lightingFor(const Camera &cam) {
  Lighting l;
  l.key = normalize((-0.45) * cam.right + 0.75 * cam.up + (-0.5) * cam.forward);
  l.fill = normalize(0.6 * cam.right + (-0.3) * cam.up + (-0.4) * cam.forward);
  l.sky = cam.up;
  return l;
}

Vec3 background(double y, int height) {
  static const Vec3 top{srgbToLinear(0.70), srgbToLinear(0.77), srgbToLinear(0.86)};
  static const Vec3 bottom{srgbToLinear(0.95), srgbToLinear(0.95), srgbToLinear(0.96)};
  double s = std::clamp(y / height, 0.0, 1.0);
  return (1 - s) * top + s * bottom;
}

Vec3 defaultAlbedo() {
  return {srgbToLinear(0xf9 / 255.0), srgbToLinear(0xd7 / 255.0), srgbToLinear(0x2c / 255.0)};
}

double srgbToLinear(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

double linearToSrgb(double c) {
  c = std::clamp(c, 0.0, 1.0);
  return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055;
}

double shadowOffset(const Vec3 &p, double extent, double t, double machineEps) {
  double scale = std::max({std::fabs(p[0]), std::fabs(p[1]), std::fabs(p[2])});
  if (std::isfinite(extent)) scale = std::max(scale, extent);
  if (std::isfinite(t)) scale = std::max(scale, std::fabs(t));
  return (1 + scale) * 1024 * machineEps;
}

} // namespace csgc::render
