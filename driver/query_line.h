// query_line.h: the line format of `csgc query` (and the REPL's ray
// arguments): numbers separated by blanks, read as decimal literals and
// rounded once to the engine's precision; answers written as printf's
// %.9g (float) and %.17g (double, long double: %.17Lg).
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

namespace csgc::driver {

// The lines of a C stream, without their newline (a last line without one
// too), by getline(3): one stdio lock a line. (std::getline on a
// stdio-synchronized std::cin reads a character a call, and once the JIT's
// compile threads exist each call takes stdio's lock: a million rays
// through `csgc query` took 5.1-5.6 s with the JIT, 3.0 s with the
// interpreter, most of it in getc and ungetc.)
class LineReader {
public:
  explicit LineReader(std::FILE *in) : in_(in) {}
  LineReader(const LineReader &) = delete;
  LineReader &operator=(const LineReader &) = delete;
  ~LineReader();
  bool next(std::string &line);

private:
  std::FILE *in_;
  char *buf_ = nullptr;
  size_t cap_ = 0;
};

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
