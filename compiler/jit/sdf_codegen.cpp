// sdf_codegen.cpp: the point-distance function as LLVM IR, and its JIT.
//
// Emitted with IRBuilder in exactly the operation order of SdfEvaluator
// (compiler/interp/sdf.cpp), so with FMA off the JIT's answers equal the
// evaluator's bit for bit; tests hold them to that.
#include "compiler/jit/sdf.h"
#include "compiler/jit/llvm_support.h"

#include "compiler/interp/sdf.h"
#include "runtime/kernels/kernels.h"

#include <llvm/ExecutionEngine/Orc/JITTargetMachineBuilder.h>
#include <llvm/ExecutionEngine/Orc/LLJIT.h>
#include <llvm/ExecutionEngine/Orc/ThreadSafeModule.h>
#include <llvm/IR/IRBuilder.h>
#include <llvm/IR/Intrinsics.h>
#include <llvm/IR/LLVMContext.h>
#include <llvm/IR/Module.h>
#include <llvm/IR/Verifier.h>
#include <llvm/Support/TargetSelect.h>
#include <llvm/Support/raw_ostream.h>
#include <llvm/Target/TargetMachine.h>
#include <llvm/Target/TargetOptions.h>

#include <cmath>
#include <mutex>

namespace csgc::jit {
namespace {

using namespace llvm;

constexpr const char *kSdfF64 = "csgc_sdf_f64";
constexpr const char *kSdfF32 = "csgc_sdf_f32";

Error failure(const Twine &message) { return make_error<StringError>(message, inconvertibleErrorCode()); }

// One function body: values of the point's coordinates flow through the
// unrolled tree.
class SdfEmitter {
public:
  SdfEmitter(IRBuilder<> &b, const ir::Scene &scene, bool f32) : b_(b), scene_(scene), f32_(f32) {
    type_ = f32 ? b.getFloatTy() : b.getDoubleTy();
  }

  Value *emit(Value *ptr) {
    for (int i = 0; i < 3; ++i)
      p_[i] = b_.CreateLoad(type_, b_.CreateConstInBoundsGEP1_64(type_, ptr, i), "p" + std::to_string(i));
    return scene_.root < 0 ? inf() : node(scene_.root, p_);
  }

private:
  // Parameters narrowed straight from extended precision, as the evaluator's
  // static_cast<T> does (no double rounding through double for f32).
  Value *c(ir::Real v) {
    if (f32_)
      return ConstantFP::get(b_.getContext(), APFloat(static_cast<float>(v)));
    return ConstantFP::get(b_.getContext(), APFloat(static_cast<double>(v)));
  }
  Value *inf() { return ConstantFP::getInfinity(type_, false); }
  Value *ninf() { return ConstantFP::getInfinity(type_, true); }
  // a > b ? a : b and a < b ? a : b, as the kernels write them.
  Value *max(Value *a, Value *x) { return b_.CreateSelect(b_.CreateFCmpOGT(a, x), a, x); }
  Value *min(Value *a, Value *x) { return b_.CreateSelect(b_.CreateFCmpOLT(a, x), a, x); }
  Value *sqrt(Value *x) { return b_.CreateUnaryIntrinsic(Intrinsic::sqrt, x); }
  Value *mul(Value *a, Value *x) { return b_.CreateFMul(a, x); }
  Value *add(Value *a, Value *x) { return b_.CreateFAdd(a, x); }
  Value *sub(Value *a, Value *x) { return b_.CreateFSub(a, x); }
  Value *dot3(Value *a0, Value *a1, Value *a2, Value *x0, Value *x1, Value *x2) {
    return add(add(mul(a0, x0), mul(a1, x1)), mul(a2, x2));
  }

  Value *part(const ir::Part &pt, Value *const x[3]) {
    switch (pt.kind) {
    case ir::PartKind::HalfSpace:
      return sub(dot3(c(pt.a[0]), c(pt.a[1]), c(pt.a[2]), x[0], x[1], x[2]), c(pt.s));
    case ir::PartKind::Sphere: {
      Value *f0 = sub(x[0], c(pt.a[0])), *f1 = sub(x[1], c(pt.a[1])), *f2 = sub(x[2], c(pt.a[2]));
      return sub(sqrt(dot3(f0, f1, f2, f0, f1, f2)), c(pt.s));
    }
    case ir::PartKind::InfiniteCylinder:
    case ir::PartKind::Cone: {
      Value *f0 = sub(x[0], c(pt.a[0])), *f1 = sub(x[1], c(pt.a[1])), *f2 = sub(x[2], c(pt.a[2]));
      Value *u0 = c(pt.b[0]), *u1 = c(pt.b[1]), *u2 = c(pt.b[2]);
      Value *h = dot3(f0, f1, f2, u0, u1, u2);
      Value *g0 = sub(f0, mul(h, u0)), *g1 = sub(f1, mul(h, u1)), *g2 = sub(f2, mul(h, u2));
      Value *rho = sqrt(dot3(g0, g1, g2, g0, g1, g2));
      if (pt.kind == ir::PartKind::InfiniteCylinder)
        return sub(rho, c(pt.s));
      Value *cosA = c(pt.s), *sinA = c(kernels::coneSin(pt.s));
      Value *along = add(mul(rho, sinA), mul(h, cosA));
      Value *apex = sqrt(dot3(f0, f1, f2, f0, f1, f2));
      Value *side = sub(mul(rho, cosA), mul(h, sinA));
      Value *behind = b_.CreateFCmpOLT(along, ConstantFP::get(type_, 0.0));
      return b_.CreateSelect(behind, apex, side);
    }
    }
    return inf();
  }

  Value *leaf(const ir::Leaf &l, Value *const p[3]) {
    Value *q[3] = {p[0], p[1], p[2]};
    if (l.mapped) {
      const ir::Affine &m = l.leafFromWorld;
      for (int i = 0; i < 3; ++i)
        q[i] = add(dot3(c(m[i][0]), c(m[i][1]), c(m[i][2]), p[0], p[1], p[2]), c(m[i][3]));
    }
    Value *f = ninf();
    for (const ir::Part &pt : l.parts)
      f = max(f, part(pt, q));
    if (l.mapped)
      f = mul(f, c(1 / largestStretch(l.leafFromWorld)));
    return f;
  }

  Value *node(int index, Value *const p[3]) {
    const ir::Node &n = scene_.nodes[index];
    switch (n.kind) {
    case ir::NodeKind::Empty: return inf();
    case ir::NodeKind::Leaf: return leaf(scene_.leaves[n.leaf], p);
    case ir::NodeKind::Union: {
      Value *f = inf();
      for (int child : n.children)
        f = min(f, node(child, p));
      return f;
    }
    case ir::NodeKind::Intersection: {
      if (n.children.empty())
        return inf();
      Value *f = ninf();
      for (int child : n.children)
        f = max(f, node(child, p));
      return f;
    }
    case ir::NodeKind::Difference: {
      if (n.children.empty())
        return inf();
      Value *f = node(n.children[0], p);
      for (size_t k = 1; k < n.children.size(); ++k)
        f = max(f, b_.CreateFNeg(node(n.children[k], p)));
      return f;
    }
    }
    return inf();
  }

  IRBuilder<> &b_;
  const ir::Scene &scene_;
  bool f32_;
  Type *type_ = nullptr;
  Value *p_[3] = {nullptr, nullptr, nullptr};
};

std::unique_ptr<Module> buildSdfModule(LLVMContext &context, const ir::Scene &scene, bool fma) {
  auto m = std::make_unique<Module>("csgc_sdf", context);
  IRBuilder<> b(context);
  if (fma) { // contraction of our own a*b+c, and nothing else of fast-math
    FastMathFlags flags;
    flags.setAllowContract(true);
    b.setFastMathFlags(flags);
  }
  for (bool f32 : {false, true}) {
    Type *t = f32 ? b.getFloatTy() : b.getDoubleTy();
    FunctionType *ft = FunctionType::get(t, {b.getPtrTy()}, false);
    Function *f = Function::Create(ft, Function::ExternalLinkage, f32 ? kSdfF32 : kSdfF64, *m);
    f->addParamAttr(0, Attribute::NoAlias);
    f->addParamAttr(0, Attribute::ReadOnly);
    f->addFnAttr(Attribute::NoUnwind);
    b.SetInsertPoint(BasicBlock::Create(context, "entry", f));
    SdfEmitter e(b, scene, f32);
    b.CreateRet(e.emit(f->getArg(0)));
  }
  return m;
}

Expected<orc::JITTargetMachineBuilder> targetBuilder(const JitOptions &opt) {
  static std::once_flag once;
  std::call_once(once, [] {
    InitializeNativeTarget();
    InitializeNativeTargetAsmPrinter();
  });
  if (!opt.triple.empty())
    return failure("the sdf jit runs only for the host (no triple)");
  auto jtmb = orc::JITTargetMachineBuilder::detectHost();
  if (!jtmb)
    return jtmb.takeError();
  if (!opt.cpu.empty() && opt.cpu != "native") {
    jtmb->setCPU(opt.cpu);
    jtmb->getFeatures() = SubtargetFeatures();
  }
  jtmb->setOptions(targetOptions(opt.fma));
  jtmb->setCodeGenOptLevel(codegenLevel(opt.optLevel));
  return std::move(*jtmb);
}

// The optimized module and the target it was made for.
Expected<std::unique_ptr<Module>> optimizedModule(LLVMContext &context, const ir::Scene &scene,
                                                  const JitOptions &opt, orc::JITTargetMachineBuilder &jtmb) {
  auto tm = jtmb.createTargetMachine();
  if (!tm)
    return tm.takeError();
  std::unique_ptr<Module> m = buildSdfModule(context, scene, opt.fma);
  m->setTargetTriple((*tm)->getTargetTriple().str());
  m->setDataLayout((*tm)->createDataLayout());
  std::string cpu = (*tm)->getTargetCPU().str(), features = (*tm)->getTargetFeatureString().str();
  for (Function &f : *m) {
    if (f.isDeclaration())
      continue;
    f.addFnAttr("target-cpu", cpu);
    if (!features.empty())
      f.addFnAttr("target-features", features);
  }
  std::string verifyText;
  raw_string_ostream vs(verifyText);
  if (verifyModule(*m, &vs))
    return failure("internal compiler error: invalid sdf module: " + vs.str());
  optimizeModule(*m, **tm, opt.optLevel);
  return m;
}

class JitSdf final : public SdfProgram {
public:
  std::unique_ptr<orc::LLJIT> jit;
};

Expected<std::unique_ptr<SdfProgram>> compileSdfImpl(const ir::Scene &scene, const JitOptions &opt) {
  auto jtmb = targetBuilder(opt);
  if (!jtmb)
    return jtmb.takeError();
  auto context = makeContext();
  auto m = optimizedModule(*context, scene, opt, *jtmb);
  if (!m)
    return m.takeError();
  auto jit = orc::LLJITBuilder().setJITTargetMachineBuilder(std::move(*jtmb)).create();
  if (!jit)
    return jit.takeError();
  auto program = std::make_unique<JitSdf>();
  program->jit = std::move(*jit);
  if (Error e = program->jit->addIRModule(orc::ThreadSafeModule(std::move(*m), std::move(context))))
    return e;
  auto f64 = program->jit->lookup(kSdfF64);
  if (!f64)
    return f64.takeError();
  auto f32 = program->jit->lookup(kSdfF32);
  if (!f32)
    return f32.takeError();
  program->f64 = f64->toPtr<SdfF64>();
  program->f32 = f32->toPtr<SdfF32>();
  return std::unique_ptr<SdfProgram>(std::move(program));
}

} // namespace

std::unique_ptr<SdfProgram> compileSdf(const ir::Scene &scene, const JitOptions &opt, std::string *error) {
  auto p = compileSdfImpl(scene, opt);
  if (!p) {
    if (error)
      *error = toString(p.takeError());
    return nullptr;
  }
  return std::move(*p);
}

std::string emitSdfLlvmIr(const ir::Scene &scene, const JitOptions &opt, std::string *error) {
  auto jtmb = targetBuilder(opt);
  if (!jtmb) {
    if (error)
      *error = toString(jtmb.takeError());
    return {};
  }
  auto context = makeContext();
  auto m = optimizedModule(*context, scene, opt, *jtmb);
  if (!m) {
    if (error)
      *error = toString(m.takeError());
    return {};
  }
  std::string text;
  raw_string_ostream os(text);
  (*m)->print(os, nullptr);
  return os.str();
}

} // namespace csgc::jit
