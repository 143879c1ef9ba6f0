// output_files.cpp: temporaries, renames and interrupt cleanup.
#include "driver/output_files.h"

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <unistd.h>

namespace csgc::driver {
namespace {

// A fixed table the signal handler can walk without allocating.
constexpr int kMaxPending = 16;
char pendingPaths[kMaxPending][4096];
std::atomic<bool> pendingUsed[kMaxPending];

extern "C" void onInterrupt(int sig) {
  for (int i = 0; i < kMaxPending; ++i)
    if (pendingUsed[i].load())
      unlink(pendingPaths[i]);
  signal(sig, SIG_DFL);
  raise(sig);
}

void track(const std::string &path, bool on) {
  for (int i = 0; i < kMaxPending; ++i) {
    if (on && !pendingUsed[i].load() && path.size() < sizeof pendingPaths[i]) {
      std::memcpy(pendingPaths[i], path.c_str(), path.size() + 1);
      pendingUsed[i].store(true);
      return;
    }
    if (!on && pendingUsed[i].load() && path == pendingPaths[i]) {
      pendingUsed[i].store(false);
      return;
    }
  }
}

} // namespace

void installInterruptCleanup() {
  static bool installed = false;
  if (installed)
    return;
  installed = true;
  std::signal(SIGINT, onInterrupt);
  std::signal(SIGTERM, onInterrupt);
}

void trackTemporary(const std::string &path, bool live) {
  installInterruptCleanup();
  track(path, live);
}

PendingOutputs::PendingOutputs() { installInterruptCleanup(); }

PendingOutputs::~PendingOutputs() {
  for (auto &[temp, final] : files_) {
    unlink(temp.c_str());
    track(temp, false);
  }
}

std::string PendingOutputs::add(const std::string &finalPath) {
  size_t slash = finalPath.rfind('/');
  std::string dir = slash == std::string::npos ? "" : finalPath.substr(0, slash + 1);
  std::string base = slash == std::string::npos ? finalPath : finalPath.substr(slash + 1);
  std::string temp = dir + "." + base + ".tmp" + std::to_string(getpid());
  files_.emplace_back(temp, finalPath);
  track(temp, true);
  return temp;
}

bool PendingOutputs::commit(std::string *error) {
  for (auto &[temp, final] : files_) {
    if (std::rename(temp.c_str(), final.c_str()) != 0) {
      *error = "cannot write '" + final + "': " + std::strerror(errno);
      return false;
    }
    track(temp, false);
  }
  files_.clear();
  return true;
}

} // namespace csgc::driver
