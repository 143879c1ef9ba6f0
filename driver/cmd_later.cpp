// cmd_later.cpp: subcommands whose libraries are still being written.
#include "driver/commands.h"

namespace csgc::driver {
Command addRender(CLI::App &) { return {}; }
Command addCompile(CLI::App &) { return {}; }
Command addRepl(CLI::App &) { return {}; }
Command addBench(CLI::App &) { return {}; }
} // namespace csgc::driver
