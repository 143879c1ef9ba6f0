// value.h: the values constant expressions evaluate to.
//
// OpenSCAD's value kinds, as far as this language needs them: undef, booleans,
// numbers (kept in extended precision), strings and vectors. Every value keeps
// the range of the expression it came from, so a check on an element of a
// vector (a polyhedron index, a matrix entry) can point at that element.
#pragma once

#include "compiler/check/solid_tree.h"
#include "compiler/source/source.h"

#include <string>
#include <string_view>
#include <vector>

namespace csgc::check {

struct Value {
  enum class Kind { Undef, Bool, Number, String, Vector };

  Kind kind = Kind::Undef;
  bool boolean = false;
  Real number = 0;
  std::string string;
  std::vector<Value> items;
  SourceRange range;

  static Value undef(SourceRange range);
  static Value fromBool(bool b, SourceRange range);
  static Value fromNumber(Real x, SourceRange range);
  static Value fromString(std::string s, SourceRange range);
  static Value fromVector(std::vector<Value> items, SourceRange range);

  bool isUndef() const { return kind == Kind::Undef; }
  bool isNumber() const { return kind == Kind::Number; }
  bool isVector() const { return kind == Kind::Vector; }
  // A vector of `n` numbers (any length when n < 0).
  bool isNumberVector(int n = -1) const;
};

// "a number", "a boolean", "undef", "a string", "a vector of 2": for type errors.
std::string describe(const Value &v);
// What a vector check says it got: the length of a vector of numbers ("2"),
// else describe(v) ("a string", "a vector of 3" holding non-numbers).
std::string describeForVector(const Value &v);
// The value as OpenSCAD would echo it: 1, 0.5, true, "text", [1, 2, 3].
std::string formatValue(const Value &v);
// The shortest decimal spelling that reads back as the same double.
std::string formatNumber(Real x);
// A decimal literal's value in Real, correctly rounded (strtold's): exactly
// when it has at most 19 significant digits and a power of ten of at most
// 27 scales them (one rounding of exact operands), else through strtold.
Real parseDecimal(std::string_view spelling);

// OpenSCAD's truthiness: false, 0, undef, "" and [] are false.
bool truthy(const Value &v);
// Deep equality (numbers compared as numbers, different kinds are unequal).
bool equalValues(const Value &a, const Value &b);
// True when no number inside the value is an infinity or a NaN.
bool allFinite(const Value &v);

} // namespace csgc::check
