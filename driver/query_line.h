// query_line.h: the line format of `csgc query` (and the REPL's ray
// arguments): numbers separated by blanks, read as decimal literals and
// rounded once to the engine's precision; answers written as printf's
// %.9g (float) and %.17g (double, long double: %.17Lg).
#pragma once

#include <string>
#include <string_view>

namespace csgc::driver {

// Whether the line carries no query (blank, or a comment starting with '#').
bool isBlankQueryLine(std::string_view line);

// Parses exactly `count` decimal numbers into out[0..count); on failure
// returns false and says why in *error ("expected 6 numbers, got 5",
// "'1e400' is out of range", "'abc' is not a decimal number").
template <class T> bool parseNumbers(std::string_view line, int count, T *out, std::string *error);

extern template bool parseNumbers<float>(std::string_view, int, float *, std::string *);
extern template bool parseNumbers<double>(std::string_view, int, double *, std::string *);
extern template bool parseNumbers<long double>(std::string_view, int, long double *, std::string *);

// Appends v as `csgc query` prints it: "inf" for an infinity, "0" for
// either zero, else %.9g / %.17g / %.17Lg in the C locale (float and double
// by std::to_chars, which writes the same characters several times faster).
void appendNumber(std::string &line, float v);
void appendNumber(std::string &line, double v);
void appendNumber(std::string &line, long double v);

} // namespace csgc::driver
