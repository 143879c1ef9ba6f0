// query_line.cpp: reading rays from text.
#include "driver/query_line.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <vector>

namespace csgc::driver {
namespace {

// [+-]? (digits [. digits?] | . digits) ([eE] [+-]? digits)?
bool isDecimalLiteral(std::string_view s) {
  size_t i = 0, n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-'))
    ++i;
  size_t intDigits = 0, fracDigits = 0;
  while (i < n && std::isdigit(static_cast<unsigned char>(s[i])))
    ++i, ++intDigits;
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i])))
      ++i, ++fracDigits;
  }
  if (intDigits + fracDigits == 0)
    return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-'))
      ++i;
    size_t expDigits = 0;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i])))
      ++i, ++expDigits;
    if (expDigits == 0)
      return false;
  }
  return i == n;
}

template <class T> T convert(const std::string &s);
template <> float convert<float>(const std::string &s) { return std::strtof(s.c_str(), nullptr); }
template <> double convert<double>(const std::string &s) { return std::strtod(s.c_str(), nullptr); }
template <> long double convert<long double>(const std::string &s) { return std::strtold(s.c_str(), nullptr); }

std::string shown(std::string_view token) {
  std::string s(token.substr(0, 40));
  for (char &ch : s)
    if (!std::isprint(static_cast<unsigned char>(ch)))
      ch = '?';
  return s;
}

} // namespace

bool isBlankQueryLine(std::string_view line) {
  for (char ch : line) {
    if (ch == '#')
      return true;
    if (!std::isspace(static_cast<unsigned char>(ch)))
      return false;
  }
  return true;
}

template <class T> bool parseNumbers(std::string_view line, int count, T *out, std::string *error) {
  std::vector<std::string_view> tokens;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i])))
      ++i;
    size_t start = i;
    while (i < line.size() && !std::isspace(static_cast<unsigned char>(line[i])))
      ++i;
    if (i > start)
      tokens.push_back(line.substr(start, i - start));
  }
  if (static_cast<int>(tokens.size()) != count) {
    *error = "expected " + std::to_string(count) + " numbers, got " + std::to_string(tokens.size());
    return false;
  }
  for (int k = 0; k < count; ++k) {
    if (!isDecimalLiteral(tokens[k])) {
      *error = "'" + shown(tokens[k]) + "' is not a decimal number";
      return false;
    }
    T v = convert<T>(std::string(tokens[k]));
    if (!std::isfinite(v)) {
      *error = "'" + shown(tokens[k]) + "' is out of range";
      return false;
    }
    out[k] = v;
  }
  return true;
}

template bool parseNumbers<float>(std::string_view, int, float *, std::string *);
template bool parseNumbers<double>(std::string_view, int, double *, std::string *);
template bool parseNumbers<long double>(std::string_view, int, long double *, std::string *);

} // namespace csgc::driver
