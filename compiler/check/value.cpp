// value.cpp: describing, printing and comparing values.
#include "compiler/check/value.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>

namespace csgc::check {

Value Value::undef(SourceRange range) {
  Value v;
  v.range = range;
  return v;
}

Value Value::fromBool(bool b, SourceRange range) {
  Value v;
  v.kind = Kind::Bool;
  v.boolean = b;
  v.range = range;
  return v;
}

Value Value::fromNumber(Real x, SourceRange range) {
  Value v;
  v.kind = Kind::Number;
  v.number = x;
  v.range = range;
  return v;
}

Value Value::fromString(std::string s, SourceRange range) {
  Value v;
  v.kind = Kind::String;
  v.string = std::move(s);
  v.range = range;
  return v;
}

Value Value::fromVector(std::vector<Value> items, SourceRange range) {
  Value v;
  v.kind = Kind::Vector;
  v.items = std::move(items);
  v.range = range;
  return v;
}

bool Value::isNumberVector(int n) const {
  if (kind != Kind::Vector || (n >= 0 && items.size() != static_cast<size_t>(n)))
    return false;
  for (const Value &item : items)
    if (!item.isNumber())
      return false;
  return true;
}

std::string describe(const Value &v) {
  switch (v.kind) {
  case Value::Kind::Undef: return "undef";
  case Value::Kind::Bool: return "a boolean";
  case Value::Kind::Number: return "a number";
  case Value::Kind::String: return "a string";
  case Value::Kind::Vector:
    return v.items.empty() ? "an empty vector" : "a vector of " + std::to_string(v.items.size());
  }
  return "undef";
}

std::string describeForVector(const Value &v) {
  if (v.isNumberVector() && !v.items.empty())
    return std::to_string(v.items.size());
  return describe(v);
}

Real parseDecimal(std::string_view s) {
  // 10^k for k <= 27 is exact in a 64-bit significand (5^27 < 2^64).
  static const std::array<Real, 28> kPow10 = [] {
    std::array<Real, 28> p{};
    p[0] = 1;
    for (size_t k = 1; k < p.size(); ++k)
      p[k] = p[k - 1] * 10;
    return p;
  }();
  uint64_t m = 0;
  int digits = 0, scale = 0; // significant digits kept; the power of ten they are off by
  size_t i = 0;
  bool any = false, point = false;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (c == '.' && !point) {
      point = true;
      continue;
    }
    if (c < '0' || c > '9')
      break;
    any = true;
    if (digits == 0 && c == '0') { // a leading zero
      scale -= point;
      continue;
    }
    if (digits == 19)
      return std::strtold(std::string(s).c_str(), nullptr);
    m = m * 10 + static_cast<uint64_t>(c - '0');
    ++digits;
    scale -= point;
  }
  if (!any)
    return std::strtold(std::string(s).c_str(), nullptr);
  if (i < s.size()) { // the exponent
    if (s[i] != 'e' && s[i] != 'E')
      return std::strtold(std::string(s).c_str(), nullptr);
    ++i;
    bool negative = false;
    if (i < s.size() && (s[i] == '+' || s[i] == '-'))
      negative = s[i++] == '-';
    int e = 0;
    size_t first = i;
    for (; i < s.size() && s[i] >= '0' && s[i] <= '9'; ++i)
      if ((e = e * 10 + (s[i] - '0')) > 100000)
        return std::strtold(std::string(s).c_str(), nullptr);
    if (i == first || i != s.size())
      return std::strtold(std::string(s).c_str(), nullptr);
    scale += negative ? -e : e;
  }
  if (m == 0)
    return 0;
  if (scale < -27 || scale > 27)
    return std::strtold(std::string(s).c_str(), nullptr);
  const Real x = static_cast<Real>(m); // exact: m < 10^19 < 2^64
  return scale >= 0 ? x * kPow10[scale] : x / kPow10[-scale];
}

std::string formatNumber(Real x) {
  if (std::isnan(x))
    return "nan";
  if (std::isinf(x))
    return x > 0 ? "inf" : "-inf";
  // Messages quote what the user wrote, so print the shortest spelling that
  // identifies the double nearest to the value, not 21 digits of noise.
  double d = static_cast<double>(x);
  char buf[64];
  if (d == std::floor(d) && std::fabs(d) < 1e15) { // integers as integers, never 1.2e+02
    std::snprintf(buf, sizeof buf, "%.0f", d);
    return std::string(buf) == "-0" ? "0" : buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, d);
    if (std::strtod(buf, nullptr) == d)
      break;
  }
  std::string s = buf;
  return s == "-0" ? "0" : s;
}

std::string formatValue(const Value &v) {
  switch (v.kind) {
  case Value::Kind::Undef: return "undef";
  case Value::Kind::Bool: return v.boolean ? "true" : "false";
  case Value::Kind::Number: return formatNumber(v.number);
  case Value::Kind::String: return "\"" + v.string + "\"";
  case Value::Kind::Vector: {
    std::string out = "[";
    for (size_t i = 0; i < v.items.size(); ++i) {
      if (i)
        out += ", ";
      out += formatValue(v.items[i]);
    }
    return out + "]";
  }
  }
  return "undef";
}

bool truthy(const Value &v) {
  switch (v.kind) {
  case Value::Kind::Undef: return false;
  case Value::Kind::Bool: return v.boolean;
  case Value::Kind::Number: return v.number != 0;
  case Value::Kind::String: return !v.string.empty();
  case Value::Kind::Vector: return !v.items.empty();
  }
  return false;
}

bool equalValues(const Value &a, const Value &b) {
  if (a.kind != b.kind)
    return false;
  switch (a.kind) {
  case Value::Kind::Undef: return true;
  case Value::Kind::Bool: return a.boolean == b.boolean;
  case Value::Kind::Number: return a.number == b.number;
  case Value::Kind::String: return a.string == b.string;
  case Value::Kind::Vector:
    if (a.items.size() != b.items.size())
      return false;
    for (size_t i = 0; i < a.items.size(); ++i)
      if (!equalValues(a.items[i], b.items[i]))
        return false;
    return true;
  }
  return false;
}

bool allFinite(const Value &v) {
  // Numbers end up in doubles (or floats) in the engines: a value past the
  // double range is as unusable as an infinity, even if long double holds it.
  if (v.kind == Value::Kind::Number)
    return std::isfinite(v.number) && std::fabs(v.number) <= std::numeric_limits<double>::max();
  if (v.kind == Value::Kind::Vector)
    for (const Value &item : v.items)
      if (!allFinite(item))
        return false;
  return true;
}

} // namespace csgc::check
