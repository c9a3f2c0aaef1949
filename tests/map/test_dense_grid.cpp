// map::buildFreeCubes against brute force: per cell and octant, the side of the largest cube of
// free cells with its corner at the cell, on hand-made and random grids.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <vector>

#include "vantage/core/error.h"
#include "vantage/core/rng.h"
#include "vantage/map/dense_grid.h"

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

// The side is the Chebyshev distance to the nearest non-free cell inside the octant (offsets of
// the octant's signs, 0 allowed), or the cap when there is none.
int bruteForce(const DenseGrid& g, int i, int j, int k, int octant) {
  const int sx = (octant & 1) ? -1 : 1, sy = (octant & 2) ? -1 : 1, sz = (octant & 4) ? -1 : 1;
  int best = kMaxFreeCube;
  for (int c = 0; c < g.nz; ++c)
    for (int b = 0; b < g.ny; ++b)
      for (int a = 0; a < g.nx; ++a) {
        const int ox = (a - i) * sx, oy = (b - j) * sy, oz = (c - k) * sz;
        if (ox < 0 || oy < 0 || oz < 0 || g.cls[g.index(a, b, c)] == VoxelClass::kFree) continue;
        best = std::min(best, std::max({ox, oy, oz}));
      }
  return best;
}

int side(const DenseGrid& g, int i, int j, int k, int octant) {
  return g.free_cube[static_cast<std::size_t>(octant) * g.size() + g.index(i, j, k)];
}

TEST(FreeCubes, OneOccupiedCellBoundsTheCubesThatReachIt) {
  DenseGrid g = freeGrid(9, 7, 5);
  g.cls[g.index(4, 3, 2)] = VoxelClass::kOccupied;
  buildFreeCubes(g);
  ASSERT_EQ(g.free_cube.size(), 8 * g.size());
  for (int o = 0; o < 8; ++o) EXPECT_EQ(side(g, 4, 3, 2, o), 0);
  // From (1, 1, 1) towards +x +y +z the cell is at offsets (3, 2, 1): a cube of side 3 fits.
  EXPECT_EQ(side(g, 1, 1, 1, 0), 3);
  // Towards -x from there, the cell is behind: nothing bounds the cube but the cap.
  EXPECT_EQ(side(g, 1, 1, 1, 1), kMaxFreeCube);
  // Diagonal neighbour (5, 4, 3) looking back (-x -y -z): side 1, only the cell itself.
  EXPECT_EQ(side(g, 5, 4, 3, 7), 1);
}

TEST(FreeCubes, UnknownCountsAsNotFreeAndTheFacesDoNot) {
  DenseGrid g = freeGrid(4, 4, 4);
  buildFreeCubes(g);
  for (const std::uint8_t v : g.free_cube) EXPECT_EQ(v, kMaxFreeCube);
  g.cls[g.index(0, 0, 0)] = VoxelClass::kUnknown;
  buildFreeCubes(g);
  EXPECT_EQ(side(g, 0, 0, 0, 0), 0);
  EXPECT_EQ(side(g, 3, 1, 2, 7), 3);  // offsets (3, 1, 2) back to the unknown cell
  EXPECT_EQ(side(g, 3, 1, 2, 0), kMaxFreeCube);
}

TEST(FreeCubes, RandomGridsMatchBruteForce) {
  Rng rng(31);
  for (int trial = 0; trial < 6; ++trial) {
    DenseGrid g = freeGrid(5 + trial * 3, 4 + trial * 2, 3 + trial);
    const double p = trial % 2 == 0 ? 0.01 : 0.1;
    for (auto& c : g.cls) {
      const double u = rng.uniform();
      c = u < p ? VoxelClass::kOccupied : (u < 1.5 * p ? VoxelClass::kUnknown : VoxelClass::kFree);
    }
    buildFreeCubes(g);
    for (int k = 0; k < g.nz; ++k)
      for (int j = 0; j < g.ny; ++j)
        for (int i = 0; i < g.nx; ++i)
          for (int o = 0; o < 8; ++o)
            ASSERT_EQ(side(g, i, j, k, o), bruteForce(g, i, j, k, o)) << trial << ": " << i << " " << j << " " << k << " octant " << o;
  }
}

TEST(FreeCubes, ClassArrayOfTheWrongSizeThrows) {
  DenseGrid g = freeGrid(3, 3, 3);
  g.cls.pop_back();
  EXPECT_THROW(buildFreeCubes(g), Error);
}

}  // namespace
}  // namespace vantage::map
