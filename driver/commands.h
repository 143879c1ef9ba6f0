// commands.h: the csgc subcommands. Each registers its options on the CLI11
// app and returns the function that runs it (its exit status).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>

namespace csgc::driver {

using Command = std::function<int()>;

Command addCheck(CLI::App &app);
Command addQuery(CLI::App &app);
Command addDump(CLI::App &app);
Command addRender(CLI::App &app);
Command addCompile(CLI::App &app);
Command addRepl(CLI::App &app);
Command addBench(CLI::App &app);

} // namespace csgc::driver
