// builtins.cpp: OpenSCAD's math functions over values.
#include "compiler/check/builtins.h"

#include <cmath>
#include <limits>

namespace csgc::check {

namespace {

// The angle reduced to [0, 360), so exact cases can be compared exactly.
Real reduceDegrees(Real degrees) {
  Real r = std::fmod(degrees, Real(360));
  if (r < 0)
    r += 360;
  return r;
}

constexpr Real kDegToRad = kPi / 180;
constexpr Real kRadToDeg = 180 / kPi;

struct Builtin {
  std::string_view name;
  int minArgs, maxArgs; // maxArgs < 0: any number
};

constexpr Builtin kBuiltins[] = {
    {"sin", 1, 1},   {"cos", 1, 1},  {"tan", 1, 1},   {"asin", 1, 1}, {"acos", 1, 1},
    {"atan", 1, 1},  {"atan2", 2, 2}, {"sqrt", 1, 1}, {"abs", 1, 1},  {"sign", 1, 1},
    {"min", 1, -1},  {"max", 1, -1}, {"pow", 2, 2},   {"exp", 1, 1},  {"ln", 1, 1},
    {"log", 1, 2},   {"floor", 1, 1}, {"ceil", 1, 1}, {"round", 1, 1}, {"norm", 1, 1},
    {"len", 1, 1},   {"concat", 0, -1},
};

const Builtin *findBuiltin(std::string_view name) {
  for (const Builtin &b : kBuiltins)
    if (b.name == name)
      return &b;
  return nullptr;
}

std::string plural(int n, const char *word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

} // namespace

Real sinDegrees(Real degrees) {
  if (!std::isfinite(degrees))
    return std::numeric_limits<Real>::quiet_NaN();
  Real r = reduceDegrees(degrees);
  if (r == 0 || r == 180) return 0;
  if (r == 90) return 1;
  if (r == 270) return -1;
  if (r == 30 || r == 150) return 0.5L;
  if (r == 210 || r == 330) return -0.5L;
  return std::sin(r * kDegToRad);
}

Real cosDegrees(Real degrees) {
  if (!std::isfinite(degrees))
    return std::numeric_limits<Real>::quiet_NaN();
  Real r = reduceDegrees(degrees);
  if (r == 90 || r == 270) return 0;
  if (r == 0) return 1;
  if (r == 180) return -1;
  if (r == 60 || r == 300) return 0.5L;
  if (r == 120 || r == 240) return -0.5L;
  return std::cos(r * kDegToRad);
}

Real tanDegrees(Real degrees) {
  if (!std::isfinite(degrees))
    return std::numeric_limits<Real>::quiet_NaN();
  Real r = reduceDegrees(degrees);
  if (r == 0 || r == 180) return 0;
  if (r == 45 || r == 225) return 1;
  if (r == 135 || r == 315) return -1;
  if (r == 90 || r == 270) return std::numeric_limits<Real>::infinity();
  return std::tan(r * kDegToRad);
}

bool isBuiltinFunction(std::string_view name) { return findBuiltin(name) != nullptr; }

std::optional<Value> callBuiltin(std::string_view name, const std::vector<Value> &args,
                                 SourceRange callRange, DiagnosticSink &diags) {
  const Builtin *b = findBuiltin(name);
  if (!b) {
    diags.error(callRange, "unknown function '" + std::string(name) + "'");
    return std::nullopt;
  }
  int n = static_cast<int>(args.size());
  if (n < b->minArgs || (b->maxArgs >= 0 && n > b->maxArgs)) {
    std::string expected = b->maxArgs < 0 ? "at least " + plural(b->minArgs, "argument")
                           : b->minArgs == b->maxArgs
                               ? plural(b->minArgs, "argument")
                               : std::to_string(b->minArgs) + " or " + plural(b->maxArgs, "argument");
    diags.error(callRange, std::string(name) + " takes " + expected + ", got " + std::to_string(n));
    return std::nullopt;
  }

  auto number = [&](int i) -> std::optional<Real> {
    if (!args[i].isNumber()) {
      diags.error(args[i].range, "expected a number, got " + describe(args[i]));
      return std::nullopt;
    }
    return args[i].number;
  };
  auto result = [&](Real x) { return Value::fromNumber(x, callRange); };

  // One-number functions.
  if (b->minArgs == 1 && b->maxArgs == 1 && name != "norm" && name != "len") {
    auto x = number(0);
    if (!x)
      return std::nullopt;
    Real v = *x;
    if (name == "sin") return result(sinDegrees(v));
    if (name == "cos") return result(cosDegrees(v));
    if (name == "tan") return result(tanDegrees(v));
    if (name == "asin") return result(std::asin(v) * kRadToDeg);
    if (name == "acos") return result(std::acos(v) * kRadToDeg);
    if (name == "atan") return result(std::atan(v) * kRadToDeg);
    if (name == "sqrt") return result(std::sqrt(v));
    if (name == "abs") return result(std::fabs(v));
    if (name == "sign") return result(v > 0 ? 1 : v < 0 ? -1 : 0);
    if (name == "exp") return result(std::exp(v));
    if (name == "ln") return result(std::log(v));
    if (name == "floor") return result(std::floor(v));
    if (name == "ceil") return result(std::ceil(v));
    if (name == "round") return result(std::round(v)); // halves away from zero, as OpenSCAD
  }
  if (name == "log") {
    if (n == 1) {
      auto x = number(0);
      return x ? std::optional<Value>(result(std::log10(*x))) : std::nullopt;
    }
    auto base = number(0), x = number(1);
    if (!base || !x)
      return std::nullopt;
    return result(std::log(*x) / std::log(*base));
  }
  if (name == "atan2" || name == "pow") {
    auto x = number(0), y = number(1);
    if (!x || !y)
      return std::nullopt;
    return result(name == "pow" ? std::pow(*x, *y) : std::atan2(*x, *y) * kRadToDeg);
  }
  if (name == "min" || name == "max") {
    // min(a, b, ...) or min(vector)
    std::vector<Value> items = args;
    if (n == 1 && args[0].isVector()) {
      items = args[0].items;
      if (items.empty()) {
        diags.error(args[0].range, std::string(name) + " of an empty vector");
        return std::nullopt;
      }
    }
    std::optional<Real> best;
    for (const Value &item : items) {
      if (!item.isNumber()) {
        diags.error(item.range, "expected a number, got " + describe(item));
        return std::nullopt;
      }
      if (!best || (name == "min" ? item.number < *best : item.number > *best))
        best = item.number;
    }
    return result(*best);
  }
  if (name == "norm") {
    if (!args[0].isNumberVector()) {
      diags.error(args[0].range, "expected a vector of numbers, got " + describe(args[0]));
      return std::nullopt;
    }
    Real sum = 0;
    for (const Value &item : args[0].items)
      sum += item.number * item.number;
    return result(std::sqrt(sum));
  }
  if (name == "len") {
    if (args[0].kind == Value::Kind::String)
      return result(static_cast<Real>(args[0].string.size()));
    if (args[0].isVector())
      return result(static_cast<Real>(args[0].items.size()));
    diags.error(args[0].range, "expected a vector or a string, got " + describe(args[0]));
    return std::nullopt;
  }
  if (name == "concat") {
    // OpenSCAD: vectors are spliced, anything else is appended as one element
    std::vector<Value> items;
    for (const Value &a : args) {
      if (a.isVector())
        items.insert(items.end(), a.items.begin(), a.items.end());
      else
        items.push_back(a);
    }
    return Value::fromVector(std::move(items), callRange);
  }
  diags.error(callRange, "internal compiler error: builtin '" + std::string(name) + "' has no body");
  return std::nullopt;
}

} // namespace csgc::check
