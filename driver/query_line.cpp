// query_line.cpp: reading rays from text, writing answers as text.
#include "driver/query_line.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <system_error>
#include <type_traits>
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

// A decimal literal (isDecimalLiteral) rounded to T once, to nearest.
// float and double by std::from_chars (libstdc++'s fast_float: a quarter
// of the time of strtod, which was a third of `csgc query`'s); where it
// reports the value out of range, strtod's answer (an infinity, caught by
// the caller, or an underflow to a subnormal or zero).
template <class T> T strtoT(const std::string &s);
template <> float strtoT<float>(const std::string &s) { return std::strtof(s.c_str(), nullptr); }
template <> double strtoT<double>(const std::string &s) { return std::strtod(s.c_str(), nullptr); }
template <> long double strtoT<long double>(const std::string &s) { return std::strtold(s.c_str(), nullptr); }

template <class T> T convert(std::string_view s) {
  if constexpr (!std::is_same_v<T, long double>) {
    std::string_view digits = s[0] == '+' ? s.substr(1) : s; // (from_chars takes no '+')
    T v;
    auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (ec == std::errc() && end == digits.data() + digits.size())
      return v;
  }
  return strtoT<T>(std::string(s));
}

std::string shown(std::string_view token) {
  std::string s(token.substr(0, 40));
  for (char &ch : s)
    if (!std::isprint(static_cast<unsigned char>(ch)))
      ch = '?';
  return s;
}

} // namespace

LineReader::~LineReader() { std::free(buf_); }

bool LineReader::next(std::string &line) {
  ssize_t n = ::getline(&buf_, &cap_, in_);
  if (n < 0)
    return false;
  if (n > 0 && buf_[n - 1] == '\n')
    --n;
  line.assign(buf_, static_cast<size_t>(n));
  return true;
}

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
    T v = convert<T>(tokens[k]);
    if (!std::isfinite(v)) {
      *error = "'" + shown(tokens[k]) + "' is out of range";
      return false;
    }
    out[k] = v;
  }
  return true;
}

namespace {

void appendGeneral(std::string &line, double v, int digits) {
  if (std::isinf(v)) {
    line += "inf";
    return;
  }
  char buf[64];
  auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v == 0 ? 0.0 : v, std::chars_format::general, digits);
  line.append(buf, ec == std::errc() ? end : buf);
}

} // namespace

void appendNumber(std::string &line, float v) { appendGeneral(line, static_cast<double>(v), 9); }
void appendNumber(std::string &line, double v) { appendGeneral(line, v, 17); }
void appendNumber(std::string &line, long double v) {
  char buf[80];
  std::snprintf(buf, sizeof buf, std::isinf(v) ? "inf" : "%.17Lg", v == 0 ? 0 : v);
  line += buf;
}

template bool parseNumbers<float>(std::string_view, int, float *, std::string *);
template bool parseNumbers<double>(std::string_view, int, double *, std::string *);
template bool parseNumbers<long double>(std::string_view, int, long double *, std::string *);

} // namespace csgc::driver
