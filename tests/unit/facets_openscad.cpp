// facets_openscad.cpp: --facets openscad against the STL the installed
// openscad writes for the same model (skipped when there is no openscad).
//
// OpenSCAD 2021.01 prints STL coordinates with 6 significant digits, which
// alone would hide any disagreement below about 1e-6 of the size. So each
// model is also exported shifted by -c for every distinct printed
// coordinate c: a vertex whose coordinate is near c comes out as v - c
// (exact in double: Sterbenz), printed to 6 digits of a number 1e5 times
// smaller, which gives its coordinate to about 1e-11 of the size. The
// rebuilt ("refined") mesh is OpenSCAD's own polytope to that accuracy, and
// the ray distances must agree with it to 1e-9 of the size. Single
// primitives under transforms only: any boolean sends OpenSCAD through CGAL,
// which snaps vertices to a 2^-20 grid (a different model, not a tessellation).
// Exports are cached in the build tree (keyed by the model text).
#include "compiler/interp/interpreter.h"
#include "compiler/lower/facets.h"
#include "compiler/pipeline/pipeline.h"
#include "tests/openscad/exports.h"
#include "tests/openscad/mesh.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <thread>

using namespace csgc;
namespace fs = std::filesystem;
using openscad::Mesh;
using openscad::V3;

namespace {

struct Model {
  const char *name;
  const char *text; // valid as .scad and as .csg
  bool plainPrimitive; // no transform: its vertices are compared one by one
};

const Model kModels[] = {
    {"sphere8", "sphere(r = 10, $fn = 8);", true},
    {"frustum6", "cylinder(h = 5, r1 = 3, r2 = 1, $fn = 6);", true},
    {"cone7", "cylinder(h = 5, r1 = 3, r2 = 0, $fn = 7);", true},
    {"sphere_fa_fs", "sphere(r = 3, $fa = 30, $fs = 1);", true},
    {"cyl_default_moved", "translate([1, 2, 3]) rotate([30, 45, 10]) cylinder(h = 4, r = 2, center = true);", false},
    {"sphere_scaled", "scale([1, 2, 0.5]) sphere(d = 4, $fn = 7);", false},
    {"cone_down", "rotate(a = 30, v = [1, 1, 0]) cylinder(h = 3, r1 = 0, r2 = 2, $fn = 5);", false},
};

fs::path cacheDir() {
  return fs::path(CSGC_BINARY).parent_path() / "tests" / "facets-openscad";
}

bool writeText(const fs::path &path, const std::string &text) {
  FILE *f = std::fopen(path.c_str(), "wb");
  if (!f)
    return false;
  bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  return std::fclose(f) == 0 && ok;
}

// Exports each (scad path, text) to the STL beside it unless the cached
// .scad already holds the same text; two at a time.
bool exportAll(const std::string &openscadExe, const std::vector<std::pair<fs::path, std::string>> &jobs,
               std::string *error) {
  std::vector<const std::pair<fs::path, std::string> *> todo;
  for (const auto &job : jobs) {
    std::string cached;
    fs::path stl = fs::path(job.first).replace_extension(".stl");
    if (fs::exists(stl) && openscad::readFile(job.first.string(), cached) && cached == job.second)
      continue;
    fs::remove(stl);
    if (!writeText(job.first, job.second)) {
      *error = "cannot write " + job.first.string();
      return false;
    }
    todo.push_back(&job);
  }
  std::vector<int> status(todo.size(), 0);
  auto worker = [&](size_t begin) {
    for (size_t i = begin; i < todo.size(); i += 2) {
      fs::path stl = fs::path(todo[i]->first).replace_extension(".stl");
      status[i] = openscad::runProgram({openscadExe, "-o", fs::absolute(stl).string(), fs::absolute(todo[i]->first).string()},
                                       fs::path(todo[i]->first).replace_extension(".log").string(), nullptr);
    }
  };
  std::thread second(worker, 1);
  worker(0);
  second.join();
  for (size_t i = 0; i < todo.size(); ++i)
    if (status[i] != 0) {
      *error = "openscad failed on " + todo[i]->first.string();
      return false;
    }
  return true;
}

bool load(const fs::path &scad, Mesh &mesh, std::string *error) {
  return openscad::loadStl(fs::path(scad).replace_extension(".stl").string(), mesh, error);
}

double diagonal(const Mesh &m) {
  return std::sqrt((m.hi[0] - m.lo[0]) * (m.hi[0] - m.lo[0]) + (m.hi[1] - m.lo[1]) * (m.hi[1] - m.lo[1]) +
                   (m.hi[2] - m.lo[2]) * (m.hi[2] - m.lo[2]));
}

// The printed coordinates of a mesh, per axis, that are worth refining.
std::array<std::vector<double>, 3> distinctCoordinates(const Mesh &mesh, double size) {
  std::array<std::set<double>, 3> seen;
  for (const auto &tri : mesh.triangles)
    for (const V3 *v : {&tri.v0, &tri.v1, &tri.v2})
      for (int a = 0; a < 3; ++a)
        if (std::fabs((*v)[a]) > 1e-6 * size)
          seen[a].insert((*v)[a]);
  std::array<std::vector<double>, 3> out;
  for (int a = 0; a < 3; ++a)
    out[a].assign(seen[a].begin(), seen[a].end());
  return out;
}

struct Refined {
  Mesh mesh;             // the plain mesh with every coordinate refined
  double maxSpread = 0;  // largest disagreement between two refinements of one value
  size_t exports = 0;
};

// See the file comment: the plain mesh and its shifted exports -> the refined mesh.
bool refine(const std::string &openscadExe, const Model &model, Refined &out, std::string *error) {
  fs::path dir = cacheDir();
  fs::create_directories(dir);
  fs::path plain = dir / (std::string(model.name) + ".scad");
  if (!exportAll(openscadExe, {{plain, model.text}}, error))
    return false;
  Mesh mesh;
  if (!load(plain, mesh, error))
    return false;
  double size = diagonal(mesh);
  auto values = distinctCoordinates(mesh, size);
  size_t k = std::max({values[0].size(), values[1].size(), values[2].size()});
  std::vector<std::pair<fs::path, std::string>> jobs;
  std::vector<std::array<double, 3>> shifts;
  for (size_t i = 0; i < k; ++i) {
    std::array<double, 3> c{};
    for (int a = 0; a < 3; ++a)
      c[a] = i < values[a].size() ? values[a][i] : 0.0;
    char head[160];
    std::snprintf(head, sizeof head, "translate([%.17g, %.17g, %.17g]) ", -c[0], -c[1], -c[2]);
    jobs.push_back({dir / (std::string(model.name) + ".shift" + std::to_string(i) + ".scad"), head + std::string(model.text)});
    shifts.push_back(c);
  }
  if (!exportAll(openscadExe, jobs, error))
    return false;
  std::array<std::map<double, double>, 3> refined;
  for (size_t i = 0; i < k; ++i) {
    Mesh shifted;
    if (!load(jobs[i].first, shifted, error))
      return false;
    for (const auto &tri : shifted.triangles)
      for (const V3 *v : {&tri.v0, &tri.v1, &tri.v2})
        for (int a = 0; a < 3; ++a) {
          double c = shifts[i][a];
          // v - c near 0: this vertex's coordinate printed as c
          if (c == 0 || std::fabs((*v)[a]) > 1e-5 * std::fabs(c))
            continue;
          double value = c + (*v)[a];
          auto [it, fresh] = refined[a].emplace(c, value);
          if (!fresh)
            out.maxSpread = std::max(out.maxSpread, std::fabs(it->second - value) / size);
        }
  }
  out.mesh = mesh;
  for (auto &tri : out.mesh.triangles)
    for (V3 *v : {&tri.v0, &tri.v1, &tri.v2})
      for (int a = 0; a < 3; ++a)
        if (auto it = refined[a].find((*v)[a]); it != refined[a].end())
          (*v)[a] = it->second;
  out.exports = k + 1;
  return true;
}

struct Agreement {
  double maxError = 0; // |t_csgc - t_mesh| / size over the rays both hit
  int mismatchedMisses = 0;
  int hits = 0;
};

// Random rays from outside at points of the box, and from the box's centre.
Agreement compare(const ir::Scene &scene, const Mesh &mesh, double size, unsigned seed) {
  Interpreter<long double> csgc(scene);
  openscad::Bvh bvh(mesh);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0, 1);
  std::normal_distribution<double> gauss;
  V3 centre{(mesh.lo[0] + mesh.hi[0]) / 2, (mesh.lo[1] + mesh.hi[1]) / 2, (mesh.lo[2] + mesh.hi[2]) / 2};
  Agreement out;
  for (int i = 0; i < 600; ++i) {
    V3 o, target;
    for (int a = 0; a < 3; ++a)
      target[a] = mesh.lo[a] + (mesh.hi[a] - mesh.lo[a]) * (0.05 + 0.9 * unit(rng));
    if (i % 4 == 3) {
      o = centre; // from inside: the exit
    } else {
      V3 g{gauss(rng), gauss(rng), gauss(rng)};
      double len = std::sqrt(g[0] * g[0] + g[1] * g[1] + g[2] * g[2]);
      for (int a = 0; a < 3; ++a)
        o[a] = centre[a] + 2 * size * g[a] / len;
    }
    V3 d{target[0] - o[0], target[1] - o[1], target[2] - o[2]};
    double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (double &x : d)
      x /= len;
    const long double lo[3] = {o[0], o[1], o[2]}, ld[3] = {d[0], d[1], d[2]};
    double tc = static_cast<double>(csgc.phi(lo, ld, 0));
    double tm = bvh.intersect(o, d, 0).t;
    if (std::isinf(tc) != std::isinf(tm)) {
      ++out.mismatchedMisses;
      continue;
    }
    if (std::isinf(tc))
      continue;
    ++out.hits;
    out.maxError = std::max(out.maxError, std::fabs(tc - tm) / size);
  }
  return out;
}

std::unique_ptr<Compilation> compileModel(const Model &model, bool facetsOn) {
  auto c = std::make_unique<Compilation>(std::make_shared<SourceBuffer>(std::string(model.name) + ".csg", model.text));
  CheckOptions options;
  options.openscadFacets = facetsOn;
  compileSource(*c, StopAfter::Lower, options);
  return c;
}

} // namespace

TEST_CASE("facets: distances agree with openscad's STL to 1e-9 of the size", "[facets][openscad]") {
  std::string exe = openscad::findOpenscad();
  if (exe.empty()) {
    WARN("openscad not found: skipped (set CSGC_OPENSCAD to run it)");
    return;
  }
  double worstRefined = 0, worstPlain = 0;
  for (const Model &model : kModels) {
    INFO(model.name << ": " << model.text);
    Refined refined;
    std::string error;
    REQUIRE(refine(exe, model, refined, &error));
    INFO("error " << error);
    double size = diagonal(refined.mesh);
    // the shifted exports agree with each other on every refined value
    CHECK(refined.maxSpread < 1e-11);

    auto faceted = compileModel(model, true);
    REQUIRE(faceted->scene);
    auto exact = compileModel(model, false);
    REQUIRE(exact->scene);

    Mesh plainMesh;
    REQUIRE(load(cacheDir() / (std::string(model.name) + ".scad"), plainMesh, &error));
    Agreement fine = compare(*faceted->scene, refined.mesh, size, 7);
    Agreement plain = compare(*faceted->scene, plainMesh, size, 7);
    Agreement exactRun = compare(*exact->scene, refined.mesh, size, 7);
    INFO("refined max " << fine.maxError << ", plain STL max " << plain.maxError << ", exact-mode max "
                        << exactRun.maxError << ", hits " << fine.hits << ", exports " << refined.exports);
    CHECK(fine.hits > 200);
    CHECK(fine.mismatchedMisses == 0);
    CHECK(fine.maxError < 1e-9);
    // the 6-digit STL itself: within its printing error
    CHECK(plain.maxError < 2e-5);
    // and the comparison can tell: exact spheres and cylinders are far off
    CHECK(exactRun.maxError > 1e-4);
    worstRefined = std::max(worstRefined, fine.maxError);
    worstPlain = std::max(worstPlain, plain.maxError);

    if (model.plainPrimitive) {
      // every refined STL vertex is one of ours, to 1e-12 of the size
      facets::Polytope poly = facets::tessellate(*faceted->checked.root->children.at(0));
      double worstVertex = 0;
      for (const auto &tri : refined.mesh.triangles)
        for (const V3 *v : {&tri.v0, &tri.v1, &tri.v2}) {
          double best = INFINITY;
          for (const check::Vec3 &p : poly.points) {
            double d = 0;
            for (int a = 0; a < 3; ++a)
              d = std::max(d, std::fabs((*v)[a] - static_cast<double>(p[a])));
            best = std::min(best, d);
          }
          worstVertex = std::max(worstVertex, best / size);
        }
      INFO("worst vertex " << worstVertex);
      CHECK(worstVertex < 1e-12);
    }
  }
  // Reported by `csgc_tests "[openscad]" -s`.
  INFO("max |t - t_stl| / size: refined " << worstRefined << ", plain 6-digit STL " << worstPlain);
  CHECK(worstRefined < 1e-9);
}
