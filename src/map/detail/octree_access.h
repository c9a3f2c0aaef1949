#pragma once
/// @file
/// Raw access to the octree behind a PartialModel, for tests and benchmarks (for example a
/// baseline that integrates scans with OctoMap's own ray casting). The only header of the map
/// module that exposes OctoMap.

#include <octomap/OcTree.h>

#include "vantage/map/partial_model.h"

namespace vantage::map::detail {

/// The octree holding the W_box voxels of `model` (read-only; inner nodes are up to date).
const octomap::OcTree& octreeOf(const PartialModel& model);

}  // namespace vantage::map::detail
