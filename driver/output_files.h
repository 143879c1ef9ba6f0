// output_files.h: outputs appear whole or not at all.
//
// A command writes each output to a temporary file beside it and renames it
// into place when everything succeeded. The temporaries are registered so
// that SIGINT/SIGTERM removes them before the process ends: an interrupt
// never leaves a truncated output or a stray temporary behind.
#pragma once

#include <string>
#include <vector>

namespace csgc::driver {

// Installs the SIGINT/SIGTERM handler (once).
void installInterruptCleanup();

// Registers (live) or unregisters a temporary file that the handler removes
// if an interrupt comes while it is registered; installs the handler. For
// temporaries that a library makes (the renderer's images).
void trackTemporary(const std::string &path, bool live);

class PendingOutputs {
public:
  PendingOutputs();
  ~PendingOutputs(); // removes temporaries not committed
  PendingOutputs(const PendingOutputs &) = delete;
  PendingOutputs &operator=(const PendingOutputs &) = delete;

  // The temporary path to write instead of `finalPath`.
  std::string add(const std::string &finalPath);
  // Renames every temporary into place; false and *error on failure.
  bool commit(std::string *error);

private:
  std::vector<std::pair<std::string, std::string>> files_; // temp, final
};

} // namespace csgc::driver
