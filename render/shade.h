// shade.h: lights, materials, background and colour encoding.
//
// Shading is done in linear light and encoded to sRGB only on output.
// - Key light: directional, from the viewer's upper left (in the camera's
//   basis, so every view is lit), casting shadows; Lambert plus a weak
//   Blinn-Phong highlight.
// - Fill light: directional from the lower right, no shadows, weaker.
// - Ambient: a sky/ground hemisphere about the camera's up.
// - Materials: color() colours (sRGB, converted to linear; alpha < 1 blends
//   toward the background), otherwise OpenSCAD's default yellow #f9d72c.
// - Background: a quiet vertical gradient, light grey-blue at the top.
//
// Shadow-ray origins (NUMERICS.md "Ray origin on a surface"): the hit point
// p = o + t d (in double) is moved along the geometric normal n, turned to the
// side of the light, by
//     eps = (1 + max(|p|_inf, extent, t |d|)) * 1024 * epsilon(T)
// (T the shading precision: 2^-13 relative in float, 2^-42 in double), after
// Mitsuba's (1 + max|p|) * RayEpsilon. It is 64 times the backends'
// regularization tolerance (16 ulps of max(|t|, extent)), so a shadow ray
// never finds the surface it leaves, and far smaller than any feature a
// picture shows. The shadow ray then asks phi with tmin = 0.
#pragma once

#include "render/camera.h"

#include <algorithm>

namespace csgc::render {

struct Lighting {
  Vec3 key;  // unit direction towards the key light
  Vec3 fill; // unit direction towards the fill light
  Vec3 sky;  // the ambient hemisphere's up
};

Lighting lightingFor(const Camera &cam);

// Linear colour of a surface point seen along view direction d (unit) with
// outward normal n turned toward the viewer; `lit` is the key light's
// visibility (0 in shadow, 1 lit).
// (Inline: the renderer calls it for every sample.)
inline Vec3 shadeSurface(const Lighting &light, const Vec3 &albedo, const Vec3 &n, const Vec3 &d,
                         double lit) {
  // Light strengths, chosen so a lit face of the default material stays below
  // white and a face in shadow keeps its shape from fill and ambient.
  constexpr double kKey = 0.85, kFill = 0.22, kSky = 0.16, kGround = 0.06;
  constexpr double kSpecular = 0.06;
  double key = std::max(0.0, dot(n, light.key)) * lit;
  double fill = std::max(0.0, dot(n, light.fill));
  double hemi = 0.5 + 0.5 * dot(n, light.sky);
  double ambient = kGround + (kSky - kGround) * hemi;
  double diffuse = kKey * key + kFill * fill + ambient;
  double spec = 0;
  if (key > 0) {
    Vec3 h = normalize(light.key - d); // half vector between light and viewer
    double c = std::max(0.0, dot(n, h)); // c^64 (the shininess) by squaring
    for (int k = 0; k < 6; ++k) c *= c;
    spec = kSpecular * lit * c;
  }
  return {albedo[0] * diffuse + spec, albedo[1] * diffuse + spec, albedo[2] * diffuse + spec};
}

// Linear background colour at image row y (pixel units, 0 at the top).
Vec3 background(double y, int height);

// The default material (OpenSCAD's #f9d72c), linear.
Vec3 defaultAlbedo();

double srgbToLinear(double c);
double linearToSrgb(double c);

// The shadow-ray offset documented above, for precision epsilon `machineEps`.
double shadowOffset(const Vec3 &p, double extent, double t, double machineEps);

} // namespace csgc::render
