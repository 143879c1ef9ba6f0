// jit.cpp: targets, the optimization pipeline, ORC LLJIT and object files.
//
// Every path runs the same steps: choose the target (triple, CPU, features),
// build the scene's module (codegen.cpp), stamp the target on it, optimize
// with the new pass manager, and then JIT it, write it out, or print it.
#include "compiler/jit/jit.h"

#include "compiler/jit/codegen.h"
#include "compiler/jit/host_kernels.h"
#include "compiler/jit/llvm_support.h"
#include "compiler/interp/interp_backend.h"

#include <llvm/ADT/StringMap.h>
#include <llvm/ExecutionEngine/Orc/CompileUtils.h>
#include <llvm/ExecutionEngine/Orc/JITTargetMachineBuilder.h>
#include <llvm/ExecutionEngine/Orc/LLJIT.h>
#include <llvm/ExecutionEngine/Orc/ThreadSafeModule.h>
#include <llvm/IR/LegacyPassManager.h>
#include <llvm/IR/Module.h>
#include <llvm/MC/MCSubtargetInfo.h>
#include <llvm/MC/TargetRegistry.h>
#include <llvm/Support/FileSystem.h>
#include <llvm/Support/TargetSelect.h>
#include <llvm/Support/raw_ostream.h>
#include <llvm/Target/TargetMachine.h>
#include <llvm/Target/TargetOptions.h>
#include <llvm/TargetParser/Host.h>
#include <llvm/TargetParser/SubtargetFeature.h>
#include <llvm/TargetParser/Triple.h>

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>
#include <vector>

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

TargetOptions targetOptions(const JitOptions &opt) { return jit::targetOptions(opt.fma); }

Expected<std::unique_ptr<TargetMachine>> makeTargetMachine(const TargetChoice &t, const JitOptions &opt) {
  std::unique_ptr<TargetMachine> tm(t.target->createTargetMachine(
      t.triple, t.cpu, featureString(t), targetOptions(opt), Reloc::PIC_, std::nullopt,
      codegenLevel(opt.optLevel)));
  if (!tm)
    return failure(fmt::format("cannot create a target machine for '{}'", t.triple));
  return tm;
}

// The scene's module for target t, optimized.
Expected<std::unique_ptr<Module>> compileModule(LLVMContext &context, const ir::Scene &scene,
                                                const CodegenOptions &cg, const TargetChoice &t,
                                                TargetMachine &tm, int optLevel) {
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
  optimizeModule(**m, tm, optLevel);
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

// The JIT backend compiles the entry points of a precision the first time one
// of them is called: a query in f64 never pays for the f32 code. The table holds
// trampolines that load the compiled function (one atomic load) and call it.
// If a later compile fails (it cannot for a scene whose first entry compiled,
// short of memory exhaustion), the backend answers from the interpreter,
// which computes the same function.
enum Entry { kPhi, kHit, kCrossings, kPhiPacket, kHitPacket, kEntryCount };

class JitBackend final : public Backend {
public:
  JitBackend(std::shared_ptr<const ir::Scene> scene, const JitOptions &opt, TargetChoice target)
      : scene_(std::move(scene)), opt_(opt), target_(std::move(target)), jtmb_(Triple(target_.triple)) {}

  ~JitBackend() override {
    if (ahead_.joinable())
      ahead_.join();
    std::lock_guard<std::mutex> lock(tierMutex_);
    for (std::thread &t : tierUps_)
      t.join();
  }

  Error start() {
    jtmb_.setCPU(target_.cpu);
    jtmb_.addFeatures(target_.features);
    jtmb_.setOptions(targetOptions(opt_));
    jtmb_.setCodeGenOptLevel(codegenLevel(opt_.optLevel));
    orc::LLJITBuilder builder;
    builder.setJITTargetMachineBuilder(jtmb_).setSupportConcurrentCompilation(true);
    useHostSymbols(builder);
    auto jit = builder.create();
    if (!jit)
      return jit.takeError();
    jit_ = std::move(*jit);
    // Generated code's calls to the table walks land in this program's copy.
    orc::SymbolMap host;
    for (const HostKernel &h : hostKernels())
      host[jit_->mangleAndIntern(StringRef(h.name.data(), h.name.size()))] = {
          orc::ExecutorAddr::fromPtr(h.address), JITSymbolFlags::Exported | JITSymbolFlags::Callable};
    if (Error err = jit_->getMainJITDylib().define(orc::absoluteSymbols(std::move(host))))
      return err;
    fillTable();
    if (opt_.packetsAhead == 32 || opt_.packetsAhead == 64) {
      const bool f32 = opt_.packetsAhead == 32;
      ahead_ = std::thread([this, f32] {
        auto compiled = compile(kPhiPacket, f32);
        if (!compiled) // the first call falls back to the interpreter
          consumeError(compiled.takeError());
      });
    }
    // Compile the cheapest entry now, so LLVM failures surface here as an
    // error the caller can report (and fall back on), not at the first ray.
    return compile(kPhi, false).takeError();
  }

  const csgc_scene &table() const override { return table_; }
  const char *name() const override { return "jit"; }

  // The compiled entry `e` of precision f32/f64, compiling it on first use.
  void *entry(Entry e, bool f32) const {
    std::atomic<void *> &slot = slots_[f32][e];
    void *fn = slot.load(std::memory_order_acquire);
    if (opt_.tiered && opt_.optLevel > 0 && fn) {
      if (e <= kCrossings) {
        if (calls_[f32][e].fetch_add(1, std::memory_order_relaxed) + 1 == kTierUpCalls)
          const_cast<JitBackend *>(this)->tierUp(e, f32);
      }
      // (The packets tier up on the time they take: samplePacketCall.)
    }
    if (fn)
      return fn;
    auto compiled = const_cast<JitBackend *>(this)->compile(e, f32);
    if (!compiled) {
      // The interpreter answers for this entry from now on (a failure
      // repeats: the code generator refuses the same scene the same way).
      consumeError(compiled.takeError());
      void *interp = fallback(e, f32);
      void *none = nullptr;
      if (slot.compare_exchange_strong(none, interp, std::memory_order_acq_rel))
        ++fallbacks_;
      return slot.load(std::memory_order_acquire);
    }
    return *compiled;
  }

private:
  // The entry points of a module: each scalar entry alone, the packet pair
  // together (the renderer calls both).
  static unsigned groupOf(Entry e) { return e > kCrossings ? 0x18u : (1u << e); }

  Expected<void *> compile(Entry e, bool f32) {
    const bool packets = e > kCrossings;
    std::lock_guard<std::mutex> lock(mutex_[f32][packets]);
    if (void *fn = slots_[f32][e].load(std::memory_order_acquire))
      return fn;
    const unsigned group = groupOf(e);
    if (!opt_.tiered || opt_.optLevel == 0) {
      if (Error err = build(group, f32, opt_.optLevel, "csgc_jit"))
        return err;
      return slots_[f32][e].load(std::memory_order_acquire);
    }
    // Tier 0 now; tierUp() replaces it once it has answered kTierUpCalls calls.
    if (Error err = build(group, f32, 0, "csgc_jit_t0"))
      return err;
    return slots_[f32][e].load(std::memory_order_acquire);
  }

  // Tier-0 packets tier up on time, not calls: their -O3 build costs 4.5
  // to 8 times their -O0 one, each alone (0.36 s against 0.08 s for
  // showcase.csg, 0.21 / 0.047 openscad_model.csg, 0.48 / 0.067
  // bench/scenes/root_booleans.csg, 1.16 / 0.15 OpenSCAD's example019, on
  // the AVX-512 host; beside the image writer's load, where csgc render
  // builds them, the -O0 build takes 3.5 times as long: 0.27 s for the
  // showcase) and gains 1.3 to 5 times the speed depending on the scene, so
  // no count of rays fits every scene. The optimized build starts once the
  // tier-0 packets have run (on all threads together) for as long as it is
  // expected to take, kTierUpPacketFactor times their own compile, or once
  // the rays the caller still expects (JitOptions::expectedPacketRays)
  // would take that long at their measured rate: a render that ends sooner
  // never waits for it, and one that goes on spends at most about twice
  // what knowing its length up front would have cost. Each thread times one
  // call in kPacketSample and counts it kPacketSample times.
  bool samplePacketCall(bool f32) const {
    if (!packetsTier0_[f32].load(std::memory_order_relaxed))
      return false;
    thread_local uint32_t calls[2] = {0, 0};
    return ++calls[f32] % kPacketSample == 0;
  }
  // With JitOptions::expectedPacketRays, the rays still to come at the rate
  // measured so far count as if already run: what they would cost at tier 0.
  void addPacketTime(bool f32, std::chrono::steady_clock::duration spent) const {
    const auto ns = static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(spent).count());
    const uint64_t total = packetTier0Ns_[f32].fetch_add(kPacketSample * ns, std::memory_order_relaxed) + kPacketSample * ns;
    const uint64_t calls = packetTier0Calls_[f32].fetch_add(kPacketSample, std::memory_order_relaxed) + kPacketSample;
    const uint64_t budget = packetBudgetNs_[f32].load(std::memory_order_relaxed);
    const int width = f32 ? target_.widths.f32 : target_.widths.f64;
    const uint64_t expected = width > 0 ? opt_.expectedPacketRays / uint64_t(width) : 0;
    const double ahead = expected > calls ? double(total) / double(calls) * double(expected - calls) : 0.0;
    if (total >= budget || ahead >= double(budget))
      const_cast<JitBackend *>(this)->tierUp(kPhiPacket, f32);
  }

  // The optimized build of e's group, on a thread of its own: it replaces
  // the tier-0 code when it is ready (the slots are atomic, and tier-0 code
  // stays valid for calls in flight). Before the threshold a caller has
  // spent only milliseconds in tier-0 code, and a short run (one query, a
  // REPL session, a short render) never waits for an -O3 build it would not
  // use.
  void tierUp(Entry e, bool f32) {
    const unsigned group = groupOf(e);
    std::lock_guard<std::mutex> tiers(tierMutex_);
    if (group == groupOf(kPhiPacket))
      packetsTier0_[f32].store(false, std::memory_order_relaxed);
    if (tieredUp_[f32] & group)
      return;
    tieredUp_[f32] |= group;
    tierUps_.emplace_back([this, group, f32] {
      if (Error err = build(group, f32, opt_.optLevel, "csgc_jit"))
        consumeError(std::move(err)); // tier 0 keeps answering
      ++tierUpsDone_;
    });
  }

public:
  // Groups tiering up (their optimized builds started), and tiered up
  // (their builds finished, or failed).
  int tierUpsStarted() const {
    std::lock_guard<std::mutex> tiers(tierMutex_);
    return static_cast<int>(tierUps_.size());
  }
  int tierUpsDone() const { return tierUpsDone_.load(); }
  // Entry points the interpreter answers for (their compile failed).
  int fallbacks() const { return fallbacks_.load(); }

private:

  // Compiles the entries of `group` at optLevel (IR passes and code
  // generation), adds the object to the JIT and points their slots at it.
  Error build(unsigned group, bool f32, int optLevel, const std::string &thunkPrefix) {
    const auto start = std::chrono::steady_clock::now();
    // A target machine per compile: groups may compile on two threads.
    auto tm = jtmb_.createTargetMachine();
    if (!tm)
      return tm.takeError();
    (*tm)->setOptLevel(codegenLevel(optLevel));
    auto context = makeContext();
    if (Error err = prepareTables(f32))
      return err;
    CodegenOptions cg = codegenOptions(target_, opt_, kPrefix);
    cg.jitThunks = true;
    if (f32) // (the module is of one precision: only its tables, which prepareTables built)
      cg.tablesF32 = &tablesF32_;
    else
      cg.tablesF64 = &tablesF64_;
    cg.externalTables = true;
    // Tier-0 code calls csgc's own compiled table walks (no compile cost);
    // optimized code compiles them from the bitcode, specialized to the
    // scene's tables and the CPU (measured 1.3-1.5x faster).
    cg.hostKernels = optLevel == 0;
    cg.thunkPrefix = thunkPrefix;
    cg.f32 = f32;
    cg.f64 = !f32;
    cg.entries = group;
    auto m = compileModule(*context, *scene_, cg, target_, **tm, optLevel);
    if (!m)
      return m.takeError();
    auto object = orc::SimpleCompiler(**tm)(**m);
    if (!object)
      return object.takeError();
    if (Error err = jit_->addObjectFile(std::move(*object)))
      return err;
    for (int i = 0; i < kEntryCount; ++i) {
      if (!((group >> i) & 1u))
        continue;
      std::string symbol = thunkPrefix + "_" + kEntryNames[i] + (f32 ? "_f32" : "_f64");
      auto addr = jit_->lookup(symbol);
      if (!addr)
        return addr.takeError();
      slots_[f32][i].store(addr->toPtr<void *>(), std::memory_order_release);
    }
    if (opt_.tiered && group == groupOf(kPhiPacket) && optLevel == 0 && opt_.optLevel > 0) {
      const auto took = std::chrono::steady_clock::now() - start;
      packetBudgetNs_[f32].store(kTierUpPacketFactor *
                                     static_cast<uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(took).count()),
                                 std::memory_order_relaxed);
      packetsTier0_[f32].store(true, std::memory_order_relaxed);
    }
    return Error::success();
  }

  void *fallback(Entry e, bool f32) const {
    std::call_once(interpOnce_, [&] {
      interp_ = makeInterpreterBackend(*scene_, target_.widths.f64, target_.widths.f32);
      fallbackSelf_.store(interp_->table().self);
    });
    const csgc_scene &t = interp_->table();
    void *fns[2][kEntryCount] = {
        {(void *)t.phi_f64, (void *)t.hit_f64, (void *)t.crossings_f64, (void *)t.phi_packet_f64,
         (void *)t.hit_packet_f64},
        {(void *)t.phi_f32, (void *)t.hit_f32, (void *)t.crossings_f32, (void *)t.phi_packet_f32,
         (void *)t.hit_packet_f32}};
    return fns[f32][e];
  }

  // Trampolines: the generated thunks ignore `self`, the interpreter's
  // functions need theirs.
  template <Entry E, bool F32, class R, class... A> static R trampoline(const void *self, A... args) {
    auto *b = static_cast<const JitBackend *>(self);
    auto fn = reinterpret_cast<R (*)(const void *, A...)>(b->entry(E, F32));
    if constexpr (E >= kPhiPacket) {
      if (b->samplePacketCall(F32)) {
        const auto start = std::chrono::steady_clock::now();
        fn(b->fallbackSelf_.load(std::memory_order_relaxed), args...);
        b->addPacketTime(F32, std::chrono::steady_clock::now() - start);
        return;
      }
    }
    return fn(b->fallbackSelf_.load(std::memory_order_relaxed), args...);
  }

  void fillTable() {
    csgc_scene &s = table_;
    s.self = this;
    s.leaf_count = static_cast<int32_t>(scene_->leaves.size());
    s.max_crossings = scene_->maxCrossings();
    s.packet_width_f64 = target_.widths.f64;
    s.packet_width_f32 = target_.widths.f32;
    for (int i = 0; i < 3; ++i) {
      s.bounds_lo[i] = static_cast<double>(scene_->bounds.lo[i]);
      s.bounds_hi[i] = static_cast<double>(scene_->bounds.hi[i]);
    }
    s.extent = static_cast<double>(scene_->extent);
    s.phi_f64 = trampoline<kPhi, false, double, const double *, const double *, double>;
    s.hit_f64 = trampoline<kHit, false, int32_t, const double *, const double *, double, csgc_hit_f64 *>;
    s.crossings_f64 = trampoline<kCrossings, false, int32_t, const double *, const double *, double,
                                 csgc_crossing_f64 *, int32_t>;
    s.phi_packet_f64 = trampoline<kPhiPacket, false, void, const double *, double, double *>;
    s.hit_packet_f64 = trampoline<kHitPacket, false, void, const double *, double, double *, int32_t *>;
    s.phi_f32 = trampoline<kPhi, true, float, const float *, const float *, float>;
    s.hit_f32 = trampoline<kHit, true, int32_t, const float *, const float *, float, csgc_hit_f32 *>;
    s.crossings_f32 = trampoline<kCrossings, true, int32_t, const float *, const float *, float,
                                 csgc_crossing_f32 *, int32_t>;
    s.phi_packet_f32 = trampoline<kPhiPacket, true, void, const float *, float, float *>;
    s.hit_packet_f32 = trampoline<kHitPacket, true, void, const float *, float, float *, int32_t *>;
  }

  // The scene's tables in each precision (tables.h), built before its first
  // module and shared by all of them: their large arrays stay here, in this
  // program's memory, and the modules name them (CodegenOptions::
  // externalTables), so that neither LLVM nor the linker copies them per
  // module.
  Error prepareTables(bool f32) {
    std::lock_guard<std::mutex> lock(tablesMutex_);
    if (tablesReady_[f32])
      return Error::success();
    orc::SymbolMap arrays;
    auto define = [&](const auto &tables) {
      for (size_t i = 0; i < tables.size(); ++i) {
        if (!tables[i])
          continue;
        const auto &t = *tables[i];
        auto add = [&](const void *p, size_t n, const char *field) {
          if (n > 0) // (as the code generator: no symbol for an empty array)
            arrays[jit_->mangleAndIntern(tableSymbol(kPrefix, i, f32, field))] = {orc::ExecutorAddr::fromPtr(p),
                                                                                JITSymbolFlags::Exported};
        };
        add(t.nodes.data(), t.nodes.size(), ".nodes");
        if (t.kind == kernels::kTableSpheres)
          add(t.spheres.data(), t.spheres.size(), ".items");
        else
          add(t.polys.data(), t.polys.size(), ".items");
        add(t.parts.data(), t.parts.size(), ".parts");
        add(t.axes.data(), t.axes.size(), ".axes");
        add(t.maps.data(), t.maps.size(), ".maps");
      }
    };
    if (f32) {
      tablesF32_ = buildTables<float>(*scene_);
      define(tablesF32_);
    } else {
      tablesF64_ = buildTables<double>(*scene_);
      define(tablesF64_);
    }
    if (!arrays.empty())
      if (Error err = jit_->getMainJITDylib().define(orc::absoluteSymbols(std::move(arrays))))
        return err;
    tablesReady_[f32] = true;
    return Error::success();
  }

  static constexpr const char *kPrefix = "csgc_scene"; // the generated functions' names
  std::shared_ptr<const ir::Scene> scene_;
  std::mutex tablesMutex_;
  bool tablesReady_[2] = {false, false};
  SceneTables<double> tablesF64_;
  SceneTables<float> tablesF32_;
  JitOptions opt_;
  TargetChoice target_;
  orc::JITTargetMachineBuilder jtmb_;
  std::unique_ptr<orc::LLJIT> jit_;
  csgc_scene table_{};
  std::mutex mutex_[2][2]; // per precision and group (scalar, packets)
  std::thread ahead_;      // JitOptions::packetsAhead
  // JitOptions::tiered: calls per scalar entry; per precision, whether its
  // packets run tier-0 code, the time they ran it and the time their
  // optimized build is expected to take; the groups tiered up, their builds.
  static constexpr uint32_t kTierUpCalls = 100000;
  static constexpr uint64_t kTierUpPacketFactor = 6;
  static constexpr uint32_t kPacketSample = 64;
  mutable std::atomic<uint32_t> calls_[2][kEntryCount] = {};
  std::atomic<bool> packetsTier0_[2] = {};
  mutable std::atomic<uint64_t> packetTier0Ns_[2] = {};
  mutable std::atomic<uint64_t> packetTier0Calls_[2] = {}; // the calls that time stands for
  std::atomic<uint64_t> packetBudgetNs_[2] = {};
  mutable std::mutex tierMutex_;
  unsigned tieredUp_[2] = {0, 0};
  std::vector<std::thread> tierUps_;
  std::atomic<int> tierUpsDone_{0};
  mutable std::atomic<int> fallbacks_{0};
  mutable std::atomic<void *> slots_[2][kEntryCount] = {};
  mutable std::once_flag interpOnce_;
  mutable std::unique_ptr<Backend> interp_;
  mutable std::atomic<const void *> fallbackSelf_{nullptr}; // the interpreter's, once it serves
};

} // namespace

int tierUpsStarted(const Backend &backend) {
  auto *jit = dynamic_cast<const JitBackend *>(&backend);
  return jit ? jit->tierUpsStarted() : 0;
}

int tierUpsDone(const Backend &backend) {
  auto *jit = dynamic_cast<const JitBackend *>(&backend);
  return jit ? jit->tierUpsDone() : 0;
}

int fallbacksUsed(const Backend &backend) {
  auto *jit = dynamic_cast<const JitBackend *>(&backend);
  return jit ? jit->fallbacks() : 0;
}

namespace {

Expected<std::unique_ptr<Backend>> compileSceneImpl(std::shared_ptr<const ir::Scene> scene, const JitOptions &opt) {
  auto t = chooseTarget(opt, true);
  if (!t)
    return t.takeError();
  auto backend = std::make_unique<JitBackend>(std::move(scene), opt, *t);
  if (Error e = backend->start())
    return e;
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
  c.context = makeContext();
  CodegenOptions cg = codegenOptions(c.target, opt, prefix);
  cg.f32 = f32;
  cg.f64 = f64;
  auto m = compileModule(*c.context, scene, cg, c.target, *c.tm, opt.optLevel);
  if (!m)
    return m.takeError();
  c.module = std::move(*m);
  return c;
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

std::unique_ptr<Backend> compileScene(std::shared_ptr<const ir::Scene> scene, const JitOptions &opt,
                                      std::string *error) {
  auto backend = compileSceneImpl(std::move(scene), opt);
  if (!backend) {
    fail(error, message(backend.takeError()));
    return nullptr;
  }
  return std::move(*backend);
}

std::unique_ptr<Backend> compileScene(const ir::Scene &scene, const JitOptions &opt, std::string *error) {
  return compileScene(std::make_shared<const ir::Scene>(scene), opt, error);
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
