// map::buildFreeRadius against brute force: the Chebyshev distance from each cell to the nearest
// non-free cell of the grid, on hand-made and random grids.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "map/dense_grid.h"

namespace vantage::map {
namespace {

DenseGrid freeGrid(int nx, int ny, int nz) {
  DenseGrid g;
  g.nx = nx;
  g.ny = ny;
  g.nz = nz;
  g.cls.assign(g.size(), VoxelClass::kFree);
  return g;
}

int bruteForce(const DenseGrid& g, int i, int j, int k) {
  int best = kMaxFreeRadius;
  for (int c = 0; c < g.nz; ++c)
    for (int b = 0; b < g.ny; ++b)
      for (int a = 0; a < g.nx; ++a) {
        if (g.cls[g.index(a, b, c)] == VoxelClass::kFree) continue;
        best = std::min(best, std::max({std::abs(a - i), std::abs(b - j), std::abs(c - k)}));
      }
  return best;
}

TEST(FreeRadius, OneOccupiedCellGivesChessboardDistances) {
  DenseGrid g = freeGrid(9, 7, 5);
  g.cls[g.index(2, 3, 1)] = VoxelClass::kOccupied;
  buildFreeRadius(g);
  ASSERT_EQ(g.free_radius.size(), g.size());
  EXPECT_EQ(g.free_radius[g.index(2, 3, 1)], 0);
  EXPECT_EQ(g.free_radius[g.index(3, 4, 2)], 1);  // diagonal neighbour
  EXPECT_EQ(g.free_radius[g.index(8, 0, 4)], 6);  // max(6, 3, 3)
  EXPECT_EQ(g.free_radius[g.index(0, 6, 0)], 3);  // max(2, 3, 1): the faces are not obstacles
}

TEST(FreeRadius, AllFreeIsCappedAndUnknownCountsAsNotFree) {
  DenseGrid g = freeGrid(4, 4, 4);
  buildFreeRadius(g);
  for (const std::uint8_t r : g.free_radius) EXPECT_EQ(r, kMaxFreeRadius);
  g.cls[g.index(0, 0, 0)] = VoxelClass::kUnknown;
  buildFreeRadius(g);
  EXPECT_EQ(g.free_radius[g.index(0, 0, 0)], 0);
  EXPECT_EQ(g.free_radius[g.index(3, 1, 2)], 3);
}

TEST(FreeRadius, RandomGridsMatchBruteForce) {
  Rng rng(31);
  for (int trial = 0; trial < 6; ++trial) {
    DenseGrid g = freeGrid(5 + trial * 3, 4 + trial * 2, 3 + trial);
    const double p = trial % 2 == 0 ? 0.01 : 0.1;
    for (auto& c : g.cls) {
      const double u = rng.uniform();
      c = u < p ? VoxelClass::kOccupied : (u < 1.5 * p ? VoxelClass::kUnknown : VoxelClass::kFree);
    }
    buildFreeRadius(g);
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i)
          ASSERT_EQ(g.free_radius[g.index(i, j, k)], bruteForce(g, i, j, k)) << trial << ": " << i << " " << j << " " << k;
  }
}

TEST(FreeRadius, ClassArrayOfTheWrongSizeThrows) {
  DenseGrid g = freeGrid(3, 3, 3);
  g.cls.pop_back();
  EXPECT_THROW(buildFreeRadius(g), Error);
}

}  // namespace
}  // namespace vantage::map
