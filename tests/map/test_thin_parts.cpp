#include <gtest/gtest.h>

#include "vantage/map/thin_parts.h"

namespace vantage::map {
namespace {

// A 7 x 7 x 7 grid, all free and in W_box.
DenseGrid freeGrid() {
  DenseGrid g;
  g.resolution = 0.02;
  g.nx = g.ny = g.nz = 7;
  g.cls.assign(g.size(), VoxelClass::kFree);
  g.flags.assign(g.size(), kFlagInBox);
  return g;
}

const Aabb kEverywhere{Vec3::Constant(-1.0), Vec3::Constant(1.0)};

TEST(ThinParts, AWallOneVoxelThickIsThinEverywhere) {
  DenseGrid g = freeGrid();
  for (int k = 1; k < 6; ++k)
    for (int j = 1; j < 6; ++j) g.cls[g.index(3, j, k)] = VoxelClass::kOccupied;  // the plane x = 3
  const ThinCounts c = countThinOccupied(g, kEverywhere);
  EXPECT_EQ(c.occupied, 25u);
  EXPECT_EQ(c.thin, 25u);  // free at x = 2 and x = 4 for every cell
}

TEST(ThinParts, ASolidBlockWithUnknownInsideHasNone) {
  // A 3 x 3 x 3 block of cells whose inside was never seen: its 26 surface cells are occupied,
  // the centre unknown. Every face cell has free space on one side only.
  DenseGrid g = freeGrid();
  for (int k = 2; k <= 4; ++k)
    for (int j = 2; j <= 4; ++j)
      for (int i = 2; i <= 4; ++i) g.cls[g.index(i, j, k)] = VoxelClass::kOccupied;
  g.cls[g.index(3, 3, 3)] = VoxelClass::kUnknown;
  const ThinCounts c = countThinOccupied(g, kEverywhere);
  EXPECT_EQ(c.occupied, 26u);
  EXPECT_EQ(c.thin, 0u);
}

TEST(ThinParts, ARodIsThinAndTheRegionAndTheBoxBoundTheCount) {
  DenseGrid g = freeGrid();
  for (int k = 0; k < 7; ++k) g.cls[g.index(3, 3, k)] = VoxelClass::kOccupied;  // a vertical rod
  EXPECT_EQ(countThinOccupied(g, kEverywhere).thin, 7u);  // free on both sides along x (and y)
  // Only cells whose centre lies in the region count: z centres 0.01, 0.03, ...; below z = 0.04.
  const Aabb low{Vec3::Constant(-1.0), Vec3(1.0, 1.0, 0.04)};
  EXPECT_EQ(countThinOccupied(g, low).occupied, 2u);
  // Cells outside W_box (the snapshot's border) never count.
  g.flags[g.index(3, 3, 0)] = 0;
  EXPECT_EQ(countThinOccupied(g, kEverywhere).occupied, 6u);
  // A neighbour beyond the grid is not free: a rod along the grid's edge is thin along one axis only.
  DenseGrid e = freeGrid();
  e.cls[e.index(0, 3, 3)] = VoxelClass::kOccupied;
  EXPECT_EQ(countThinOccupied(e, kEverywhere).thin, 1u);  // free at y = 2 and y = 4 (and z)
  e.cls[e.index(0, 2, 3)] = e.cls[e.index(0, 4, 3)] = e.cls[e.index(0, 3, 2)] = e.cls[e.index(0, 3, 4)] =
      VoxelClass::kUnknown;
  EXPECT_EQ(countThinOccupied(e, kEverywhere).thin, 0u);  // x: the grid's edge on one side
}

}  // namespace
}  // namespace vantage::map
