// camera.cpp: the documented camera model and automatic framing.
#include "render/camera.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <limits>

namespace csgc::render {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFrameFill = 0.9; // framing keeps the region inside 90% of the frame

bool finite3(const Vec3 &v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// r = normalize(f x up); falls back to another up when up is parallel to f.
Vec3 rightOf(const Vec3 &f, const Vec3 &up) {
  Vec3 c = cross(f, up);
  double len2 = dot(c, c);
  if (!(len2 > 1e-24 * dot(up, up))) {
    Vec3 alt = std::fabs(f[1]) < 0.9 ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
    c = cross(f, alt);
  }
  return normalize(c);
}

void setBasis(Camera &cam, const Vec3 &eye, const Vec3 &lookAt, const Vec3 &up) {
  cam.eye = eye;
  cam.forward = normalize(lookAt - eye);
  cam.right = rightOf(cam.forward, up);
  cam.up = cross(cam.right, cam.forward);
}

// The three-quarter view direction (1, -1.3, 0.9) expressed about `up`, and
// its mirror images, in the order framing tries them.
std::vector<Vec3> viewDirections(const Vec3 &upIn) {
  Vec3 up = normalize(upIn);
  Vec3 x{1, 0, 0};
  if (std::fabs(dot(x, up)) > 0.9) x = {0, 1, 0};
  Vec3 a = normalize(x - dot(x, up) * up); // plays the role of +x
  Vec3 b = cross(up, a);                   // and of +y
  const double k[][3] = {{1, -1.3, 0.9},  {1, -1.3, -0.9}, {-1, 1.3, 0.9},
                         {-1, 1.3, -0.9}, {0, 0, 1},       {0, 0, -1}};
  std::vector<Vec3> dirs;
  for (auto &c : k) dirs.push_back(normalize(c[0] * a + c[1] * b + c[2] * up));
  return dirs;
}

// True when the scene can tell that `eye` lies inside the solid: the first
// crossing towards `target` leaves the solid.
bool eyeInside(const csgc_scene *scene, const Vec3 &eye, const Vec3 &target) {
  if (!scene || !scene->hit_f64) return false;
  Vec3 d = normalize(target - eye);
  csgc_hit_f64 hit{};
  if (!scene->hit_f64(scene->self, eye.data(), d.data(), 0.0, &hit)) return false;
  return hit.normal[0] * d[0] + hit.normal[1] * d[1] + hit.normal[2] * d[2] > 0;
}

// The distance from `centre` along `dir` at which every corner of [lo, hi]
// lies inside the frame.
double framingDistance(const Camera &shape, const Vec3 &centre, const Vec3 &dir, const Vec3 &up,
                       const Vec3 &lo, const Vec3 &hi) {
  Camera c = shape;
  setBasis(c, centre + dir, centre, up);
  double aspect = double(shape.width) / shape.height;
  double tanV = shape.tanHalfFov * kFrameFill, tanH = tanV * aspect;
  double dist = 0, radius = 0;
  for (int corner = 0; corner < 8; ++corner) {
    Vec3 q{(corner & 1) ? hi[0] : lo[0], (corner & 2) ? hi[1] : lo[1],
           (corner & 4) ? hi[2] : lo[2]};
    Vec3 rel = q - centre;
    radius = std::max(radius, std::sqrt(dot(rel, rel)));
    double qr = dot(rel, c.right), qu = dot(rel, c.up), qf = dot(rel, c.forward);
    if (shape.ortho) {
      dist = std::max(dist, -qf);
    } else {
      dist = std::max(dist, std::fabs(qr) / tanH - qf);
      dist = std::max(dist, std::fabs(qu) / tanV - qf);
    }
  }
  // Keep the eye outside the region's bounding sphere (orthographic: well
  // outside, its rays start on the eye plane).
  double minDist = shape.ortho ? 2 * radius : 1.05 * radius;
  dist = std::max(dist, minDist);
  if (!(dist > 0)) dist = 1; // a region of one point
  return dist;
}

} // namespace

void framingRegion(const SceneView &view, Vec3 &lo, Vec3 &hi) {
  bool empty = false;
  for (int k = 0; k < 3; ++k)
    if (!(view.boundsLo[k] <= view.boundsHi[k])) empty = true;
  for (int k = 0; k < 3; ++k) {
    double l = view.boundsLo[k], h = view.boundsHi[k];
    if (!empty && std::isfinite(l) && std::isfinite(h)) {
      lo[k] = l;
      hi[k] = h;
      continue;
    }
    double amin = std::numeric_limits<double>::infinity(), amax = -amin;
    for (const Vec3 &a : view.anchors) {
      if (!std::isfinite(a[k])) continue;
      amin = std::min(amin, a[k]);
      amax = std::max(amax, a[k]);
    }
    if (!(amin <= amax)) amin = amax = 0;
    lo[k] = amin - kDefaultRegionSide / 2;
    hi[k] = amax + kDefaultRegionSide / 2;
  }
}

bool makeCamera(const SceneView &view, const RenderOptions &opt, Camera &cam,
                std::string *error) {
  auto fail = [&](std::string msg) {
    if (error) *error = std::move(msg);
    return false;
  };
  if (opt.width < 1 || opt.height < 1 || opt.width > 32768 || opt.height > 32768)
    return fail(fmt::format("image size {}x{} is not between 1x1 and 32768x32768", opt.width,
                            opt.height));
  if (!finite3(opt.up) || dot(opt.up, opt.up) == 0) return fail("up vector must be finite and nonzero");
  if ((opt.eye && !finite3(*opt.eye)) || (opt.lookAt && !finite3(*opt.lookAt)))
    return fail("eye and look-at points must be finite");
  cam.width = opt.width;
  cam.height = opt.height;
  cam.ortho = opt.orthoHeight.has_value();
  if (cam.ortho) {
    if (!(*opt.orthoHeight > 0) || !std::isfinite(*opt.orthoHeight))
      return fail("orthographic view height must be positive");
    cam.orthoHeight = *opt.orthoHeight;
  } else {
    if (!(opt.fovDeg > 0 && opt.fovDeg < 180))
      return fail(fmt::format("field of view {} is not between 0 and 180 degrees", opt.fovDeg));
    cam.tanHalfFov = std::tan(opt.fovDeg * kPi / 360);
  }
  if (opt.eye && opt.lookAt) {
    if (*opt.eye == *opt.lookAt) return fail("eye and look-at point coincide");
    setBasis(cam, *opt.eye, *opt.lookAt, opt.up);
    return true;
  }

  Vec3 lo, hi;
  framingRegion(view, lo, hi);
  Vec3 centre = 0.5 * (lo + hi);
  if (opt.eye) { // an eye without a target looks at the region's centre
    if (*opt.eye == centre) return fail("eye is at the centre of the scene: give --look-at");
    setBasis(cam, *opt.eye, centre, opt.up);
    return true;
  }
  Vec3 target = opt.lookAt ? *opt.lookAt : centre;
  // Frame the region about the target, from the first direction whose eye is
  // not inside the solid.
  std::vector<Vec3> dirs = viewDirections(opt.up);
  Vec3 chosen = dirs[0];
  double chosenDist = framingDistance(cam, target, dirs[0], opt.up, lo, hi);
  for (const Vec3 &dir : dirs) {
    double dist = framingDistance(cam, target, dir, opt.up, lo, hi);
    if (!eyeInside(view.scene, target + dist * dir, target)) {
      chosen = dir;
      chosenDist = dist;
      break;
    }
  }
  setBasis(cam, target + chosenDist * chosen, target, opt.up);
  return true;
}

CameraRays::CameraRays(const Camera &cam)
    : scaleX_(2.0 / cam.width), scaleY_(2.0 / cam.height), ortho_(cam.ortho) {
  double a, b;
  if (cam.ortho) {
    a = cam.orthoHeight * cam.width / cam.height / 2;
    b = cam.orthoHeight / 2;
  } else {
    a = cam.tanHalfFov * (double(cam.width) / cam.height);
    b = cam.tanHalfFov;
  }
  for (int k = 0; k < 3; ++k) {
    eye_[k] = cam.eye[k];
    forward_[k] = cam.forward[k];
    right_[k] = a * cam.right[k];
    up_[k] = b * cam.up[k];
  }
}

void cameraRayAt(const Camera &cam, double x, double y, double out_o[3], double out_d[3]) {
  CameraRays(cam).at(x, y, out_o, out_d);
}

TileFrustum::TileFrustum(const Camera &cam, double x0, double y0, double x1, double y1) {
  const CameraRays rays(cam);
  const double xs[4] = {x0, x1, x1, x0}, ys[4] = {y0, y0, y1, y1};
  Vec3 o[4], d[4], oc, dc;
  for (int c = 0; c < 4; ++c) rays.at(xs[c], ys[c], o[c].data(), d[c].data());
  rays.at((x0 + x1) / 2, (y0 + y1) / 2, oc.data(), dc.data());
  for (int side = 0; side < 4; ++side) {
    const int next = (side + 1) % 4;
    // The side plane holds both edge rays: through the eye and spanned by
    // their directions (perspective), or spanned by the origins' step and
    // the common direction (orthographic); its normal points inwards.
    Vec3 n = cam.ortho ? cross(o[next] - o[side], d[side]) : cross(d[side], d[next]);
    Vec3 inward = cam.ortho ? oc - o[side] : dc;
    double len = std::sqrt(dot(n, n));
    if (!(len > 0) || !std::isfinite(len)) continue;
    if (dot(n, inward) < 0) n = -1.0 * n;
    origin_[side] = o[side];
    normal_[side] = n;
    length_[side] = len;
  }
}

bool TileFrustum::misses(const double lo[3], const double hi[3]) const {
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(lo[k]) || !std::isfinite(hi[k]) || lo[k] > hi[k]) return false;
  for (int side = 0; side < 4; ++side) {
    if (length_[side] == 0) continue;
    bool allOutside = true;
    for (int c = 0; c < 8 && allOutside; ++c) {
      Vec3 p{c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]};
      Vec3 rel = p - origin_[side];
      double margin = 1e-5 * length_[side] * (std::sqrt(dot(rel, rel)) + 1e-300);
      allOutside = dot(normal_[side], rel) < -margin;
    }
    if (allOutside) return true;
  }
  return false;
}

bool rectangleMissesBox(const Camera &cam, double x0, double y0, double x1, double y1, const double lo[3],
                        const double hi[3]) {
  return TileFrustum(cam, x0, y0, x1, y1).misses(lo, hi);
}

void cameraRay(const Camera &cam, int i, int j, double out_o[3], double out_d[3]) {
  cameraRayAt(cam, i + 0.5, j + 0.5, out_o, out_d);
}

bool projectPoint(const Camera &cam, const Vec3 &p, double &x, double &y) {
  Vec3 rel = p - cam.eye;
  double qr = dot(rel, cam.right), qu = dot(rel, cam.up), qf = dot(rel, cam.forward);
  double sx, sy;
  if (cam.ortho) {
    double h = cam.orthoHeight, w = cam.orthoHeight * cam.width / cam.height;
    sx = qr / (w / 2);
    sy = qu / (h / 2);
  } else {
    if (!(qf > 0)) return false;
    double aspect = double(cam.width) / cam.height;
    sx = qr / (qf * cam.tanHalfFov * aspect);
    sy = qu / (qf * cam.tanHalfFov);
  }
  x = (sx + 1) * cam.width / 2;
  y = (1 - sy) * cam.height / 2;
  return true;
}

void tilePixelOrder(int x0, int y0, int x1, int y1, int perPacket, std::vector<Pixel> &order) {
  const PacketBlock block = packetBlock(perPacket);
  const int bw = block.w, bh = block.h;
  order.clear();
  for (int by = y0; by < y1; by += bh)
    for (int bx = x0; bx < x1; bx += bw)
      for (int j = by; j < std::min(by + bh, y1); ++j)
        for (int i = bx; i < std::min(bx + bw, x1); ++i) order.push_back({i, j});
}

} // namespace csgc::render
