// camera.h: the camera model and automatic framing.
//
// Model (what `csgc render` documents and tests compare with queries):
//   f = normalize(look_at - eye), r = normalize(f x up), u = r x f.
//   Pixel (i, j), i the column from the left, j the row from the top:
//     sx = 2 (i + 0.5) / W - 1,  sy = 1 - 2 (j + 0.5) / H.
//   Perspective (vertical field of view fov):
//     origin = eye, direction = normalize(f + sx tan(fov/2) (W/H) r + sy tan(fov/2) u).
//   Orthographic (view height h, width w = h W / H):
//     origin = eye + sx (w/2) r + sy (h/2) u, direction = f.
// Everything is computed in double; normalize(v) divides each component by
// sqrt(v.v). When up is parallel to f, up falls back to +y (or +x when f is
// along y) so the basis stays defined.
#pragma once

#include "render/packet_block.h"
#include "render/renderer.h"

#include <cmath>
#include <string>
#include <vector>

namespace csgc::render {

struct Camera {
  int width = 1, height = 1;
  Vec3 eye{0, 0, 0};
  Vec3 forward{0, 1, 0}, right{1, 0, 0}, up{0, 0, 1}; // f, r, u of the model
  bool ortho = false;
  double tanHalfFov = 0;  // perspective: tan(fov / 2)
  double orthoHeight = 0; // orthographic: view height h
};

// The box automatic framing looks at: the finite part of the view's bounds;
// an axis without finite extent takes the anchors' range widened to a side of
// at least kDefaultRegionSide (centred on the anchors, or on 0 without any),
// clamped to the finite end of that axis where there is one.
constexpr double kDefaultRegionSide = 10;
void framingRegion(const SceneView &view, Vec3 &lo, Vec3 &hi);

// Builds the camera of the options. Missing eye/look-at come from framing:
// look at the region's centre from the three-quarter direction
// (1, -1.3, 0.9) (z up, as OpenSCAD), at the distance that puts every corner
// of the region inside 90% of the frame. When the scene table can tell (a
// first hit whose normal faces along the ray), an eye inside the solid is
// avoided by trying the mirrored directions (1,-1.3,-0.9), (-1,1.3,0.9), ...
bool makeCamera(const SceneView &view, const RenderOptions &opt, Camera &cam,
                std::string *error);

// The ray through the sample point (x, y) in pixel units: x in [0, W) from the
// left, y in [0, H) from the top; the pixel centre of (i, j) is (i+0.5, j+0.5).
void cameraRayAt(const Camera &cam, double x, double y, double out_o[3], double out_d[3]);

// cameraRayAt with the camera's constants worked out once, for the
// renderer's inner loop (a division and a square root per ray).
class CameraRays {
public:
  explicit CameraRays(const Camera &cam);
  void at(double x, double y, double out_o[3], double out_d[3]) const {
    const double sx = x * scaleX_ - 1, sy = 1 - y * scaleY_;
    if (ortho_) {
      for (int k = 0; k < 3; ++k) {
        out_o[k] = eye_[k] + sx * right_[k] + sy * up_[k];
        out_d[k] = forward_[k];
      }
      return;
    }
    double v[3], len2 = 0;
    for (int k = 0; k < 3; ++k) {
      v[k] = forward_[k] + sx * right_[k] + sy * up_[k];
      len2 += v[k] * v[k];
    }
    const double inv = 1 / std::sqrt(len2);
    for (int k = 0; k < 3; ++k) {
      out_o[k] = eye_[k];
      out_d[k] = v[k] * inv;
    }
  }

private:
  double scaleX_, scaleY_; // 2/W, 2/H
  bool ortho_;
  // right and up scaled by the view's half extents: tan(fov/2) (W/H) and
  // tan(fov/2) (perspective), w/2 and h/2 (orthographic).
  double eye_[3], forward_[3], right_[3], up_[3];
};
// The frustum of the rays through the pixel-unit rectangle [x0, x1] x
// [y0, y1]: misses(lo, hi) says no such ray can meet the box [lo, hi] (whose
// sides must be finite, else false): the box lies outside one side plane,
// with a margin of 1e-5 relative that covers the rays' rounding to float.
class TileFrustum {
public:
  TileFrustum(const Camera &cam, double x0, double y0, double x1, double y1);
  bool misses(const double lo[3], const double hi[3]) const;

private:
  Vec3 origin_[4], normal_[4]; // a point and the inward normal of each side plane
  double length_[4] = {0, 0, 0, 0}; // |normal|; 0: a degenerate side (never culls)
};

// The pixels of the tile [x0, x1) x [y0, y1) in the order their rays are
// traced, so that the `perPacket` pixels a packet takes are a compact block
// (its rays part later than a row's do): blocks of packetBlock(perPacket)
// pixels (packet_block.h: 4 x 2 for 8, 4 x 4 for 16, rows for 1), blocks
// in rows, and row by row within a block; blocks at the tile's edges are
// cut. A permutation of the tile's pixels.
struct Pixel {
  int i, j;
};
void tilePixelOrder(int x0, int y0, int x1, int y1, int perPacket, std::vector<Pixel> &order);

// TileFrustum(cam, x0, y0, x1, y1).misses(lo, hi).
bool rectangleMissesBox(const Camera &cam, double x0, double y0, double x1, double y1, const double lo[3],
                        const double hi[3]);

// The ray through the centre of pixel (i, j), exactly the documented model.
void cameraRay(const Camera &cam, int i, int j, double out_o[3], double out_d[3]);
// Where a world point lands, in the pixel units of cameraRayAt; false when it
// is behind the eye (perspective).
bool projectPoint(const Camera &cam, const Vec3 &p, double &x, double &y);

// Vector helpers shared by the renderer's files.
inline Vec3 operator+(const Vec3 &a, const Vec3 &b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Vec3 operator-(const Vec3 &a, const Vec3 &b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Vec3 operator*(double s, const Vec3 &a) { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3 &a, const Vec3 &b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline Vec3 normalize(const Vec3 &v) {
  double len = std::sqrt(dot(v, v));
  return {v[0] / len, v[1] / len, v[2] / len};
}

} // namespace csgc::render
