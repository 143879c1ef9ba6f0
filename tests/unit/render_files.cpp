// render_files.cpp: images written through OpenImageIO, and output errors.
#include "render/image_writer.h"
#include "render/shade.h"
#include "tests/unit/render_support.h"

#include <OpenImageIO/imageio.h>

#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

using namespace csgc::render;
using namespace csgc::render::test;
namespace fs = std::filesystem;

namespace {

// A fresh, empty directory for one test, removed afterwards.
struct TempDir {
  fs::path path;
  explicit TempDir(const char *name) {
    path = fs::temp_directory_path() / fmt::format("csgc-render-{}-{}", name, getpid());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const char *file) const { return (path / file).string(); }
  size_t entries() const {
    size_t n = 0;
    for (auto &e : fs::directory_iterator(path)) n += bool(e.path().c_str());
    return n;
  }
};

RenderOptions smallView() {
  RenderOptions opt;
  opt.width = 40;
  opt.height = 30;
  opt.eye = Vec3{3, -7, 4};
  opt.lookAt = Vec3{0, 0, -0.5};
  return opt;
}

std::vector<float> readImage(const std::string &path, OIIO::ImageSpec &spec) {
  auto in = OIIO::ImageInput::open(path);
  REQUIRE(in);
  spec = in->spec();
  std::vector<float> pixels(size_t(spec.width) * spec.height * spec.nchannels);
  REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, pixels.data()));
  in->close();
  return pixels;
}

// How a PNG file was compressed: the zlib header's level field (FLG >> 6:
// 0 fastest, 1 fast, 2 default, 3 best) and each row's filter byte, from
// its IDAT chunks inflated; rows = -1 when the file is not such a PNG.
struct PngCoding {
  int level = -1, rows = -1;
  std::vector<int> filters;
};
PngCoding pngCoding(const std::string &path, int width, int channels) {
  std::ifstream in(path, std::ios::binary);
  std::string f((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  PngCoding c;
  std::string z;
  auto word = [&](size_t at) {
    return uint32_t(uint8_t(f[at])) << 24 | uint32_t(uint8_t(f[at + 1])) << 16 | uint32_t(uint8_t(f[at + 2])) << 8 |
           uint32_t(uint8_t(f[at + 3]));
  };
  for (size_t at = 8; at + 12 <= f.size();) {
    const uint32_t length = word(at);
    if (at + 12 + length > f.size())
      return c;
    if (f.compare(at + 4, 4, "IDAT") == 0)
      z.append(f, at + 8, length);
    at += 12 + length;
  }
  if (z.size() < 2)
    return c;
  c.level = uint8_t(z[1]) >> 6;
  std::vector<unsigned char> raw(1 << 20);
  uLongf size = raw.size();
  if (uncompress(raw.data(), &size, reinterpret_cast<const Bytef *>(z.data()), z.size()) != Z_OK)
    return c;
  const size_t stride = 1 + size_t(width) * channels; // 8-bit samples
  c.rows = int(size / stride);
  for (size_t r = 0; r < size / stride; ++r)
    c.filters.push_back(raw[r * stride]);
  return c;
}

} // namespace

TEST_CASE("render files: png, exr and the AOVs read back", "[render]") {
  TempDir dir("write");
  MockScene m;
  m.hasPlane = true;
  m.build();
  SceneView view = viewOf(m);
  RenderOptions opt = smallView();
  opt.output = dir / "picture.png";
  opt.depthPath = dir / "depth.exr";
  opt.normalsPath = dir / "normals.exr";
  opt.leafIdsPath = dir / "ids.tif";
  RenderStats stats;
  std::string error;
  REQUIRE(renderToFiles(view, opt, &stats, &error));
  CHECK(dir.entries() == 4); // no temporary file left behind

  Frame frame;
  REQUIRE(renderFrame(view, opt, frame, nullptr, &error));

  OIIO::ImageSpec spec;
  std::vector<float> png = readImage(opt.output, spec);
  CHECK(spec.width == 40);
  CHECK(spec.height == 30);
  CHECK(spec.nchannels == 3);
  CHECK(spec.format == OIIO::TypeDesc::UINT8);
  double worst = 0;
  for (size_t k = 0; k < png.size(); ++k)
    worst = std::max(worst, std::fabs(png[k] - linearToSrgb(frame.rgb[k])));
  CHECK(worst < 1.6 / 255); // sRGB-encoded, within the one-step dither
  // Written fast (oiio_writer.cpp): zlib level 4 (its "fast" band, not
  // OpenImageIO's default 6), every row filtered by Sub (1).
  const PngCoding coding = pngCoding(opt.output, 40, 3);
  CHECK(coding.level == 1);
  CHECK(coding.rows == 30);
  CHECK(coding.filters == std::vector<int>(30, 1));

  std::vector<float> depth = readImage(opt.depthPath, spec);
  CHECK(spec.nchannels == 1);
  CHECK(spec.format == OIIO::TypeDesc::FLOAT);
  CHECK(depth == frame.depth);

  std::vector<float> normals = readImage(opt.normalsPath, spec);
  CHECK(spec.nchannels == 3);
  CHECK(normals == frame.normals);

  auto in = OIIO::ImageInput::open(opt.leafIdsPath);
  REQUIRE(in);
  CHECK(in->spec().nchannels == 1);
  CHECK(in->spec().format == OIIO::TypeDesc::INT32);
  std::vector<int32_t> ids(frame.leaf.size());
  REQUIRE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::INT32, ids.data()));
  in->close();
  CHECK(ids == frame.leaf);

  // Colour to tif: the same 8-bit sRGB pixels as the png, written as LZW
  // (oiio_writer.cpp), not OpenImageIO's default deflate.
  opt = smallView();
  opt.output = dir / "picture.tif";
  REQUIRE(renderToFiles(view, opt, nullptr, &error));
  std::vector<float> tif = readImage(opt.output, spec);
  CHECK(spec.format == OIIO::TypeDesc::UINT8);
  CHECK(spec.nchannels == 3);
  CHECK(spec.get_string_attribute("compression") == "lzw");
  CHECK(tif == png);
  // The float AOVs keep deflate.
  opt.output.clear();
  opt.depthPath = dir / "depth.tif";
  REQUIRE(renderToFiles(view, opt, nullptr, &error));
  std::vector<float> depthTif = readImage(opt.depthPath, spec);
  CHECK(spec.format == OIIO::TypeDesc::FLOAT);
  CHECK(spec.get_string_attribute("compression") == "zip");
  CHECK(depthTif == frame.depth);

  // Colour to exr stays linear float.
  opt = smallView();
  opt.output = dir / "linear.exr";
  REQUIRE(renderToFiles(view, opt, nullptr, &error));
  std::vector<float> exr = readImage(opt.output, spec);
  CHECK(spec.format == OIIO::TypeDesc::FLOAT);
  CHECK(exr == frame.rgb);
}

TEST_CASE("render files: bad outputs fail before any work and leave no file", "[render]") {
  TempDir dir("errors");
  MockScene m;
  m.build();
  SceneView view = viewOf(m);
  struct Case {
    std::string output, depth, message;
  };
  std::vector<Case> cases = {
      {dir / "picture.xyz", "", "unknown image format '.xyz'"},
      {dir / "picture", "", "no file extension"},
      {dir / "missing/picture.png", "", "does not exist"},
      {dir / "ok.png", dir / "depth.png", "cannot hold float data"},
      {dir / "same.exr", dir / "same.exr", "is given for both"},
      {"", "", "no output image given"},
  };
  for (const Case &c : cases) {
    RenderOptions opt = smallView();
    opt.output = c.output;
    opt.depthPath = c.depth;
    m.resetCounts();
    std::string error;
    INFO(c.output << " / " << c.depth);
    CHECK_FALSE(renderToFiles(view, opt, nullptr, &error));
    CHECK(error.find(c.message) != std::string::npos);
    CHECK(error.rfind("cannot write", 0) == (c.output.empty() ? std::string::npos : 0));
    CHECK(m.packetCalls + m.scalarCalls == 0);
    CHECK(dir.entries() == 0);
  }

  // A directory where a file is wanted.
  fs::create_directories(dir.path / "taken.png");
  RenderOptions opt = smallView();
  opt.output = dir / "taken.png";
  std::string error;
  CHECK_FALSE(renderToFiles(view, opt, nullptr, &error));
  CHECK(error.find("is a directory") != std::string::npos);

  // A parent that is a file.
  opt.output = "/dev/null/picture.png";
  CHECK_FALSE(renderToFiles(view, opt, nullptr, &error));
  CHECK(error.rfind("cannot write image '/dev/null/picture.png':", 0) == 0);
}

TEST_CASE("render: OpenImageIO is a module loaded for images, not a library csgc starts with", "[render]") {
  // Its ~250 libraries took 0.4-0.5 s to load at every command's start.
  std::string error;
  const ImageWriter *writer = imageWriter(&error);
  INFO(error);
  REQUIRE(writer);
  char why[256] = "";
  CHECK(writer->canWrite("picture.png", why, sizeof why) == 1);
  CHECK(writer->canWrite("picture.exr", why, sizeof why) == 1);
  CHECK(writer->canWrite("picture.xyz", why, sizeof why) == 0);
  CHECK(std::string(why).size() > 0);
  // The executable itself needs no OpenImageIO.
  std::string dynamic;
  if (FILE *p = popen("readelf -d '" CSGC_BINARY "'", "r")) {
    char line[512];
    while (std::fgets(line, sizeof line, p))
      dynamic += line;
    pclose(p);
  }
  CHECK(dynamic.find("(NEEDED)") != std::string::npos); // readelf ran and listed them
  CHECK(dynamic.find("libLLVM") != std::string::npos);
  CHECK(dynamic.find("libOpenImageIO") == std::string::npos);
}
