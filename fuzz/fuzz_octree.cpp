// Partial models from OctoMap files (.ot/.bt, map/partial_model.h): the first byte picks the
// format, the rest is the file, read with the default map config (resolution 0.02 m).
#include "fuzz_common.h"
#include "vantage/core/error.h"
#include "vantage/map/partial_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const vantage::fuzz::TempFile file(data + 1, size - 1, (data[0] & 1) ? ".bt" : ".ot");
  try {
    const vantage::map::PartialModel model = vantage::map::PartialModel::load(file.path(), vantage::MapConfig{});
    (void)model.counts();
  } catch (const vantage::Error&) {
  }
  return 0;
}
