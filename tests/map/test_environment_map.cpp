// The environment map cell by cell: one ray's crossed cells, its end, hits the known model
// explains, hits inside W_box, the range limit, all against counts and probabilities worked out
// by hand from the sensor model (prob_hit 0.7, prob_miss 0.4).
#include <gtest/gtest.h>

#include <cmath>

#include "vantage/core/error.h"
#include "vantage/map/environment_map.h"

namespace vantage::map {
namespace {

// 10 x 10 x 10 cells of 0.1 m over [0, 1]^3.
MapConfig unitBox() {
  MapConfig c;
  c.environment_resolution = 0.1;
  c.environment_box = {Vec3(0, 0, 0), Vec3(1, 1, 1)};
  return c;
}

const Aabb kNoBox{Vec3(5, 5, 5), Vec3(6, 6, 6)};  // W_box far away
double p(double logodds) { return 1.0 - 1.0 / (1.0 + std::exp(logodds)); }
double logit(double q) { return std::log(q / (1.0 - q)); }

TEST(EnvironmentMap, ARayClearsTheCellsItCrossesAndMarksItsEnd) {
  EnvironmentMap env(unitBox());
  ASSERT_TRUE(env.enabled());
  EXPECT_EQ(env.nx(), 10);
  EXPECT_EQ(env.size(), 1000u);
  // Along x at y = z = 0.55, from cell 0 to a hit in cell 9, above the floor tolerance (3 cm).
  const PointCloud end{Vec3f(0.95f, 0.55f, 0.55f)};
  EXPECT_EQ(env.integrate(Vec3(0.05, 0.55, 0.55), end, {1}, kNoBox, {}), 1u);
  EXPECT_EQ(env.count(VoxelClass::kFree), 9u);
  EXPECT_EQ(env.count(VoxelClass::kOccupied), 1u);
  EXPECT_EQ(env.count(VoxelClass::kUnknown), 990u);
  EXPECT_NEAR(env.probability(Vec3(0.95, 0.55, 0.55)), 0.7, 1e-6);
  EXPECT_NEAR(env.probability(Vec3(0.45, 0.55, 0.55)), 0.4, 1e-6);
  EXPECT_EQ(env.classify(Vec3(0.45, 0.45, 0.55)), VoxelClass::kUnknown);  // the next row: untouched
  EXPECT_EQ(env.classify(Vec3(3, 3, 3)), VoxelClass::kUnknown);           // outside the box
  // The same hit again, now explained by a known box around it: its cell gets a miss,
  // logit(0.7) + logit(0.4) = 0.4418, p = 0.6087 (still occupied).
  const Aabb table{Vec3(0.9, 0.5, 0.5), Vec3(1.0, 0.6, 0.6)};
  EXPECT_EQ(env.integrate(Vec3(0.05, 0.55, 0.55), end, {1}, kNoBox, {table}), 0u);
  EXPECT_NEAR(env.probability(Vec3(0.95, 0.55, 0.55)), p(logit(0.7) + logit(0.4)), 1e-6);
  EXPECT_NEAR(env.probability(Vec3(0.45, 0.55, 0.55)), p(2 * logit(0.4)), 1e-6);
}

TEST(EnvironmentMap, FloorHitsWBoxHitsMissesAndTheRangeLimit) {
  EnvironmentMap env(unitBox());
  // A hit on the floor (z = 0.01 <= 3 cm): its cell is cleared like the crossed ones.
  EXPECT_EQ(env.integrate(Vec3(0.55, 0.55, 0.95), {Vec3f(0.55f, 0.55f, 0.01f)}, {1}, kNoBox, {}), 0u);
  EXPECT_EQ(env.count(VoxelClass::kFree), 10u);
  EXPECT_EQ(env.count(VoxelClass::kOccupied), 0u);
  // A hit inside W_box: the cells before it are cleared, its own cell is left alone.
  EnvironmentMap boxed(unitBox());
  const Aabb wbox{Vec3(0.8, 0.0, 0.0), Vec3(1.0, 1.0, 1.0)};
  EXPECT_EQ(boxed.integrate(Vec3(0.05, 0.55, 0.55), {Vec3f(0.95f, 0.55f, 0.55f)}, {1}, wbox, {}), 0u);
  EXPECT_EQ(boxed.count(VoxelClass::kFree), 9u);
  EXPECT_EQ(boxed.classify(Vec3(0.95, 0.55, 0.55)), VoxelClass::kUnknown);
  // A hit 2 m away is beyond map.max_range (1.8 m): a miss cut there, its end cell cleared. From
  // (0.05, 0.05, 0.05) along the diagonal, the cut end lies outside the box: the box's diagonal
  // (10 cells, each entered through a corner or a face) is all cleared, nothing occupied.
  EnvironmentMap far(unitBox());
  const Vec3 o(0.05, 0.05, 0.05);
  const Vec3 e = o + 2.0 * Vec3(1, 1, 1).normalized();
  EXPECT_EQ(far.integrate(o, {e.cast<float>()}, {1}, kNoBox, {}), 0u);
  EXPECT_EQ(far.count(VoxelClass::kOccupied), 0u);
  EXPECT_GE(far.count(VoxelClass::kFree), 10u);
  EXPECT_EQ(far.classify(Vec3(0.95, 0.95, 0.95)), VoxelClass::kFree);
  // Misses skipped with integrate_misses off.
  MapConfig no_misses = unitBox();
  no_misses.integrate_misses = false;
  EnvironmentMap quiet(no_misses);
  EXPECT_EQ(quiet.integrate(o, {Vec3f(0.95f, 0.05f, 0.05f)}, {0}, kNoBox, {}), 0u);
  EXPECT_EQ(quiet.count(VoxelClass::kFree), 0u);
}

TEST(EnvironmentMap, OffAtResolutionZeroAndBadBoxes) {
  MapConfig off = unitBox();
  off.environment_resolution = 0.0;
  EnvironmentMap none(off);
  EXPECT_FALSE(none.enabled());
  EXPECT_EQ(none.integrate(Vec3(0, 0, 0), {Vec3f(1, 1, 1)}, {1}, kNoBox, {}), 0u);
  EXPECT_EQ(none.classify(Vec3(0.5, 0.5, 0.5)), VoxelClass::kUnknown);
  MapConfig bad = unitBox();
  bad.environment_box = {Vec3(0, 0, 0), Vec3(1, 0, 1)};
  EXPECT_THROW(EnvironmentMap{bad}, Error);
  MapConfig huge = unitBox();
  huge.environment_box = {Vec3(0, 0, 0), Vec3(5000, 1, 1)};
  EXPECT_THROW(EnvironmentMap{huge}, Error);
}

}  // namespace
}  // namespace vantage::map
