// eval.h: evaluating constant expressions in nested scopes.
//
// OpenSCAD's rule: in each scope (the file, or one `{ }` block) a name has
// the value of its last assignment there, visible in the whole scope and in
// nested scopes; inner blocks shadow outer ones. Constants are evaluated
// lazily, on first use, in the scope that defines them, so a cycle
// (a = b; b = a + 1;) is found as re-entry and reported, not followed.
#pragma once

#include "compiler/check/value.h"
#include "compiler/parse/ast.h"
#include "compiler/source/diagnostics.h"

#include <cstdint>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

namespace csgc::check {

class Scope {
public:
  explicit Scope(const Scope *parent = nullptr) : parent_(parent) {}

  // Records the assignments among `statements`; the last one of a name wins.
  void define(const std::vector<ast::StmtPtr> &statements);

private:
  friend class Evaluator;
  enum class State { Unevaluated, Evaluating, Done, Failed };
  struct Slot {
    const ast::Stmt *assignment = nullptr;
    State state = State::Unevaluated;
    Value value;
  };

  const Scope *parent_;
  // Filled by define() before any lookup; lookups only change a slot's
  // state and value, so references into the map stay valid while nested
  // evaluations run.
  mutable std::unordered_map<std::string, Slot> slots_;
};

// How deep constants may refer to constants (a0 = a1; a1 = a2; ...). The
// parser bounds the nesting of one expression; this bounds chains of names,
// so no input can overflow the stack.
constexpr int kMaxConstantDepth = 1000;
// How deep evaluation may recurse in all, names and operators together: each
// expression is bounded by the parser (kMaxNesting) and each chain of names by
// kMaxConstantDepth, but a chain of deep expressions multiplies the two
// (1000 x 256 levels would overflow an 8 MiB stack).
constexpr int kMaxEvalNesting = 2500;
// How many values the evaluation of one file may copy or compute in all
// (a name's value is copied at each use, a matrix product costs rows x cols x
// inner): a = [1, 1]; b = [a, a]; c = [b, b]; ... doubles at each step, so
// without a budget a short file could ask for more memory or time than exists.
constexpr uint64_t kMaxEvalWork = 2'000'000;

class Evaluator {
public:
  explicit Evaluator(DiagnosticSink &diags) : diags_(diags) {}

  // The value of `expr` in `scope`; std::nullopt after an error was reported
  // (or for a syntax-error placeholder, which the parser already reported).
  std::optional<Value> eval(const ast::Expr &expr, const Scope &scope);

  // The value of constant `name` used at `use`.
  std::optional<Value> lookup(const std::string &name, SourceRange use, const Scope &scope);

  // Like lookup, but an unassigned name gives nullopt without an error
  // (for $fn and friends, which have defaults).
  std::optional<Value> lookupIfDefined(const std::string &name, SourceRange use, const Scope &scope);

private:
  std::optional<Value> evalNumber(const ast::Expr &expr);
  std::optional<Value> evalCall(const ast::Expr &expr, const Scope &scope);
  std::optional<Value> evalIndex(const ast::Expr &expr, const Scope &scope);
  std::optional<Value> evalUnary(const ast::Expr &expr, const Scope &scope);
  std::optional<Value> evalBinary(const ast::Expr &expr, const Scope &scope);
  std::optional<Value> arithmetic(ast::BinaryOp op, const Value &a, const Value &b, SourceRange range);
  std::optional<Value> multiply(const Value &a, const Value &b, SourceRange range);
  std::optional<Value> scaleBy(const Value &v, Real k, bool divide, SourceRange range);
  std::optional<Value> finiteOrError(std::optional<Value> v, SourceRange range);

  // Adds `cost` to the work done (kMaxEvalWork); false, and one report, past it.
  bool charge(uint64_t cost, SourceRange at);

  DiagnosticSink &diags_;
  int depth_ = 0; // constants being evaluated, outermost first
  uint64_t work_ = 0;
  int nesting_ = 0; // eval() calls in progress
};

} // namespace csgc::check
