// decimal_spellings.h: random decimal literals as exports write them, for
// the tests that compare csgc's number reading with the C library's.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace csgc::test {

// `count` spellings: 1..maxDigits digits (a leading zero in about one of
// three), a point somewhere or at the end, and with probability 1/everyExp
// an exponent (e or E, a sign, 0..maxExp).
inline std::vector<std::string> randomDecimals(uint64_t seed, int count, int maxDigits, int everyExp, int maxExp) {
  std::mt19937_64 rng(seed);
  std::vector<std::string> out;
  for (int i = 0; i < count; ++i) {
    std::string d;
    const int digits = 1 + static_cast<int>(rng() % maxDigits), point = static_cast<int>(rng() % (digits + 1));
    for (int k = 0; k < digits; ++k) {
      if (k == point)
        d += '.';
      d += static_cast<char>('0' + rng() % (k == 0 && rng() % 3 == 0 ? 1 : 10));
    }
    if (rng() % everyExp == 0)
      d += (rng() % 2 ? "e" : "E") + std::string(rng() % 2 ? "-" : (rng() % 2 ? "+" : "")) +
           std::to_string(rng() % (maxExp + 1));
    out.push_back(d);
  }
  return out;
}

} // namespace csgc::test
