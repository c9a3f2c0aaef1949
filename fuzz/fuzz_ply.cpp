// PLY point clouds (core/ply.h).
#include "fuzz_common.h"
#include "vantage/core/error.h"
#include "vantage/core/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const vantage::fuzz::TempFile file(data, size, ".ply");
  try {
    (void)vantage::readPointCloudPly(file.path());
  } catch (const vantage::Error&) {
  }
  return 0;
}
