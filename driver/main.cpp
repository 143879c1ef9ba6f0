// main.cpp: the csgc executable, a thin driver over the libraries.
#include "driver/commands.h"

#include <cstdio>
#include <map>

int main(int argc, char **argv) {
  CLI::App app{"csgc: exact ray distances for CSG solids built from convex pieces\n"
               "(the .csg language OpenSCAD exports, plus planes, cones and infinite cylinders)",
               "csgc"};
  app.require_subcommand(1);
  app.fallthrough(false);

  std::map<CLI::App *, csgc::driver::Command> commands;
  auto reg = [&](csgc::driver::Command (*add)(CLI::App &)) {
    size_t before = app.get_subcommands({}).size();
    csgc::driver::Command run = add(app);
    auto subs = app.get_subcommands({});
    if (subs.size() > before)
      commands[subs.back()] = std::move(run);
  };
  reg(csgc::driver::addCheck);
  reg(csgc::driver::addQuery);
  reg(csgc::driver::addDump);
  reg(csgc::driver::addRender);
  reg(csgc::driver::addCompile);
  reg(csgc::driver::addRepl);
  reg(csgc::driver::addBench);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError &e) {
    return app.exit(e);
  }
  for (auto &[sub, run] : commands)
    if (sub->parsed())
      return run();
  return 2;
}
