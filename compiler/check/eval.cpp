// eval.cpp: constant expressions, OpenSCAD's operators and scope rules.
#include "compiler/check/eval.h"

#include "compiler/check/builtins.h"

#include <cmath>
#include <cstdlib>

namespace csgc::check {

using ast::BinaryOp;
using ast::ExprKind;

namespace {

const char *opSpelling(BinaryOp op) {
  switch (op) {
  case BinaryOp::Add: return "+";
  case BinaryOp::Sub: return "-";
  case BinaryOp::Mul: return "*";
  case BinaryOp::Div: return "/";
  case BinaryOp::Mod: return "%";
  case BinaryOp::Lt: return "<";
  case BinaryOp::Le: return "<=";
  case BinaryOp::Gt: return ">";
  case BinaryOp::Ge: return ">=";
  case BinaryOp::Eq: return "==";
  case BinaryOp::Ne: return "!=";
  case BinaryOp::And: return "&&";
  case BinaryOp::Or: return "||";
  }
  return "?";
}

// A non-empty vector of equally long, non-empty vectors of numbers.
bool isMatrix(const Value &v) {
  if (!v.isVector() || v.items.empty())
    return false;
  for (const Value &row : v.items)
    if (!row.isNumberVector() || row.items.empty() || row.items.size() != v.items[0].items.size())
      return false;
  return true;
}

// The number of values in v, itself included.
uint64_t valueCount(const Value &v) {
  uint64_t n = 1;
  for (const Value &item : v.items)
    n += valueCount(item);
  return n;
}

} // namespace

bool Evaluator::charge(uint64_t cost, SourceRange at) {
  const bool wasOver = work_ > kMaxEvalWork;
  work_ = cost > kMaxEvalWork ? kMaxEvalWork + 1 : work_ + cost;
  if (work_ <= kMaxEvalWork)
    return true;
  if (!wasOver)
    diags_.error(at, "constant expressions make too many values (limit " + std::to_string(kMaxEvalWork) + ")");
  return false;
}

void Scope::define(const std::vector<ast::StmtPtr> &statements) {
  for (const auto &stmt : statements)
    if (stmt->kind == ast::StmtKind::Assignment && stmt->value)
      slots_[stmt->name] = Slot{stmt.get(), State::Unevaluated, Value{}};
}

std::optional<Value> Evaluator::lookupIfDefined(const std::string &name, SourceRange use, const Scope &scope) {
  for (const Scope *s = &scope; s; s = s->parent_) {
    auto it = s->slots_.find(name);
    if (it == s->slots_.end())
      continue;
    Scope::Slot &slot = it->second;
    switch (slot.state) {
    case Scope::State::Done: {
      if (!charge(valueCount(slot.value), use))
        return std::nullopt;
      Value v = slot.value;
      v.range = use; // a type error about the value points at this use
      return v;
    }
    case Scope::State::Failed:
      return std::nullopt; // reported where it was evaluated
    case Scope::State::Evaluating:
      diags_.error(use, "constant '" + name + "' refers to itself");
      return std::nullopt;
    case Scope::State::Unevaluated: {
      if (depth_ >= kMaxConstantDepth) {
        diags_.error(use, "constants refer to each other too deeply (more than " +
                              std::to_string(kMaxConstantDepth) + " levels)");
        return std::nullopt;
      }
      slot.state = Scope::State::Evaluating;
      ++depth_;
      std::optional<Value> v = eval(*slot.assignment->value, *s);
      --depth_;
      slot.state = v ? Scope::State::Done : Scope::State::Failed;
      if (!v)
        return std::nullopt;
      slot.value = *v;
      if (!charge(valueCount(slot.value), use))
        return std::nullopt;
      Value result = *v;
      result.range = use;
      return result;
    }
    }
  }
  return std::nullopt;
}

std::optional<Value> Evaluator::lookup(const std::string &name, SourceRange use, const Scope &scope) {
  for (const Scope *s = &scope; s; s = s->parent_)
    if (s->slots_.count(name))
      return lookupIfDefined(name, use, scope);
  // OpenSCAD's special variables have defaults; everything else must be assigned.
  if (name == "$fn" || name == "$t")
    return Value::fromNumber(0, use);
  if (name == "$fa")
    return Value::fromNumber(12, use);
  if (name == "$fs")
    return Value::fromNumber(2, use);
  diags_.error(use, "unknown name '" + name + "'");
  return std::nullopt;
}

std::optional<Value> Evaluator::finiteOrError(std::optional<Value> v, SourceRange range) {
  if (v && !allFinite(*v)) {
    diags_.error(range, "arithmetic result is not finite");
    return std::nullopt;
  }
  return v;
}

std::optional<Value> Evaluator::eval(const ast::Expr &expr, const Scope &scope) {
  if (nesting_ >= kMaxEvalNesting) {
    diags_.error(expr.range, "constants and expressions nest too deeply (limit " +
                                 std::to_string(kMaxEvalNesting) + " levels)");
    return std::nullopt;
  }
  struct Level {
    int &n;
    explicit Level(int &n) : n(++n) {}
    ~Level() { --n; }
  } level(nesting_);
  switch (expr.kind) {
  case ExprKind::Number: return evalNumber(expr);
  case ExprKind::Bool: return Value::fromBool(expr.boolean, expr.range);
  case ExprKind::Undef: return Value::undef(expr.range);
  case ExprKind::String: return Value::fromString(expr.text, expr.range);
  case ExprKind::Name: return lookup(expr.text, expr.range, scope);
  case ExprKind::Vector: {
    std::vector<Value> items;
    bool ok = true;
    for (const auto &e : expr.operands) {
      // every element is evaluated, so several bad elements are all reported
      std::optional<Value> v = eval(*e, scope);
      if (v)
        items.push_back(std::move(*v));
      else
        ok = false;
    }
    if (!ok)
      return std::nullopt;
    return Value::fromVector(std::move(items), expr.range);
  }
  case ExprKind::Call: return finiteOrError(evalCall(expr, scope), expr.range);
  case ExprKind::Unary: return finiteOrError(evalUnary(expr, scope), expr.range);
  case ExprKind::Binary: return finiteOrError(evalBinary(expr, scope), expr.range);
  case ExprKind::Ternary: {
    std::optional<Value> cond = eval(*expr.operands[0], scope);
    if (!cond)
      return std::nullopt;
    return eval(*expr.operands[truthy(*cond) ? 1 : 2], scope);
  }
  case ExprKind::Index: return evalIndex(expr, scope);
  case ExprKind::Error: return std::nullopt;
  }
  return std::nullopt;
}

std::optional<Value> Evaluator::evalIndex(const ast::Expr &expr, const Scope &scope) {
  std::optional<Value> v = eval(*expr.operands[0], scope);
  std::optional<Value> i = eval(*expr.operands[1], scope);
  if (!v || !i)
    return std::nullopt;
  if (!v->isVector() && v->kind != Value::Kind::String) {
    diags_.error(v->range, "expected a vector or a string to index, got " + describe(*v));
    return std::nullopt;
  }
  if (!i->isNumber()) {
    diags_.error(i->range, "expected a number, got " + describe(*i));
    return std::nullopt;
  }
  size_t size = v->isVector() ? v->items.size() : v->string.size();
  if (i->number != std::floor(i->number) || i->number < 0 || i->number >= static_cast<Real>(size)) {
    diags_.error(i->range, "index " + formatNumber(i->number) + " is out of range for " + describe(*v));
    return std::nullopt;
  }
  size_t k = static_cast<size_t>(i->number);
  if (v->isVector()) {
    Value item = v->items[k];
    item.range = expr.range;
    return item;
  }
  return Value::fromString(v->string.substr(k, 1), expr.range);
}

std::optional<Value> Evaluator::evalNumber(const ast::Expr &expr) {
  // Re-read the literal in extended precision: Expr::number is only a double.
  Real x = expr.number;
  if (!expr.text.empty())
    x = parseDecimal(expr.text);
  if (!allFinite(Value::fromNumber(x, expr.range))) {
    diags_.error(expr.range, "number is too large to represent");
    return std::nullopt;
  }
  return Value::fromNumber(x, expr.range);
}

std::optional<Value> Evaluator::evalCall(const ast::Expr &expr, const Scope &scope) {
  if (!isBuiltinFunction(expr.text)) {
    diags_.error(expr.range, "unknown function '" + expr.text + "'");
    return std::nullopt;
  }
  std::vector<Value> args;
  bool ok = true;
  for (const ast::Arg &arg : expr.args) {
    if (!arg.name.empty()) {
      diags_.error(arg.range, "unknown argument '" + arg.name + "' for " + expr.text);
      ok = false;
      continue;
    }
    std::optional<Value> v = eval(*arg.value, scope);
    if (v)
      args.push_back(std::move(*v));
    else
      ok = false;
  }
  if (!ok)
    return std::nullopt;
  return callBuiltin(expr.text, args, expr.range, diags_);
}

std::optional<Value> Evaluator::evalUnary(const ast::Expr &expr, const Scope &scope) {
  std::optional<Value> v = eval(*expr.operands[0], scope);
  if (!v)
    return std::nullopt;
  switch (expr.unaryOp) {
  case ast::UnaryOp::Not: return Value::fromBool(!truthy(*v), expr.range);
  case ast::UnaryOp::Plus: return scaleBy(*v, 1, false, expr.range);
  case ast::UnaryOp::Neg: return scaleBy(*v, -1, false, expr.range);
  }
  return std::nullopt;
}

std::optional<Value> Evaluator::evalBinary(const ast::Expr &expr, const Scope &scope) {
  // && and || short-circuit, as in OpenSCAD
  if (expr.binaryOp == BinaryOp::And || expr.binaryOp == BinaryOp::Or) {
    std::optional<Value> a = eval(*expr.operands[0], scope);
    if (!a)
      return std::nullopt;
    bool left = truthy(*a);
    if (left == (expr.binaryOp == BinaryOp::Or))
      return Value::fromBool(left, expr.range);
    std::optional<Value> b = eval(*expr.operands[1], scope);
    if (!b)
      return std::nullopt;
    return Value::fromBool(truthy(*b), expr.range);
  }
  std::optional<Value> a = eval(*expr.operands[0], scope);
  std::optional<Value> b = eval(*expr.operands[1], scope);
  if (!a || !b)
    return std::nullopt;
  return arithmetic(expr.binaryOp, *a, *b, expr.range);
}

// k * v for a number or a (nested) vector of numbers; v / k when `divide`.
std::optional<Value> Evaluator::scaleBy(const Value &v, Real k, bool divide, SourceRange range) {
  if (v.isNumber())
    return Value::fromNumber(divide ? v.number / k : v.number * k, range);
  if (v.isVector()) {
    std::vector<Value> items;
    for (const Value &item : v.items) {
      std::optional<Value> s = scaleBy(item, k, divide, item.range);
      if (!s)
        return std::nullopt;
      items.push_back(std::move(*s));
    }
    return Value::fromVector(std::move(items), range);
  }
  diags_.error(v.range, "expected a number, got " + describe(v));
  return std::nullopt;
}

std::optional<Value> Evaluator::multiply(const Value &a, const Value &b, SourceRange range) {
  if (a.isNumber() && b.isNumber())
    return Value::fromNumber(a.number * b.number, range);
  if (a.isNumber() && b.isVector())
    return scaleBy(b, a.number, false, range);
  if (a.isVector() && b.isNumber())
    return scaleBy(a, b.number, false, range);
  if (a.isNumberVector() && b.isNumberVector()) { // dot product
    if (a.items.size() != b.items.size()) {
      diags_.error(range, "'*' needs vectors of the same length, got " + std::to_string(a.items.size()) +
                              " and " + std::to_string(b.items.size()));
      return std::nullopt;
    }
    Real sum = 0;
    for (size_t i = 0; i < a.items.size(); ++i)
      sum += a.items[i].number * b.items[i].number;
    return Value::fromNumber(sum, range);
  }
  if (isMatrix(a) && (b.isNumberVector() || isMatrix(b))) {
    // matrix * vector, matrix * matrix: rows of a against columns of b
    size_t inner = a.items[0].items.size();
    bool bIsVector = b.isNumberVector();
    if (b.items.size() != inner) {
      diags_.error(range, "'*' needs matching sizes, got a matrix with " + std::to_string(inner) +
                              " columns and " + describe(b));
      return std::nullopt;
    }
    size_t cols = bIsVector ? 1 : b.items[0].items.size();
    if (!charge(uint64_t(a.items.size()) * cols * inner, range))
      return std::nullopt;
    std::vector<Value> rows;
    for (const Value &row : a.items) {
      std::vector<Value> out;
      for (size_t j = 0; j < cols; ++j) {
        Real sum = 0;
        for (size_t k = 0; k < inner; ++k)
          sum += row.items[k].number * (bIsVector ? b.items[k].number : b.items[k].items[j].number);
        out.push_back(Value::fromNumber(sum, range));
      }
      rows.push_back(bIsVector ? out[0] : Value::fromVector(std::move(out), range));
    }
    return Value::fromVector(std::move(rows), range);
  }
  if (a.isNumberVector() && isMatrix(b)) { // row vector * matrix
    if (a.items.size() != b.items.size()) {
      diags_.error(range, "'*' needs matching sizes, got " + describe(a) + " and a matrix with " +
                              std::to_string(b.items.size()) + " rows");
      return std::nullopt;
    }
    if (!charge(uint64_t(a.items.size()) * b.items[0].items.size(), range))
      return std::nullopt;
    std::vector<Value> out;
    for (size_t j = 0; j < b.items[0].items.size(); ++j) {
      Real sum = 0;
      for (size_t k = 0; k < a.items.size(); ++k)
        sum += a.items[k].number * b.items[k].items[j].number;
      out.push_back(Value::fromNumber(sum, range));
    }
    return Value::fromVector(std::move(out), range);
  }
  const Value &bad = (a.isNumber() || a.isVector()) ? b : a;
  diags_.error(bad.range, "expected a number or a vector, got " + describe(bad));
  return std::nullopt;
}

std::optional<Value> Evaluator::arithmetic(BinaryOp op, const Value &a, const Value &b, SourceRange range) {
  auto expectNumber = [&](const Value &v) {
    diags_.error(v.range, "expected a number, got " + describe(v));
    return std::nullopt;
  };
  switch (op) {
  case BinaryOp::Add:
  case BinaryOp::Sub: {
    if (a.isNumber() && b.isNumber())
      return Value::fromNumber(op == BinaryOp::Add ? a.number + b.number : a.number - b.number, range);
    if (a.isVector() && b.isVector()) {
      if (a.items.size() != b.items.size()) {
        diags_.error(range, std::string("'") + opSpelling(op) + "' needs vectors of the same length, got " +
                                std::to_string(a.items.size()) + " and " + std::to_string(b.items.size()));
        return std::nullopt;
      }
      std::vector<Value> items;
      for (size_t i = 0; i < a.items.size(); ++i) {
        std::optional<Value> item = arithmetic(op, a.items[i], b.items[i], a.items[i].range);
        if (!item)
          return std::nullopt;
        items.push_back(std::move(*item));
      }
      return Value::fromVector(std::move(items), range);
    }
    if (a.isVector()) {
      diags_.error(b.range, "expected a vector, got " + describe(b));
      return std::nullopt;
    }
    return expectNumber(a.isNumber() ? b : a);
  }
  case BinaryOp::Mul: return multiply(a, b, range);
  case BinaryOp::Div:
    if (a.isNumber() && b.isNumber())
      return Value::fromNumber(a.number / b.number, range);
    if (a.isVector() && b.isNumber())
      return scaleBy(a, b.number, true, range);
    return expectNumber(a.isNumber() || a.isVector() ? b : a);
  case BinaryOp::Mod:
    if (a.isNumber() && b.isNumber())
      return Value::fromNumber(std::fmod(a.number, b.number), range);
    return expectNumber(a.isNumber() ? b : a);
  case BinaryOp::Lt:
  case BinaryOp::Le:
  case BinaryOp::Gt:
  case BinaryOp::Ge: {
    int cmp;
    if (a.isNumber() && b.isNumber())
      cmp = a.number < b.number ? -1 : a.number > b.number ? 1 : 0;
    else if (a.kind == Value::Kind::String && b.kind == Value::Kind::String)
      cmp = a.string.compare(b.string) < 0 ? -1 : a.string == b.string ? 0 : 1;
    else
      return expectNumber(a.isNumber() ? b : a);
    bool r = op == BinaryOp::Lt ? cmp < 0 : op == BinaryOp::Le ? cmp <= 0 : op == BinaryOp::Gt ? cmp > 0 : cmp >= 0;
    return Value::fromBool(r, range);
  }
  case BinaryOp::Eq: return Value::fromBool(equalValues(a, b), range);
  case BinaryOp::Ne: return Value::fromBool(!equalValues(a, b), range);
  case BinaryOp::And:
  case BinaryOp::Or: return Value::fromBool(op == BinaryOp::And ? truthy(a) && truthy(b) : truthy(a) || truthy(b), range);
  }
  return std::nullopt;
}

} // namespace csgc::check
