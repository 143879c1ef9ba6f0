// jit.cpp: targets, the optimization pipeline, ORC LLJIT and object files.
//
// Every path runs the same steps: choose the target (triple, CPU, features),
// build the scene's module (codegen.cpp), stamp the target on it, optimize
// with the new pass manager, and then JIT it, write it out, or print it.
#include "compiler/jit/jit.h"

#include "compiler/jit/codegen.h"

#include <llvm/ADT/StringMap.h>
#include <llvm/ExecutionEngine/Orc/JITTargetMachineBuilder.h>
#include <llvm/ExecutionEngine/Orc/LLJIT.h>
#include <llvm/ExecutionEngine/Orc/ThreadSafeModule.h>
#include <llvm/IR/LegacyPassManager.h>
#include <llvm/IR/Module.h>
#include <llvm/MC/MCSubtargetInfo.h>
#include <llvm/MC/TargetRegistry.h>
#include <llvm/Passes/PassBuilder.h>
#include <llvm/Support/FileSystem.h>
#include <llvm/Support/TargetSelect.h>
#include <llvm/Support/raw_ostream.h>
#include <llvm/Target/TargetMachine.h>
#include <llvm/Target/TargetOptions.h>
#include <llvm/TargetParser/Host.h>
#include <llvm/TargetParser/SubtargetFeature.h>
#include <llvm/TargetParser/Triple.h>

#include <fmt/format.h>

#include <cmath>
#include <mutex>

namespace csgc::embedded {
extern const unsigned char kCsgcHeaderText[];
extern const std::size_t kCsgcHeaderTextSize;
} // namespace csgc::embedded

namespace csgc::jit {
namespace {

using namespace llvm;

void initializeTargets() {
  static std::once_flag once;
  std::call_once(once, [] {
    InitializeAllTargetInfos();
    InitializeAllTargets();
    InitializeAllTargetMCs();
    InitializeAllAsmPrinters();
  });
}

Error failure(const Twine &message) { return make_error<StringError>(message, inconvertibleErrorCode()); }

std::string message(Error e) { return toString(std::move(e)); }

struct TargetChoice {
  std::string triple, cpu;
  std::vector<std::string> features; // "+avx2", ...
  const Target *target = nullptr;
  PacketWidths widths;
};

std::string featureString(const TargetChoice &t) {
  SubtargetFeatures f;
  for (const std::string &s : t.features)
    f.AddFeature(s);
  return f.getString();
}

// The triple, CPU and features for the options; forJit: they must describe
// this host, since the code runs here.
Expected<TargetChoice> chooseTarget(const JitOptions &opt, bool forJit) {
  initializeTargets();
  TargetChoice t;
  std::string host = sys::getProcessTriple();
  t.triple = opt.triple.empty() ? host : Triple::normalize(opt.triple);
  Triple triple(t.triple);
  std::string lookupError;
  t.target = TargetRegistry::lookupTarget(t.triple, lookupError);
  if (!t.target)
    return failure(fmt::format("unknown target triple '{}'", opt.triple));
  Triple hostTriple(host);
  bool isHost = triple.getArch() == hostTriple.getArch() && triple.getOS() == hostTriple.getOS();
  if (forJit && !isHost)
    return failure(fmt::format("cannot run code for target '{}' on this host ('{}')", t.triple, host));
  if (opt.cpu == "native" || opt.cpu.empty()) {
    if (isHost) {
      t.cpu = sys::getHostCPUName().str();
      for (auto &f : sys::getHostCPUFeatures())
          t.features.push_back((f.second ? "+" : "-") + f.first().str());
    } else {
      t.cpu = "generic";
    }
  } else {
    // Ask with the generic CPU first: naming an unknown CPU makes LLVM print.
    std::unique_ptr<MCSubtargetInfo> generic(t.target->createMCSubtargetInfo(t.triple, "", ""));
    if (!generic || !generic->isCPUStringValid(opt.cpu))
      return failure(fmt::format("unknown cpu '{}' for target '{}'", opt.cpu, t.triple));
    t.cpu = opt.cpu;
  }
  if (triple.isX86()) {
    std::unique_ptr<MCSubtargetInfo> sti(
        t.target->createMCSubtargetInfo(t.triple, t.cpu, featureString(t)));
    if (sti && sti->checkFeatures("+avx512f"))
      t.widths = {16, 8};
    else if (sti && sti->checkFeatures("+avx2"))
      t.widths = {8, 4};
  }
  return t;
}

TargetOptions targetOptions(const JitOptions &opt) {
  TargetOptions to;
  // Strict: never fuse a*b+c unless the FMA mode asked for it (NUMERICS.md).
  to.AllowFPOpFusion = opt.fma ? FPOpFusion::Fast : FPOpFusion::Strict;
  return to;
}

CodeGenOptLevel codegenLevel(int level) {
  switch (level) {
  case 0: return CodeGenOptLevel::None;
  case 1: return CodeGenOptLevel::Less;
  case 2: return CodeGenOptLevel::Default;
  default: return CodeGenOptLevel::Aggressive;
  }
}

Expected<std::unique_ptr<TargetMachine>> makeTargetMachine(const TargetChoice &t, const JitOptions &opt) {
  std::unique_ptr<TargetMachine> tm(t.target->createTargetMachine(
      t.triple, t.cpu, featureString(t), targetOptions(opt), Reloc::PIC_, std::nullopt,
      codegenLevel(opt.optLevel)));
  if (!tm)
    return failure(fmt::format("cannot create a target machine for '{}'", t.triple));
  return tm;
}

void optimize(Module &m, TargetMachine &tm, int level) {
  LoopAnalysisManager lam;
  FunctionAnalysisManager fam;
  CGSCCAnalysisManager cgam;
  ModuleAnalysisManager mam;
  PassBuilder pb(&tm);
  pb.registerModuleAnalyses(mam);
  pb.registerCGSCCAnalyses(cgam);
  pb.registerFunctionAnalyses(fam);
  pb.registerLoopAnalyses(lam);
  pb.crossRegisterProxies(lam, fam, cgam, mam);
  ModulePassManager mpm;
  switch (level) {
  case 0: mpm = pb.buildO0DefaultPipeline(OptimizationLevel::O0); break;
  case 1: mpm = pb.buildPerModuleDefaultPipeline(OptimizationLevel::O1); break;
  case 2: mpm = pb.buildPerModuleDefaultPipeline(OptimizationLevel::O2); break;
  default: mpm = pb.buildPerModuleDefaultPipeline(OptimizationLevel::O3); break;
  }
  mpm.run(m, mam);
}

// The scene's module for target t, optimized.
Expected<std::unique_ptr<Module>> compileModule(LLVMContext &context, const ir::Scene &scene,
                                                const CodegenOptions &cg, const TargetChoice &t,
                                                TargetMachine &tm, const JitOptions &opt) {
  auto m = buildSceneModule(context, scene, cg);
  if (!m)
    return m.takeError();
  (*m)->setTargetTriple(t.triple);
  (*m)->setDataLayout(tm.createDataLayout());
  std::string features = featureString(t);
  for (Function &f : **m) {
    if (f.isDeclaration())
      continue;
    f.addFnAttr("target-cpu", t.cpu);
    if (!features.empty())
      f.addFnAttr("target-features", features);
  }
  optimize(**m, tm, opt.optLevel);
  return m;
}

CodegenOptions codegenOptions(const TargetChoice &t, const JitOptions &opt, std::string prefix) {
  CodegenOptions cg;
  cg.prefix = std::move(prefix);
  cg.fma = opt.fma;
  cg.packetF32 = t.widths.f32;
  cg.packetF64 = t.widths.f64;
  return cg;
}

class JitBackend final : public Backend {
public:
  std::unique_ptr<orc::LLJIT> jit;
  csgc_scene scene{};
  const csgc_scene &table() const override { return scene; }
  const char *name() const override { return "jit"; }
};

template <class F> Error lookup(orc::LLJIT &jit, const std::string &symbol, F &out) {
  auto addr = jit.lookup(symbol);
  if (!addr)
    return addr.takeError();
  out = addr->toPtr<F>();
  return Error::success();
}

Expected<std::unique_ptr<Backend>> compileSceneImpl(const ir::Scene &scene, const JitOptions &opt) {
  auto t = chooseTarget(opt, true);
  if (!t)
    return t.takeError();
  orc::JITTargetMachineBuilder jtmb{Triple(t->triple)};
  jtmb.setCPU(t->cpu);
  jtmb.addFeatures(t->features);
  jtmb.setOptions(targetOptions(opt));
  jtmb.setCodeGenOptLevel(codegenLevel(opt.optLevel));
  auto tm = jtmb.createTargetMachine();
  if (!tm)
    return tm.takeError();

  auto context = std::make_unique<LLVMContext>();
  CodegenOptions cg = codegenOptions(*t, opt, "csgc_scene");
  cg.jitThunks = true;
  auto m = compileModule(*context, scene, cg, *t, **tm, opt);
  if (!m)
    return m.takeError();

  auto backend = std::make_unique<JitBackend>();
  auto jit = orc::LLJITBuilder().setJITTargetMachineBuilder(std::move(jtmb)).create();
  if (!jit)
    return jit.takeError();
  backend->jit = std::move(*jit);
  if (Error e = backend->jit->addIRModule(orc::ThreadSafeModule(std::move(*m), std::move(context))))
    return std::move(e);

  csgc_scene &s = backend->scene;
  s.self = backend.get();
  s.leaf_count = static_cast<int32_t>(scene.leaves.size());
  s.max_crossings = scene.maxCrossings();
  s.packet_width_f64 = t->widths.f64;
  s.packet_width_f32 = t->widths.f32;
  for (int i = 0; i < 3; ++i) {
    s.bounds_lo[i] = static_cast<double>(scene.bounds.lo[i]);
    s.bounds_hi[i] = static_cast<double>(scene.bounds.hi[i]);
  }
  s.extent = static_cast<double>(scene.extent);
  orc::LLJIT &j = *backend->jit;
  std::string p = std::string(kJitThunkPrefix) + "_";
  auto lookupAll = [&]() -> Error {
    if (Error e = lookup(j, p + "phi_f64", s.phi_f64))
      return e;
    if (Error e = lookup(j, p + "hit_f64", s.hit_f64))
      return e;
    if (Error e = lookup(j, p + "crossings_f64", s.crossings_f64))
      return e;
    if (Error e = lookup(j, p + "phi_packet_f64", s.phi_packet_f64))
      return e;
    if (Error e = lookup(j, p + "hit_packet_f64", s.hit_packet_f64))
      return e;
    if (Error e = lookup(j, p + "phi_f32", s.phi_f32))
      return e;
    if (Error e = lookup(j, p + "hit_f32", s.hit_f32))
      return e;
    if (Error e = lookup(j, p + "crossings_f32", s.crossings_f32))
      return e;
    if (Error e = lookup(j, p + "phi_packet_f32", s.phi_packet_f32))
      return e;
    if (Error e = lookup(j, p + "hit_packet_f32", s.hit_packet_f32))
      return e;
    return Error::success();
  };
  if (Error e = lookupAll())
    return std::move(e);
  return std::unique_ptr<Backend>(std::move(backend));
}

// The optimized module for a target (object files and listings).
struct Compiled {
  std::unique_ptr<LLVMContext> context;
  std::unique_ptr<Module> module;
  std::unique_ptr<TargetMachine> tm;
  TargetChoice target;
};

Expected<Compiled> compileForTarget(const ir::Scene &scene, const JitOptions &opt, const std::string &prefix,
                                    bool f32, bool f64) {
  Compiled c;
  auto t = chooseTarget(opt, false);
  if (!t)
    return t.takeError();
  c.target = *t;
  auto tm = makeTargetMachine(c.target, opt);
  if (!tm)
    return tm.takeError();
  c.tm = std::move(*tm);
  c.context = std::make_unique<LLVMContext>();
  CodegenOptions cg = codegenOptions(c.target, opt, prefix);
  cg.f32 = f32;
  cg.f64 = f64;
  auto m = compileModule(*c.context, scene, cg, c.target, *c.tm, opt);
  if (!m)
    return m.takeError();
  c.module = std::move(*m);
  return std::move(c);
}

Error emitFile(Compiled &c, raw_pwrite_stream &os, CodeGenFileType type) {
  legacy::PassManager pm;
  if (c.tm->addPassesToEmitFile(pm, os, nullptr, type))
    return failure("the target cannot emit this kind of file");
  pm.run(*c.module);
  return Error::success();
}

bool validPrefix(const std::string &p) {
  if (p.empty() || std::isdigit(static_cast<unsigned char>(p[0])))
    return false;
  for (char ch : p)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'))
      return false;
  return true;
}

std::string upper(std::string s) {
  for (char &ch : s)
    ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
  return s;
}

std::string cHeader(const ir::Scene &scene, const ObjectOptions &opt, const PacketWidths &w) {
  const std::string p = opt.prefix, P = upper(opt.prefix);
  std::string h;
  h += fmt::format("/* {}.h: generated by csgc from {}; do not edit.\n", p, scene.name.empty() ? "a scene" : scene.name);
  h += " * The ray-distance functions of one scene: csgc.h's entry points without\n"
       " * `self` (see the conventions there, repeated below). */\n";
  h += fmt::format("#ifndef {0}_SCENE_H\n#define {0}_SCENE_H\n\n", P);
  // csgc.h verbatim: its own include guard makes either include order work.
  h += std::string(reinterpret_cast<const char *>(embedded::kCsgcHeaderText), embedded::kCsgcHeaderTextSize);
  h += "\n";
  h += fmt::format("#define {}_LEAF_COUNT {}\n", P, scene.leaves.size());
  h += fmt::format("#define {}_MAX_CROSSINGS {}\n", P, scene.maxCrossings());
  h += fmt::format("#define {}_PACKET_WIDTH_F64 {}\n", P, w.f64);
  h += fmt::format("#define {}_PACKET_WIDTH_F32 {}\n", P, w.f32);
  h += fmt::format("#define {}_EXTENT {:.17g}\n\n", P, static_cast<double>(scene.extent));
  h += "#ifdef __cplusplus\nextern \"C\" {\n#endif\n\n";
  for (auto [on, T, S] : {std::tuple{opt.f64, "double", "f64"}, std::tuple{opt.f32, "float", "f32"}}) {
    if (!on)
      continue;
    h += fmt::format("{1} {0}_phi_{2}(const {1} o[3], const {1} d[3], {1} tmin);\n", p, T, S);
    h += fmt::format("int32_t {0}_hit_{2}(const {1} o[3], const {1} d[3], {1} tmin, csgc_hit_{2} *out);\n", p, T, S);
    h += fmt::format("int32_t {0}_crossings_{2}(const {1} o[3], const {1} d[3], {1} tmin,\n"
                     "                          csgc_crossing_{2} *out, int32_t capacity);\n", p, T, S);
    h += fmt::format("void {0}_phi_packet_{2}(const {1} *rays, {1} tmin, {1} *t_out);\n", p, T, S);
    h += fmt::format("void {0}_hit_packet_{2}(const {1} *rays, {1} tmin, {1} *out, int32_t *leaf_out);\n\n", p, T, S);
  }
  h += "#ifdef __cplusplus\n}\n#endif\n\n#endif\n";
  return h;
}

bool fail(std::string *error, const std::string &msg) {
  if (error)
    *error = msg;
  return false;
}

} // namespace

std::unique_ptr<Backend> compileScene(const ir::Scene &scene, const JitOptions &opt, std::string *error) {
  auto backend = compileSceneImpl(scene, opt);
  if (!backend) {
    fail(error, message(backend.takeError()));
    return nullptr;
  }
  return std::move(*backend);
}

PacketWidths packetWidths(const JitOptions &opt, std::string *error) {
  auto t = chooseTarget(opt, false);
  if (!t) {
    fail(error, message(t.takeError()));
    return {};
  }
  return t->widths;
}

bool writeObject(const ir::Scene &scene, const ObjectOptions &opt, std::string *error) {
  if (!validPrefix(opt.prefix))
    return fail(error, fmt::format("'{}' is not a valid C identifier prefix", opt.prefix));
  if (!opt.f32 && !opt.f64)
    return fail(error, "no precision selected for the object file");
  auto c = compileForTarget(scene, opt.jit, opt.prefix, opt.f32, opt.f64);
  if (!c)
    return fail(error, message(c.takeError()));
  std::error_code ec;
  raw_fd_ostream obj(opt.objectPath, ec, sys::fs::OF_None);
  if (ec)
    return fail(error, fmt::format("cannot write '{}': {}", opt.objectPath, ec.message()));
  if (Error e = emitFile(*c, obj, CodeGenFileType::ObjectFile))
    return fail(error, message(std::move(e)));
  obj.close();
  if (obj.has_error())
    return fail(error, fmt::format("cannot write '{}': {}", opt.objectPath, obj.error().message()));
  if (!opt.headerPath.empty()) {
    raw_fd_ostream header(opt.headerPath, ec, sys::fs::OF_Text);
    if (ec)
      return fail(error, fmt::format("cannot write '{}': {}", opt.headerPath, ec.message()));
    header << cHeader(scene, opt, c->target.widths);
    header.close();
    if (header.has_error())
      return fail(error, fmt::format("cannot write '{}': {}", opt.headerPath, header.error().message()));
  }
  return true;
}

std::string emitLlvmIr(const ir::Scene &scene, const JitOptions &opt, std::string *error) {
  auto c = compileForTarget(scene, opt, "scene", true, true);
  if (!c) {
    fail(error, message(c.takeError()));
    return {};
  }
  std::string text;
  raw_string_ostream os(text);
  c->module->print(os, nullptr);
  return os.str();
}

std::string emitAsm(const ir::Scene &scene, const JitOptions &opt, std::string *error) {
  auto c = compileForTarget(scene, opt, "scene", true, true);
  if (!c) {
    fail(error, message(c.takeError()));
    return {};
  }
  SmallString<0> text;
  raw_svector_ostream os(text);
  if (Error e = emitFile(*c, os, CodeGenFileType::AssemblyFile)) {
    fail(error, message(std::move(e)));
    return {};
  }
  return std::string(text.str());
}

} // namespace csgc::jit
