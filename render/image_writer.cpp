// image_writer.cpp: finding and loading the image writer module.
#include "render/image_writer.h"

#include <dlfcn.h>
#include <fmt/format.h>

#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

namespace csgc::render {

namespace fs = std::filesystem;

namespace {

constexpr const char *kModule = "libcsgc_oiio.so";

struct Loaded {
  ImageWriter writer{};
  bool ok = false;
  std::string error;
};

// Beside the running program (build/csgc), one folder up (build/tests/,
// build/bench/), then where the build put it.
std::vector<fs::path> candidates() {
  std::vector<fs::path> list;
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    list.push_back(self.parent_path() / kModule);
    list.push_back(self.parent_path().parent_path() / kModule);
  }
#ifdef CSGC_OIIO_MODULE
  list.push_back(CSGC_OIIO_MODULE);
#endif
  return list;
}

Loaded loadModule() {
  Loaded l;
  std::string tried;
  for (const fs::path &path : candidates()) {
    std::error_code ec;
    if (!fs::exists(path, ec))
      continue;
    void *handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      const char *why = dlerror();
      l.error = fmt::format("cannot load the image writer {}: {}", path.string(), why ? why : "unknown error");
      return l;
    }
    l.writer.canWrite = reinterpret_cast<csgc_image_can_write_fn>(dlsym(handle, "csgc_image_can_write"));
    l.writer.write = reinterpret_cast<csgc_image_write_fn>(dlsym(handle, "csgc_image_write"));
    if (!l.writer.canWrite || !l.writer.write) {
      l.error = fmt::format("the image writer {} lacks its entry points", path.string());
      return l;
    }
    l.ok = true;
    return l;
  }
  for (const fs::path &path : candidates())
    tried += (tried.empty() ? "" : ", ") + path.string();
  l.error = fmt::format("cannot find the image writer {} (looked for {})", kModule, tried);
  return l;
}

// Callers on other threads wait for the first; never destroyed (a load that
// finishes while the program exits registers nothing).
const Loaded &loaded() {
  static const Loaded *l = new Loaded(loadModule());
  return *l;
}

// The background load's thread, joined at exit (a load still running
// finishes first; one still held does not start), and its hold.
struct Preload {
  std::thread thread;
  std::mutex mutex;
  std::condition_variable cv;
  bool released = false, exiting = false;
  void release(bool exit = false) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      released = true;
      exiting = exiting || exit;
    }
    cv.notify_all();
  }
  ~Preload() {
    release(true);
    if (thread.joinable())
      thread.join();
  }
};
Preload &preload() {
  static Preload p;
  return p;
}

} // namespace

const ImageWriter *imageWriter(std::string *error) {
  const Loaded &l = loaded();
  if (!l.ok) {
    if (error)
      *error = l.error;
    return nullptr;
  }
  return &l.writer;
}

void preloadImageWriter(std::chrono::milliseconds hold) {
  static std::once_flag once;
  std::call_once(once, [hold] {
    Preload &p = preload();
    p.thread = std::thread([&p, hold] {
      {
        std::unique_lock<std::mutex> lock(p.mutex);
        p.cv.wait_for(lock, hold, [&p] { return p.released; });
        if (p.exiting)
          return;
      }
      (void)loaded();
    });
  });
}

void releaseImageWriterPreload() { preload().release(); }

} // namespace csgc::render
