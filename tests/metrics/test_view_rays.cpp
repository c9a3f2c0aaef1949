#include <gtest/gtest.h>

#include <cmath>

#include "vantage/core/error.h"
#include "vantage/metrics/view_rays.h"
#include "vantage/sensor/range_sensor.h"
#include "hand_grid.h"

namespace vantage::metrics {
namespace {

SensorConfig sensor(int w, int h, double fov_h, double fov_v) {
  SensorConfig s;
  s.width = w;
  s.height = h;
  s.fov_h = fov_h;
  s.fov_v = fov_v;
  return s;
}

Vec3 dirOf(const RaySet& set, int i) {
  return Vec3(set.dirs[3 * i], set.dirs[3 * i + 1], set.dirs[3 * i + 2]).cast<double>();
}

TEST(ViewRays, DirectionsSpanTheFieldOfViewEdgeToEdge) {
  const ViewRays rays(sensor(3, 2, 2 * std::atan(0.25), 2 * std::atan(0.5)));
  const RaySet& full = rays.full();
  ASSERT_EQ(full.count, 6);
  ASSERT_EQ(full.dirs.size(), 18u);
  // Row 0 (top, +z), col 0 (left, +y) first; x varies slowest within the row order col.
  const Vec3 expected[6] = {Vec3(1, 0.25, 0.5), Vec3(1, 0, 0.5), Vec3(1, -0.25, 0.5),
                            Vec3(1, 0.25, -0.5), Vec3(1, 0, -0.5), Vec3(1, -0.25, -0.5)};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR((dirOf(full, i) - expected[i].normalized()).norm(), 0.0, 1e-6) << i;
  }
  // The corner ray makes half the horizontal field of view with the x-z plane.
  EXPECT_NEAR(std::atan2(dirOf(full, 0).y(), dirOf(full, 0).x()), std::atan(0.25), 1e-6);
}

TEST(ViewRays, SingleRayLooksStraightAhead) {
  const ViewRays rays(sensor(1, 1, 0.5, 0.5));
  ASSERT_EQ(rays.full().count, 1);
  EXPECT_NEAR((dirOf(rays.full(), 0) - Vec3::UnitX()).norm(), 0.0, 1e-7);
}

TEST(ViewRays, StridedSubsetsKeepTheLastColumnAndRow) {
  const ViewRays rays(sensor(10, 7, 0.77, 0.61));
  EXPECT_EQ(rays.full().count, 70);
  // stride 3: cols 0 3 6 9 (4), rows 0 3 6 (3)
  EXPECT_EQ(rays.atStride(3).count, 12);
  // stride 4: cols 0 4 8 9 (4), rows 0 4 6 (3)
  EXPECT_EQ(rays.atStride(4).count, 12);
  // The last ray of every subset is the bottom-right corner ray.
  for (int s = 1; s <= rays.maxStride(); ++s) {
    const RaySet& set = rays.atStride(s);
    EXPECT_NEAR((dirOf(set, set.count - 1) - dirOf(rays.full(), 69)).norm(), 0.0, 1e-7) << s;
  }
  EXPECT_THROW((void)rays.atStride(0), Error);
  EXPECT_THROW((void)rays.atStride(rays.maxStride() + 1), Error);
}

TEST(ViewRays, AdaptivePicksTheLargestStrideWithinTheSpacing) {
  const ViewRays rays(sensor(176, 144, 0.77, 0.61), 0.75, 16);
  const double pitch = 2 * std::tan(0.385) / 175;  // horizontal pitch dominates
  EXPECT_NEAR(rays.full().spacing_per_metre, pitch, 1e-12);
  // At distance d the spacing of stride s is s * pitch * d; allowed 0.75 * 0.02 = 0.015 m.
  const double d = 0.8;
  const int expected = static_cast<int>(std::floor(0.015 / (pitch * d)));
  EXPECT_EQ(rays.adaptive(d, 0.02).stride, expected);
  EXPECT_EQ(rays.adaptive(0.0, 0.02).stride, 1);
  EXPECT_EQ(rays.adaptive(0.01, 0.02).stride, 16);  // capped at max_stride

  // forView measures the distance to the farthest point of the grid box, capped at max_range.
  const map::DenseGrid g = testing::makeGrid(10, 10, 10, 0.02);  // box [0, 0.2]^3
  const Vec3 from(-0.6, 0.1, 0.1);  // farthest corner (0.2, 0 or 0.2, 0 or 0.2): sqrt(0.8^2 + 2 * 0.1^2)
  const double far = std::sqrt(0.64 + 0.02);
  EXPECT_DOUBLE_EQ(farthestDistanceToBox(g.bounds(), from), far);
  EXPECT_EQ(rays.forView(g, from, 1.8).stride, static_cast<int>(std::floor(0.015 / (pitch * far))));
  EXPECT_EQ(rays.forView(g, from, 0.5).stride, static_cast<int>(std::floor(0.015 / (pitch * 0.5))));
  EXPECT_EQ(rays.forView(g, Vec3(0.1, 0.1, 0.1), 1.8).stride, 16);  // 0.17 m away at most: capped at max_stride
  EXPECT_DOUBLE_EQ(distanceToBox(g.bounds(), Vec3(0.5, 0.6, 0.1)), 0.5);
}

TEST(ViewRays, TheSimulatorsRaysBitForBit) {
  // One ray model: the planner traces exactly the directions the simulated sensor casts.
  const SensorConfig c = sensor(17, 11, 0.77, 0.61);
  const sensor::RangeSensor simulated(c);
  const ViewRays rays(c, 0.75, 6);
  for (int stride = 1; stride <= 6; ++stride) {
    const RaySet& set = rays.atStride(stride);
    const std::vector<int> subset = simulated.strideSubset(stride);
    ASSERT_EQ(set.count, static_cast<int>(subset.size()));
    for (int r = 0; r < set.count; ++r) {
      const Vec3f& d = simulated.direction(subset[static_cast<std::size_t>(r)]);
      EXPECT_EQ(set.dirs[3 * r], d.x());
      EXPECT_EQ(set.dirs[3 * r + 1], d.y());
      EXPECT_EQ(set.dirs[3 * r + 2], d.z());
    }
    for (int col = 0; col < set.cols; ++col)
      EXPECT_EQ(set.tan_h[col], simulated.tangentOfColumn(sensor::strideIndices(c.width, stride)[col]));
  }
}

TEST(ViewRays, BadSensorThrows) {
  EXPECT_THROW(ViewRays(sensor(0, 10, 0.5, 0.5)), Error);
  EXPECT_THROW(ViewRays(sensor(10, 10, 0.0, 0.5)), Error);
  EXPECT_THROW(ViewRays(sensor(10, 10, 0.5, 3.2)), Error);
  EXPECT_THROW(ViewRays(sensor(10, 10, 0.5, 0.5), 0.0), Error);
  EXPECT_THROW(ViewRays(sensor(10, 10, 0.5, 0.5), 0.75, 0), Error);
}

}  // namespace
}  // namespace vantage::metrics
