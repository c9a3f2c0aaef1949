// --set overrides: each input line-free assignment either applies to one key or throws
// vantage::Error; several in a row (split at NUL bytes) are validated together.
#include "fuzz_common.h"
#include "vantage/core/config.h"
#include "vantage/core/error.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1 << 14) return 0;
  const std::string all = vantage::fuzz::text(data, size);
  vantage::Config config;
  try {
    std::size_t start = 0;
    while (start <= all.size()) {
      std::size_t end = all.find('\x01', start);
      if (end == std::string::npos) end = all.size();
      vantage::applyOverride(config, all.substr(start, end - start));
      start = end + 1;
    }
    vantage::validateConfig(config, "fuzz");
    vantage::checkCosts(config, false, 1.0, "fuzz");
  } catch (const vantage::Error&) {
  }
  return 0;
}
