// query_format.cpp: `csgc query`'s numbers, read and written as the C
// library reads and writes them (driver/query_line.cpp uses std::from_chars
// and std::to_chars for speed; these tests hold them to strtod / strtof and
// printf's %.17g / %.9g).
#include "driver/query_line.h"
#include "tests/unit/decimal_spellings.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

using csgc::driver::appendNumber;
using csgc::driver::parseNumbers;

namespace {

template <class T> bool sameBits(T a, T b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// One literal through parseNumbers against the C library's reading of it.
template <class T> void readsAsC(const std::string &text, T (*c)(const char *, char **)) {
  INFO(text);
  const T want = c(text.c_str(), nullptr);
  T got = 0;
  std::string error;
  const bool ok = parseNumbers<T>(text, 1, &got, &error);
  if (std::isfinite(want)) {
    REQUIRE(ok);
    CHECK(sameBits(got, want)); // subnormals, underflows to zero and -0 alike
  } else {
    CHECK(!ok);
    CHECK(error.find("out of range") != std::string::npos);
  }
}

template <class T> std::string written(T v) {
  std::string s;
  appendNumber(s, v);
  return s;
}

std::string printed(const char *format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

} // namespace

TEST_CASE("query numbers: read as strtod and strtof read them", "[query]") {
  std::mt19937_64 rng(11);
  const char *signs[] = {"", "-", "+"};
  // up to 30 digits and exponents to 330: halfway cases, subnormals,
  // underflows to zero and overflows in both precisions
  for (const std::string &d : csgc::test::randomDecimals(5, 20000, 30, 2, 330)) {
    const std::string text = signs[rng() % 3] + d;
    readsAsC<double>(text, std::strtod);
    readsAsC<float>(text, std::strtof);
  }
  for (const char *text : {"4.9406564584124654e-324", "2.4703282292062327e-324", "2.4703282292062328e-324",
                           "1e-400", "-1e-400", "1.7976931348623157e308", "1.7976931348623159e308", "-0", "+.5",
                           "7.", "0.1000000000000000055511151231257827021181583404541015625",
                           "3.4028235677973366e38", "1.4e-45", "7e-46"}) {
    readsAsC<double>(text, std::strtod);
    readsAsC<float>(text, std::strtof);
  }
}

TEST_CASE("query numbers: written as printf's %.17g and %.9g", "[query]") {
  std::mt19937_64 rng(12);
  for (int i = 0; i < 200000; ++i) {
    const uint64_t bits = rng();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    if (!std::isfinite(v) || v == 0)
      continue;
    INFO(printed("%a", v));
    CHECK(written(v) == printed("%.17g", v));
    const float f = static_cast<float>(std::ldexp(static_cast<double>(rng() % 100000000) / 1e8, int(rng() % 300) - 150));
    if (std::isfinite(f) && f != 0)
      CHECK(written(f) == printed("%.9g", static_cast<double>(f)));
  }
  for (double v : {1e-5, 1e16, 1e17, 1e21, 1e-7, 0.1, 100.0, 123456789012345678.0, 5e-324, 1.7976931348623157e308})
    CHECK(written(v) == printed("%.17g", v));
  CHECK(written(0.0) == "0");
  CHECK(written(-0.0) == "0");
  CHECK(written(-0.0f) == "0");
  CHECK(written(INFINITY) == "inf");
  CHECK(written(static_cast<float>(INFINITY)) == "inf");
  char buf[80];
  std::snprintf(buf, sizeof buf, "%.17Lg", 1.0L / 3);
  CHECK(written(1.0L / 3) == buf);
}
