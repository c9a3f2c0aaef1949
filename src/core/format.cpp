#include "vantage/core/format.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace vantage {

std::string formatShortest(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  // Both forms are the shortest that round-trip in their notation (std::to_chars without a
  // precision). Plain notation is easier to read, so it wins unless the number is tiny or huge
  // (where plain notation would be zeros, or integer digits beyond the 17 that carry the value)
  // or it is much longer (1e+10 rather than 10000000000).
  char fixed[400];
  char sci[40];
  const auto f = std::to_chars(fixed, fixed + sizeof fixed, v, std::chars_format::fixed);
  const auto s = std::to_chars(sci, sci + sizeof sci, v, std::chars_format::scientific);
  const std::size_t nf = static_cast<std::size_t>(f.ptr - fixed);
  const std::size_t ns = static_cast<std::size_t>(s.ptr - sci);
  const std::string exponent(std::find(sci, s.ptr, 'e') + 1, s.ptr);
  const int e10 = std::stoi(exponent);
  const bool plain = v == 0.0 || (e10 >= -5 && e10 <= 16 && nf <= ns + 5);
  return plain ? std::string(fixed, nf) : std::string(sci, ns);
}

}  // namespace vantage
