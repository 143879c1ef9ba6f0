// jit_errors.cpp: bad targets come back as error strings; generated IR keeps
// IEEE semantics (no fast-math flags besides `contract` in the FMA mode).
#include "compiler/jit/jit.h"
#include "jit_scenes.h"

#include <catch2/catch.hpp>

#include <cstdio>
#include <filesystem>
#include <unistd.h>

using namespace csgc;
using namespace csgc::test;

TEST_CASE("jit: bad triples and cpus are errors, not crashes", "[jit]") {
  const ir::Scene scene = jitTestScenes()[0];
  std::string error;
  jit::JitOptions opt;
  opt.triple = "frobnicator-unknown-nowhere";
  CHECK(jit::compileScene(scene, opt, &error) == nullptr);
  CHECK(error.find("unknown target triple 'frobnicator-unknown-nowhere'") != std::string::npos);
  error.clear();
  CHECK(jit::emitLlvmIr(scene, opt, &error).empty());
  CHECK_FALSE(error.empty());

  opt = {};
  opt.cpu = "not-a-cpu";
  error.clear();
  CHECK(jit::compileScene(scene, opt, &error) == nullptr);
  CHECK(error.find("unknown cpu 'not-a-cpu'") != std::string::npos);
  error.clear();
  jit::ObjectOptions obj;
  obj.objectPath = "/nonexistent-dir/x.o";
  obj.jit = opt;
  CHECK_FALSE(jit::writeObject(scene, obj, &error));
  CHECK(error.find("unknown cpu") != std::string::npos);

  // A foreign target can be compiled for, but not run here.
  opt = {};
  opt.triple = "aarch64-unknown-linux-gnu";
  error.clear();
  CHECK(jit::compileScene(scene, opt, &error) == nullptr);
  CHECK(error.find("cannot run code for target") != std::string::npos);
  error.clear();
  std::string asmText = jit::emitAsm(scene, opt, &error);
  INFO(error);
  CHECK(asmText.find("scene_phi_f64") != std::string::npos);
  CHECK(asmText.find("fsqrt") != std::string::npos); // aarch64 code, not x86

  obj = {};
  obj.objectPath = "/nonexistent-dir/x.o";
  error.clear();
  CHECK_FALSE(jit::writeObject(scene, obj, &error));
  CHECK(error.find("cannot write '/nonexistent-dir/x.o'") != std::string::npos);
}

TEST_CASE("jit: a named cpu compiles and runs", "[jit]") {
  const ir::Scene scene = jitTestScenes()[0];
  jit::JitOptions opt;
  opt.cpu = "x86-64"; // baseline: no AVX, packets of 4/2
  std::string error;
  auto b = jit::compileScene(scene, opt, &error);
  INFO(error);
  REQUIRE(b);
  CHECK(b->table().packet_width_f64 == 2);
  CHECK(b->table().packet_width_f32 == 4);
  double o[3] = {-5, 0.2, 0.7}, d[3] = {1, 0, 0};
  CHECK(b->table().phi_f64(b->table().self, o, d, 0) == Approx(4).margin(1e-12)); // x = -1 face
}

TEST_CASE("jit: optimized IR keeps IEEE semantics", "[jit]") {
  const ir::Scene scene = jitTestScenes()[1];
  std::string error;
  std::string ir = jit::emitLlvmIr(scene, {}, &error);
  INFO(error);
  REQUIRE_FALSE(ir.empty());
  CHECK(ir.find("define double @scene_phi_f64(") != std::string::npos);
  CHECK(ir.find("define float @scene_phi_f32(") != std::string::npos);
  CHECK(ir.find("define void @scene_hit_packet_f32(") != std::string::npos);
  for (const char *flag : {" fast ", " nnan ", " ninf ", " afn ", " reassoc ", " nsz ", " arcp ", " contract "})
    CHECK(ir.find(flag) == std::string::npos);
  // The primitive kernels were inlined with the scene's constants.
  CHECK(ir.find("@csgc_k_sphere_f64") == std::string::npos);
  CHECK(ir.find("@csgc_k_cone_f64") == std::string::npos);

  jit::JitOptions fma;
  fma.fma = true;
  std::string irFma = jit::emitLlvmIr(scene, fma, &error);
  CHECK((irFma.find(" contract ") != std::string::npos || irFma.find("fmuladd") != std::string::npos));
  CHECK(irFma.find(" nnan ") == std::string::npos);
}

TEST_CASE("jit: compiling prints nothing, whatever the optimizer has to remark", "[jit]") {
  // For a baseline x86-64 (no vectors wider than SSE2) the optimizer cannot
  // widen the packets' lane loops as asked and says so in remarks ("loop not
  // vectorized"); library code never prints, so they are dropped.
  const std::vector<ir::Scene> scenes = jitTestScenes();
  const auto dir = std::filesystem::temp_directory_path() / ("csgc_quiet_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::fflush(stderr);
  const int saved = ::dup(2);
  std::FILE *capture = std::tmpfile();
  REQUIRE(capture);
  ::dup2(::fileno(capture), 2);
  bool wrote = true;
  std::string error;
  for (const ir::Scene &scene : scenes) {
    jit::ObjectOptions opt;
    opt.objectPath = (dir / "scene.o").string();
    opt.headerPath = (dir / "scene.h").string();
    opt.jit.cpu = "x86-64";
    wrote = jit::writeObject(scene, opt, &error) && wrote;
  }
  std::fflush(stderr);
  ::dup2(saved, 2);
  ::close(saved);
  const long printed = std::ftell(capture) >= 0 ? (std::fseek(capture, 0, SEEK_END), std::ftell(capture)) : -1;
  std::fclose(capture);
  std::filesystem::remove_all(dir);
  INFO(error);
  CHECK(wrote);
  CHECK(printed == 0);
}
