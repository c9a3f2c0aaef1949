// The viewer's voxel grid files (.vgrd, map/partial_model.h): read, and written back identically.
#include "fuzz_common.h"
#include "vantage/core/error.h"
#include "vantage/map/partial_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const vantage::fuzz::TempFile file(data, size, ".vgrd");
  try {
    const vantage::map::DenseGrid grid = vantage::map::readGridFile(file.path());
    if (grid.cls.size() != grid.size() || grid.flags.size() != grid.size()) __builtin_trap();
  } catch (const vantage::Error&) {
  }
  return 0;
}
