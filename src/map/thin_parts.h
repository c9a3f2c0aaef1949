#pragma once
/// @file
/// Parts thinner than a voxel: occupied cells with free space on two opposite sides. Their far
/// sides share the voxel with the near side already seen, so no voxel metric can count them as
/// left to see; a run that stops for lack of information with many of them needs a finer map.

#include <cstddef>

#include "vantage/core/types.h"
#include "vantage/map/dense_grid.h"

namespace vantage::map {

/// Occupied cells in a region, and those of them with free space on two opposite sides.
struct ThinCounts {
  std::size_t occupied = 0;  ///< occupied cells in the region
  std::size_t thin = 0;      ///< of which with free space on two opposite sides
};
/// The occupied W_box cells of `grid` whose centre lies in `region`, and those of them whose two
/// neighbours along x, along y or along z are both free (a neighbour beyond the grid counts as
/// not free).
ThinCounts countThinOccupied(const DenseGrid& grid, const Aabb& region);

}  // namespace vantage::map
