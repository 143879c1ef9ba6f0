// fuzz_query_line.cpp: the `csgc query` line format in every precision.
// Besides crashes it checks the contract of parseNumbers: on success every
// number is finite; on failure there is a reason.
#include "driver/query_line.h"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

namespace {

template <class T> void parseAs(std::string_view line, int count) {
  T out[8];
  std::string error;
  if (csgc::driver::parseNumbers<T>(line, count, out, &error)) {
    for (int i = 0; i < count; ++i)
      if (!std::isfinite(out[i]))
        std::abort();
  } else if (error.empty()) {
    std::abort();
  }
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  std::string_view line(reinterpret_cast<const char *>(data), size);
  // the first byte picks the count, as the REPL asks for 3 or 6
  int count = size ? 1 + data[0] % 8 : 6;
  csgc::driver::isBlankQueryLine(line);
  parseAs<float>(line, 6);
  parseAs<double>(line, 6);
  parseAs<long double>(line, count);
  return 0;
}
