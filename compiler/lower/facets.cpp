// facets.cpp: OpenSCAD 2021.01's sphere and cylinder polytopes.
//
// Every number here is computed in double with OpenSCAD's own expressions and
// in its order of operations, so the vertices are OpenSCAD's bit for bit
// (the test compares them with the installed openscad to about 1e-12).
#include "compiler/lower/facets.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace csgc::facets {
namespace {

// OpenSCAD's GRID_FINE: radii below it get the minimum of 3 fragments.
constexpr double kGridFine = 0.00000095367431640625;
constexpr double kPi = 3.14159265358979323846; // M_PI
constexpr double kSqrt1_2 = 0.70710678118654752440;
constexpr double kSqrt3_4 = 0.86602540378443859659;
// degree_trig.cc: beyond this the reduction to [0, 360) loses every digit.
constexpr double kTrigHuge = double(1L << 26) * 360.0 * double(1L << 26);

double degToRad(double x) { return x * kPi / 180.0; }

// Both reductions of degree_trig.cc: x into [0, 360).
bool reduceDegrees(double &x) {
  if (x < 360.0 && x >= 0.0)
    return true;
  if (!(x < kTrigHuge && x > -kTrigHuge))
    return false;
  double revolutions = std::floor(x / 360.0);
  x -= 360.0 * revolutions;
  return true;
}

check::Vec3 vec(double x, double y, double z) { return check::Vec3{x, y, z}; }

// generate_circle: n points of radius r at angles 360 i / n.
void appendCircle(std::vector<check::Vec3> &points, double r, int n, double z) {
  for (int i = 0; i < n; ++i) {
    double phi = (360.0 * i) / n;
    points.push_back(vec(r * cosDegrees(phi), r * sinDegrees(phi), z));
  }
}

double toDouble(check::Real x) { return static_cast<double>(x); }

void walk(const check::Solid &solid, DiagnosticSink &diags) {
  if (isFaceted(solid.kind)) {
    const char *name = solid.kind == check::SolidKind::Sphere ? "sphere" : "cylinder";
    if (solid.fa < kMinAngleOrSize)
      diags.warning(solid.range, "$fa too small for " + std::string(name) + "; openscad clamps it to 0.01");
    if (solid.fs < kMinAngleOrSize)
      diags.warning(solid.range, "$fs too small for " + std::string(name) + "; openscad clamps it to 0.01");
    size_t faces = leafFaceCount(solid);
    if (faces > kMaxFaces)
      diags.error(solid.range, std::string(name) + " with " + std::to_string(leafFragments(solid)) +
                                   " fragments has " + std::to_string(faces) +
                                   " faces; --facets openscad allows at most " + std::to_string(kMaxFaces));
  }
  for (const auto &child : solid.children)
    walk(*child, diags);
}

} // namespace

int fragmentsFromRadius(double r, double fn, double fs, double fa) {
  // The clamps of PrimitiveModule::instantiate, then get_fragments_from_r.
  if (fs < kMinAngleOrSize)
    fs = kMinAngleOrSize;
  if (fa < kMinAngleOrSize)
    fa = kMinAngleOrSize;
  if (r < kGridFine || std::isinf(fn) || std::isnan(fn))
    return 3;
  if (fn > 0.0) {
    // OpenSCAD casts without a bound; a count past int is refused anyway
    // (checkFacets), so saturate instead of overflowing.
    if (fn >= double(std::numeric_limits<int>::max()))
      return std::numeric_limits<int>::max();
    return static_cast<int>(fn >= 3 ? fn : 3);
  }
  return static_cast<int>(std::ceil(std::fmax(std::fmin(360.0 / fa, r * 2 * kPi / fs), 5)));
}

double sinDegrees(double x) {
  if (!reduceDegrees(x))
    return std::numeric_limits<double>::quiet_NaN();
  bool oppose = x >= 180.0;
  if (oppose)
    x -= 180.0;
  if (x > 90.0)
    x = 180.0 - x;
  if (x < 45.0)
    x = x == 30.0 ? 0.5 : std::sin(degToRad(x));
  else if (x == 45.0)
    x = kSqrt1_2;
  else if (x == 60.0)
    x = kSqrt3_4;
  else
    x = std::cos(degToRad(90.0 - x));
  return oppose ? -x : x;
}

double cosDegrees(double x) {
  if (!reduceDegrees(x))
    return std::numeric_limits<double>::quiet_NaN();
  bool oppose = x >= 180.0;
  if (oppose)
    x -= 180.0;
  if (x > 90.0) {
    x = 180.0 - x;
    oppose = !oppose;
  }
  if (x > 45.0)
    x = x == 60.0 ? 0.5 : std::sin(degToRad(90.0 - x));
  else if (x == 45.0)
    x = kSqrt1_2;
  else if (x == 30.0)
    x = kSqrt3_4;
  else
    x = std::cos(degToRad(x));
  return oppose ? -x : x;
}

int leafFragments(const check::Solid &s) {
  double r = s.kind == check::SolidKind::Sphere ? toDouble(s.r) : std::fmax(toDouble(s.r1), toDouble(s.r2));
  return fragmentsFromRadius(r, toDouble(s.fn), toDouble(s.fs), toDouble(s.fa));
}

size_t leafFaceCount(const check::Solid &s) {
  size_t n = static_cast<size_t>(leafFragments(s));
  if (s.kind == check::SolidKind::Sphere) {
    size_t rings = (n + 1) / 2;
    return 2 + (rings - 1) * n;
  }
  return n + (s.r1 > 0 ? 1 : 0) + (s.r2 > 0 ? 1 : 0);
}

Polytope sphere(double r, int n) {
  // Rings of n points from the top down, at polar angles 180 (i + 1/2) / rings;
  // neighbouring rings share their angles, so each band is n planar
  // trapezoids (OpenSCAD splits each into two triangles of the same plane).
  Polytope p;
  int rings = (n + 1) / 2;
  for (int i = 0; i < rings; ++i) {
    double phi = (180.0 * (i + 0.5)) / rings;
    double ringR = r * sinDegrees(phi);
    double z = r * cosDegrees(phi);
    appendCircle(p.points, ringR, n, z);
  }
  auto at = [n](int ring, int j) { return ring * n + (j % n); };
  std::vector<int> top, bottom;
  for (int j = 0; j < n; ++j) {
    top.push_back(at(0, j));
    bottom.push_back(at(rings - 1, n - 1 - j));
  }
  p.faces.push_back(top);
  for (int i = 0; i + 1 < rings; ++i)
    for (int j = 0; j < n; ++j)
      p.faces.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
  p.faces.push_back(bottom);
  return p;
}

Polytope cylinder(double h, double r1, double r2, bool center, int n) {
  Polytope p;
  double z1 = center ? -h / 2 : 0;
  double z2 = center ? +h / 2 : h;
  // A zero radius is one apex point (OpenSCAD repeats it n times; the
  // repeats add nothing to the solid).
  auto rim = [&](double r, double z) {
    int first = static_cast<int>(p.points.size());
    if (r > 0)
      appendCircle(p.points, r, n, z);
    else
      p.points.push_back(vec(0, 0, z));
    return first;
  };
  int bottom = rim(r1, z1), top = rim(r2, z2);
  auto b = [&](int j) { return r1 > 0 ? bottom + j % n : bottom; };
  auto t = [&](int j) { return r2 > 0 ? top + j % n : top; };
  for (int j = 0; j < n; ++j) {
    if (r1 > 0 && r2 > 0)
      p.faces.push_back({b(j), b(j + 1), t(j + 1), t(j)});
    else if (r1 > 0)
      p.faces.push_back({b(j), b(j + 1), t(j)});
    else
      p.faces.push_back({b(j), t(j + 1), t(j)});
  }
  if (r1 > 0) {
    std::vector<int> cap;
    for (int j = n - 1; j >= 0; --j)
      cap.push_back(b(j));
    p.faces.push_back(cap);
  }
  if (r2 > 0) {
    std::vector<int> cap;
    for (int j = 0; j < n; ++j)
      cap.push_back(t(j));
    p.faces.push_back(cap);
  }
  return p;
}

Polytope tessellate(const check::Solid &s) {
  int n = leafFragments(s);
  if (s.kind == check::SolidKind::Sphere)
    return sphere(toDouble(s.r), n);
  return cylinder(toDouble(s.h), toDouble(s.r1), toDouble(s.r2), s.center, n);
}

void checkFacets(const check::CheckedScene &scene, DiagnosticSink &diags) {
  if (scene.root)
    walk(*scene.root, diags);
}

} // namespace csgc::facets
