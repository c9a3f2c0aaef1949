#include "core/paths.h"

#include <cstdlib>

namespace vantage {

std::filesystem::path dataDir() {
  if (const char* env = std::getenv("VANTAGE_DATA_DIR"); env && *env) return env;
  return VANTAGE_DEFAULT_DATA_DIR;
}

}  // namespace vantage
