#include "vantage/map/thin_parts.h"

namespace vantage::map {

ThinCounts countThinOccupied(const DenseGrid& g, const Aabb& region) {
  ThinCounts c;
  const auto free = [&g](int i, int j, int k) { return g.inside(i, j, k) && g.cls[g.index(i, j, k)] == VoxelClass::kFree; };
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t n = g.index(i, j, k);
        if (g.cls[n] != VoxelClass::kOccupied || !(g.flags[n] & kFlagInBox) || !region.contains(g.cellCenter(i, j, k)))
          continue;
        ++c.occupied;
        if ((free(i - 1, j, k) && free(i + 1, j, k)) || (free(i, j - 1, k) && free(i, j + 1, k)) ||
            (free(i, j, k - 1) && free(i, j, k + 1)))
          ++c.thin;
      }
  return c;
}

}  // namespace vantage::map
