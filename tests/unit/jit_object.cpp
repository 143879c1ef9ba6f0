// jit_object.cpp: object file + C header, compiled into a C program with `cc`.
//
// The program asks the exported functions about fixed rays (written into its
// source as hex floats, so they are exact) and prints the answers as hex
// floats; they must equal the JIT's answers for the same scene bit for bit
// (same code generator, same target).
#include "compiler/jit/jit.h"
#include "jit_scenes.h"

#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

using namespace csgc;
using namespace csgc::test;

namespace {

std::string hexDouble(double v) { return fmt::format("{:a}", v); }

std::string runCapture(const std::string &command, int *status) {
  std::string out;
  FILE *p = popen(command.c_str(), "r");
  if (!p) {
    *status = -1;
    return out;
  }
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0)
    out.append(buf, n);
  *status = pclose(p);
  return out;
}

} // namespace

TEST_CASE("jit: object file and header work from a C program", "[jit][object]") {
  namespace fs = std::filesystem;
  // A mixed union; a union emitted as tables (at the root); tables below it;
  // small tables (scalar entries) beside unrolled packets.
  const size_t which = GENERATE(1, 5, 6, 7, 8);
  // -O3 (the default) and -O0 (`csgc compile -O 0`): no fast-math at any
  // level, so the same answers as the JIT's -O3 code, bit for bit.
  const int level = GENERATE(3, 0);
  INFO("scene " << which << ", -O" << level);
  fs::path dir = fs::temp_directory_path() /
                 fmt::format("csgc_jit_object_{}_{}_O{}", static_cast<long>(getpid()), which, level);
  fs::create_directories(dir);
  const ir::Scene scene = jitTestScenes()[which];

  jit::ObjectOptions opt;
  opt.objectPath = (dir / "demo.o").string();
  opt.headerPath = (dir / "demo.h").string();
  opt.prefix = "demo";
  opt.jit.optLevel = level;
  std::string error;
  REQUIRE(jit::writeObject(scene, opt, &error));
  INFO(error);
  REQUIRE(fs::file_size(opt.objectPath) > 0);

  std::vector<TestRay> rays = randomRays(40, 23);
  std::string c = "#include \"demo.h\"\n#include \"demo.h\" /* twice: guarded */\n#include <stdio.h>\n"
                  "static const double R[][6] = {\n";
  for (const TestRay &r : rays)
    c += fmt::format("  {{{}, {}, {}, {}, {}, {}}},\n", hexDouble(r.o[0]), hexDouble(r.o[1]), hexDouble(r.o[2]),
                     hexDouble(r.d[0]), hexDouble(r.d[1]), hexDouble(r.d[2]));
  c += "};\n"
       "int main(void) {\n"
       "  csgc_hit_f64 h; csgc_crossing_f64 cr[DEMO_MAX_CROSSINGS > 0 ? DEMO_MAX_CROSSINGS : 1];\n"
       "  double rays[6 * DEMO_PACKET_WIDTH_F64], t[DEMO_PACKET_WIDTH_F64];\n"
       "  printf(\"leaves %d\\n\", DEMO_LEAF_COUNT);\n"
       "  for (unsigned i = 0; i < sizeof R / sizeof R[0]; ++i) {\n"
       "    const double *o = R[i], *d = R[i] + 3;\n"
       "    float of[3] = {(float)o[0], (float)o[1], (float)o[2]}, df[3] = {(float)d[0], (float)d[1], (float)d[2]};\n"
       "    int32_t n;\n"
       "    demo_hit_f64(o, d, 0.0, &h);\n"
       "    n = demo_crossings_f64(o, d, 0.0, cr, DEMO_MAX_CROSSINGS);\n"
       "    printf(\"%a %a %d %a %d %a\\n\", demo_phi_f64(o, d, 0.0), h.t, h.leaf, h.normal[0], n,\n"
       "           (double)demo_phi_f32(of, df, 0.0f));\n"
       "    for (int k = 0; k < 6; ++k)\n"
       "      for (int l = 0; l < DEMO_PACKET_WIDTH_F64; ++l)\n"
       "        rays[k * DEMO_PACKET_WIDTH_F64 + l] = R[(i + l) % (sizeof R / sizeof R[0])][k];\n"
       "    demo_phi_packet_f64(rays, 0.0, t);\n"
       "    printf(\"packet %a\\n\", t[0]);\n"
       "  }\n"
       "  return 0;\n"
       "}\n";
  std::ofstream((dir / "main.c").string()) << c;
  int status = 0;
  std::string build = fmt::format("cd '{}' && cc -std=c99 -Wall -Werror -o main main.c demo.o -lm 2>&1", dir.string());
  std::string log = runCapture(build, &status);
  INFO(log);
  REQUIRE(status == 0);
  std::string out = runCapture(fmt::format("'{}'", (dir / "main").string()), &status);
  REQUIRE(status == 0);

  auto backend = jit::compileScene(scene, {}, &error);
  REQUIRE(backend);
  const csgc_scene &s = backend->table();
  std::string want = fmt::format("leaves {}\n", s.leaf_count);
  std::vector<csgc_crossing_f64> cr(std::max(s.max_crossings, 1));
  int hits = 0;
  for (const TestRay &r : rays) {
    float of[3], df[3];
    for (int k = 0; k < 3; ++k) {
      of[k] = static_cast<float>(r.o[k]);
      df[k] = static_cast<float>(r.d[k]);
    }
    csgc_hit_f64 h{};
    s.hit_f64(s.self, r.o, r.d, 0, &h);
    hits += h.leaf >= 0;
    int32_t n = s.crossings_f64(s.self, r.o, r.d, 0, cr.data(), s.max_crossings);
    // printf's %a and fmt's {:a} spell hex floats differently: compare values.
    char line[256];
    std::snprintf(line, sizeof line, "%a %a %d %a %d %a\npacket %a\n", s.phi_f64(s.self, r.o, r.d, 0), h.t,
                  h.leaf, h.normal[0], n, static_cast<double>(s.phi_f32(s.self, of, df, 0)),
                  s.phi_f64(s.self, r.o, r.d, 0));
    want += line;
  }
  CHECK(hits > 5);
  CHECK(out == want);
  fs::remove_all(dir);
}

TEST_CASE("jit: the header states the scene's sizes", "[jit][object]") {
  namespace fs = std::filesystem;
  fs::path dir = fs::temp_directory_path() / fmt::format("csgc_jit_header_{}", static_cast<long>(getpid()));
  fs::create_directories(dir);
  const ir::Scene scene = jitTestScenes()[0];
  jit::ObjectOptions opt;
  opt.objectPath = (dir / "s.o").string();
  opt.headerPath = (dir / "s.h").string();
  opt.prefix = "part7";
  opt.f32 = false;
  std::string error;
  REQUIRE(jit::writeObject(scene, opt, &error));
  std::stringstream text;
  text << std::ifstream(opt.headerPath).rdbuf();
  std::string h = text.str();
  CHECK(h.find(fmt::format("#define PART7_MAX_CROSSINGS {}", scene.maxCrossings())) != std::string::npos);
  CHECK(h.find(fmt::format("#define PART7_LEAF_COUNT {}", scene.leaves.size())) != std::string::npos);
  CHECK(h.find("PART7_PACKET_WIDTH_F64") != std::string::npos);
  CHECK(h.find("double part7_phi_f64(const double o[3], const double d[3], double tmin);") != std::string::npos);
  CHECK(h.find("part7_phi_f32") == std::string::npos); // f32 not asked for
  CHECK(h.find("typedef struct csgc_hit_f64") != std::string::npos);
  fs::remove_all(dir);

  opt.prefix = "9lives";
  CHECK_FALSE(jit::writeObject(scene, opt, &error));
  CHECK(error.find("not a valid C identifier") != std::string::npos);
}
