// cmd_check.cpp: `csgc check FILE`: diagnostics only.
#include "driver/commands.h"
#include "driver/common.h"

namespace csgc::driver {

Command addCheck(CLI::App &app) {
  auto *cmd = app.add_subcommand("check", "Parse and check a .csg file; exit 0 when clean, 1 on errors");
  auto path = std::make_shared<std::string>();
  cmd->add_option("FILE", *path, "the .csg file")->required();
  auto options = std::make_shared<CheckOptions>();
  addFacetsOption(*cmd, *options);
  return [path, options] {
    auto c = compileFile(*path, StopAfter::Lower, *options);
    return c && !c->diags.hasErrors() ? 0 : 1;
  };
}

} // namespace csgc::driver
