// The config YAML: parseConfig() either returns a valid config, which writes back to YAML that
// reads as the same config, or throws vantage::Error.
#include "fuzz_common.h"
#include "vantage/core/config.h"
#include "vantage/core/error.h"

#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1 << 16) return 0;
  vantage::Config config;
  try {
    config = vantage::parseConfig(vantage::fuzz::text(data, size), "fuzz.yaml");
  } catch (const vantage::Error&) {
    return 0;
  }
  (void)vantage::estimateCosts(config, 1.0);
  const std::string yaml = vantage::configToYaml(config);
  const vantage::Config again = vantage::parseConfig(yaml, "round trip");  // must not throw
  if (vantage::configToYaml(again) != yaml) std::abort();
  (void)vantage::configToJson(config);
  return 0;
}
