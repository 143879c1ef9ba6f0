// codegen.cpp: the scene IR as LLVM IR calling the shared kernels.
//
// Per precision the module gets one evaluation function (the scene's span
// list for a ray, children first, booleans on fixed-size stack arrays), one
// normal function (a switch over the winning tag's part) and the entry
// points built on them. Every scene parameter is a constant operand of a
// kernel call, so after always-inlining the optimizer specializes the
// kernels to the scene. Only `contract` is ever set as a fast-math flag
// (with the FMA option): slabs and half-spaces rely on IEEE infinities.
#include "compiler/jit/codegen.h"
#include "compiler/jit/host_kernels.h"
#include "compiler/jit/tables.h"
#include "runtime/kernels/kernels.h"

#include <llvm/Bitcode/BitcodeReader.h>
#include <llvm/IR/CFG.h>
#include <llvm/IR/Constants.h>
#include <llvm/IR/IRBuilder.h>
#include <llvm/IR/InlineAsm.h>
#include <llvm/IR/Verifier.h>
#include <llvm/Support/MemoryBuffer.h>
#include <llvm/Support/raw_ostream.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <cfloat>
#include <limits>
#include <optional>
#include <unordered_set>

namespace csgc::embedded {
extern const unsigned char kKernelsBitcode_off[];
extern const std::size_t kKernelsBitcode_offSize;
extern const unsigned char kKernelsBitcode_fast[];
extern const std::size_t kKernelsBitcode_fastSize;
} // namespace csgc::embedded

namespace csgc::jit {
namespace {

using namespace llvm;

Error internalError(const Twine &what) {
  return make_error<StringError>("internal compiler error: " + what, inconvertibleErrorCode());
}

struct Kernels {
  Function *halfSpace, *halfSpaceFrom, *sphere, *cone, *cylinder;
  Function *halfSpaceNormal, *sphereNormal, *coneNormal, *cylinderNormal;
  Function *convexBegin, *convexAdd, *convexEnd;
  Function *unite, *intersect, *subtract;
  Function *firstCrossing, *crossingList, *pastCrossing;
  // The table walks by kernels::TableKind; the packets' for this
  // precision's packet width.
  static constexpr int kTableKinds = 3;
  Function *tableUnion[kTableKinds], *tableFirst[kTableKinds], *tableCrossings[kTableKinds];
  Function *tablePacket[kTableKinds];
  Function *tableNormal, *windowedFirst;
  Function *packetLeaf, *packetUnite, *packetIntersect, *packetSubtract, *packetFirst; // the same
};

// The most stack one generated function may take for its span buffers
// (static allocas): well inside the 4 MiB of a TBB worker's stack. A scene
// that needs more (a table union of many thousand children) is refused and
// the tools use the interpreter.
constexpr uint64_t kMaxFrameBytes = 1u << 20;

// Rounds a folded parameter to the engine's precision the way the
// interpreter does (one rounding, to nearest).
template <class T> double toT(ir::Real v) { return static_cast<double>(static_cast<T>(v)); }

// A box bound rounded outward (ir::roundDown, ir::roundUp), as a constant.
template <class T> double boundDown(ir::Real v) { return static_cast<double>(ir::roundDown<T>(v)); }
template <class T> double boundUp(ir::Real v) { return static_cast<double>(ir::roundUp<T>(v)); }

bool allInfinite(const ir::Box &b) {
  for (int i = 0; i < 3; ++i)
    if (!(std::isinf(b.lo[i]) && b.lo[i] < 0 && std::isinf(b.hi[i]) && b.hi[i] > 0))
      return false;
  return true;
}

bool sameBox(const ir::Box &a, const ir::Box &b) { return a.lo == b.lo && a.hi == b.hi; }

// The code of one precision (float or double) for one scene.
class PrecisionCodegen {
public:
  PrecisionCodegen(Module &m, const ir::Scene &scene, const CodegenOptions &opt, bool f32)
      : M(m), C(m.getContext()), S(scene), opt(opt), f32(f32), B(m.getContext()) {
    suffix = f32 ? "f32" : "f64";
    T = f32 ? Type::getFloatTy(C) : Type::getDoubleTy(C);
    i32 = Type::getInt32Ty(C);
    ptr = PointerType::get(C, 0);
    spanTy = StructType::get(C, {T, T, i32, i32});
    hitTy = StructType::get(C, {T, ArrayType::get(T, 3), i32});
    crossingTy = StructType::get(C, {T, ArrayType::get(T, 3), i32, i32});
    if (opt.fma) {
      FastMathFlags fmf;
      fmf.setAllowContract(true);
      B.setFastMathFlags(fmf);
    }
    width = f32 ? opt.packetF32 : opt.packetF64;
    capacity.assign(S.nodes.size(), 1);
    for (size_t i = 0; i < S.nodes.size(); ++i) {
      // A boolean's output must hold the sum of its inputs (kernels.h).
      int sum = 0;
      for (int c : S.nodes[i].children)
        sum += std::max(1, S.nodes[c].maxSpans);
      capacity[i] = std::max({1, S.nodes[i].maxSpans, sum});
    }
    tableOf.assign(S.nodes.size(), nullptr);
  }

  Error emit() {
    if (Error e = findKernels())
      return e;
    emitTables();
    auto want = [&](int i) { return (opt.entries >> i) & 1u; };
    const bool packets = want(3) || want(4);
    // With a union of kPacketTableMinItems or more as tables, the packet
    // entry points walk its tables (below that, its BVH in code: walked at
    // the root, emitPacketWalk; unrolled below): once for all lanes where it
    // is the scene (kernels::tablePacketFirst), else by
    // the scalar evaluation per lane. A scene that is one table union needs
    // no eval at all: its walks (kernels::tableFirst, tableCrossings,
    // tablePacketFirst) keep buffers that do not grow with the union.
    const bool rootTable = S.root >= 0 && tableOf[S.root];
    const bool needsEval = !rootTable && (want(0) || want(1) || want(2) || (packets && packetTables));
    // A small scene's packets fold every lane's spans at once (packetNode).
    packetLists = packets && !packetTables && (S.root < 0 || packetCapOf(S.root) > 0);
    // A root hierarchy's packets walk it for all lanes (emitPacketWalk).
    const bool packetWalk = packets && !packetLists && walksRootPacket();
    Function *eval = needsEval ? emitEval() : nullptr;
    Function *evalLane = packets && !packetTables && !packetLists && !packetWalk ? emitEvalLane() : nullptr;
    Function *prepare = evalLane || packetLists ? emitPreparePacket() : nullptr;
    Function *normal = want(1) || want(2) || want(4) ? emitNormal() : nullptr;
    packetFirstFn = packetLists ? emitPacketFirst(prepare) : packetWalk ? emitPacketWalk() : nullptr;
    Function *phi = want(0) ? emitPhi(eval) : nullptr;
    Function *hit = want(1) ? emitHit(eval, normal) : nullptr;
    Function *crossings = want(2) ? emitCrossings(eval, normal) : nullptr;
    Function *phiPacket = want(3) ? emitPhiPacket(eval, prepare, evalLane) : nullptr;
    Function *hitPacket = want(4) ? emitHitPacket(eval, prepare, evalLane, normal) : nullptr;
    Function *entries[] = {phi, hit, crossings, phiPacket, hitPacket};
    if (frameTooLarge) // a limit of the generated code, not a fault
      return make_error<StringError>("the scene's span buffers need " + Twine(frameTooLarge >> 10) +
                                         " KiB of stack in one function, more than the " +
                                         Twine(kMaxFrameBytes >> 10) + " KiB generated code may use",
                                     inconvertibleErrorCode());
    if (opt.jitThunks) {
      // Only the thunks are looked up; the entries stay internal so that
      // modules compiled for different entry points never clash.
      for (int i = 0; i < 5; ++i) {
        if (!entries[i])
          continue;
        entries[i]->setLinkage(GlobalValue::InternalLinkage);
        if (want(i))
          emitThunk(entries[i]);
      }
    }
    return Error::success();
  }

private:
  Module &M;
  LLVMContext &C;
  const ir::Scene &S;
  const CodegenOptions &opt;
  bool f32;
  IRBuilder<> B;
  std::string suffix;
  Type *T;
  IntegerType *i32;
  PointerType *ptr;
  StructType *spanTy, *hitTy, *crossingTy;
  int width;
  Kernels k{};
  std::vector<int> capacity; // spans each node's output buffer holds
  // Per node: the constant TableUnion of a union emitted as tables (else null).
  std::vector<GlobalVariable *> tableOf;
  bool packetTables = false; // some table union has kPacketTableMinItems children or more
  bool packetLists = false;  // the packets' booleans run on all lanes at once (packetNode)
  // Then, or where the packets walk the root hierarchy: every lane's first
  // crossing (emitPacketFirst, emitPacketWalk).
  Function *packetFirstFn = nullptr;
  // A table union below the root: phi and hit evaluate in windows
  // (kernels::windowedFirst) of the span of the root's spine leaf, or of the
  // root's box where there is none (the interpreter's firstCrossing).
  GlobalVariable *rootBox = nullptr;
  int spineLeaf = -1;
  struct TableInfo {
    int kind = 0, firstPart = 0, partCount = 0;
    uint64_t scratchBytes = 0, firstScratchBytes = 0; // tableUnion's, tableFirst's
  };
  std::vector<TableInfo> tableInfo; // by node, where tableOf is set
  uint64_t frameBytes = 0, frameTooLarge = 0; // of the function being emitted
  uint64_t evalFrameBytes = 0;                 // eval's, once emitted
  uint64_t itemFrameBytes = 0;                 // the largest outlined item's (outlinedItem)
  // In the scalar walk's loop: the line it reads (o, d, 1/d), which its
  // outlined items take.
  Value *walkLine = nullptr;

  // The function being emitted.
  Function *F = nullptr;
  Value *scratchT0 = nullptr, *scratchT1 = nullptr;

  std::string name(const std::string &entry) const { return opt.prefix + "_" + entry + "_" + suffix; }

  Error findKernels() {
    auto get = [&](const char *base, Function *&out) -> Error {
      std::string n = std::string("csgc_k_") + base + "_" + suffix;
      out = M.getFunction(n);
      // (With hostKernels the table walks are declarations: ORC resolves them.)
      if (!out || (out->isDeclaration() && !opt.hostKernels))
        return internalError("kernel bitcode lacks " + n);
      return Error::success();
    };
    std::pair<const char *, Function **> all[] = {
        {"halfspace", &k.halfSpace},
        {"halfspace_from", &k.halfSpaceFrom},
        {"sphere", &k.sphere},
        {"cone", &k.cone},
        {"cylinder", &k.cylinder},
        {"halfspace_normal", &k.halfSpaceNormal},
        {"sphere_normal", &k.sphereNormal},
        {"cone_normal", &k.coneNormal},
        {"cylinder_normal", &k.cylinderNormal},
        {"convex_begin", &k.convexBegin},
        {"convex_add", &k.convexAdd},
        {"convex_end", &k.convexEnd},
        {"union", &k.unite},
        {"intersection", &k.intersect},
        {"difference", &k.subtract},
        {"first_crossing", &k.firstCrossing},
        {"crossing_list", &k.crossingList},
        {"past_crossing", &k.pastCrossing},
        {"table_normal", &k.tableNormal},
        {"windowed_first", &k.windowedFirst},
    };
    for (auto &[base, slot] : all)
      if (Error e = get(base, *slot))
        return e;
    const std::string w = "_w" + std::to_string(width);
    std::vector<std::pair<std::string, Function **>> packet = {
        {"packet_leaf", &k.packetLeaf},
        {"packet_union", &k.packetUnite},
        {"packet_intersection", &k.packetIntersect},
        {"packet_difference", &k.packetSubtract},
        {"packet_first", &k.packetFirst},
    };
    static_assert(kernels::kTableSpheres == 0 && kernels::kTablePolys == 1 && kernels::kTableMixed == 2);
    const char *kinds[Kernels::kTableKinds] = {"spheres", "polys", "mixed"};
    for (int i = 0; i < Kernels::kTableKinds; ++i) {
      const std::string kind = kinds[i];
      if (Error e = get(("table_" + kind).c_str(), k.tableUnion[i]))
        return e;
      if (Error e = get(("table_first_" + kind).c_str(), k.tableFirst[i]))
        return e;
      if (Error e = get(("table_crossings_" + kind).c_str(), k.tableCrossings[i]))
        return e;
      packet.push_back({"table_packet_" + kind, &k.tablePacket[i]});
    }
    for (auto &[base, slot] : packet)
      if (Error e = get((base + w).c_str(), *slot))
        return e;
    return Error::success();
  }

  Value *real(ir::Real v) { return ConstantFP::get(T, f32 ? toT<float>(v) : toT<double>(v)); }
  Value *lit(double v) { return ConstantFP::get(T, v); }
  Value *int32(int v) { return ConstantInt::get(i32, v, true); }
  Value *extent() { return real(S.extent); }

  Function *begin(const std::string &fname, Type *ret, std::vector<Type *> params, bool internal) {
    auto *fty = FunctionType::get(ret, params, false);
    F = Function::Create(fty, internal ? GlobalValue::InternalLinkage : GlobalValue::ExternalLinkage,
                         fname, M);
    F->addFnAttr(Attribute::NoUnwind);
    B.SetInsertPoint(BasicBlock::Create(C, "entry", F));
    // Functions emitted after eval may call it: its frame counts with theirs.
    frameBytes = evalFrameBytes;
    return F;
  }

  // Stack arrays live in the entry block, so they are static allocas.
  Value *stackArray(Type *ty, int count, const Twine &label) {
    frameBytes += M.getDataLayout().getTypeAllocSize(ty) * static_cast<uint64_t>(count);
    if (frameBytes > kMaxFrameBytes)
      frameTooLarge = std::max(frameTooLarge, frameBytes);
    IRBuilder<> entry(&F->getEntryBlock(), F->getEntryBlock().begin());
    return entry.CreateAlloca(ArrayType::get(ty, count), nullptr, label);
  }

  Value *elem(Value *base, Type *ty, Value *index) { return B.CreateInBoundsGEP(ty, base, {index}); }
  Value *elem(Value *base, Type *ty, int index) { return elem(base, ty, int32(index)); }
  Value *load(Value *base, int index) { return B.CreateLoad(T, elem(base, T, index)); }
  void store(Value *v, Value *base, int index) { B.CreateStore(v, elem(base, T, index)); }

  // y = M[:, 0..2] x (+ M[:, 3] for points), into a fresh [3 x T].
  Value *mapVector(const ir::Affine &m, Value *x, bool point, const Twine &label) {
    Value *out = stackArray(T, 3, label);
    Value *xs[3] = {load(x, 0), load(x, 1), load(x, 2)};
    for (int i = 0; i < 3; ++i) {
      Value *v = B.CreateFMul(real(m[i][0]), xs[0]);
      v = B.CreateFAdd(v, B.CreateFMul(real(m[i][1]), xs[1]));
      v = B.CreateFAdd(v, B.CreateFMul(real(m[i][2]), xs[2]));
      if (point)
        v = B.CreateFAdd(v, real(m[i][3]));
      store(v, out, i);
    }
    return out;
  }

  // Emits `body(i)` for i in [0, count); returns the loop's latch branch.
  BranchInst *loop(Value *count, const std::function<void(Value *)> &body) {
    BasicBlock *pre = B.GetInsertBlock();
    BasicBlock *head = BasicBlock::Create(C, "loop", F);
    BasicBlock *exit = BasicBlock::Create(C, "loop.end", F);
    B.CreateCondBr(B.CreateICmpSGT(count, int32(0)), head, exit);
    B.SetInsertPoint(head);
    PHINode *i = B.CreatePHI(i32, 2, "i");
    i->addIncoming(int32(0), pre);
    body(i);
    Value *next = B.CreateAdd(i, int32(1));
    i->addIncoming(next, B.GetInsertBlock());
    BranchInst *latch = B.CreateCondBr(B.CreateICmpSLT(next, count), head, exit);
    B.SetInsertPoint(exit);
    return latch;
  }

  // --- evaluation: leaves for all lanes, then each lane's booleans ----------
  //
  // The scalar entry points call eval(o, d, out), which walks the tree,
  // tests a node's box where it reaches it (with the reciprocal direction
  // computed once) and computes the leaves it reaches (lazily: an empty
  // intersection stops early). The packet entry points work in two steps:
  // 1. prepare_packet(): the packet's box tests, branch-free over the W
  //    lanes (a subtree that no lane enters is skipped), and the span of every
  //    convex leaf that a lane may reach, by a loop over the lanes that LLVM
  //    vectorizes (the kernels inline into if-convertible code);
  // 2. eval_lane(batch, lane, w, out), per lane: its span list, folding the
  //    leaf spans through the span-list kernels in the interpreter's order;
  //    its box tests are bit tests of step 1's masks.
  // Both steps walk the tree in node()'s order (prepareNode() mirrors it),
  // which numbers the tested boxes (slots) and the leaves.

  // The arrays of a batch: masks[slot] (bit `lane`), and per leaf and lane
  // (index leaf * w + lane) the leaf's span and its count (0 or 1).
  struct Batch {
    Value *masks = nullptr, *t0 = nullptr, *t1 = nullptr, *tag0 = nullptr, *tag1 = nullptr, *count = nullptr;
  };
  Batch batch;
  Value *laneIndex = nullptr, *batchWidth = nullptr;
  int nextSlot = 0, nextLeaf = 0;
  // The scalar form, eval(o, d, out), tests boxes and computes leaves where
  // node() reaches them instead (lazily: an empty intersection stops early).
  bool scalarEval = false;
  Value *rayO = nullptr, *rayD = nullptr;
  // eval's tmin and firstOnly: a root table union needs only the crossing
  // at or after tmin when firstOnly is 1 (phi, hit).
  Value *evalTmin = nullptr, *evalFirstOnly = nullptr;
  Value *evalWlo = nullptr, *evalWhi = nullptr; // the window a table below the root looks in
  Value *ray[3] = {}, *dir[3] = {}, *inv[3] = {};

  double boxLo(const ir::Box &box, int i) const {
    return f32 ? boundDown<float>(box.lo[i]) : boundDown<double>(box.lo[i]);
  }
  double boxHi(const ir::Box &box, int i) const {
    return f32 ? boundUp<float>(box.hi[i]) : boundUp<double>(box.hi[i]);
  }

  // Whether a non-empty box needs a test below `covered`, the box tested
  // above it: not when it is all of space or that same box.
  bool testsBvhBox(const ir::Box &box, const ir::Box *covered) const {
    return !(allInfinite(box) || (covered && sameBox(*covered, box)));
  }

  // Whether node() tests this node's box (given the box tested above it).
  bool testsBox(const ir::Node &n, const ir::Box *covered) const {
    if (n.kind == ir::NodeKind::Empty || n.bounds.empty())
      return false;
    return testsBvhBox(n.bounds, covered);
  }

  Value *missesBox(const ir::Box &box) {
    if (scalarEval)
      return B.CreateNot(boxHitMask(box, ray, dir, inv));
    Value *word = B.CreateLoad(i32, elem(batch.masks, i32, nextSlot++));
    Value *bit = B.CreateAnd(B.CreateLShr(word, laneIndex), int32(1));
    return B.CreateICmpEQ(bit, int32(0));
  }

  // Writes node `index`'s spans to dest and returns their count. `covered`
  // is the box an enclosing node already tested on this path.
  Value *node(int index, Value *dest, const ir::Box *covered) {
    const ir::Node &n = S.nodes[index];
    if (n.kind == ir::NodeKind::Empty || n.bounds.empty())
      return int32(0);
    if (!testsBox(n, covered))
      return nodeBody(n, dest, covered);
    // A line that misses the box meets nothing inside it: skip the subtree.
    BasicBlock *pre = B.GetInsertBlock();
    BasicBlock *inside = BasicBlock::Create(C, "box.hit", F);
    BasicBlock *join = BasicBlock::Create(C, "box.join", F);
    B.CreateCondBr(missesBox(n.bounds), join, inside);
    B.SetInsertPoint(inside);
    Value *count = nodeBody(n, dest, &n.bounds);
    BasicBlock *last = B.GetInsertBlock();
    B.CreateBr(join);
    B.SetInsertPoint(join);
    PHINode *phi = B.CreatePHI(i32, 2, "spans");
    phi->addIncoming(int32(0), pre);
    phi->addIncoming(count, last);
    return phi;
  }

  Value *nodeBody(const ir::Node &n, Value *dest, const ir::Box *covered) {
    switch (n.kind) {
    case ir::NodeKind::Leaf:
      return scalarEval ? leafSpan(S.leaves[n.leaf], rayO, rayD, dest) : leafFromBatch(dest);
    case ir::NodeKind::Union:
    case ir::NodeKind::Intersection:
    case ir::NodeKind::Difference: return boolean(n, dest, covered);
    case ir::NodeKind::Empty: break;
    }
    return int32(0);
  }

  // The next leaf's span for this lane, from the batch.
  Value *leafFromBatch(Value *dest) {
    Value *at = B.CreateAdd(B.CreateMul(int32(nextLeaf++), batchWidth), laneIndex);
    B.CreateStore(B.CreateLoad(T, elem(batch.t0, T, at)), B.CreateStructGEP(spanTy, dest, 0));
    B.CreateStore(B.CreateLoad(T, elem(batch.t1, T, at)), B.CreateStructGEP(spanTy, dest, 1));
    B.CreateStore(B.CreateLoad(i32, elem(batch.tag0, i32, at)), B.CreateStructGEP(spanTy, dest, 2));
    B.CreateStore(B.CreateLoad(i32, elem(batch.tag1, i32, at)), B.CreateStructGEP(spanTy, dest, 3));
    return B.CreateLoad(i32, elem(batch.count, i32, at));
  }

  // c.x for the scene constant c: terms with a zero coefficient are left out
  // and unit ones need no product, which changes at most the sign of a zero
  // result (x + 0 * y is x for finite y), never a value.
  Value *dotConst(const ir::Vec3 &c, Value *x) {
    Value *sum = nullptr;
    for (int i = 0; i < 3; ++i) {
      const double ci = f32 ? toT<float>(c[i]) : toT<double>(c[i]);
      if (ci == 0)
        continue;
      Value *xi = load(x, i);
      Value *term = ci == 1 ? xi : ci == -1 ? B.CreateFNeg(xi) : B.CreateFMul(lit(ci), xi);
      sum = sum ? B.CreateFAdd(sum, term) : term;
    }
    return sum ? sum : lit(0);
  }

  // The dot products of the last half-space, for its opposite partner (a
  // slab): for -n they are exactly -(n.d) and n.o negated.
  struct PlaneDots {
    const ir::Part *part = nullptr;
    Value *nd = nullptr, *no = nullptr;
  } lastPlane;

  Value *interval(const ir::Part &p, Value *o, Value *d) {
    auto a = [&](int i) { return real(p.a[i]); };
    auto b = [&](int i) { return real(p.b[i]); };
    switch (p.kind) {
    case ir::PartKind::HalfSpace: {
      const ir::Part *q = lastPlane.part;
      Value *nd, *dist;
      if (q && ir::oppositePlanes(*q, p)) {
        nd = B.CreateFNeg(lastPlane.nd);
        dist = B.CreateFAdd(real(p.s), lastPlane.no);
        lastPlane = {};
      } else {
        nd = dotConst(p.a, d);
        Value *no = dotConst(p.a, o);
        dist = B.CreateFSub(real(p.s), no);
        lastPlane = {&p, nd, no};
      }
      return B.CreateCall(k.halfSpaceFrom, {nd, dist, scratchT0, scratchT1});
    }
    default: break;
    }
    lastPlane = {}; // a pair is two adjacent parts
    switch (p.kind) {
    case ir::PartKind::HalfSpace: break;
    case ir::PartKind::Sphere:
      return B.CreateCall(k.sphere, {o, d, a(0), a(1), a(2), real(p.s), scratchT0, scratchT1});
    case ir::PartKind::Cone:
      return B.CreateCall(k.cone, {o, d, a(0), a(1), a(2), b(0), b(1), b(2), real(p.s),
                                   real(kernels::coneSin(p.s)), scratchT0, scratchT1});
    case ir::PartKind::InfiniteCylinder:
      return B.CreateCall(k.cylinder, {o, d, a(0), a(1), a(2), b(0), b(1), b(2), real(p.s),
                                       scratchT0, scratchT1});
    }
    return int32(0);
  }

  // A convex leaf for the ray (o, d): the intersection of its parts'
  // intervals, one span or none, into dest.
  Value *leafSpan(const ir::Leaf &leaf, Value *o, Value *d, Value *dest) {
    if (leaf.mapped) { // into the leaf's frame; t stays the world's
      o = mapVector(leaf.leafFromWorld, o, true, "o.leaf");
      d = mapVector(leaf.leafFromWorld, d, false, "d.leaf");
    }
    B.CreateCall(k.convexBegin, {dest});
    lastPlane = {};
    BasicBlock *done = BasicBlock::Create(C, "leaf.done", F);
    std::vector<std::pair<BasicBlock *, Value *>> incoming;
    for (size_t i = 0; i < leaf.parts.size(); ++i) {
      Value *met = interval(leaf.parts[i], o, d);
      BasicBlock *next = BasicBlock::Create(C, "leaf.part", F);
      incoming.push_back({B.GetInsertBlock(), int32(0)});
      B.CreateCondBr(B.CreateICmpNE(met, int32(0)), next, done);
      B.SetInsertPoint(next);
      int tag = 2 * (leaf.firstPart + static_cast<int>(i));
      B.CreateCall(k.convexAdd, {dest, B.CreateLoad(T, scratchT0), B.CreateLoad(T, scratchT1), int32(tag)});
    }
    Value *kept = B.CreateCall(k.convexEnd, {dest, extent()});
    incoming.push_back({B.GetInsertBlock(), kept});
    B.CreateBr(done);
    B.SetInsertPoint(done);
    PHINode *phi = B.CreatePHI(i32, static_cast<unsigned>(incoming.size()), "leaf.spans");
    for (auto &[bb, v] : incoming)
      phi->addIncoming(v, bb);
    return phi;
  }

  // Children folded left to right through the span kernels, in the
  // interpreter's order (a difference subtracts the union of the rest);
  // intersections and differences stop as soon as nothing is left.
  Value *boolean(const ir::Node &n, Value *dest, const ir::Box *covered) {
    const std::vector<int> &ch = n.children;
    if (ch.empty())
      return int32(0);
    if (ch.size() == 1)
      return node(ch[0], dest, covered);
    if (GlobalVariable *table = tableOf[&n - S.nodes.data()]; table && scalarEval)
      return tableUnion(n, table, dest); // (the packets' batch walks it unrolled)
    if (unrollsBvh(n) && scalarEval && &n - S.nodes.data() == S.root && !n.wideBvh.empty())
      return bvhWalk(n, dest, covered);
    if (unrollsBvh(n))
      return bvhUnion(n, dest, covered);
    BasicBlock *done = BasicBlock::Create(C, "bool.done", F);
    std::vector<std::pair<BasicBlock *, Value *>> incoming;
    auto stopIfEmpty = [&](Value *count) {
      BasicBlock *next = BasicBlock::Create(C, "bool.next", F);
      incoming.push_back({B.GetInsertBlock(), int32(0)});
      B.CreateCondBr(B.CreateICmpEQ(count, int32(0)), done, next);
      B.SetInsertPoint(next);
    };
    // Folds children [first, ch.size()) with op; the last result goes to out.
    auto fold = [&](size_t first, Function *op, Value *out, bool stop) -> Value * {
      if (first + 1 == ch.size())
        return node(ch[first], out, covered);
      int sum = 0;
      for (size_t j = first; j < ch.size(); ++j)
        sum += capacity[ch[j]];
      Value *accBuf = stackArray(spanTy, capacity[ch[first]], "spans.child");
      Value *acc = node(ch[first], accBuf, covered);
      if (stop)
        stopIfEmpty(acc);
      Value *temps[2] = {stackArray(spanTy, sum, "spans.fold"),
                         ch.size() - first > 2 ? stackArray(spanTy, sum, "spans.fold") : nullptr};
      for (size_t j = first + 1; j < ch.size(); ++j) {
        Value *childBuf = stackArray(spanTy, capacity[ch[j]], "spans.child");
        Value *count = node(ch[j], childBuf, covered);
        if (stop)
          stopIfEmpty(count);
        Value *to = j + 1 == ch.size() ? out : temps[(j - first) % 2];
        acc = B.CreateCall(op, {accBuf, acc, childBuf, count, to, extent()});
        accBuf = to;
      }
      return acc;
    };
    Value *result;
    if (n.kind == ir::NodeKind::Difference) {
      Value *firstBuf = stackArray(spanTy, capacity[ch[0]], "spans.child");
      Value *kept = node(ch[0], firstBuf, covered);
      stopIfEmpty(kept);
      int sum = 0;
      for (size_t j = 1; j < ch.size(); ++j)
        sum += capacity[ch[j]];
      Value *restBuf = stackArray(spanTy, sum, "spans.rest");
      Value *rest = fold(1, k.unite, restBuf, false);
      result = B.CreateCall(k.subtract, {firstBuf, kept, restBuf, rest, dest, extent()});
    } else {
      bool isUnion = n.kind == ir::NodeKind::Union;
      result = fold(0, isUnion ? k.unite : k.intersect, dest, !isUnion);
    }
    incoming.push_back({B.GetInsertBlock(), result});
    B.CreateBr(done);
    B.SetInsertPoint(done);
    PHINode *phi = B.CreatePHI(i32, static_cast<unsigned>(incoming.size()), "bool.spans");
    for (auto &[bb, v] : incoming)
      phi->addIncoming(v, bb);
    return phi;
  }

  // --- unions as tables (tables.h) --------------------------------------------

  void emitTables() {
    tableInfo.assign(S.nodes.size(), {});
    for (size_t i = 0; i < S.nodes.size(); ++i) {
      if (tableKind(S, static_cast<int>(i)) < 0)
        continue;
      if (f32 && opt.tablesF32)
        emitTable(*opt.tablesF32->at(i), i);
      else if (!f32 && opt.tablesF64)
        emitTable(*opt.tablesF64->at(i), i);
      else if (f32)
        emitTable(buildTable<float>(S, static_cast<int>(i)), i);
      else
        emitTable(buildTable<double>(S, static_cast<int>(i)), i);
    }
    if (rootBox)
      spineLeaf = spineLeafOf(S);
  }

  // The leaf reached from the root through first children of differences
  // and intersections, whose span holds every crossing of the root; -1 when
  // there is none, the root is that leaf, or some node has two parents (as
  // the interpreter decides it).
  static int spineLeafOf(const ir::Scene &s) {
    std::vector<char> hasParent(s.nodes.size(), 0);
    for (const ir::Node &n : s.nodes)
      for (int c : n.children) {
        if (hasParent[c])
          return -1;
        hasParent[c] = 1;
      }
    for (int j = s.root; j >= 0;) {
      const ir::Node &n = s.nodes[j];
      if (n.kind == ir::NodeKind::Leaf)
        return j == s.root ? -1 : n.leaf;
      if ((n.kind != ir::NodeKind::Difference && n.kind != ir::NodeKind::Intersection) || n.children.empty())
        return -1;
      j = n.children[0];
    }
    return -1;
  }

  // The tables as private constants (or, with opt.externalTables, the large
  // arrays declared for the JIT to resolve) and the kernels::TableUnion over
  // them, a constant the code reads its counts and bases from.
  template <class R> void emitTable(const TableData<R> &t, size_t i) {
    const std::string base = tableSymbol(opt.prefix, i, f32, "");
    auto bytes = [&](const void *p, size_t n, const char *what, bool large = false) -> Constant * {
      if (n == 0)
        return ConstantPointerNull::get(ptr);
      GlobalVariable *g;
      if (large && opt.externalTables) {
        g = new GlobalVariable(M, ArrayType::get(Type::getInt8Ty(C), n), true, GlobalValue::ExternalLinkage,
                               nullptr, base + what);
      } else {
        Constant *init = ConstantDataArray::get(C, ArrayRef<uint8_t>(static_cast<const uint8_t *>(p), n));
        g = new GlobalVariable(M, init->getType(), true, GlobalValue::PrivateLinkage, init, base + what);
      }
      g->setAlignment(Align(64)); // a node's boxes in whole cache lines (TableArray's too)
      return g;
    };
    const bool spheres = t.kind == kernels::kTableSpheres;
    const size_t items = spheres ? t.spheres.size() : t.polys.size();
    Constant *fields[] = {
        bytes(t.nodes.data(), t.nodes.size() * sizeof(t.nodes[0]), ".nodes", true),
        spheres ? bytes(t.spheres.data(), items * sizeof(t.spheres[0]), ".items", true)
                : bytes(t.polys.data(), items * sizeof(t.polys[0]), ".items", true),
        bytes(t.parts.data(), t.parts.size() * sizeof(t.parts[0]), ".parts", true),
        t.framed ? bytes(&t.frame, sizeof(t.frame), ".frame") : ConstantPointerNull::get(ptr),
        bytes(t.box, sizeof(t.box), ".box"),
        cast<Constant>(int32(t.kind)),
        cast<Constant>(int32(static_cast<int>(t.nodes.size()))),
        cast<Constant>(int32(static_cast<int>(items))),
        cast<Constant>(int32(t.depth)),
        cast<Constant>(int32(t.firstPart)),
        cast<Constant>(int32(static_cast<int>(t.parts.size()))),
        bytes(t.axes.data(), t.axes.size() * sizeof(t.axes[0]), ".axes", true),
        bytes(t.maps.data(), t.maps.size() * sizeof(t.maps[0]), ".maps", true),
    };
    auto *ty = StructType::get(C, {ptr, ptr, ptr, ptr, ptr, i32, i32, i32, i32, i32, i32, ptr, ptr});
    tableOf[i] = new GlobalVariable(M, ty, true, GlobalValue::PrivateLinkage, ConstantStruct::get(ty, fields), base);
    tableInfo[i] = {t.kind, t.firstPart, static_cast<int>(t.parts.size()), t.scratchBytes(),
                    kernels::tableFirstScratchBytes<R>(t.depth)};
    packetTables = packetTables || S.nodes[i].children.size() >= kPacketTableMinItems;
    if (static_cast<int>(i) != S.root && !rootBox) {
      const ir::Box &b = S.nodes[S.root].bounds;
      std::vector<Constant *> v;
      for (int a = 0; a < 6; ++a)
        v.push_back(ConstantFP::get(T, a < 3 ? boxLo(b, a) : boxHi(b, a - 3)));
      auto *ty = ArrayType::get(T, 6);
      rootBox = new GlobalVariable(M, ty, true, GlobalValue::PrivateLinkage, ConstantArray::get(ty, v),
                                   opt.prefix + "_root_box_" + suffix);
    }
  }

  // The kernel's walk of a union's tables (scalar evaluation only: with
  // tables the packets evaluate lane by lane), its scratch on the stack.
  Value *tableUnion(const ir::Node &n, GlobalVariable *table, Value *dest) {
    const int i = static_cast<int>(&n - S.nodes.data());
    const TableInfo &info = tableInfo[i];
    const uint64_t need = info.scratchBytes;
    auto *scratch = cast<AllocaInst>(
        stackArray(Type::getInt8Ty(C), need > kMaxFrameBytes ? 1 : static_cast<int>(need), "table.scratch"));
    if (need > kMaxFrameBytes)
      frameTooLarge = std::max(frameTooLarge, frameBytes + need);
    scratch->setAlignment(Align(16));
    Value *firstOnly = i == S.root ? evalFirstOnly : int32(0);
    Function *walk = k.tableUnion[info.kind];
    Value *wlo = i == S.root ? lit(-INFINITY) : evalWlo, *whi = i == S.root ? lit(INFINITY) : evalWhi;
    return B.CreateCall(walk, {table, rayO, rayD, evalTmin, firstOnly, wlo, whi, extent(), dest, scratch});
  }

  // A union with a BVH (compiler/ir/bvh.h): its hierarchy unrolled, each
  // BVH box a test that skips the children below it, the children merged
  // into an accumulator as they come (union is order-free). The packet
  // step (prepareBvh) walks the same boxes in the same order.

  struct Accumulator {
    Value *acc, *tmp, *count; // stack slots: two span buffers (ping-pong) and the count
    // bvhWalk's: whether it skips boxes past the crossing (an i32 slot), the
    // first crossing so far, the nearest entry of a skipped box, and the
    // crossing's tag and direction (unused).
    Value *prune = nullptr, *best = nullptr, *skipped = nullptr, *tag = nullptr, *entering = nullptr;
  };

  // The line in a BVH's frame (ir::Node::bvhFrame), for o, d of the current
  // width: o' = R o, d' = R d, 1 / d', and per axis the widening of the
  // frame boxes, exactly the interpreter's (evalBvhUnion): 8 u (|R| |o| +
  // tm |R| |d|) with tm = (|o - c|_1 + h1) / |d|_inf, all space when that is
  // not finite.
  struct FrameLine {
    Value *o[3], *d[3], *inv[3], *pad[3];
  };
  FrameLine frameLine(const ir::Node &n, Value *const o[3], Value *const d[3]) {
    FrameLine f;
    auto fabs = [&](Value *v) { return B.CreateUnaryIntrinsic(Intrinsic::fabs, v); };
    auto rT = [&](ir::Real v) { return f32 ? double(static_cast<float>(v)) : double(static_cast<double>(v)); };
    ir::Real h1 = 0;
    Value *dist = nullptr, *dmax = nullptr;
    for (int k = 0; k < 3; ++k) {
      const ir::Real c = (n.bounds.lo[k] + n.bounds.hi[k]) / 2;
      h1 += (n.bounds.hi[k] - n.bounds.lo[k]) / 2 + std::fabs(c - static_cast<ir::Real>(rT(c)));
      Value *e = fabs(B.CreateFSub(o[k], splat(rT(c))));
      dist = dist ? B.CreateFAdd(dist, e) : e;
      dmax = dmax ? vmax(dmax, fabs(d[k])) : fabs(d[k]);
    }
    const double h1T = f32 ? boundUp<float>(h1) : boundUp<double>(h1);
    Value *tm = B.CreateFDiv(B.CreateFAdd(dist, splat(h1T)), dmax);
    const double u = f32 ? FLT_EPSILON / 2 : DBL_EPSILON / 2;
    for (int k = 0; k < 3; ++k) {
      Value *po = nullptr, *pd = nullptr, *ao = nullptr, *ad = nullptr;
      for (int j = 0; j < 3; ++j) { // the interpreter's order: ((r0 x0 + r1 x1) + r2 x2)
        const double r = rT(n.bvhFrame->rows[k][j]), ar = std::fabs(r);
        Value *mo = B.CreateFMul(splat(r), o[j]), *md = B.CreateFMul(splat(r), d[j]);
        Value *mao = B.CreateFMul(splat(ar), fabs(o[j])), *mad = B.CreateFMul(splat(ar), fabs(d[j]));
        po = po ? B.CreateFAdd(po, mo) : mo;
        pd = pd ? B.CreateFAdd(pd, md) : md;
        ao = ao ? B.CreateFAdd(ao, mao) : mao;
        ad = ad ? B.CreateFAdd(ad, mad) : mad;
      }
      f.o[k] = po;
      f.d[k] = pd;
      f.inv[k] = B.CreateFDiv(splat(1), pd);
      Value *pad = B.CreateFMul(splat(8 * u), B.CreateFAdd(ao, B.CreateFMul(tm, ad)));
      f.pad[k] = B.CreateSelect(B.CreateFCmpOLT(pad, splat(INFINITY)), pad, splat(INFINITY));
    }
    return f;
  }

  // The box a BVH node is tested by: its frame box in a framed BVH.
  static const ir::Box &walkBox(const ir::Node &n, int b) {
    return n.bvhFramed() ? n.bvhFrame->nodeBoxes[b] : n.bvh[b].box;
  }

  Value *bvhUnion(const ir::Node &n, Value *dest, const ir::Box *covered) {
    const int cap = capacity[&n - S.nodes.data()];
    Accumulator a{stackArray(ptr, 1, "acc"), stackArray(ptr, 1, "acc.tmp"), stackArray(i32, 1, "acc.count")};
    B.CreateStore(stackArray(spanTy, cap, "spans.bvh"), a.acc);
    B.CreateStore(stackArray(spanTy, cap, "spans.bvh"), a.tmp);
    B.CreateStore(int32(0), a.count);
    std::optional<FrameLine> frame; // eval_lane reads the batch's masks instead
    if (n.bvhFramed() && scalarEval)
      frame = frameLine(n, ray, dir);
    bvhNode(n, 0, covered, nullptr, frame ? &*frame : nullptr, a);
    Value *count = B.CreateLoad(i32, a.count);
    const uint64_t spanBytes = M.getDataLayout().getTypeAllocSize(spanTy);
    Value *bytes = B.CreateMul(B.CreateZExt(count, B.getInt64Ty()), B.getInt64(spanBytes));
    B.CreateMemCpy(dest, MaybeAlign(), B.CreateLoad(ptr, a.acc), MaybeAlign(), bytes);
    return count;
  }

  // A function emitted in the middle of another's code (an outlined item):
  // while it is open, the builder's place, the scratch, the pending plane and
  // the frame count of the function around it are set aside; close() brings
  // them back and returns the new function's frame.
  struct NestedFunction {
    PrecisionCodegen &g;
    Function *const outer;
    const IRBuilderBase::InsertPoint at;
    Value *const scratch[2];
    const uint64_t frame;
    const PlaneDots plane;
    Function *fn = nullptr;
    NestedFunction(PrecisionCodegen &gen, const std::string &fname, Type *ret, std::vector<Type *> params)
        : g(gen), outer(gen.F), at(gen.B.saveIP()), scratch{gen.scratchT0, gen.scratchT1}, frame(gen.frameBytes),
          plane(gen.lastPlane) {
      fn = g.begin(fname, ret, std::move(params), true);
      fn->addFnAttr(Attribute::NoInline);
      g.frameBytes = 0;
      g.scratchT0 = g.stackArray(g.T, 1, "t0");
      g.scratchT1 = g.stackArray(g.T, 1, "t1");
      g.lastPlane = {};
    }
    uint64_t close() {
      const uint64_t own = g.frameBytes;
      g.F = outer;
      g.B.restoreIP(at);
      g.scratchT0 = scratch[0], g.scratchT1 = scratch[1];
      g.frameBytes = frame;
      g.lastPlane = plane;
      return own;
    }
  };

  // Item c of the scalar walk, a boolean, in a function of its own
  // (eval_item_<c>, never inlined): its spans into dest. One function holding
  // every item took the register allocator seconds for a few dozen booleans
  // of balls (its time grows faster than the code); small functions keep it
  // linear, for a call per item visited. The item reads the walk's line.
  bool outlinesItem(int c) const { return S.nodes[c].kind != ir::NodeKind::Leaf; }
  Value *outlinedItem(int c, Value *dest, const ir::Box *covered) {
    Value *const saved[9] = {ray[0], ray[1], ray[2], dir[0], dir[1], dir[2], inv[0], inv[1], inv[2]};
    Value *const savedO = rayO, *const savedD = rayD, *const line = walkLine;
    Value *const savedArgs[4] = {evalTmin, evalFirstOnly, evalWlo, evalWhi};

    NestedFunction item(*this, name("eval_item_" + std::to_string(c)), i32, {ptr, ptr, T, i32, T, T});
    Value *l = item.fn->getArg(0);
    for (int k = 0; k < 3; ++k)
      ray[k] = load(l, k), dir[k] = load(l, 3 + k), inv[k] = load(l, 6 + k);
    rayO = elem(l, T, 0);
    rayD = elem(l, T, 3);
    evalTmin = item.fn->getArg(2), evalFirstOnly = item.fn->getArg(3);
    evalWlo = item.fn->getArg(4), evalWhi = item.fn->getArg(5);
    walkLine = nullptr;
    B.CreateRet(node(c, item.fn->getArg(1), covered));
    itemFrameBytes = std::max(itemFrameBytes, item.close());

    for (int k = 0; k < 3; ++k)
      ray[k] = saved[k], dir[k] = saved[3 + k], inv[k] = saved[6 + k];
    rayO = savedO, rayD = savedD, walkLine = line;
    evalTmin = savedArgs[0], evalFirstOnly = savedArgs[1], evalWlo = savedArgs[2], evalWhi = savedArgs[3];
    return B.CreateCall(item.fn, {line, dest, evalTmin, evalFirstOnly, evalWlo, evalWhi});
  }

  // A BVH item, node c, merged into the accumulator; where the walk prunes
  // (a.prune set), the first crossing so far updated.
  void mergeItem(int c, const ir::Box *covered, const Accumulator &a) {
    Value *childBuf = stackArray(spanTy, capacity[c], "spans.child");
    Value *count = walkLine && outlinesItem(c) ? outlinedItem(c, childBuf, covered) : node(c, childBuf, covered);
    BasicBlock *merge = BasicBlock::Create(C, "bvh.merge", F), *next = BasicBlock::Create(C, "bvh.next", F);
    B.CreateCondBr(B.CreateICmpEQ(count, int32(0)), next, merge);
    B.SetInsertPoint(merge);
    Value *acc = B.CreateLoad(ptr, a.acc), *tmp = B.CreateLoad(ptr, a.tmp);
    Value *merged = B.CreateCall(k.unite, {acc, B.CreateLoad(i32, a.count), childBuf, count, tmp, extent()});
    B.CreateStore(tmp, a.acc);
    B.CreateStore(acc, a.tmp);
    B.CreateStore(merged, a.count);
    if (a.prune) {
      BasicBlock *update = BasicBlock::Create(C, "bvh.best", F);
      B.CreateCondBr(B.CreateICmpNE(B.CreateLoad(i32, a.prune), int32(0)), update, next);
      B.SetInsertPoint(update);
      B.CreateStore(B.CreateCall(k.firstCrossing, {tmp, merged, evalTmin, extent(), a.tag, a.entering}), a.best);
    }
    B.CreateBr(next);
    B.SetInsertPoint(next);
  }

  // `covered` is the world box tested above; in a framed BVH the walk's own
  // boxes are frame boxes, with `frameCovered` the one tested above (world
  // and frame boxes are never compared), and the children keep `covered`.
  void bvhNode(const ir::Node &n, int b, const ir::Box *covered, const ir::Box *frameCovered,
               const FrameLine *frame, const Accumulator &a) {
    const ir::BvhNode &bn = n.bvh[b];
    const ir::Box &box = walkBox(n, b);
    const ir::Box *&above = n.bvhFramed() ? frameCovered : covered;
    BasicBlock *join = nullptr;
    if (testsBvhBox(box, above)) {
      BasicBlock *inside = BasicBlock::Create(C, "bvh.hit", F);
      join = BasicBlock::Create(C, "bvh.join", F);
      Value *misses = frame && scalarEval ? B.CreateNot(boxHitMask(box, frame->o, frame->d, frame->inv, frame->pad))
                                          : missesBox(box);
      B.CreateCondBr(misses, join, inside);
      B.SetInsertPoint(inside);
      above = &box;
    }
    if (bn.count == 0) {
      bvhNode(n, bn.left, covered, frameCovered, frame, a);
      bvhNode(n, bn.right, covered, frameCovered, frame, a);
    }
    for (int item = bn.first; item < bn.first + bn.count; ++item)
      mergeItem(n.bvhItems[item], covered, a);
    if (join) {
      B.CreateBr(join);
      B.SetInsertPoint(join);
    }
  }

  // --- what the walks of a wide BVH share (bvhWalk, emitPacketWalk) ----------

  // The boxes a walk tests: wide node j's (world or frame), item k's (its
  // node's world box, or its frame box).
  static const ir::Box &wideNodeBox(const ir::Node &n, int j) {
    return n.bvhFramed() ? n.bvhFrame->wideBoxes[j] : n.wideBvh[j].box;
  }
  const ir::Box &wideItemBox(const ir::Node &n, int k) const {
    return n.bvhFramed() ? n.bvhFrame->itemBoxes[k] : S.nodes[n.bvhItems[k]].bounds;
  }
  // What item k's code takes as tested above it: its world box, tested with
  // it when unframed; else the union's.
  const ir::Box *wideItemCovered(const ir::Node &n, int k, const ir::Box *covered) const {
    return n.bvhFramed() ? covered : &S.nodes[n.bvhItems[k]].bounds;
  }
  // A walk's ids: wide node j is j, item k is (nodes + k); child c of a wide
  // node is the node c >= 0 or the item -c - 1.
  static int wideChildId(const ir::Node &n, int c) { return c < 0 ? static_cast<int>(n.wideBvh.size()) - c - 1 : c; }

  // The line a walk's loop reads, through a pointer renewed at every step
  // (an empty inline asm), so that no node's or item's code, which depends
  // on the line alone, is hoisted out of the loop (LICM would compute every
  // one of them for every ray).
  Value *renewedLine(Value *line) {
    InlineAsm *opaque = InlineAsm::get(FunctionType::get(ptr, {ptr}, false), "", "=r,0", true);
    return B.CreateCall(opaque, {line});
  }

  // The loop's head: to `done` when the stack is empty, else pops it: the
  // index of the entry popped.
  Value *popOr(Value *top, BasicBlock *done) {
    Value *at = B.CreateLoad(i32, top);
    BasicBlock *pop = BasicBlock::Create(C, "walk.pop", F);
    B.CreateCondBr(B.CreateICmpEQ(at, int32(0)), done, pop);
    B.SetInsertPoint(pop);
    Value *last = B.CreateSub(at, int32(1));
    B.CreateStore(last, top);
    return last;
  }

  // The switch on the popped id: each node's and item's code, then back to head.
  void walkCases(const ir::Node &n, BasicBlock *head, Value *id, const std::function<void(int)> &nodeCase,
                 const std::function<void(int)> &itemCase) {
    const int nodes = static_cast<int>(n.wideBvh.size()), items = static_cast<int>(n.bvhItems.size());
    SwitchInst *sw = B.CreateSwitch(id, head, static_cast<unsigned>(nodes + items));
    for (int j = 0; j < nodes + items; ++j) {
      BasicBlock *bb = BasicBlock::Create(C, j < nodes ? "walk.node" : "walk.item", F);
      sw->addCase(cast<ConstantInt>(int32(j)), bb);
      B.SetInsertPoint(bb);
      if (j < nodes)
        nodeCase(j);
      else
        itemCase(j - nodes);
      B.CreateBr(head);
    }
  }

  // A node's children's entries (each its order key first, then what goes
  // with it) sorted farthest first by a sorting network of selects: pushed
  // in that order, the nearest is popped next.
  void sortFarthestFirst(std::vector<std::vector<Value *>> &e) {
    static_assert(ir::kWideBvhArity == 4, "the sorting network is for four children");
    auto order = [&](size_t x, size_t y) { // e[x] no nearer than e[y]
      if (y >= e.size())
        return;
      Value *swap = B.CreateFCmpOLT(e[x][0], e[y][0]);
      for (size_t f = 0; f < e[x].size(); ++f) {
        Value *vx = e[x][f], *vy = e[y][f];
        e[x][f] = B.CreateSelect(swap, vy, vx);
        e[y][f] = B.CreateSelect(swap, vx, vy);
      }
    };
    order(0, 1), order(2, 3), order(0, 2), order(1, 3), order(1, 2);
  }

  // The scene's root union through its wide BVH (ir::Node::wideBvh, as the
  // interpreter walks it) in the scalar eval: nearest box first (a stack of
  // nodes and items with their entries; a switch on the one popped runs its
  // code: a node's children's boxes tested side by side, or an item), and
  // where only the first crossing is asked for (firstOnly: phi and hit),
  // children merged as they come and an entry past the crossing found so far
  // skipped (kernels::pastCrossing, the interpreter's prune). The crossing
  // moves later only where a merge extends the span it ends; if it moved
  // past a skipped entry, eval runs again unpruned, so the answer is always
  // the whole union's.
  Value *bvhWalk(const ir::Node &n, Value *dest, const ir::Box *covered) {
    const int cap = capacity[&n - S.nodes.data()];
    constexpr int kArity = ir::kWideBvhArity;
    Accumulator a{stackArray(ptr, 1, "acc"), stackArray(ptr, 1, "acc.tmp"), stackArray(i32, 1, "acc.count")};
    a.prune = stackArray(i32, 1, "acc.prune");
    a.best = stackArray(T, 1, "acc.best");
    a.skipped = stackArray(T, 1, "acc.skipped");
    a.tag = stackArray(i32, 1, "acc.tag");
    a.entering = stackArray(i32, 1, "acc.entering");
    B.CreateStore(stackArray(spanTy, cap, "spans.bvh"), a.acc);
    B.CreateStore(stackArray(spanTy, cap, "spans.bvh"), a.tmp);
    B.CreateStore(int32(0), a.count);
    B.CreateStore(evalFirstOnly, a.prune);
    B.CreateStore(lit(INFINITY), a.best);
    B.CreateStore(lit(INFINITY), a.skipped);
    std::optional<FrameLine> frame;
    if (n.bvhFramed())
      frame = frameLine(n, ray, dir);
    // The line as the loop's code reads it: from a copy through an opaque
    // pointer, renewed at every step, so that no node's box tests or item is
    // hoisted out of the loop (LICM would compute every one of them for
    // every ray: they depend on the line alone).
    Value *line = stackArray(T, 21, "walk.line");
    Value **slots[7] = {ray, dir, inv, frame ? frame->o : nullptr, frame ? frame->d : nullptr,
                        frame ? frame->inv : nullptr, frame ? frame->pad : nullptr};
    for (int g = 0; g < 7; ++g)
      for (int c = 0; c < 3 && slots[g]; ++c)
        store(slots[g][c], line, 3 * g + c);
    Value *const saved[9] = {ray[0], ray[1], ray[2], dir[0], dir[1], dir[2], inv[0], inv[1], inv[2]};
    Value *const savedO = rayO, *const savedD = rayD;
    auto nodeBox = [&](int j) -> const ir::Box & { return wideNodeBox(n, j); };
    auto itemBox = [&](int k) -> const ir::Box & { return wideItemBox(n, k); };
    // (Each node popped makes room for at most arity - 1 more: the table walk's bound.)
    const int stackSize = static_cast<int>(kernels::tableStackEntries(n.wideBvhDepth));
    Value *ids = stackArray(i32, stackSize, "bvh.ids"), *nears = stackArray(T, stackSize, "bvh.nears");
    Value *top = stackArray(i32, 1, "bvh.top");
    // Pushes (id, near) when `meets`.
    auto push = [&](Value *id, Value *near, Value *meets) {
      Value *at = B.CreateLoad(i32, top);
      B.CreateStore(id, elem(ids, i32, at));
      B.CreateStore(near, elem(nears, T, at));
      B.CreateStore(B.CreateAdd(at, B.CreateZExt(meets, i32)), top);
    };
    B.CreateStore(int32(0), top);
    if (!n.bvhFramed() && covered && sameBox(*covered, nodeBox(0))) {
      push(int32(0), lit(-INFINITY), B.getTrue());
    } else {
      auto [meets, near] = frame ? boxLine(nodeBox(0), frame->o, frame->d, frame->inv, frame->pad)
                                 : boxLine(nodeBox(0), ray, dir, inv);
      push(int32(0), near, meets);
    }
    BasicBlock *head = BasicBlock::Create(C, "walk", F);
    BasicBlock *visit = BasicBlock::Create(C, "walk.visit", F), *skip = BasicBlock::Create(C, "walk.skip", F);
    BasicBlock *done = BasicBlock::Create(C, "walk.done", F);
    B.CreateBr(head);
    B.SetInsertPoint(head);
    {
      Value *l = renewedLine(line);
      for (int g = 0; g < 7; ++g)
        for (int c = 0; c < 3 && slots[g]; ++c)
          slots[g][c] = load(l, 3 * g + c);
      rayO = elem(l, T, 0);
      rayD = elem(l, T, 3);
      walkLine = l;
    }
    Value *last = popOr(top, done);
    Value *id = B.CreateLoad(i32, elem(ids, i32, last)), *near = B.CreateLoad(T, elem(nears, T, last));
    Value *past = B.CreateCall(k.pastCrossing, {B.CreateLoad(T, a.best), near, extent()});
    B.CreateCondBr(B.CreateAnd(B.CreateICmpNE(B.CreateLoad(i32, a.prune), int32(0)), B.CreateICmpNE(past, int32(0))),
                   skip, visit);
    B.SetInsertPoint(skip);
    Value *skipped = B.CreateLoad(T, a.skipped);
    B.CreateStore(B.CreateSelect(B.CreateFCmpOLT(near, skipped), near, skipped), a.skipped);
    B.CreateBr(head);
    B.SetInsertPoint(visit);
    auto nodeCase = [&](int j) {
      const ir::WideBvhNode &w = n.wideBvh[j];
      // The children's boxes side by side (an unused lane: an empty box).
      const int saveVw = vw;
      vw = kArity;
      Value *lo[3], *hi[3], *o4[3], *d4[3], *inv4[3], *pad4[3];
      for (int c = 0; c < 3; ++c) {
        std::vector<Constant *> l, h;
        for (int i = 0; i < kArity; ++i) {
          const ir::Box *box = i >= w.count ? nullptr : w.child[i] < 0 ? &itemBox(-w.child[i] - 1) : &nodeBox(w.child[i]);
          l.push_back(ConstantFP::get(T, box ? boxLo(*box, c) : INFINITY));
          h.push_back(ConstantFP::get(T, box ? boxHi(*box, c) : -INFINITY));
        }
        lo[c] = ConstantVector::get(l);
        hi[c] = ConstantVector::get(h);
        o4[c] = B.CreateVectorSplat(kArity, frame ? frame->o[c] : ray[c]);
        d4[c] = B.CreateVectorSplat(kArity, frame ? frame->d[c] : dir[c]);
        inv4[c] = B.CreateVectorSplat(kArity, frame ? frame->inv[c] : inv[c]);
        pad4[c] = frame ? B.CreateVectorSplat(kArity, frame->pad[c]) : nullptr;
      }
      auto [meets, nearV] = boxLineOf(lo, hi, o4, d4, inv4, frame ? pad4 : nullptr);
      vw = saveVw;
      // Sorted by entry, farthest first, then pushed: the nearest is popped next.
      std::vector<std::vector<Value *>> e;
      for (int i = 0; i < w.count; ++i)
        e.push_back({B.CreateExtractElement(nearV, uint64_t(i)), int32(wideChildId(n, w.child[i])),
                     B.CreateExtractElement(meets, uint64_t(i))});
      sortFarthestFirst(e);
      for (const auto &x : e)
        push(x[1], x[0], x[2]);
    };
    walkCases(n, head, id, nodeCase, [&](int item) { mergeItem(n.bvhItems[item], wideItemCovered(n, item, covered), a); });
    walkLine = nullptr;
    for (int c = 0; c < 3; ++c)
      ray[c] = saved[c], dir[c] = saved[3 + c], inv[c] = saved[6 + c];
    rayO = savedO;
    rayD = savedD;
    B.SetInsertPoint(done);
    // A skipped entry the crossing has since moved past: the whole union again.
    skipped = B.CreateLoad(T, a.skipped);
    Value *moved = B.CreateICmpEQ(B.CreateCall(k.pastCrossing, {B.CreateLoad(T, a.best), skipped, extent()}), int32(0));
    BasicBlock *redo = BasicBlock::Create(C, "walk.redo", F), *walked = BasicBlock::Create(C, "walk.walked", F);
    B.CreateCondBr(B.CreateAnd(B.CreateFCmpOLT(skipped, lit(INFINITY)), moved), redo, walked);
    B.SetInsertPoint(redo);
    std::vector<Value *> args;
    for (Argument &arg : F->args())
      args.push_back(&arg);
    args[4] = int32(0); // firstOnly
    B.CreateRet(B.CreateCall(F, args));
    B.SetInsertPoint(walked);
    Value *spans = B.CreateLoad(i32, a.count);
    const uint64_t spanBytes = M.getDataLayout().getTypeAllocSize(spanTy);
    Value *bytes = B.CreateMul(B.CreateZExt(spans, B.getInt64Ty()), B.getInt64(spanBytes));
    B.CreateMemCpy(dest, MaybeAlign(), B.CreateLoad(ptr, a.acc), MaybeAlign(), bytes);
    return spans;
  }

  int rootCapacity() const { return S.root >= 0 ? capacity[S.root] : 1; }

  // int32 eval(const T o[3], const T d[3], Span *out): the scene's spans.
  Function *emitEval() {
    begin(opt.prefix + "_eval_" + suffix, i32, {ptr, ptr, ptr, T, i32, T, T}, true);
    rayO = F->getArg(0);
    rayD = F->getArg(1);
    evalTmin = F->getArg(3);
    evalFirstOnly = F->getArg(4);
    evalWlo = F->getArg(5);
    evalWhi = F->getArg(6);
    for (int c = 0; c < 3; ++c) {
      ray[c] = load(rayO, c);
      dir[c] = load(rayD, c);
      inv[c] = B.CreateFDiv(lit(1), dir[c]); // one division per axis for every box
    }
    scratchT0 = stackArray(T, 1, "t0");
    scratchT1 = stackArray(T, 1, "t1");
    scalarEval = true;
    Value *count = S.root >= 0 ? node(S.root, F->getArg(2), nullptr) : int32(0);
    scalarEval = false;
    B.CreateRet(count);
    // (An outlined item's frame is below eval's while it runs.)
    evalFrameBytes = frameBytes + itemFrameBytes;
    if (evalFrameBytes > kMaxFrameBytes)
      frameTooLarge = std::max(frameTooLarge, evalFrameBytes);
    return F;
  }

  // int32 eval_lane(masks, t0, t1, tag0, tag1, count, int32 lane, int32 w,
  // Span *out): the lane's span list of the whole scene.
  Function *emitEvalLane() {
    begin(opt.prefix + "_eval_lane_" + suffix, i32, {ptr, ptr, ptr, ptr, ptr, ptr, i32, i32, ptr}, true);
    F->addFnAttr(Attribute::AlwaysInline);
    batch = {F->getArg(0), F->getArg(1), F->getArg(2), F->getArg(3), F->getArg(4), F->getArg(5)};
    laneIndex = F->getArg(6);
    batchWidth = F->getArg(7);
    nextSlot = nextLeaf = 0;
    Value *count = S.root >= 0 ? node(S.root, F->getArg(8), nullptr) : int32(0);
    B.CreateRet(count);
    return F;
  }

  // --- step 1: box masks and leaf spans of a batch ---------------------------

  int vw = 1; // lanes of the batch being prepared
  Type *vecT() const { return vw == 1 ? T : static_cast<Type *>(FixedVectorType::get(T, vw)); }
  Value *splat(double v) {
    Constant *c = ConstantFP::get(T, v);
    return vw == 1 ? c : ConstantVector::getSplat(ElementCount::getFixed(vw), c);
  }
  // select(a > b, a, b), the kernels' maxOf (no NaN reaches it).
  Value *vmax(Value *a, Value *b) { return B.CreateSelect(B.CreateFCmpOGT(a, b), a, b); }
  Value *vmin(Value *a, Value *b) { return B.CreateSelect(B.CreateFCmpOLT(a, b), a, b); }

  // The lanes whose line meets the box: kernels::lineMissesBox (with inv) on w lanes,
  // branch-free (a zero direction component is decided by the origin).
  // With `pad`, the box is widened by pad[k] on both sides of axis k.
  Value *boxHitMask(const ir::Box &box, Value *const o[3], Value *const d[3], Value *const inv[3],
                    Value *const *pad = nullptr) {
    return boxLine(box, o, d, inv, pad).first;
  }

  // boxHitMask's test and the line's entry into the box, tNear (no span
  // inside the box begins before it, up to a rounding that the prune's
  // margin of twice the tolerance covers).
  std::pair<Value *, Value *> boxLine(const ir::Box &box, Value *const o[3], Value *const d[3],
                                      Value *const inv[3], Value *const *pad = nullptr) {
    Value *lo[3], *hi[3];
    for (int k = 0; k < 3; ++k) {
      lo[k] = splat(boxLo(box, k));
      hi[k] = splat(boxHi(box, k));
    }
    return boxLineOf(lo, hi, o, d, inv, pad);
  }

  // boxLine for the box [lo, hi] given lane by lane (vw lanes).
  std::pair<Value *, Value *> boxLineOf(Value *const boxLo[3], Value *const boxHi[3], Value *const o[3],
                                        Value *const d[3], Value *const inv[3], Value *const *pad) {
    const double inf = INFINITY;
    Value *tNear = splat(-inf), *tFar = splat(inf);
    Value *outside = nullptr;
    for (int k = 0; k < 3; ++k) {
      Value *lo = boxLo[k], *hi = boxHi[k];
      if (pad) {
        lo = B.CreateFSub(lo, pad[k]);
        hi = B.CreateFAdd(hi, pad[k]);
      }
      Value *zero = B.CreateFCmpOEQ(d[k], splat(0));
      Value *out = B.CreateAnd(zero, B.CreateOr(B.CreateFCmpOLT(o[k], lo), B.CreateFCmpOGT(o[k], hi)));
      outside = outside ? B.CreateOr(outside, out) : out;
      // kernels' slabEnd: 0 * inf (origin on the plane, subnormal d) is 0.
      auto slabEnd = [&](Value *plane) {
        Value *t = B.CreateFMul(B.CreateFSub(plane, o[k]), inv[k]);
        return B.CreateSelect(B.CreateFCmpUNO(t, t), splat(0), t);
      };
      Value *ta = slabEnd(lo), *tb = slabEnd(hi);
      Value *pos = B.CreateFCmpOGT(d[k], splat(0));
      Value *near = B.CreateSelect(zero, splat(-inf), B.CreateSelect(pos, ta, tb));
      Value *far = B.CreateSelect(zero, splat(inf), B.CreateSelect(pos, tb, ta));
      tNear = vmax(tNear, near);
      tFar = vmin(tFar, far);
    }
    // kernels::lineMissesBox's slack, 2 gamma(3) in T.
    const double slack = f32 ? double(2 * (3 * (FLT_EPSILON / 2) / (1 - 3 * (FLT_EPSILON / 2))))
                             : 2 * (3 * (DBL_EPSILON / 2) / (1 - 3 * (DBL_EPSILON / 2)));
    Value *m = vmax(B.CreateUnaryIntrinsic(Intrinsic::fabs, tNear), B.CreateUnaryIntrinsic(Intrinsic::fabs, tFar));
    Value *finite = B.CreateFCmpOLT(m, splat(inf));
    Value *close = B.CreateNot(B.CreateFCmpOGT(B.CreateFSub(tNear, tFar), B.CreateFMul(splat(slack), m)));
    Value *meets = B.CreateOr(B.CreateFCmpOLE(tNear, tFar), B.CreateAnd(finite, close));
    return {B.CreateAnd(meets, B.CreateNot(outside)), tNear};
  }

  Value *maskWord(Value *lanes) {
    if (vw == 1)
      return B.CreateZExt(lanes, i32);
    return B.CreateZExt(B.CreateBitCast(lanes, IntegerType::get(C, vw)), i32);
  }

  // Emits `body(lane)` for every lane of the batch: straight-line for one
  // lane, else a loop marked for vectorization.
  void forLanes(const std::function<void(Value *)> &body) {
    if (vw == 1) {
      body(int32(0));
      return;
    }
    vectorizeLoop(loop(int32(vw), body), vw);
  }

  // Tells the vectorizer to leave the loop of this latch as it is.
  void keepScalar(BranchInst *latch) {
    MDNode *off = MDNode::get(C, {MDString::get(C, "llvm.loop.vectorize.enable"),
                                  ConstantAsMetadata::get(ConstantInt::getFalse(C))});
    MDNode *self = MDNode::getDistinct(C, {nullptr, off});
    self->replaceOperandWith(0, self);
    latch->setMetadata(LLVMContext::MD_loop, self);
  }

  // Asks the vectorizer for `lanes` lanes on the loop of this latch (a
  // forLanes loop: lane i reads and writes only its own elements, at
  // indices computed from i, and the rest of its memory is scratch of fixed
  // indices that SROA makes registers). The accesses at indices computed
  // from i are marked parallel (llvm.loop.parallel_accesses; any other
  // stays the vectorizer's to check): without that, where it cannot prove
  // that the line it reads and the arrays it writes are apart, it emits a
  // run-time overlap test and a scalar copy of the loop (every leaf's code
  // twice in a packet walk).
  void vectorizeLoop(BranchInst *latch, int lanes) {
    BasicBlock *head = latch->getSuccessor(0);
    Value *lane = &head->front(); // loop()'s counter
    // (Indices are the lane plus or times constants: a few steps deep.)
    std::function<bool(Value *, int)> fromLane = [&](Value *v, int depth) {
      if (v == lane)
        return true;
      auto *inst = dyn_cast<Instruction>(v);
      if (!inst || depth == 0 || isa<PHINode>(inst))
        return false;
      for (Value *op : inst->operands())
        if (fromLane(op, depth - 1))
          return true;
      return false;
    };
    MDNode *group = MDNode::getDistinct(C, {});
    std::vector<BasicBlock *> work{head};
    std::unordered_set<BasicBlock *> seen{head, latch->getSuccessor(1)};
    while (!work.empty()) {
      BasicBlock *bb = work.back();
      work.pop_back();
      for (Instruction &inst : *bb) {
        auto *gep = dyn_cast_or_null<GetElementPtrInst>(getLoadStorePointerOperand(&inst));
        if (gep && std::any_of(gep->idx_begin(), gep->idx_end(), [&](Value *i) { return fromLane(i, 4); }))
          inst.setMetadata(LLVMContext::MD_access_group, group);
      }
      for (BasicBlock *next : successors(bb))
        if (seen.insert(next).second)
          work.push_back(next);
    }
    MDNode *enable = MDNode::get(C, {MDString::get(C, "llvm.loop.vectorize.enable"),
                                     ConstantAsMetadata::get(ConstantInt::getTrue(C))});
    MDNode *widthMd = MDNode::get(C, {MDString::get(C, "llvm.loop.vectorize.width"),
                                      ConstantAsMetadata::get(ConstantInt::get(i32, lanes))});
    MDNode *parallel = MDNode::get(C, {MDString::get(C, "llvm.loop.parallel_accesses"), group});
    // (Not unrolled first: the full unroll runs before the vectorizer and
    // takes loops of few lanes, 4 doubles, whose branchy leaves the SLP
    // vectorizer then leaves scalar.)
    MDNode *noUnroll = MDNode::get(C, {MDString::get(C, "llvm.loop.unroll.disable")});
    MDNode *self = MDNode::getDistinct(C, {nullptr, enable, widthMd, parallel, noUnroll});
    self->replaceOperandWith(0, self);
    latch->setMetadata(LLVMContext::MD_loop, self);
  }

  // The span of leaf node n for every lane into the batch arrays.
  void prepareLeaf(const ir::Leaf &leaf, Value *rayO, Value *rayD) {
    const int slot = nextLeaf++;
    Value *o = stackArray(T, 3, "o.lane"), *d = stackArray(T, 3, "d.lane");
    Value *span = stackArray(spanTy, 1, "leaf.span");
    forLanes([&](Value *lane) {
      for (int c = 0; c < 3; ++c) {
        store(B.CreateLoad(T, elem(rayO, T, B.CreateAdd(int32(c * vw), lane))), o, c);
        store(B.CreateLoad(T, elem(rayD, T, B.CreateAdd(int32(c * vw), lane))), d, c);
      }
      Value *count = leafSpan(leaf, o, d, span);
      Value *at = B.CreateAdd(int32(slot * vw), lane);
      B.CreateStore(B.CreateLoad(T, B.CreateStructGEP(spanTy, span, 0)), elem(batch.t0, T, at));
      B.CreateStore(B.CreateLoad(T, B.CreateStructGEP(spanTy, span, 1)), elem(batch.t1, T, at));
      B.CreateStore(B.CreateLoad(i32, B.CreateStructGEP(spanTy, span, 2)), elem(batch.tag0, i32, at));
      B.CreateStore(B.CreateLoad(i32, B.CreateStructGEP(spanTy, span, 3)), elem(batch.tag1, i32, at));
      B.CreateStore(count, elem(batch.count, i32, at));
    });
  }

  // A tested box of the batch walk: stores the mask word of the lanes that
  // meet it (within `parent`, which becomes those lanes) in the next slot
  // and continues in a block that no lane-free batch enters; returns the
  // join block the caller closes the box's subtree with.
  BasicBlock *enterBoxLanes(const ir::Box &box, Value *const o[3], Value *const d[3], Value *const inv[3],
                            Value *&parent, Value *const *pad = nullptr) {
    Value *lanes = boxHitMask(box, o, d, inv, pad);
    if (parent)
      lanes = B.CreateAnd(lanes, parent);
    Value *word = maskWord(lanes);
    B.CreateStore(word, elem(batch.masks, i32, nextSlot++));
    parent = lanes;
    BasicBlock *inside = BasicBlock::Create(C, "batch.any", F);
    BasicBlock *join = BasicBlock::Create(C, "batch.join", F);
    B.CreateCondBr(B.CreateICmpEQ(word, int32(0)), join, inside);
    B.SetInsertPoint(inside);
    return join;
  }

  // node()'s walk for the whole batch: stores the lanes meeting each tested
  // box and computes the leaves; a subtree no lane enters is skipped (no
  // lane's eval_lane reads its words or leaves).
  void prepareNode(int index, const ir::Box *covered, Value *parent, Value *rayO, Value *rayD,
                   Value *const o[3], Value *const d[3], Value *const inv[3]) {
    const ir::Node &n = S.nodes[index];
    if (n.kind == ir::NodeKind::Empty || n.bounds.empty())
      return;
    const ir::Box *below = covered;
    BasicBlock *join = nullptr;
    if (testsBox(n, covered)) {
      join = enterBoxLanes(n.bounds, o, d, inv, parent);
      below = &n.bounds;
    }
    if (n.kind == ir::NodeKind::Leaf)
      prepareLeaf(S.leaves[n.leaf], rayO, rayD);
    if (unrollsBvh(n)) {
      std::optional<FrameLine> frame;
      if (n.bvhFramed())
        frame = frameLine(n, o, d);
      prepareBvh(n, 0, below, nullptr, frame ? &*frame : nullptr, parent, rayO, rayD, o, d, inv);
    }
    else
      for (int c : n.children)
        prepareNode(c, below, parent, rayO, rayD, o, d, inv);
    if (join) {
      B.CreateBr(join);
      B.SetInsertPoint(join);
    }
  }

  // Whether node() walks this node's children through its BVH (bvhUnion).
  static bool unrollsBvh(const ir::Node &n) {
    return n.kind == ir::NodeKind::Union && n.children.size() > 1 && !n.bvh.empty();
  }

  // The masks and leaves of bvhNode()'s walk, for the batch.
  // bvhNode's walk (same boxes, same order) for the batch.
  void prepareBvh(const ir::Node &n, int b, const ir::Box *covered, const ir::Box *frameCovered,
                  const FrameLine *frame, Value *parent, Value *rayO, Value *rayD, Value *const o[3],
                  Value *const d[3], Value *const inv[3]) {
    const ir::BvhNode &bn = n.bvh[b];
    const ir::Box &box = walkBox(n, b);
    const ir::Box *&above = n.bvhFramed() ? frameCovered : covered;
    BasicBlock *join = nullptr;
    if (testsBvhBox(box, above)) {
      join = frame ? enterBoxLanes(box, frame->o, frame->d, frame->inv, parent, frame->pad)
                   : enterBoxLanes(box, o, d, inv, parent);
      above = &box;
    }
    if (bn.count == 0) {
      prepareBvh(n, bn.left, covered, frameCovered, frame, parent, rayO, rayD, o, d, inv);
      prepareBvh(n, bn.right, covered, frameCovered, frame, parent, rayO, rayD, o, d, inv);
    }
    for (int k = bn.first; k < bn.first + bn.count; ++k)
      prepareNode(n.bvhItems[k], covered, parent, rayO, rayD, o, d, inv);
    if (join) {
      B.CreateBr(join);
      B.SetInsertPoint(join);
    }
  }

  void countBvh(const ir::Node &n, int b, const ir::Box *covered, const ir::Box *frameCovered, int &tests,
                int &leaves) const {
    const ir::BvhNode &bn = n.bvh[b];
    const ir::Box &box = walkBox(n, b);
    const ir::Box *&above = n.bvhFramed() ? frameCovered : covered;
    if (testsBvhBox(box, above)) {
      ++tests;
      above = &box;
    }
    if (bn.count == 0) {
      countBvh(n, bn.left, covered, frameCovered, tests, leaves);
      countBvh(n, bn.right, covered, frameCovered, tests, leaves);
    }
    for (int k = bn.first; k < bn.first + bn.count; ++k)
      countBatch(n.bvhItems[k], covered, tests, leaves);
  }

  void countBatch(int index, const ir::Box *covered, int &tests, int &leaves) const {
    const ir::Node &n = S.nodes[index];
    if (n.kind == ir::NodeKind::Empty || n.bounds.empty())
      return;
    bool tested = testsBox(n, covered);
    tests += tested ? 1 : 0;
    leaves += n.kind == ir::NodeKind::Leaf ? 1 : 0;
    if (unrollsBvh(n)) {
      countBvh(n, 0, tested ? &n.bounds : covered, nullptr, tests, leaves);
      return;
    }
    for (int c : n.children)
      countBatch(c, tested ? &n.bounds : covered, tests, leaves);
  }

  // The batch arrays of w lanes, on the current function's stack: the
  // scene's, or room for `tests` box masks and `leaves` leaves.
  void allocateBatch(int w) {
    int tests = 0, leaves = 0;
    if (S.root >= 0)
      countBatch(S.root, nullptr, tests, leaves);
    allocateBatch(w, tests, leaves);
  }
  void allocateBatch(int w, int tests, int leaves) {
    const int cells = std::max(1, leaves * w);
    batch.masks = stackArray(i32, std::max(1, tests), "masks");
    if (packetLists) // packetNode reads the words of boxes below one that no lane met
      B.CreateMemSet(batch.masks, B.getInt8(0), B.getInt64(4 * std::max(1, tests)), MaybeAlign(4));
    batch.t0 = stackArray(T, cells, "leaf.t0");
    batch.t1 = stackArray(T, cells, "leaf.t1");
    batch.tag0 = stackArray(i32, cells, "leaf.tag0");
    batch.tag1 = stackArray(i32, cells, "leaf.tag1");
    batch.count = stackArray(i32, cells, "leaf.count");
  }

  // void prepare_packet(const T *rays, masks, t0, t1, tag0, tag1, count):
  // step 1 for a packet (SoA rays, W lanes) into the caller's batch arrays.
  Function *emitPreparePacket() {
    begin(opt.prefix + "_prepare_packet_" + suffix, Type::getVoidTy(C), {ptr, ptr, ptr, ptr, ptr, ptr, ptr}, true);
    if (packetLists) // its batch arrays then live only inside packet_first
      F->addFnAttr(Attribute::AlwaysInline);
    Value *rays = F->getArg(0);
    batch = {F->getArg(1), F->getArg(2), F->getArg(3), F->getArg(4), F->getArg(5), F->getArg(6)};
    vw = width;
    scratchT0 = stackArray(T, 1, "t0");
    scratchT1 = stackArray(T, 1, "t1");
    Value *rayD = elem(rays, T, 3 * width);
    Value *o[3], *d[3], *inv[3];
    Align a(f32 ? 4 : 8); // the caller's arrays need only the alignment of T
    for (int c = 0; c < 3; ++c) {
      o[c] = B.CreateAlignedLoad(vecT(), elem(rays, T, c * width), a);
      d[c] = B.CreateAlignedLoad(vecT(), elem(rayD, T, c * width), a);
      inv[c] = B.CreateFDiv(splat(1), d[c]); // one division per axis for every box
    }
    nextSlot = nextLeaf = 0;
    if (S.root >= 0)
      prepareNode(S.root, nullptr, nullptr, rays, rayD, o, d, inv);
    vw = 1;
    B.CreateRetVoid();
    return F;
  }

  void preparePacketCall(Function *prepare, Value *rays) {
    allocateBatch(width);
    B.CreateCall(prepare, {rays, batch.masks, batch.t0, batch.t1, batch.tag0, batch.tag1, batch.count});
  }

  Value *evalLaneCall(Function *evalLane, Value *lane, int w, Value *spans) {
    return B.CreateCall(evalLane, {batch.masks, batch.t0, batch.t1, batch.tag0, batch.tag1, batch.count, lane,
                                   int32(w), spans});
  }

  // --- step 2 for small scenes: every lane's booleans at once ------------------
  //
  // Where no union is walked from tables or an unrolled BVH and no node's
  // span list needs more than kPacketListCap positions, the packet entry
  // points fold the batch's leaf spans through the packet booleans of
  // span_packet.h (every lane at once, each lane's result the scalar
  // kernel's) in node()'s order, and take every lane's first crossing at
  // once, instead of eval_lane and firstCrossing lane by lane. A lane
  // outside a tested box gets no span from the leaves below it (the word
  // of the innermost box holds the lanes that met every box above), which
  // empties what they make, as eval_lane's skipped subtree does.
  // All of it is one function, packet_first, that phi_packet and
  // hit_packet call; prepare_packet is inlined into it, so the batch arrays
  // and the lists become registers.

  // The packet booleans' code grows with the square of their capacity (a
  // bound on code size and compile time, not tuned); past it the lanes go
  // one by one.
  static constexpr int kPacketListCap = 12;

  struct PacketList {
    Value *base = nullptr, *count = nullptr; // PacketSpans<T, W>::List blocks, W counts
    int cap = 1;
    Value *live = nullptr; // i1, false: empty for every lane (null: not known)
  };

  // The positions of node index's packet list (what its kernel can write:
  // a union of a and b a + b, an intersection a + b - 1, a difference
  // a + b); 0 where the subtree has a table or an unrolled BVH, or needs
  // more than kPacketListCap.
  int packetCapOf(int index) const {
    const ir::Node &n = S.nodes[index];
    if (n.kind == ir::NodeKind::Empty || n.bounds.empty() || n.kind == ir::NodeKind::Leaf || n.children.empty())
      return 1;
    if (tableOf[index] || unrollsBvh(n))
      return 0;
    std::vector<int> caps;
    for (int c : n.children) {
      caps.push_back(packetCapOf(c));
      if (caps.back() == 0)
        return 0;
    }
    int cap = caps[0];
    if (n.kind == ir::NodeKind::Difference && caps.size() > 1) {
      int rest = caps[1];
      for (size_t j = 2; j < caps.size(); ++j)
        rest += caps[j];
      cap += rest;
    } else {
      for (size_t j = 1; j < caps.size(); ++j)
        cap += caps[j] - (n.kind == ir::NodeKind::Intersection ? 1 : 0);
    }
    return cap <= kPacketListCap ? cap : 0;
  }

  PacketList packetList(int cap, const Twine &label) {
    // The tags and counts are integers as wide as T: the blocks are T-sized.
    auto *base = cast<AllocaInst>(stackArray(T, 4 * cap * width, label));
    auto *count = cast<AllocaInst>(stackArray(T, width, label + ".n"));
    base->setAlignment(Align(64));
    count->setAlignment(Align(64));
    return {base, count, cap};
  }

  uint64_t packetBytes(const PacketList &l) const {
    return 4 * static_cast<uint64_t>(l.cap) * width * M.getDataLayout().getTypeAllocSize(T);
  }
  uint64_t countBytes() const { return width * M.getDataLayout().getTypeAllocSize(T); }

  void clearPacketList(const PacketList &l) {
    B.CreateMemSet(l.base, B.getInt8(0), B.getInt64(packetBytes(l)), MaybeAlign(64));
    B.CreateMemSet(l.count, B.getInt8(0), B.getInt64(countBytes()), MaybeAlign(64));
  }

  PacketList emptyPacketList() {
    PacketList e = packetList(1, "packet.empty");
    clearPacketList(e);
    e.live = B.getFalse();
    return e;
  }

  // dst = src (dst.cap >= src.cap; dst's other positions zero).
  void copyPacketList(const PacketList &src, const PacketList &dst) {
    clearPacketList(dst);
    const uint64_t block = packetBytes(src) / 4;
    for (int b = 0; b < 4; ++b)
      B.CreateMemCpy(B.CreateConstInBoundsGEP1_64(B.getInt8Ty(), dst.base, b * (packetBytes(dst) / 4)), Align(64),
                     B.CreateConstInBoundsGEP1_64(B.getInt8Ty(), src.base, b * block), Align(64), B.getInt64(block));
    B.CreateMemCpy(dst.count, Align(64), src.count, Align(64), B.getInt64(countBytes()));
  }

  // Emits `then()` where cond holds and `otherwise()` where it does not.
  void branch(Value *cond, const std::function<void()> &then, const std::function<void()> &otherwise) {
    BasicBlock *yes = BasicBlock::Create(C, "packet.yes", F), *no = BasicBlock::Create(C, "packet.no", F);
    BasicBlock *join = BasicBlock::Create(C, "packet.join", F);
    B.CreateCondBr(cond, yes, no);
    B.SetInsertPoint(yes);
    then();
    B.CreateBr(join);
    B.SetInsertPoint(no);
    otherwise();
    B.CreateBr(join);
    B.SetInsertPoint(join);
  }

  // node()'s walk for all lanes: `lanes` is the mask word of the innermost
  // tested box above (null: every lane). A subtree whose box no lane meets
  // is not evaluated (its list is empty, `live` false), and a boolean with
  // such an operand takes the answer the kernel would give without calling
  // it: a union or difference whose second list is empty for every lane
  // gives its first one unchanged (push() of a regularized list is the
  // list), an intersection with an empty list nothing.
  PacketList packetNode(int index, const ir::Box *covered, Value *lanes) {
    const ir::Node &n = S.nodes[index];
    if (n.kind == ir::NodeKind::Empty || n.bounds.empty())
      return emptyPacketList();
    if (!testsBox(n, covered))
      return packetBody(n, covered, lanes);
    Value *word = B.CreateLoad(i32, elem(batch.masks, i32, nextSlot++));
    PacketList out = packetList(packetCapOf(index), "packet.node");
    BasicBlock *pre = B.GetInsertBlock(), *any = BasicBlock::Create(C, "packet.any", F);
    BasicBlock *join = BasicBlock::Create(C, "packet.join", F);
    clearPacketList(out);
    B.CreateCondBr(B.CreateICmpEQ(word, int32(0)), join, any);
    B.SetInsertPoint(any);
    copyPacketList(packetBody(n, &n.bounds, word), out);
    BasicBlock *anyEnd = B.GetInsertBlock();
    B.CreateBr(join);
    B.SetInsertPoint(join);
    PHINode *live = B.CreatePHI(B.getInt1Ty(), 2, "packet.live");
    live->addIncoming(B.getFalse(), pre);
    live->addIncoming(B.getTrue(), anyEnd);
    out.live = live;
    return out;
  }

  PacketList packetBody(const ir::Node &n, const ir::Box *covered, Value *lanes) {
    if (n.kind == ir::NodeKind::Leaf) {
      Value *at = int32(nextLeaf++ * width);
      PacketList out = packetList(1, "packet.leaf");
      B.CreateCall(k.packetLeaf, {elem(batch.t0, T, at), elem(batch.t1, T, at), elem(batch.tag0, i32, at),
                                  elem(batch.tag1, i32, at), elem(batch.count, i32, at),
                                  lanes ? lanes : int32(-1), out.base, out.count});
      return out;
    }
    const std::vector<int> &ch = n.children;
    if (ch.empty())
      return emptyPacketList();
    auto apply = [&](Function *op, const PacketList &a, const PacketList &b, int cap) {
      PacketList out = packetList(cap, "packet.bool");
      auto call = [&] {
        B.CreateCall(op, {a.base, int32(a.cap), a.count, b.base, int32(b.cap), b.count, out.base,
                          int32(out.cap), out.count, extent()});
      };
      auto none = [&] { clearPacketList(out); };
      if (op == k.packetIntersect) {
        Value *dead = nullptr; // some operand empty for every lane
        for (const PacketList *l : {&a, &b})
          if (l->live)
            dead = dead ? B.CreateOr(dead, B.CreateNot(l->live)) : B.CreateNot(l->live);
        if (dead)
          branch(dead, none, call);
        else
          call();
        if (a.live && b.live)
          out.live = B.CreateAnd(a.live, b.live);
        return out;
      }
      // a union or a difference: with b empty for every lane, a
      auto keepA = [&] { copyPacketList(a, out); };
      if (op == k.packetSubtract && a.live)
        branch(a.live, [&] { b.live ? branch(b.live, call, keepA) : call(); }, none);
      else if (b.live)
        branch(b.live, call, keepA);
      else if (a.live && op == k.packetUnite)
        branch(a.live, call, [&] { copyPacketList(b, out); });
      else
        call();
      if (op == k.packetSubtract)
        out.live = a.live;
      else if (a.live && b.live)
        out.live = B.CreateOr(a.live, b.live);
      return out;
    };
    // Children [first, end) folded with op, in node()'s order.
    auto fold = [&](size_t first, Function *op, int less) {
      PacketList acc = packetNode(ch[first], covered, lanes);
      for (size_t j = first + 1; j < ch.size(); ++j) {
        PacketList next = packetNode(ch[j], covered, lanes);
        acc = apply(op, acc, next, acc.cap + next.cap - less);
      }
      return acc;
    };
    if (n.kind == ir::NodeKind::Difference && ch.size() > 1) {
      PacketList kept = packetNode(ch[0], covered, lanes);
      PacketList rest = fold(1, k.packetUnite, 0);
      return apply(k.packetSubtract, kept, rest, kept.cap + rest.cap);
    }
    if (n.kind == ir::NodeKind::Intersection)
      return fold(0, k.packetIntersect, 1);
    return fold(0, k.packetUnite, 0);
  }

  // void packet_first(const T *rays, T tmin, T t[W], int32 tag[W],
  // int32 entering[W]): every lane's first crossing, for phi_packet and
  // hit_packet (one copy of the packet's code: half the compile time).
  Function *emitPacketFirst(Function *prepare) {
    begin(opt.prefix + "_packet_first_" + suffix, Type::getVoidTy(C), {ptr, T, ptr, ptr, ptr}, true);
    F->addFnAttr(Attribute::NoInline);
    preparePacketCall(prepare, F->getArg(0));
    nextSlot = nextLeaf = 0;
    PacketList root = S.root >= 0 ? packetNode(S.root, nullptr, nullptr) : emptyPacketList();
    B.CreateCall(k.packetFirst, {root.base, int32(root.cap), root.count, F->getArg(1), extent(), F->getArg(2),
                                 F->getArg(3), F->getArg(4)});
    B.CreateRetVoid();
    return F;
  }

  // --- the root hierarchy's packet walk ---------------------------------------
  //
  // Where the root is a union walked through its wide BVH (bvhWalk) and the
  // packets would go lane by lane (eval_lane), they walk the hierarchy once
  // for all lanes instead: a stack of nodes and items, each with the lanes
  // that met its box and their entries; a popped entry keeps the lanes whose
  // entry is not past their own crossing so far (kernels::pastCrossing, the
  // scalar walk's prune, lane by lane; the others note it as skipped); a
  // node tests its four children's boxes for all lanes (boxLine, as the
  // scalar walk's vector test) and pushes those some lane met, nearest (by
  // the least entry of its lanes) popped next; an item's leaves are computed
  // for all lanes at once (prepareNode, into a batch the items share) and
  // its booleans lane by lane for its lanes (node() from the batch), each
  // merged into that lane's union and its crossing so far. So each lane
  // merges what the scalar walk merges for its ray, up to children past its
  // crossing, which change no crossing; a lane whose crossing moved past a
  // skipped entry (bvhWalk's redo) walks again without the prune.

  // Whether the packets walk the root hierarchy (see above): the union the
  // scalar code walks (bvhWalk, or as a table, tableFirst), no table the
  // packets walk (tablePacketFirst) or leave to the scalar code (smaller
  // ones the batch unrolls, as eval_lane does), and per-lane unions that fit
  // in a frame.
  bool walksRootPacket() const {
    if (S.root < 0 || packetTables || width < 2)
      return false;
    const ir::Node &n = S.nodes[S.root];
    if (!unrollsBvh(n) || n.wideBvh.empty())
      return false;
    const uint64_t spanBytes = M.getDataLayout().getTypeAllocSize(spanTy);
    return 2 * static_cast<uint64_t>(width) * capacity[S.root] * spanBytes <= kMaxFrameBytes / 4;
  }

  // kernels::pastCrossing on vw lanes: best < inf, near > best and
  // near - best > 2 tolerance(max(|best|, |near|), extent), the same operations.
  Value *pastCrossingLanes(Value *best, Value *near) {
    auto fabs = [&](Value *v) { return B.CreateUnaryIntrinsic(Intrinsic::fabs, v); };
    const double eps = f32 ? double(std::numeric_limits<float>::epsilon()) : std::numeric_limits<double>::epsilon();
    Value *m = vmax(vmax(fabs(best), fabs(near)), splat(f32 ? double(toT<float>(S.extent)) : toT<double>(S.extent)));
    Value *tol = B.CreateFMul(splat(double(kernels::kToleranceUlps) * eps), m);
    Value *beyond = B.CreateFCmpOGT(B.CreateFSub(near, best), B.CreateFMul(splat(2), tol));
    return B.CreateAnd(B.CreateAnd(B.CreateFCmpOLT(best, splat(INFINITY)), B.CreateFCmpOGT(near, best)), beyond);
  }

  // The least of v's lanes (no NaN among them), by halves.
  Value *leastLane(Value *v) {
    for (int w = cast<FixedVectorType>(v->getType())->getNumElements(); w > 1; w /= 2) {
      std::vector<int> lo, hi;
      for (int i = 0; i < w / 2; ++i)
        lo.push_back(i), hi.push_back(w / 2 + i);
      v = vmin(B.CreateShuffleVector(v, lo), B.CreateShuffleVector(v, hi));
    }
    return B.CreateExtractElement(v, uint64_t(0));
  }

  // void packet_walk(const T *rays, T tmin, T t[W], int32 tag[W],
  // int32 entering[W]): every lane's first crossing, for phi_packet and
  // hit_packet.
  Function *emitPacketWalk() {
    begin(opt.prefix + "_packet_walk_" + suffix, Type::getVoidTy(C), {ptr, T, ptr, ptr, ptr}, true);
    F->addFnAttr(Attribute::NoInline);
    frameBytes = 0; // (it calls no eval: its frame is its own)
    Value *rays = F->getArg(0), *tmin = F->getArg(1);
    Value *outT = F->getArg(2), *outTag = F->getArg(3), *outEntering = F->getArg(4);
    const ir::Node &n = S.nodes[S.root];
    const int W = width, cap = capacity[S.root];
    const Align a(f32 ? 4 : 8);
    Type *laneWord = IntegerType::get(C, W);
    auto lanesOf = [&](Value *word) { return B.CreateBitCast(B.CreateTrunc(word, laneWord), FixedVectorType::get(B.getInt1Ty(), W)); };
    scratchT0 = stackArray(T, 1, "t0");
    scratchT1 = stackArray(T, 1, "t1");

    // The line for all lanes, and its copy the loop reads (see bvhWalk).
    vw = W;
    Value *o[3], *d[3], *inv[3];
    for (int c = 0; c < 3; ++c) {
      o[c] = B.CreateAlignedLoad(vecT(), elem(rays, T, c * W), a);
      d[c] = B.CreateAlignedLoad(vecT(), elem(rays, T, (3 + c) * W), a);
      inv[c] = B.CreateFDiv(splat(1), d[c]);
    }
    std::optional<FrameLine> frame;
    if (n.bvhFramed())
      frame = frameLine(n, o, d);
    Value *line = stackArray(T, 21 * W, "walk.line");
    Value **groups[7] = {o, d, inv, frame ? frame->o : nullptr, frame ? frame->d : nullptr,
                         frame ? frame->inv : nullptr, frame ? frame->pad : nullptr};
    for (int g = 0; g < 7; ++g)
      for (int c = 0; c < 3 && groups[g]; ++c)
        B.CreateAlignedStore(groups[g][c], elem(line, T, (3 * g + c) * W), a);

    // Per lane: its union (two buffers, ping-pong), its count, its crossing
    // so far and the nearest entry it skipped.
    Value *bufs = stackArray(spanTy, 2 * W * cap, "walk.unions");
    Value *accP = stackArray(ptr, W, "walk.acc"), *tmpP = stackArray(ptr, W, "walk.tmp");
    Value *counts = stackArray(i32, W, "walk.count");
    Value *best = stackArray(T, W, "walk.best"), *skipped = stackArray(T, W, "walk.skipped");
    // (A lane's crossing's tag and direction go straight to the outputs:
    // firstCrossing's for no span, -1 and 0, until it merges one.)
    for (int l = 0; l < W; ++l) {
      B.CreateStore(int32(-1), elem(outTag, i32, l));
      B.CreateStore(int32(0), elem(outEntering, i32, l));
    }
    B.CreateAlignedStore(splat(INFINITY), outT, a);

    // The items' batch: room for the largest item's masks and leaves.
    const ir::Box *covered = testsBox(n, nullptr) ? &n.bounds : nullptr;
    {
      int tests = 0, leaves = 0;
      for (int k = 0; k < static_cast<int>(n.bvhItems.size()); ++k) {
        int t = 0, l = 0;
        if (outlinesItem(n.bvhItems[k])) // (its batch is its function's)
          continue;
        countBatch(n.bvhItems[k], wideItemCovered(n, k, covered), t, l);
        tests = std::max(tests, t), leaves = std::max(leaves, l);
      }
      allocateBatch(W, tests, leaves);
    }
    batchWidth = int32(W);

    // The stack: a BVH node, the word of its lanes, their entries.
    const int stackSize = static_cast<int>(kernels::tableStackEntries(n.wideBvhDepth));
    Value *ids = stackArray(i32, stackSize, "walk.ids"), *words = stackArray(i32, stackSize, "walk.words");
    Value *nears = stackArray(T, stackSize * W, "walk.nears");
    Value *top = stackArray(i32, 1, "walk.top");
    auto push = [&](Value *id, Value *word, Value *near) {
      Value *at = B.CreateLoad(i32, top);
      B.CreateStore(id, elem(ids, i32, at));
      B.CreateStore(word, elem(words, i32, at));
      B.CreateAlignedStore(near, elem(nears, T, B.CreateMul(at, int32(W))), a);
      B.CreateStore(B.CreateAdd(at, B.CreateZExt(B.CreateICmpNE(word, int32(0)), i32)), top);
    };
    // The root: the lanes that meet its box, and their entries.
    Value *rootWord, *rootNear;
    {
      Value *lanes = covered ? boxHitMask(*covered, o, d, inv) : nullptr;
      const ir::Box &box = wideNodeBox(n, 0);
      if (!testsBvhBox(box, n.bvhFramed() ? nullptr : covered)) {
        rootWord = lanes ? maskWord(lanes) : int32(static_cast<int>((uint64_t(1) << W) - 1));
        rootNear = splat(-INFINITY);
      } else {
        auto [meets, near] = frame ? boxLine(box, frame->o, frame->d, frame->inv, frame->pad) : boxLine(box, o, d, inv);
        rootWord = maskWord(lanes ? B.CreateAnd(lanes, meets) : meets);
        rootNear = near;
      }
    }
    B.CreateStore(int32(0), top);
    push(int32(0), rootWord, rootNear);
    // The lanes walked again without the prune (see the end).
    Value *unpruned = stackArray(i32, 1, "walk.unpruned");
    B.CreateStore(int32(0), unpruned);

    BasicBlock *head = BasicBlock::Create(C, "pwalk", F);
    BasicBlock *visit = BasicBlock::Create(C, "pwalk.visit", F), *done = BasicBlock::Create(C, "pwalk.done", F);
    BasicBlock *walk = BasicBlock::Create(C, "pwalk.start", F), *exit = BasicBlock::Create(C, "pwalk.exit", F);
    // A packet whose lines all miss the root's box: every lane's answer is a miss.
    B.CreateCondBr(B.CreateICmpEQ(B.CreateLoad(i32, top), int32(0)), exit, walk);
    B.SetInsertPoint(walk);
    for (int l = 0; l < W; ++l) {
      B.CreateStore(elem(bufs, spanTy, 2 * l * cap), elem(accP, ptr, l));
      B.CreateStore(elem(bufs, spanTy, (2 * l + 1) * cap), elem(tmpP, ptr, l));
    }
    B.CreateMemSet(counts, B.getInt8(0), B.getInt64(4 * W), MaybeAlign(4));
    B.CreateAlignedStore(splat(INFINITY), best, a);
    B.CreateAlignedStore(splat(INFINITY), skipped, a);
    B.CreateBr(head);
    B.SetInsertPoint(head);
    Value *l = renewedLine(line);
    for (int g = 0; g < 7; ++g)
      for (int c = 0; c < 3 && groups[g]; ++c)
        groups[g][c] = B.CreateAlignedLoad(vecT(), elem(l, T, (3 * g + c) * W), a);
    Value *last = popOr(top, done);
    Value *id = B.CreateLoad(i32, elem(ids, i32, last)), *word = B.CreateLoad(i32, elem(words, i32, last));
    Value *near = B.CreateAlignedLoad(vecT(), elem(nears, T, B.CreateMul(last, int32(W))), a);
    {
      Value *pruning = lanesOf(B.CreateAnd(word, B.CreateNot(B.CreateLoad(i32, unpruned))));
      Value *pruned = B.CreateAnd(pruning, pastCrossingLanes(B.CreateAlignedLoad(vecT(), best, a), near));
      Value *skippedV = B.CreateAlignedLoad(vecT(), skipped, a);
      B.CreateAlignedStore(B.CreateSelect(B.CreateAnd(pruned, B.CreateFCmpOLT(near, skippedV)), near, skippedV),
                           skipped, a);
      word = B.CreateAnd(word, B.CreateNot(maskWord(pruned)));
    }
    B.CreateCondBr(B.CreateICmpEQ(word, int32(0)), head, visit);
    B.SetInsertPoint(visit);
    Value *childBuf = stackArray(spanTy, cap, "walk.child");
    // Item c (its box met by the lanes of `word`): its leaves for all lanes
    // at once, then its booleans and the merge lane by lane.
    auto mergeItemLanes = [&](int c, const ir::Box *itemCovered) {
      vw = W;
      nextSlot = nextLeaf = 0;
      prepareNode(c, itemCovered, lanesOf(word), l, elem(l, T, 3 * W), o, d, inv);
      vw = 1;
      BasicBlock *pre = B.GetInsertBlock(), *laneHead = BasicBlock::Create(C, "pwalk.lane", F);
      BasicBlock *laneEnd = BasicBlock::Create(C, "pwalk.lanes", F);
      B.CreateBr(laneHead);
      B.SetInsertPoint(laneHead);
      PHINode *bits = B.CreatePHI(i32, 2, "lanes");
      bits->addIncoming(word, pre);
      Value *lane = B.CreateIntrinsic(Intrinsic::cttz, {i32}, {bits, B.getTrue()});
      laneIndex = lane;
      nextSlot = nextLeaf = 0;
      Value *count = node(c, childBuf, itemCovered);
      BasicBlock *merge = BasicBlock::Create(C, "pwalk.merge", F), *next = BasicBlock::Create(C, "pwalk.next", F);
      B.CreateCondBr(B.CreateICmpEQ(count, int32(0)), next, merge);
      B.SetInsertPoint(merge);
      Value *accSlot = elem(accP, ptr, lane), *tmpSlot = elem(tmpP, ptr, lane), *countSlot = elem(counts, i32, lane);
      Value *acc = B.CreateLoad(ptr, accSlot), *tmp = B.CreateLoad(ptr, tmpSlot);
      Value *merged = B.CreateCall(k.unite, {acc, B.CreateLoad(i32, countSlot), childBuf, count, tmp, extent()});
      B.CreateStore(tmp, accSlot);
      B.CreateStore(acc, tmpSlot);
      B.CreateStore(merged, countSlot);
      B.CreateStore(B.CreateCall(k.firstCrossing, {tmp, merged, tmin, extent(), elem(outTag, i32, lane),
                                                   elem(outEntering, i32, lane)}),
                    elem(best, T, lane));
      B.CreateBr(next);
      B.SetInsertPoint(next);
      Value *rest = B.CreateAnd(bits, B.CreateSub(bits, int32(1)));
      bits->addIncoming(rest, B.GetInsertBlock());
      B.CreateCondBr(B.CreateICmpEQ(rest, int32(0)), laneEnd, laneHead);
      B.SetInsertPoint(laneEnd);
      vw = W;
    };
    // A child's entry: the least entry of the lanes of `word` that meet its
    // box (the order), its id, their word and their entries.
    auto entry = [&](const ir::Box &box, int child) {
      auto [meets, near] = frame ? boxLine(box, frame->o, frame->d, frame->inv, frame->pad) : boxLine(box, o, d, inv);
      Value *lanes = B.CreateAnd(meets, lanesOf(word));
      return std::vector<Value *>{leastLane(B.CreateSelect(lanes, near, splat(INFINITY))),
                                  int32(wideChildId(n, child)), maskWord(lanes), near};
    };
    auto nodeCase = [&](int j) {
      const ir::WideBvhNode &w = n.wideBvh[j];
      std::vector<std::vector<Value *>> e;
      for (int i = 0; i < w.count; ++i)
        e.push_back(entry(w.child[i] < 0 ? wideItemBox(n, -w.child[i] - 1) : wideNodeBox(n, w.child[i]), w.child[i]));
      sortFarthestFirst(e);
      for (const auto &x : e)
        push(x[1], x[2], x[3]);
    };
    // A boolean item in a function of its own (packet_item_<c>, never
    // inlined; see outlinedItem): the walk's values it reads become its
    // arguments while its code is emitted, and its batch is its own.
    uint64_t itemFrames = 0;
    auto outlinedItemLanes = [&](int c, const ir::Box *itemCovered) {
      Value *const walkValues[] = {l, word, accP, tmpP, counts, best, outTag, outEntering, tmin, childBuf};
      Value *const walkLineV[9] = {o[0], o[1], o[2], d[0], d[1], d[2], inv[0], inv[1], inv[2]};
      const Batch walkBatch = batch;

      NestedFunction item(*this, name("packet_item_" + std::to_string(c)), Type::getVoidTy(C),
                          {ptr, i32, ptr, ptr, ptr, ptr, ptr, ptr, T});
      Function *fn = item.fn;
      l = fn->getArg(0), word = fn->getArg(1), accP = fn->getArg(2), tmpP = fn->getArg(3);
      counts = fn->getArg(4), best = fn->getArg(5), outTag = fn->getArg(6), outEntering = fn->getArg(7);
      tmin = fn->getArg(8);
      vw = W;
      for (int k = 0; k < 3; ++k) {
        o[k] = B.CreateAlignedLoad(vecT(), elem(l, T, k * W), a);
        d[k] = B.CreateAlignedLoad(vecT(), elem(l, T, (3 + k) * W), a);
        inv[k] = B.CreateAlignedLoad(vecT(), elem(l, T, (6 + k) * W), a);
      }
      int tests = 0, leaves = 0;
      countBatch(c, itemCovered, tests, leaves);
      allocateBatch(W, tests, leaves);
      childBuf = stackArray(spanTy, capacity[c], "walk.child");
      mergeItemLanes(c, itemCovered);
      B.CreateRetVoid();
      itemFrames = std::max(itemFrames, item.close());

      l = walkValues[0], word = walkValues[1], accP = walkValues[2], tmpP = walkValues[3];
      counts = walkValues[4], best = walkValues[5], outTag = walkValues[6], outEntering = walkValues[7];
      tmin = walkValues[8], childBuf = walkValues[9];
      for (int k = 0; k < 3; ++k)
        o[k] = walkLineV[k], d[k] = walkLineV[3 + k], inv[k] = walkLineV[6 + k];
      batch = walkBatch;
      vw = W;
      B.CreateCall(fn, {l, word, accP, tmpP, counts, best, outTag, outEntering, tmin});
    };
    walkCases(n, head, id, nodeCase, [&](int item) {
      const int c = n.bvhItems[item];
      if (outlinesItem(c))
        outlinedItemLanes(c, wideItemCovered(n, item, covered));
      else
        mergeItemLanes(c, wideItemCovered(n, item, covered));
    });
    vw = 1;
    laneIndex = batchWidth = nullptr;
    if (frameBytes + itemFrames > kMaxFrameBytes) // (an item's frame is below the walk's while it runs)
      frameTooLarge = std::max(frameTooLarge, frameBytes + itemFrames);

    // Each lane's first crossing. A lane whose crossing moved past an entry
    // it skipped (bvhWalk's redo) walks again, alone or with others such,
    // without the prune: its union is then the whole one.
    B.SetInsertPoint(done);
    vw = W;
    Value *bestV = B.CreateAlignedLoad(vecT(), best, a), *skippedV = B.CreateAlignedLoad(vecT(), skipped, a);
    Value *redo = B.CreateAnd(B.CreateFCmpOLT(skippedV, splat(INFINITY)),
                              B.CreateNot(pastCrossingLanes(bestV, skippedV)));
    Value *redoWord = maskWord(redo);
    BasicBlock *again = BasicBlock::Create(C, "pwalk.redo", F), *finish = BasicBlock::Create(C, "pwalk.finish", F);
    B.CreateCondBr(B.CreateICmpEQ(redoWord, int32(0)), finish, again);
    B.SetInsertPoint(again);
    {
      Value *lanes = lanesOf(redoWord);
      B.CreateAlignedStore(B.CreateSelect(lanes, splat(INFINITY), bestV), best, a);
      B.CreateAlignedStore(B.CreateSelect(lanes, splat(INFINITY), skippedV), skipped, a);
      auto *vi = FixedVectorType::get(i32, W);
      auto resetI = [&](Value *arr, int v) {
        Value *old = B.CreateAlignedLoad(vi, arr, Align(4));
        B.CreateAlignedStore(B.CreateSelect(lanes, ConstantVector::getSplat(ElementCount::getFixed(W), cast<Constant>(int32(v))), old),
                             arr, Align(4));
      };
      resetI(counts, 0);
      resetI(outTag, -1);
      resetI(outEntering, 0);
      B.CreateStore(redoWord, unpruned);
      B.CreateStore(int32(0), top);
      push(int32(0), B.CreateAnd(rootWord, redoWord), rootNear);
      B.CreateBr(head);
    }
    B.SetInsertPoint(finish);
    B.CreateAlignedStore(bestV, outT, a);
    vw = 1;
    B.CreateBr(exit);
    B.SetInsertPoint(exit);
    B.CreateRetVoid();
    return F;
  }

  // --- normals -------------------------------------------------------------

  void normalCall(const ir::Part &p, Value *x, Value *n) {
    auto a = [&](int i) { return real(p.a[i]); };
    auto b = [&](int i) { return real(p.b[i]); };
    switch (p.kind) {
    case ir::PartKind::HalfSpace: B.CreateCall(k.halfSpaceNormal, {x, a(0), a(1), a(2), n}); break;
    case ir::PartKind::Sphere: B.CreateCall(k.sphereNormal, {x, a(0), a(1), a(2), n}); break;
    case ir::PartKind::Cone:
      B.CreateCall(k.coneNormal,
                   {x, a(0), a(1), a(2), b(0), b(1), b(2), real(p.s), real(kernels::coneSin(p.s)), n});
      break;
    case ir::PartKind::InfiniteCylinder:
      B.CreateCall(k.cylinderNormal, {x, a(0), a(1), a(2), b(0), b(1), b(2), n});
      break;
    }
  }

  // The world normal of leaf normal nl: normalize(A^T nl) for A =
  // leafFromWorld (normals map by the inverse transpose of worldFromLeaf).
  void worldNormal(const ir::Affine &A, Value *const nl[3], Value *n[3]) {
    for (int j = 0; j < 3; ++j) {
      Value *v = B.CreateFMul(real(A[0][j]), nl[0]);
      v = B.CreateFAdd(v, B.CreateFMul(real(A[1][j]), nl[1]));
      n[j] = B.CreateFAdd(v, B.CreateFMul(real(A[2][j]), nl[2]));
    }
    Value *len2 = B.CreateFMul(n[0], n[0]);
    len2 = B.CreateFAdd(len2, B.CreateFMul(n[1], n[1]));
    len2 = B.CreateFAdd(len2, B.CreateFMul(n[2], n[2]));
    Value *len = B.CreateUnaryIntrinsic(Intrinsic::sqrt, len2);
    for (int j = 0; j < 3; ++j)
      n[j] = B.CreateFDiv(n[j], len);
  }

  // int32 normal(o, d, t, tag, T n[3]): the outward unit normal of the
  // crossing with this tag at o + t d, and its leaf id (-1: no part).
  Function *emitNormal() {
    begin(opt.prefix + "_normal_" + suffix, i32, {ptr, ptr, T, i32, ptr}, true);
    Value *o = F->getArg(0), *d = F->getArg(1), *t = F->getArg(2), *tag = F->getArg(3);
    Value *out = F->getArg(4);
    Value *x = stackArray(T, 3, "x");
    Value *local = stackArray(T, 3, "n.leaf");
    for (int i = 0; i < 3; ++i)
      store(B.CreateFAdd(load(o, i), B.CreateFMul(t, load(d, i))), x, i);
    Value *flipped = B.CreateICmpNE(B.CreateAnd(tag, int32(1)), int32(0));
    Value *part = B.CreateAShr(tag, int32(1));
    // A table's parts: its kernel reads them from the table.
    std::vector<char> tabled(S.leaves.size(), 0);
    for (size_t i = 0; i < S.nodes.size(); ++i) {
      if (!tableOf[i])
        continue;
      for (int c : S.nodes[i].children)
        tabled[S.nodes[c].leaf] = 1;
      const TableInfo &info = tableInfo[i];
      BasicBlock *in = BasicBlock::Create(C, "table.part", F), *next = BasicBlock::Create(C, "table.next", F);
      Value *rel = B.CreateSub(part, int32(info.firstPart));
      B.CreateCondBr(B.CreateICmpULT(rel, int32(info.partCount)), in, next);
      B.SetInsertPoint(in);
      Value *leafId = B.CreateCall(k.tableNormal, {tableOf[i], rel, x, local});
      for (int j = 0; j < 3; ++j) {
        Value *v = load(local, j);
        store(B.CreateSelect(flipped, B.CreateFNeg(v), v), out, j);
      }
      B.CreateRet(leafId);
      B.SetInsertPoint(next);
    }
    BasicBlock *none = BasicBlock::Create(C, "no.part", F);
    SwitchInst *sw = B.CreateSwitch(part, none, S.partCount());
    for (const ir::Leaf &leaf : S.leaves) {
      if (tabled[leaf.id])
        continue;
      for (size_t i = 0; i < leaf.parts.size(); ++i) {
        int part = leaf.firstPart + static_cast<int>(i);
        BasicBlock *bb = BasicBlock::Create(C, "part", F);
        sw->addCase(cast<ConstantInt>(int32(part)), bb);
        B.SetInsertPoint(bb);
        Value *n[3];
        if (leaf.mapped) {
          const ir::Affine &A = leaf.leafFromWorld;
          normalCall(leaf.parts[i], mapVector(A, x, true, "x.leaf"), local);
          Value *nl[3] = {load(local, 0), load(local, 1), load(local, 2)};
          worldNormal(A, nl, n);
        } else {
          normalCall(leaf.parts[i], x, local);
          for (int j = 0; j < 3; ++j)
            n[j] = load(local, j);
        }
        for (int j = 0; j < 3; ++j)
          store(B.CreateSelect(flipped, B.CreateFNeg(n[j]), n[j]), out, j);
        B.CreateRet(int32(S.partLeaf[part]));
      }
    }
    B.SetInsertPoint(none);
    for (int j = 0; j < 3; ++j)
      store(lit(0), out, j);
    B.CreateRet(int32(-1));
    return F;
  }

  // --- entry points -----------------------------------------------------------

  // Evaluates the scene for the scalar ray (o, d) into a root-sized stack
  // array; firstOnly: only the first crossing at or after tmin is read.
  std::pair<Value *, Value *> evalInto(Function *eval, Value *o, Value *d, Value *tmin, bool firstOnly) {
    Value *spans = stackArray(spanTy, rootCapacity(), "spans");
    return {spans, B.CreateCall(eval, {o, d, spans, tmin, int32(firstOnly), lit(-INFINITY), lit(INFINITY)})};
  }

  // The small buffers of a root table union's walks (tableFirst,
  // tableCrossings: kernels::tableFirstScratchBytes), on the stack.
  Value *rootTableScratch(const Twine &label) {
    auto *scratch = cast<AllocaInst>(
        stackArray(Type::getInt8Ty(C), static_cast<int>(tableInfo[S.root].firstScratchBytes), label));
    scratch->setAlignment(Align(16));
    return scratch;
  }

  // The scene's first crossing at or after tmin for the ray (o, d), its tag
  // and direction into the slots.
  Value *firstOf(Function *eval, Value *o, Value *d, Value *tmin, Value *tag, Value *entering) {
    if (S.root >= 0 && tableOf[S.root]) { // the scene is one table union
      Value *scratch = rootTableScratch("table.first");
      Function *walk = k.tableFirst[tableInfo[S.root].kind];
      return B.CreateCall(walk, {tableOf[S.root], o, d, tmin, extent(), tag, entering, scratch});
    }
    Value *spans = stackArray(spanTy, rootCapacity(), "spans");
    if (rootBox && spineLeaf < 0)
      return B.CreateCall(k.windowedFirst,
                          {eval, o, d, spans, tmin, extent(), rootBox, ConstantPointerNull::get(ptr), tag, entering});
    if (rootBox) { // the spine leaf's span first: a line that misses it misses the scene
      scratchT0 = stackArray(T, 1, "t0");
      scratchT1 = stackArray(T, 1, "t1");
      Value *hull = stackArray(spanTy, 1, "spine");
      Value *met = leafSpan(S.leaves[spineLeaf], o, d, hull);
      BasicBlock *inside = BasicBlock::Create(C, "spine.met", F), *missed = BasicBlock::Create(C, "spine.missed", F);
      BasicBlock *join = BasicBlock::Create(C, "spine.join", F);
      B.CreateCondBr(B.CreateICmpNE(met, int32(0)), inside, missed);
      B.SetInsertPoint(missed);
      B.CreateStore(int32(-1), tag);
      B.CreateStore(int32(0), entering);
      B.CreateBr(join);
      B.SetInsertPoint(inside);
      Value *t = B.CreateCall(k.windowedFirst, {eval, o, d, spans, tmin, extent(), rootBox, hull, tag, entering});
      BasicBlock *insideEnd = B.GetInsertBlock();
      B.CreateBr(join);
      B.SetInsertPoint(join);
      PHINode *first = B.CreatePHI(T, 2, "first");
      first->addIncoming(lit(INFINITY), missed);
      first->addIncoming(t, insideEnd);
      return first;
    }
    Value *count = B.CreateCall(eval, {o, d, spans, tmin, int32(1), lit(-INFINITY), lit(INFINITY)});
    return B.CreateCall(k.firstCrossing, {spans, count, tmin, extent(), tag, entering});
  }

  Function *emitPhi(Function *eval) {
    begin(name("phi"), T, {ptr, ptr, T}, false);
    Value *o = F->getArg(0), *d = F->getArg(1), *tmin = F->getArg(2);
    Value *tag = stackArray(i32, 1, "tag"), *entering = stackArray(i32, 1, "entering");
    B.CreateRet(firstOf(eval, o, d, tmin, tag, entering));
    return F;
  }

  Function *emitHit(Function *eval, Function *normal) {
    begin(name("hit"), i32, {ptr, ptr, T, ptr}, false);
    Value *o = F->getArg(0), *d = F->getArg(1), *tmin = F->getArg(2), *out = F->getArg(3);
    Value *tagSlot = stackArray(i32, 1, "tag"), *entering = stackArray(i32, 1, "entering");
    Value *t = firstOf(eval, o, d, tmin, tagSlot, entering);
    Value *tag = B.CreateLoad(i32, tagSlot);
    BasicBlock *hitBB = BasicBlock::Create(C, "hit", F), *miss = BasicBlock::Create(C, "miss", F);
    B.CreateCondBr(B.CreateICmpSGE(tag, int32(0)), hitBB, miss);
    Value *normalPtr = nullptr;
    B.SetInsertPoint(hitBB);
    normalPtr = B.CreateStructGEP(hitTy, out, 1);
    Value *leafId = B.CreateCall(normal, {o, d, t, tag, normalPtr});
    B.CreateStore(t, B.CreateStructGEP(hitTy, out, 0));
    B.CreateStore(leafId, B.CreateStructGEP(hitTy, out, 2));
    B.CreateRet(int32(1));
    B.SetInsertPoint(miss);
    B.CreateStore(lit(INFINITY), B.CreateStructGEP(hitTy, out, 0));
    normalPtr = B.CreateStructGEP(hitTy, out, 1);
    for (int j = 0; j < 3; ++j)
      store(lit(0), normalPtr, j);
    B.CreateStore(int32(-1), B.CreateStructGEP(hitTy, out, 2));
    B.CreateRet(int32(0));
    return F;
  }

  Function *emitCrossings(Function *eval, Function *normal) {
    begin(name("crossings"), i32, {ptr, ptr, T, ptr, i32}, false);
    Value *o = F->getArg(0), *d = F->getArg(1), *tmin = F->getArg(2), *out = F->getArg(3);
    Value *cap = F->getArg(4);
    if (S.root >= 0 && tableOf[S.root]) { // the scene is one table union
      Value *scratch = rootTableScratch("table.crossings");
      Function *walk = k.tableCrossings[tableInfo[S.root].kind];
      // The kernel writes t, entering and the tag (in the leaf field) of
      // the first `cap`; here the tags become normals and leaf ids.
      Value *total = B.CreateCall(walk, {tableOf[S.root], o, d, tmin, extent(), out, cap, scratch});
      Value *some = B.CreateSelect(B.CreateICmpSLT(total, int32(0)), int32(0), total); // -1: no memory
      Value *written = B.CreateSelect(B.CreateICmpSLT(cap, some), cap, some);
      loop(written, [&](Value *i) {
        Value *c = B.CreateInBoundsGEP(crossingTy, out, {i});
        Value *t = B.CreateLoad(T, B.CreateStructGEP(crossingTy, c, 0));
        Value *tag = B.CreateLoad(i32, B.CreateStructGEP(crossingTy, c, 2));
        Value *leafId = B.CreateCall(normal, {o, d, t, tag, B.CreateStructGEP(crossingTy, c, 1)});
        B.CreateStore(leafId, B.CreateStructGEP(crossingTy, c, 2));
      });
      B.CreateRet(total);
      return F;
    }
    auto [spans, count] = evalInto(eval, o, d, tmin, false);
    int most = 2 * rootCapacity();
    Value *ts = stackArray(T, most, "ts"), *tags = stackArray(i32, most, "tags");
    Value *enter = stackArray(i32, most, "entering");
    Value *total = B.CreateCall(k.crossingList, {spans, count, tmin, extent(), ts, tags, enter});
    Value *written = B.CreateSelect(B.CreateICmpSLT(cap, total), cap, total);
    loop(written, [&](Value *i) {
      Value *c = B.CreateInBoundsGEP(crossingTy, out, {i});
      Value *t = B.CreateLoad(T, elem(ts, T, i));
      Value *tag = B.CreateLoad(i32, elem(tags, i32, i));
      Value *leafId = B.CreateCall(normal, {o, d, t, tag, B.CreateStructGEP(crossingTy, c, 1)});
      B.CreateStore(t, B.CreateStructGEP(crossingTy, c, 0));
      B.CreateStore(leafId, B.CreateStructGEP(crossingTy, c, 2));
      B.CreateStore(B.CreateLoad(i32, elem(enter, i32, i)), B.CreateStructGEP(crossingTy, c, 3));
    });
    B.CreateRet(total);
    return F;
  }

  // Lane `i` of a SoA packet into stack arrays o[3], d[3].
  void gatherRay(Value *rays, Value *i, Value *o, Value *d) {
    for (int c = 0; c < 6; ++c) {
      Value *v = B.CreateLoad(T, elem(rays, T, B.CreateAdd(i, int32(c * width))));
      store(v, c < 3 ? o : d, c % 3);
    }
  }

  // The first crossing of lane i (its tag and direction into the slots):
  // from every lane's at once (packet_first, packet_walk, or a root table's
  // tablePacketFirst), from the batch (prepare, then evalLane), or with
  // tables by the scalar evaluation of that lane's ray.
  std::function<Value *(Value *)> laneFirst(Function *eval, Function *prepare, Function *evalLane, Value *rays,
                                            Value *tmin, Value *tag, Value *entering) {
    if (packetFirstFn) { // every lane's first crossing at once (packet_first or packet_walk)
      Value *ts = stackArray(T, width, "t.lanes"), *tags = stackArray(i32, width, "tag.lanes");
      Value *ents = stackArray(i32, width, "entering.lanes");
      B.CreateCall(packetFirstFn, {rays, tmin, ts, tags, ents});
      return [=, this](Value *i) {
        B.CreateStore(B.CreateLoad(i32, elem(tags, i32, i)), tag);
        B.CreateStore(B.CreateLoad(i32, elem(ents, i32, i)), entering);
        return static_cast<Value *>(B.CreateLoad(T, elem(ts, T, i)));
      };
    }
    if (!evalLane && S.root >= 0 && tableOf[S.root]) {
      // The scene is one table union: one walk for the packet's lanes
      // (kernels::tablePacketFirst), then each lane's answer.
      Value *ts = stackArray(T, width, "t.lanes"), *tags = stackArray(i32, width, "tag.lanes");
      Value *ents = stackArray(i32, width, "entering.lanes");
      Function *walk = k.tablePacket[tableInfo[S.root].kind];
      // (scratch: for lanes left to kernels::tableFirst)
      B.CreateCall(walk, {tableOf[S.root], rays, tmin, extent(), ts, tags, ents, rootTableScratch("table.first")});
      return [=, this](Value *i) {
        B.CreateStore(B.CreateLoad(i32, elem(tags, i32, i)), tag);
        B.CreateStore(B.CreateLoad(i32, elem(ents, i32, i)), entering);
        return static_cast<Value *>(B.CreateLoad(T, elem(ts, T, i)));
      };
    }
    if (!evalLane) {
      Value *o = stackArray(T, 3, "o.lane"), *d = stackArray(T, 3, "d.lane");
      return [=, this](Value *i) {
        gatherRay(rays, i, o, d);
        return firstOf(eval, o, d, tmin, tag, entering);
      };
    }
    Value *spans = stackArray(spanTy, rootCapacity(), "spans");
    preparePacketCall(prepare, rays);
    return [=, this](Value *i) {
      Value *count = evalLaneCall(evalLane, i, width, spans);
      return static_cast<Value *>(B.CreateCall(k.firstCrossing, {spans, count, tmin, extent(), tag, entering}));
    };
  }

  Function *emitPhiPacket(Function *eval, Function *prepare, Function *evalLane) {
    begin(name("phi_packet"), Type::getVoidTy(C), {ptr, T, ptr}, false);
    Value *rays = F->getArg(0), *tmin = F->getArg(1), *out = F->getArg(2);
    Value *tag = stackArray(i32, 1, "tag"), *entering = stackArray(i32, 1, "entering");
    auto lane = laneFirst(eval, prepare, evalLane, rays, tmin, tag, entering);
    loop(int32(width), [&](Value *i) {
      Value *t = lane(i);
      B.CreateStore(t, elem(out, T, i));
    });
    B.CreateRetVoid();
    return F;
  }

  // The parts past which the packets' normals go lane by lane (every lane
  // computes every part's normal below it).
  static constexpr int kNormalPacketParts = 48;

  // hit_packet's answers for every lane from packet_first's, the normals
  // of all parts computed for every lane and each lane's own selected, in a
  // loop the vectorizer turns into W-lane code: emitNormal()'s operations
  // (the same kernels) without its switch.
  void normalsForLanes(Value *rays, Value *ts, Value *tags, Value *out, Value *leafOut) {
    Value *x = stackArray(T, 3, "x"), *local = stackArray(T, 3, "n.part");
    BranchInst *latch = loop(int32(width), [&](Value *i) {
      Value *t = B.CreateLoad(T, elem(ts, T, i)), *tag = B.CreateLoad(i32, elem(tags, i32, i));
      for (int c = 0; c < 3; ++c) {
        Value *o = B.CreateLoad(T, elem(rays, T, B.CreateAdd(i, int32(c * width))));
        Value *d = B.CreateLoad(T, elem(rays, T, B.CreateAdd(i, int32((3 + c) * width))));
        store(B.CreateFAdd(o, B.CreateFMul(t, d)), x, c);
      }
      Value *part = B.CreateAShr(tag, int32(1));
      Value *n[3] = {lit(0), lit(0), lit(0)};
      Value *leafId = int32(-1);
      for (const ir::Leaf &leaf : S.leaves) {
        Value *xl = leaf.mapped ? mapVector(leaf.leafFromWorld, x, true, "x.leaf") : x;
        for (size_t k = 0; k < leaf.parts.size(); ++k) {
          const int index = leaf.firstPart + static_cast<int>(k);
          normalCall(leaf.parts[k], xl, local);
          Value *np[3] = {load(local, 0), load(local, 1), load(local, 2)};
          if (leaf.mapped) {
            Value *m[3] = {np[0], np[1], np[2]};
            worldNormal(leaf.leafFromWorld, m, np);
          }
          Value *is = B.CreateICmpEQ(part, int32(index));
          for (int j = 0; j < 3; ++j)
            n[j] = B.CreateSelect(is, np[j], n[j]);
          leafId = B.CreateSelect(is, int32(S.partLeaf[index]), leafId);
        }
      }
      Value *flipped = B.CreateICmpNE(B.CreateAnd(tag, int32(1)), int32(0));
      Value *hit = B.CreateICmpSGE(tag, int32(0));
      B.CreateStore(B.CreateSelect(hit, t, lit(INFINITY)), elem(out, T, i));
      for (int j = 0; j < 3; ++j) {
        Value *v = B.CreateSelect(flipped, B.CreateFNeg(n[j]), n[j]);
        B.CreateStore(B.CreateSelect(hit, v, lit(0)), elem(out, T, B.CreateAdd(i, int32((1 + j) * width))));
      }
      B.CreateStore(B.CreateSelect(hit, leafId, int32(-1)), elem(leafOut, i32, i));
    });
    vectorizeLoop(latch, width);
  }

  Function *emitHitPacket(Function *eval, Function *prepare, Function *evalLane, Function *normal) {
    begin(name("hit_packet"), Type::getVoidTy(C), {ptr, T, ptr, ptr}, false);
    Value *rays = F->getArg(0), *tmin = F->getArg(1), *out = F->getArg(2), *leafOut = F->getArg(3);
    if (packetFirstFn && S.partCount() <= kNormalPacketParts) {
      Value *ts = stackArray(T, width, "t.lanes"), *tags = stackArray(i32, width, "tag.lanes");
      Value *ents = stackArray(i32, width, "entering.lanes");
      B.CreateCall(packetFirstFn, {rays, tmin, ts, tags, ents});
      // A packet that hits nothing (a camera's rays past the scene) needs
      // no normals: its lanes' answers are misses.
      auto *vecTags = B.CreateAlignedLoad(FixedVectorType::get(i32, width), tags, Align(4));
      Value *hits = B.CreateBitCast(B.CreateICmpSGE(vecTags, ConstantInt::get(vecTags->getType(), 0)),
                                    IntegerType::get(C, width));
      BasicBlock *some = BasicBlock::Create(C, "packet.hits", F), *none = BasicBlock::Create(C, "packet.misses", F);
      B.CreateCondBr(B.CreateICmpEQ(hits, ConstantInt::get(hits->getType(), 0)), none, some);
      B.SetInsertPoint(some);
      normalsForLanes(rays, ts, tags, out, leafOut);
      B.CreateRetVoid();
      B.SetInsertPoint(none);
      loop(int32(width), [&](Value *i) {
        B.CreateStore(lit(INFINITY), elem(out, T, i));
        for (int j = 0; j < 3; ++j)
          B.CreateStore(lit(0), elem(out, T, B.CreateAdd(i, int32((1 + j) * width))));
        B.CreateStore(int32(-1), elem(leafOut, i32, i));
      });
      B.CreateRetVoid();
      return F;
    }
    Value *o = stackArray(T, 3, "o"), *d = stackArray(T, 3, "d");
    Value *tagSlot = stackArray(i32, 1, "tag"), *entering = stackArray(i32, 1, "entering");
    auto lane = laneFirst(eval, prepare, evalLane, rays, tmin, tagSlot, entering);
    Value *n = stackArray(T, 3, "n");
    // (Not widened: with the answers in arrays the vectorizer would gather
    // every lane's normal under masks, slower than a hit lane's branch.)
    BranchInst *latch = loop(int32(width), [&](Value *i) {
      Value *t = lane(i);
      Value *tag = B.CreateLoad(i32, tagSlot);
      BasicBlock *hitBB = BasicBlock::Create(C, "hit", F), *miss = BasicBlock::Create(C, "miss", F);
      BasicBlock *next = BasicBlock::Create(C, "lane.done", F);
      B.CreateCondBr(B.CreateICmpSGE(tag, int32(0)), hitBB, miss);
      B.SetInsertPoint(hitBB);
      gatherRay(rays, i, o, d);
      Value *leafId = B.CreateCall(normal, {o, d, t, tag, n});
      B.CreateStore(t, elem(out, T, i));
      for (int j = 0; j < 3; ++j)
        B.CreateStore(load(n, j), elem(out, T, B.CreateAdd(i, int32((1 + j) * width))));
      B.CreateStore(leafId, elem(leafOut, i32, i));
      B.CreateBr(next);
      B.SetInsertPoint(miss);
      B.CreateStore(lit(INFINITY), elem(out, T, i));
      for (int j = 0; j < 3; ++j)
        B.CreateStore(lit(0), elem(out, T, B.CreateAdd(i, int32((1 + j) * width))));
      B.CreateStore(int32(-1), elem(leafOut, i32, i));
      B.CreateBr(next);
      B.SetInsertPoint(next);
    });
    keepScalar(latch);
    B.CreateRetVoid();
    return F;
  }

  // csgc_jit_<entry>(const void *self, args...) -> <prefix>_<entry>(args...)
  void emitThunk(Function *target) {
    std::vector<Type *> params{ptr};
    for (Type *t : target->getFunctionType()->params())
      params.push_back(t);
    std::string entry = target->getName().str().substr(opt.prefix.size() + 1);
    begin(opt.thunkPrefix + "_" + entry, target->getReturnType(), params, false);
    std::vector<Value *> args;
    for (unsigned i = 1; i < F->arg_size(); ++i)
      args.push_back(F->getArg(i));
    Value *r = B.CreateCall(target, args);
    if (target->getReturnType()->isVoidTy())
      B.CreateRetVoid();
    else
      B.CreateRet(r);
  }
};

// Reads the bodies of the kernels the scene's functions call, directly or
// not, and drops the others unread (parsing the whole bitcode cost every
// module several milliseconds).
Error materializeReached(Module &m) {
  std::vector<Function *> work;
  std::unordered_set<Function *> seen;
  for (Function &f : m)
    if (!f.isMaterializable() && !f.isDeclaration() && seen.insert(&f).second)
      work.push_back(&f);
  while (!work.empty()) {
    Function *f = work.back();
    work.pop_back();
    for (BasicBlock &bb : *f)
      for (Instruction &i : bb)
        for (Value *op : i.operands()) {
          auto *g = dyn_cast<Function>(op->stripPointerCasts());
          if (!g || !seen.insert(g).second)
            continue;
          if (g->isMaterializable())
            if (Error e = g->materialize())
              return e;
          if (!g->isDeclaration())
            work.push_back(g);
        }
  }
  for (auto it = m.begin(); it != m.end();) {
    Function &f = *it++;
    if (f.isMaterializable())
      f.eraseFromParent();
  }
  return m.materializeAll();
}

} // namespace

Expected<std::unique_ptr<Module>> buildSceneModule(LLVMContext &context, const ir::Scene &scene,
                                                   const CodegenOptions &opt) {
  if (scene.root >= static_cast<int>(scene.nodes.size()))
    return internalError("scene root out of range");
  const unsigned char *bytes = opt.fma ? embedded::kKernelsBitcode_fast : embedded::kKernelsBitcode_off;
  std::size_t size = opt.fma ? embedded::kKernelsBitcode_fastSize : embedded::kKernelsBitcode_offSize;
  MemoryBufferRef buffer(StringRef(reinterpret_cast<const char *>(bytes), size), "csgc_kernels");
  // Lazily: a body is read only when the scene's code reaches it (below).
  Expected<std::unique_ptr<Module>> parsed = getLazyBitcodeModule(buffer, context);
  if (!parsed)
    return parsed.takeError();
  std::unique_ptr<Module> m = std::move(*parsed);
  m->setModuleIdentifier(scene.name.empty() ? "scene" : scene.name);
  // The kernels exist only to be inlined into this scene's code; the
  // target's CPU and features are set on every function by the caller.
  if (opt.hostKernels)
    for (const HostKernel &h : hostKernels())
      if (Function *f = m->getFunction(StringRef(h.name.data(), h.name.size()))) {
        f->deleteBody();
        f->setLinkage(GlobalValue::ExternalLinkage);
      }
  for (Function &f : *m) {
    if (f.isDeclaration())
      continue;
    f.setLinkage(GlobalValue::InternalLinkage);
    f.setComdat(nullptr);
    f.removeFnAttr(Attribute::OptimizeNone);
    f.removeFnAttr("target-cpu");
    f.removeFnAttr("target-features");
    f.removeFnAttr("tune-cpu");
    // A kernel the source marks noinline (a rare path kept out of a hot
    // loop's code) stays a call.
    if (f.hasFnAttribute(Attribute::NoInline))
      continue;
    // The span-list kernels work on run-time data only, so inlining them at
    // every boolean buys little and costs compile time: the inliner decides.
    // (Not the packet lists' kernels: their capacities are constants of the
    // call, which unroll their loops.)
    StringRef n = f.getName();
    bool listKernel = !n.starts_with("csgc_k_packet_") &&
                      (n.contains("_union_") || n.contains("_intersection_") || n.contains("_difference_") ||
                       n.contains("_first_crossing_") || n.contains("_crossing_list_") || n.contains("_table_"));
    if (!listKernel)
      f.addFnAttr(Attribute::AlwaysInline);
  }
  for (bool f32 : {false, true}) {
    if (f32 ? !opt.f32 : !opt.f64)
      continue;
    PrecisionCodegen gen(*m, scene, opt, f32);
    if (Error e = gen.emit())
      return e;
  }
  if (Error e = materializeReached(*m))
    return e;
  std::string problems;
  raw_string_ostream os(problems);
  if (verifyModule(*m, &os))
    return internalError("generated code does not verify: " + os.str());
  return m;
}

} // namespace csgc::jit
