// cmd_bench.cpp: `csgc bench FILE...`: speed against error of every method.
#include "driver/commands.h"
#include "driver/common.h"

#include "bench/bench.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#ifndef CSGC_PLOT_SCRIPT
#define CSGC_PLOT_SCRIPT "tools/plot_bench.py"
#endif

namespace csgc::driver {

namespace {
// Single quotes for /bin/sh, so any path survives.
std::string shellQuote(const std::string &s) {
  std::string q = "'";
  for (char c : s)
    q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
} // namespace

Command addBench(CLI::App &app) {
  auto *cmd = app.add_subcommand("bench", "Measure rays/s against error for every engine and sphere tracing");
  struct Args {
    std::vector<std::string> paths;
    std::string json, plot;
    bench::BenchOptions opt;
    bool noTrace = false;
  };
  auto a = std::make_shared<Args>();
  cmd->add_option("FILE", a->paths, "the .csg files")->required();
  cmd->add_option("--rays", a->opt.rays, "rays per scene (default 20000)")->check(CLI::Range(4, 100000000));
  cmd->add_option("--threads", a->opt.threads, "threads for the all-threads column (default: all)")
      ->check(CLI::Range(0, 4096));
  cmd->add_option("--json", a->json, "write the results as JSON to this file");
  cmd->add_option("--plot", a->plot, "draw rays/s against error (log-log) into this PNG (needs matplotlib)");
  cmd->add_option("--seed", a->opt.seed, "seed of the ray sets (default 1)");
  cmd->add_option("--min-time", a->opt.minSeconds, "seconds each timing runs at least (default 0.1)")
      ->check(CLI::Range(0.0, 60.0));
  cmd->add_flag("--fma", a->opt.fma, "compile the JIT methods with FMA contraction");
  cmd->add_flag("--no-sphere-trace", a->noTrace, "skip the sphere-tracing methods");
  return [a] {
    a->opt.sphereTracing = !a->noTrace;
    std::vector<bench::SceneResult> results;
    int status = 0;
    for (const std::string &path : a->paths) {
      auto c = compileFile(path);
      if (!c || !c->scene) {
        status = 1;
        continue;
      }
      bench::SceneResult r;
      std::string error;
      if (!bench::benchScene(*c->scene, a->opt, r, &error)) {
        std::fprintf(stderr, "csgc: error: %s: %s\n", path.c_str(), error.c_str());
        status = 1;
        continue;
      }
      if (r.name.empty())
        r.name = path;
      std::fputs(bench::formatTable({r}).c_str(), stdout);
      std::fflush(stdout);
      results.push_back(std::move(r));
    }
    if (results.empty())
      return status ? status : 1;
    std::fputs(bench::formatLegend().c_str(), stdout);
    std::string json = bench::toJson(results, a->opt);
    std::string jsonPath = a->json;
    bool tempJson = false;
    if (jsonPath.empty() && !a->plot.empty()) {
      jsonPath = (std::filesystem::temp_directory_path() / ("csgc-bench-" + std::to_string(getpid()) + ".json"))
                     .string();
      tempJson = true;
    }
    if (!jsonPath.empty()) {
      std::ofstream f(jsonPath);
      f << json;
      f.close();
      if (!f) {
        std::fprintf(stderr, "csgc: error: cannot write '%s'\n", jsonPath.c_str());
        return 1;
      }
    }
    if (!a->plot.empty()) {
      std::string command = "/usr/bin/python3 " + shellQuote(CSGC_PLOT_SCRIPT) + " " + shellQuote(jsonPath) +
                            " " + shellQuote(a->plot);
      int rc = std::system(command.c_str());
      if (tempJson)
        std::filesystem::remove(jsonPath);
      if (rc != 0) {
        std::fprintf(stderr, "csgc: error: the plot script failed (%s)\n", command.c_str());
        return 1;
      }
    }
    return status;
  };
}

} // namespace csgc::driver
