// PCD point clouds (core/pcd.h): the header, the three DATA forms and the LZF decompressor.
#include "fuzz_common.h"
#include "vantage/core/error.h"
#include "vantage/core/pcd.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const vantage::fuzz::TempFile file(data, size, ".pcd");
  try {
    (void)vantage::readPointCloudPcd(file.path());
  } catch (const vantage::Error&) {
  }
  try {  // the stream alone, into a buffer of the size its first byte says
    if (size > 1) (void)vantage::lzfDecompress(data + 1, size - 1, data[0] * 4u, "fuzz");
  } catch (const vantage::Error&) {
  }
  return 0;
}
