// cli.cpp: CLI11 flags for RenderOptions.
#include "render/cli.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace csgc::render {

namespace {

// Parses a comma-separated list of exactly `count` finite numbers.
bool parseNumbers(const std::string &text, size_t count, std::vector<double> &out) {
  out.clear();
  std::string item;
  std::stringstream in(text);
  while (std::getline(in, item, ',')) {
    const char *begin = item.c_str();
    char *end = nullptr;
    errno = 0;
    double v = std::strtod(begin, &end);
    if (end == begin || errno == ERANGE || !std::isfinite(v)) return false;
    while (*end == ' ' || *end == '\t') ++end;
    if (*end != '\0') return false;
    out.push_back(v);
  }
  if (!text.empty() && text.back() == ',') return false;
  return out.size() == count;
}

CLI::Validator vecCheck(size_t count, const char *form) {
  return CLI::Validator(
      [count, form](std::string &s) -> std::string {
        std::vector<double> v;
        return parseNumbers(s, count, v) ? std::string() : std::string("expected ") + form;
      },
      form);
}

} // namespace

bool parseVec3(const std::string &text, Vec3 &out) {
  std::vector<double> v;
  if (!parseNumbers(text, 3, v)) return false;
  out = {v[0], v[1], v[2]};
  return true;
}

bool parseSize(const std::string &text, int &width, int &height) {
  size_t x = text.find_first_of("xX");
  if (x == std::string::npos || x == 0 || x + 1 >= text.size()) return false;
  auto number = [](const std::string &s, int &v) {
    if (s.find_first_not_of("0123456789") != std::string::npos || s.size() > 6) return false;
    v = std::atoi(s.c_str());
    return v > 0;
  };
  return number(text.substr(0, x), width) && number(text.substr(x + 1), height);
}

void addRenderOptions(CLI::App &app, RenderOptions &opt) {
  app.add_option("-o,--output", opt.output, "image to write; the extension picks the format");
  app.add_option_function<std::string>(
         "--size", [&opt](const std::string &s) { parseSize(s, opt.width, opt.height); },
         "image size in pixels (default 800x600)")
      ->check(CLI::Validator(
          [](std::string &s) -> std::string {
            int w, h;
            return parseSize(s, w, h) ? std::string() : std::string("expected WxH, e.g. 800x600");
          },
          "WxH"));
  auto *eye = app.add_option_function<std::string>(
                     "--eye", [&opt](const std::string &s) { Vec3 v; parseVec3(s, v); opt.eye = v; },
                     "camera position (default: framed from the scene's bounds)")
                  ->check(vecCheck(3, "x,y,z"));
  auto *lookAt = app.add_option_function<std::string>(
                        "--look-at",
                        [&opt](const std::string &s) { Vec3 v; parseVec3(s, v); opt.lookAt = v; },
                        "point the camera looks at (default: the scene's centre)")
                     ->check(vecCheck(3, "x,y,z"));
  app.add_option_function<std::string>(
         "--up", [&opt](const std::string &s) { parseVec3(s, opt.up); }, "up direction (default 0,0,1)")
      ->check(vecCheck(3, "x,y,z"));
  app.add_option_function<std::string>(
         "--camera",
         [&opt](const std::string &s) {
           std::vector<double> v;
           parseNumbers(s, 6, v);
           opt.eye = Vec3{v[0], v[1], v[2]};
           opt.lookAt = Vec3{v[3], v[4], v[5]};
         },
         "OpenSCAD's eye and centre: --camera=ex,ey,ez,cx,cy,cz")
      ->check(vecCheck(6, "ex,ey,ez,cx,cy,cz"))
      ->excludes(eye)
      ->excludes(lookAt);
  app.add_option("--fov", opt.fovDeg, "vertical field of view in degrees (default 40)")
      ->check(CLI::Range(0.0, 180.0));
  app.add_option_function<double>(
         "--ortho", [&opt](double h) { opt.orthoHeight = h; },
         "orthographic view with this height in scene units")
      ->check(CLI::PositiveNumber);
  app.add_option("--spp", opt.spp, "samples per pixel (stratified jitter; default 1)")
      ->check(CLI::Range(1, 4096));
  app.add_option("--threads", opt.threads, "worker threads (default: all)")->check(CLI::NonNegativeNumber);
  app.add_option_function<std::string>(
         "--precision",
         [&opt](const std::string &s) { opt.precision = s == "f64" ? Precision::F64 : Precision::F32; },
         "precision of the shading rays (default f32; AOVs always use f64)")
      ->check(CLI::IsMember({"f32", "f64"}));
  app.add_option("--depth", opt.depthPath, "float image of each pixel's centre-ray distance (exr/tif)");
  app.add_option("--normals", opt.normalsPath, "float image of the normals at the centre rays' hits");
  app.add_option("--leaf-ids", opt.leafIdsPath, "image of the leaf hit by each centre ray (-1: miss)");
  app.add_flag("--stats", opt.stats, "print trace time and ray counts");
  app.add_flag("-q,--quiet", opt.quiet, "no progress bar");
  app.add_flag_callback("--no-progress", [&opt] { opt.progress = false; }, "no progress bar");
}

} // namespace csgc::render
