#pragma once
/// @file
/// Where Vantage finds its data (robots, objects): $VANTAGE_DATA_DIR if set, else the `data/`
/// folder of the source tree it was built from.

#include <filesystem>

namespace vantage {

std::filesystem::path dataDir();

}  // namespace vantage
