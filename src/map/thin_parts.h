#pragma once
/// @file
/// Parts thinner than a voxel: occupied cells with free space on two opposite sides. Their far
/// sides share the voxel with the near side already seen, so no voxel metric can count them as
/// left to see; a run that stops for lack of information with many of them needs a finer map.

#include <cstddef>
#include <cstdint>

#include <string>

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

/// Which faces of an occupied cell count as a side left to see (utility.unseen_faces).
enum class UnseenFaces : std::uint8_t {
  kNone,  ///< none: only unknown voxels are information (the paper)
  /// A face no ray has looked through (DenseGrid::seen_faces), whose neighbour is free and whose
  /// opposite neighbour is free too: the far side of a part thinner than the voxel, which shares
  /// the voxel with the near side.
  kThin,
  kAll,   ///< every face no ray has looked through whose neighbour is free
};
/// Parses "none", "thin" or "all"; throws vantage::Error naming `key` and the valid values.
UnseenFaces parseUnseenFaces(const std::string& value, const std::string& key = "utility.unseen_faces");

/// Fills grid.unseen_faces from grid.cls and grid.seen_faces by `rule` for the occupied W_box
/// cells (kFlagInBox); clears it for kNone or when grid.seen_faces is empty. A neighbour beyond
/// the grid counts as not free. Throws vantage::Error when the arrays do not match the grid.
void markUnseenFaces(DenseGrid& grid, UnseenFaces rule);

/// Occupied W_box cells of `grid` whose centre lies in `region` and which have a face that counts
/// by `rule` (the faces markUnseenFaces() would mark; read from grid.cls and grid.seen_faces, not
/// from grid.unseen_faces): the sides of the surface the model still has to see beside its unknown
/// voxels. 0 without a record (seen_faces empty) or for kNone. Throws as markUnseenFaces().
std::size_t countUnseenFaceCells(const DenseGrid& grid, const Aabb& region, UnseenFaces rule);

}  // namespace vantage::map
