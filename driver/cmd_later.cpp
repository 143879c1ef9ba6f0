// cmd_later.cpp: subcommands whose libraries are still being written.
#include "driver/commands.h"

namespace csgc::driver {
} // namespace csgc::driver
