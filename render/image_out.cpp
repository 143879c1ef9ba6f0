// image_out.cpp: output checks, temporary files and renames.
#include "render/image_out.h"

#include "render/image_writer.h"
#include "render/shade.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fmt/format.h>
#include <unistd.h>

namespace csgc::render {

namespace fs = std::filesystem;

namespace {

enum class Kind { Color, Depth, Normals, LeafIds };

struct Output {
  std::string path;
  Kind kind;
  const char *what; // for messages
};

std::vector<Output> outputsOf(const RenderOptions &opt) {
  std::vector<Output> list;
  if (!opt.output.empty()) list.push_back({opt.output, Kind::Color, "image"});
  if (!opt.depthPath.empty()) list.push_back({opt.depthPath, Kind::Depth, "depth image"});
  if (!opt.normalsPath.empty()) list.push_back({opt.normalsPath, Kind::Normals, "normals image"});
  if (!opt.leafIdsPath.empty()) list.push_back({opt.leafIdsPath, Kind::LeafIds, "leaf-id image"});
  return list;
}

std::string extensionOf(const std::string &path) {
  std::string ext = fs::path(path).extension().string();
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  for (char &c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

bool linearFormat(const std::string &ext) { return ext == "exr" || ext == "hdr" || ext == "pfm"; }
bool floatFormat(const std::string &ext) { return ext == "exr" || ext == "tif" || ext == "tiff"; }

std::string lowerFirst(std::string s) {
  if (!s.empty()) s[0] = char(std::tolower(static_cast<unsigned char>(s[0])));
  while (!s.empty() && (s.back() == '\n' || s.back() == '.')) s.pop_back();
  return s;
}

fs::path directoryOf(const std::string &path) {
  fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? fs::path(".") : dir;
}

// A name beside the target, hidden, unique to this process and call.
std::string temporaryName(const std::string &path) {
  static std::atomic<unsigned> counter{0};
  fs::path p(path);
  return (directoryOf(path) /
          fmt::format(".{}.csgc-tmp-{}-{}", p.filename().string(), getpid(), counter++))
      .string();
}

bool checkOutput(const Output &o, const RenderOptions &opt, std::string *error) {
  auto fail = [&](std::string msg) {
    if (error) *error = fmt::format("cannot write {} '{}': {}", o.what, o.path, msg);
    return false;
  };
  std::string ext = extensionOf(o.path);
  if (ext.empty()) return fail("no file extension to choose the image format by");
  std::string why;
  const ImageWriter *writer = imageWriter(&why);
  if (!writer) return fail(why);
  char reason[512] = "";
  if (!writer->canWrite(o.path.c_str(), reason, sizeof reason))
    return fail(fmt::format("unknown image format '.{}'", ext));
  if (o.kind != Kind::Color && !floatFormat(ext))
    return fail(fmt::format("'.{}' cannot hold float data: use .exr or .tif", ext));
  std::error_code ec;
  fs::path dir = directoryOf(o.path);
  if (!fs::exists(dir, ec)) return fail(fmt::format("directory '{}' does not exist", dir.string()));
  if (!fs::is_directory(dir, ec)) return fail(fmt::format("'{}' is not a directory", dir.string()));
  if (fs::is_directory(o.path, ec)) return fail("it is a directory");
  // Probe the directory with the kind of file the write will make.
  std::string probe = temporaryName(o.path);
  if (opt.onTemporary) opt.onTemporary(probe, true);
  int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  int openError = errno;
  if (fd >= 0) {
    ::close(fd);
    ::unlink(probe.c_str());
  }
  if (opt.onTemporary) opt.onTemporary(probe, false);
  if (fd < 0) return fail(lowerFirst(std::strerror(openError)));
  return true;
}

bool writeOne(const Frame &f, const Output &o, const std::string &tempPath, std::string *error) {
  auto fail = [&](const std::string &why) {
    if (error) *error = fmt::format("cannot write {} '{}': {}", o.what, o.path, lowerFirst(why));
    return false;
  };
  std::string why;
  const ImageWriter *writer = imageWriter(&why);
  if (!writer) return fail(why);
  std::string ext = extensionOf(o.path);
  size_t pixels = size_t(f.w) * size_t(f.h);
  std::vector<float> data;
  csgc_image image{f.w, f.h, 0, CSGC_IMAGE_FLOAT, nullptr, nullptr, nullptr, CSGC_IMAGE_FLOAT};
  static const char *const kDepth[] = {"Z"}, *const kNormals[] = {"N.X", "N.Y", "N.Z"}, *const kIds[] = {"id"};
  switch (o.kind) {
  case Kind::Color: {
    bool linear = linearFormat(ext);
    image.channels = 3;
    image.type = linear ? CSGC_IMAGE_FLOAT : CSGC_IMAGE_UINT8;
    image.color_space = linear ? "Linear" : "sRGB";
    data.resize(3 * pixels);
    uint64_t state = 0x2545F4914F6CDD1Dull;
    for (size_t k = 0; k < 3 * pixels; ++k) {
      if (linear) {
        data[k] = f.rgb[k];
        continue;
      }
      // Triangular dither of one 8-bit step against banding in the gradient.
      state ^= state << 13, state ^= state >> 7, state ^= state << 17;
      double u = double(state >> 11) * 0x1.0p-53;
      state ^= state << 13, state ^= state >> 7, state ^= state << 17;
      double v = double(state >> 11) * 0x1.0p-53;
      double s = linearToSrgb(f.rgb[k]) + (u - v) / 255.0;
      data[k] = float(std::clamp(s, 0.0, 1.0));
    }
    break;
  }
  case Kind::Depth:
    image.channels = 1;
    image.channel_names = kDepth;
    data = f.depth;
    break;
  case Kind::Normals:
    image.channels = 3;
    image.channel_names = kNormals;
    data = f.normals;
    break;
  case Kind::LeafIds: {
    bool asInt = ext != "exr";
    image.channels = 1;
    image.channel_names = kIds;
    if (asInt) {
      image.type = image.data_type = CSGC_IMAGE_INT32;
      image.data = f.leaf.data();
      if (f.leaf.size() != pixels) return fail("internal error: no data");
      break;
    }
    data.resize(pixels);
    for (size_t k = 0; k < pixels; ++k) data[k] = float(f.leaf[k]);
    break;
  }
  }
  if (image.data_type == CSGC_IMAGE_FLOAT) {
    if (data.size() != pixels * size_t(image.channels)) return fail("internal error: no data");
    image.data = data.data();
  }
  char reason[512] = "";
  if (!writer->write(o.path.c_str(), tempPath.c_str(), &image, reason, sizeof reason)) return fail(reason);
  return true;
}

} // namespace

bool validateOutputs(const RenderOptions &opt, std::string *error) {
  std::vector<Output> list = outputsOf(opt);
  if (list.empty()) {
    if (error) *error = "no output image given";
    return false;
  }
  for (size_t a = 0; a < list.size(); ++a) {
    if (!checkOutput(list[a], opt, error)) return false;
    for (size_t b = 0; b < a; ++b) {
      std::error_code ec;
      fs::path pa = fs::weakly_canonical(list[a].path, ec), pb = fs::weakly_canonical(list[b].path, ec);
      if (pa == pb) {
        if (error)
          *error = fmt::format("cannot write {} '{}': the file is given for both the {} and the {}",
                               list[a].what, list[a].path, list[b].what, list[a].what);
        return false;
      }
    }
  }
  return true;
}

bool writeImages(const Frame &frame, const RenderOptions &opt, std::string *error) {
  std::vector<Output> list = outputsOf(opt);
  std::vector<std::string> temps;
  auto announce = [&](const std::string &t, bool live) {
    if (opt.onTemporary) opt.onTemporary(t, live);
  };
  auto cleanup = [&] {
    for (const std::string &t : temps) {
      ::unlink(t.c_str());
      announce(t, false);
    }
  };
  for (const Output &o : list) {
    temps.push_back(temporaryName(o.path));
    announce(temps.back(), true);
    if (!writeOne(frame, o, temps.back(), error)) {
      cleanup();
      return false;
    }
  }
  for (size_t k = 0; k < list.size(); ++k) {
    std::error_code ec;
    fs::rename(temps[k], list[k].path, ec);
    if (ec) {
      if (error)
        *error = fmt::format("cannot write {} '{}': {}", list[k].what, list[k].path,
                             lowerFirst(ec.message()));
      temps.erase(temps.begin(), temps.begin() + long(k));
      cleanup();
      return false;
    }
    announce(temps[k], false);
  }
  return true;
}

bool renderToFiles(const SceneView &view, const RenderOptions &opt, RenderStats *stats,
                   std::string *error) {
  if (!validateOutputs(opt, error)) return false;
  Frame frame;
  if (!renderFrame(view, opt, frame, stats, error, /*withAovs=*/false, /*withColor=*/!opt.output.empty()))
    return false;
  return writeImages(frame, opt, error);
}

} // namespace csgc::render
