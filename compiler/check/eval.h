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

  DiagnosticSink &diags_;
  int depth_ = 0; // constants being evaluated, outermost first
};

} // namespace csgc::check
