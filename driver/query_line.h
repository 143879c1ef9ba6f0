// query_line.h: the line format of `csgc query` (and the REPL's ray
// arguments): numbers separated by blanks, read as decimal literals and
// rounded once to the engine's precision.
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

} // namespace csgc::driver
