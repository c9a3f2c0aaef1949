#pragma once
/// @file
/// A dense snapshot of the partial model over the object box W_box plus a one-voxel border, in
/// flat arrays, rebuilt once per scan. Metrics trace rays through it and the collision checker
/// reads its obstacles from it: a flat grid costs a few ns per voxel step where the octree costs
/// tens. Cells coincide with the octree's voxels.

#include <cstdint>
#include <vector>

#include "vantage/core/types.h"

namespace vantage::map {

/// Class of a voxel by occupancy probability p (thresholds in MapConfig).
enum class VoxelClass : std::uint8_t {
  kFree = 0,      ///< p < unknown_min
  kUnknown = 1,   ///< unknown_min <= p <= unknown_max, or never observed inside W_box
  kOccupied = 2,  ///< p > unknown_max
};

/// Flags per cell (bit set).
enum CellFlag : std::uint8_t {
  kFlagVisibleUnknown = 1,  ///< unknown and 6-adjacent to a free cell
  kFlagInBox = 2,           ///< inside W_box (not the border)
};

struct DenseGrid {
  Vec3 origin = Vec3::Zero();  ///< world position of the min corner of cell (0, 0, 0), metres
  double resolution = 0.02;    ///< cell edge, metres
  int nx = 0, ny = 0, nz = 0;  ///< cells per axis (x varies fastest in the arrays)
  std::vector<VoxelClass> cls;      ///< class per cell
  std::vector<std::uint8_t> flags;  ///< CellFlag bits per cell
  std::vector<float> probability;   ///< occupancy probability per cell
  std::vector<float> entropy;       ///< H(p) = -p ln p - (1-p) ln(1-p) per cell, nats
  /// Optional (empty: none). Eight values per cell, free_cube[octant * size() + cell], octant =
  /// (x decreasing) | (y decreasing) << 1 | (z decreasing) << 2: the side, in cells, of the largest
  /// cube of free cells that has this cell as its corner and extends into that octant (cells
  /// beyond the grid's faces count as free), capped at kMaxFreeCube; 0 for a cell that is not
  /// free. A ray heading into that octant passes only free cells until it has moved side - 1
  /// cells along some axis, so unique-cell traces jump that far (metrics::trace). Built by
  /// buildFreeCubes(); it describes `cls` when it was built, so rebuild it after changing `cls`.
  std::vector<std::uint8_t> free_cube;
  /// Per cell, the faces through which the scans have looked into it: every face a ray entered it
  /// through, and the face of the cell right behind a hit that the hit's ray would have entered
  /// next. Bit 2a is the cell's lower face along axis a (x, y, z = 0, 1, 2), bit 2a + 1 its upper
  /// face, so a ray moving up axis a enters through bit 2a. kAllFaces outside W_box and wherever no
  /// record exists (a model read from an octree file). Empty: no record (every face seen).
  std::vector<std::uint8_t> seen_faces;
  /// Optional (empty: none). Per occupied cell, the faces whose hit would show a side of the
  /// surface not yet seen (markUnseenFaces(), utility.unseen_faces); 0 elsewhere. A trace counts
  /// the cells a ray enters through such a face (metrics::ViewStats::unseen_faces).
  std::vector<std::uint8_t> unseen_faces;

  [[nodiscard]] std::size_t size() const { return static_cast<std::size_t>(nx) * ny * nz; }
  [[nodiscard]] std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) + static_cast<std::size_t>(nx) * (static_cast<std::size_t>(j) + static_cast<std::size_t>(ny) * k);
  }
  [[nodiscard]] bool inside(int i, int j, int k) const {
    return i >= 0 && j >= 0 && k >= 0 && i < nx && j < ny && k < nz;
  }
  /// Cell holding world point p (may be outside the grid: check with inside()).
  void cellOf(const Vec3& p, int& i, int& j, int& k) const {
    const Vec3 c = (p - origin) / resolution;
    i = static_cast<int>(std::floor(c.x()));
    j = static_cast<int>(std::floor(c.y()));
    k = static_cast<int>(std::floor(c.z()));
  }
  [[nodiscard]] Vec3 cellCenter(int i, int j, int k) const {
    return origin + resolution * Vec3(i + 0.5, j + 0.5, k + 0.5);
  }
  [[nodiscard]] Aabb bounds() const {
    return {origin, origin + resolution * Vec3(nx, ny, nz)};
  }
};

/// All six face bits of DenseGrid::seen_faces.
inline constexpr std::uint8_t kAllFaces = 0x3F;

/// Largest value stored in DenseGrid::free_cube.
inline constexpr int kMaxFreeCube = 255;

/// Fills grid.free_cube from grid.cls: per octant one raster pass from the far corner, with
/// side(c) = 1 + min(side of the 7 neighbours c + e, e in the octant's {0, 1}^3 \ {0}) for a free
/// cell (exact). Throws vantage::Error when cls does not hold nx * ny * nz cells.
void buildFreeCubes(DenseGrid& grid);

}  // namespace vantage::map
