#include <gtest/gtest.h>

#include <filesystem>

#include "vantage/core/error.h"
#include "vantage/map/partial_model.h"
#include "vantage/map/thin_parts.h"
#include "vantage_test/temp_dir.h"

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

// Face bits (DenseGrid::seen_faces): 2a the lower face along axis a, 2a + 1 the upper.
constexpr std::uint8_t kLowX = 1, kHighX = 2, kLowY = 4, kHighY = 8, kLowZ = 16, kHighZ = 32;

// A 3 x 3 x 3 box of 0.1 m voxels (centres 0.05, 0.15, 0.25); its snapshot has a one-voxel border,
// so the box's cell (i, j, k) is the snapshot's (i + 1, j + 1, k + 1).
MapConfig tinyBox() {
  MapConfig c;
  c.resolution = 0.1;
  c.object_box = {Vec3(0, 0, 0), Vec3(0.3, 0.3, 0.3)};
  return c;
}

void hitOnce(PartialModel& m, const Vec3& origin, const Vec3& end) {
  m.integrate(origin, PointCloud{end.cast<float>()}, {1});
}

TEST(UnseenFaces, TheModelRecordsTheFacesItsRaysEnteredEachVoxelThrough) {
  PartialModel m(tinyBox());
  // Along +x into the centre voxel: it enters through its lower x face.
  hitOnce(m, Vec3(-0.5, 0.15, 0.15), Vec3(0.16, 0.15, 0.15));
  DenseGrid g = m.snapshot();
  ASSERT_EQ(g.seen_faces.size(), g.size());
  EXPECT_EQ(g.seen_faces[g.index(2, 2, 2)], kLowX);
  // And the cell behind it along the ray, through the face the ray would enter it by: a hit in
  // front of a cell shows that cell's side facing the sensor (the part may lie in both).
  EXPECT_EQ(g.seen_faces[g.index(3, 2, 2)], kLowX);
  EXPECT_EQ(g.seen_faces[g.index(1, 2, 2)], 0);
  // Straight down onto it: the upper z face. From above at a slant that still crosses z = 0.2
  // last (x moves 0.04 over 0.36 of z): the upper z face again.
  hitOnce(m, Vec3(0.15, 0.15, 0.9), Vec3(0.15, 0.15, 0.14));
  hitOnce(m, Vec3(0.11, 0.15, 0.55), Vec3(0.15, 0.15, 0.19));
  // Down a diagonal whose last crossing is of x: from (0.55, 0.15, 0.35) to (0.19, 0.15, 0.12)
  // the ray crosses z = 0.2 at x = 0.315 and x = 0.2 after that: the upper x face.
  hitOnce(m, Vec3(0.55, 0.15, 0.35), Vec3(0.19, 0.15, 0.12));
  g = m.snapshot();
  EXPECT_EQ(g.seen_faces[g.index(2, 2, 2)], kLowX | kHighZ | kHighX);
  // A ray that passes (a miss along +y through the row z = 0.05) has looked into every cell it
  // entered, from its lower y face; the first cell of W_box it meets is entered through the box's
  // side, which counts as no face. A hit from inside its own voxel has none to mark.
  m.integrate(Vec3(0.15, -0.5, 0.05), PointCloud{Vec3(0.15, 0.25, 0.05).cast<float>()}, {0});
  hitOnce(m, Vec3(0.26, 0.26, 0.26), Vec3(0.29, 0.24, 0.21));
  g = m.snapshot();
  EXPECT_EQ(g.seen_faces[g.index(2, 1, 1)], 0);
  EXPECT_EQ(g.seen_faces[g.index(2, 2, 1)], kLowY | kHighZ);  // and below the downward hit
  EXPECT_EQ(g.seen_faces[g.index(2, 3, 1)], kLowY);
  EXPECT_EQ(g.seen_faces[g.index(3, 3, 3)], 0);
  // The border (outside W_box) counts as seen on every face.
  EXPECT_EQ(g.seen_faces[g.index(0, 2, 2)], kAllFaces);
  // A copy keeps the record.
  const PartialModel copy = m;
  EXPECT_EQ(copy.snapshot().seen_faces, g.seen_faces);
}

TEST(UnseenFaces, AModelReadFromAFileHasNoRecordSoEveryFaceCountsAsSeen) {
  PartialModel m(tinyBox());
  hitOnce(m, Vec3(-0.5, 0.15, 0.15), Vec3(0.16, 0.15, 0.15));
  const std::filesystem::path file = vantage::test::tempDir("vantage_test_thin_parts", "unseen_faces") / "map.ot";
  m.save(file);
  DenseGrid g = PartialModel::load(file, tinyBox()).snapshot();
  for (std::size_t c = 0; c < g.size(); ++c) ASSERT_EQ(g.seen_faces[c], kAllFaces) << c;
  markUnseenFaces(g, UnseenFaces::kAll);
  EXPECT_EQ(countUnseenFaceCells(g, kEverywhere, UnseenFaces::kAll), 0u);
}

TEST(UnseenFaces, AThinWallSeenFromOneSideHasItsFarSideLeft) {
  // The plane x = 3 of occupied cells, seen from -x (every hit entered through the lower x face).
  DenseGrid g = freeGrid();
  g.seen_faces.assign(g.size(), kAllFaces);
  for (int k = 1; k < 6; ++k)
    for (int j = 1; j < 6; ++j) {
      g.cls[g.index(3, j, k)] = VoxelClass::kOccupied;
      g.seen_faces[g.index(3, j, k)] = kLowX;
    }
  markUnseenFaces(g, UnseenFaces::kThin);
  ASSERT_EQ(g.unseen_faces.size(), g.size());
  // Thin: the far side (upper x, free at x = 4 and at x = 2) of every wall cell; the wall's edge
  // cells also have free space above and below along y or z, but not on both sides of it.
  EXPECT_EQ(g.unseen_faces[g.index(3, 3, 3)], kHighX);
  EXPECT_EQ(g.unseen_faces[g.index(3, 1, 3)], kHighX);
  EXPECT_EQ(g.unseen_faces[g.index(2, 3, 3)], 0);  // free cells carry none
  EXPECT_EQ(countUnseenFaceCells(g, kEverywhere, UnseenFaces::kThin), 25u);
  // All: also the edges' open faces (the cell at j = 1 has free space at j = 0).
  markUnseenFaces(g, UnseenFaces::kAll);
  EXPECT_EQ(g.unseen_faces[g.index(3, 3, 3)], kHighX);
  EXPECT_EQ(g.unseen_faces[g.index(3, 1, 3)], kHighX | kLowY);
  EXPECT_EQ(g.unseen_faces[g.index(3, 1, 1)], kHighX | kLowY | kLowZ);
  // Once a hit has entered the far side, nothing is left there.
  for (int k = 1; k < 6; ++k)
    for (int j = 1; j < 6; ++j) g.seen_faces[g.index(3, j, k)] |= kHighX;
  markUnseenFaces(g, UnseenFaces::kThin);
  EXPECT_EQ(countUnseenFaceCells(g, kEverywhere, UnseenFaces::kThin), 0u);
  // None, or no record: no mask at all.
  markUnseenFaces(g, UnseenFaces::kNone);
  EXPECT_TRUE(g.unseen_faces.empty());
  g.seen_faces.clear();
  markUnseenFaces(g, UnseenFaces::kAll);
  EXPECT_TRUE(g.unseen_faces.empty());
}

TEST(UnseenFaces, ASolidBlockHasNoThinSideAndUnknownOrEdgeNeighboursAreNotOpen) {
  DenseGrid g = freeGrid();
  g.seen_faces.assign(g.size(), kAllFaces);
  for (int k = 2; k <= 4; ++k)
    for (int j = 2; j <= 4; ++j)
      for (int i = 2; i <= 4; ++i) {
        g.cls[g.index(i, j, k)] = VoxelClass::kOccupied;
        g.seen_faces[g.index(i, j, k)] = kHighZ;  // seen from above only
      }
  markUnseenFaces(g, UnseenFaces::kThin);
  EXPECT_EQ(countUnseenFaceCells(g, kEverywhere, UnseenFaces::kThin), 0u);
  // All: the side faces of the block count, its top (seen) and inner faces (occupied) do not.
  markUnseenFaces(g, UnseenFaces::kAll);
  EXPECT_EQ(g.unseen_faces[g.index(3, 3, 4)], 0);             // the top's centre
  EXPECT_EQ(g.unseen_faces[g.index(2, 3, 3)], kLowX);         // a side's centre
  EXPECT_EQ(g.unseen_faces[g.index(2, 2, 2)], kLowX | kLowY | kLowZ);  // a bottom corner
  // An unknown neighbour is not open (the unknown voxel is the information there); nor is the
  // space beyond the grid; nor a cell outside W_box.
  g.cls[g.index(1, 3, 3)] = VoxelClass::kUnknown;
  g.flags[g.index(4, 4, 4)] = 0;
  markUnseenFaces(g, UnseenFaces::kAll);
  EXPECT_EQ(g.unseen_faces[g.index(2, 3, 3)], 0);
  EXPECT_EQ(g.unseen_faces[g.index(4, 4, 4)], 0);
  DenseGrid e = freeGrid();
  e.seen_faces.assign(e.size(), 0);
  e.cls[e.index(0, 3, 3)] = VoxelClass::kOccupied;
  markUnseenFaces(e, UnseenFaces::kAll);
  EXPECT_EQ(e.unseen_faces[e.index(0, 3, 3)], kHighX | kLowY | kHighY | kLowZ | kHighZ);
}

TEST(UnseenFaces, TheRuleIsParsedByNameAndABadGridIsAnError) {
  EXPECT_EQ(parseUnseenFaces("none"), UnseenFaces::kNone);
  EXPECT_EQ(parseUnseenFaces("thin"), UnseenFaces::kThin);
  EXPECT_EQ(parseUnseenFaces("all"), UnseenFaces::kAll);
  try {
    (void)parseUnseenFaces("some");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("utility.unseen_faces: got 'some', expected one of: none, thin, all"),
              std::string::npos)
        << e.what();
  }
  DenseGrid g = freeGrid();
  g.seen_faces.assign(3, 0);
  EXPECT_THROW(markUnseenFaces(g, UnseenFaces::kThin), Error);
}

}  // namespace
}  // namespace vantage::map
