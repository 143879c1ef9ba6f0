// robust_support.h: helpers shared by the robustness tests.
#pragma once

#include <string>

namespace csgc::test {

// s, n times over (hostile inputs: deep nesting, many statements).
inline std::string repeat(const std::string &s, size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (size_t i = 0; i < n; ++i)
    out += s;
  return out;
}

} // namespace csgc::test
