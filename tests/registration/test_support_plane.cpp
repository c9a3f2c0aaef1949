#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "vantage/core/rng.h"
#include "vantage/registration/support_plane.h"

namespace vantage::registration {
namespace {

// Table points on a 0.6 x 0.6 m top at `height`, tilted by `tilt` about x and shifted by `dz`,
// with Gaussian noise along z, on a grid of `step` metres.
PointCloud tiltedTable(double height, double tilt, double dz, double noise, double step, Rng& rng) {
  PointCloud pts;
  const Eigen::AngleAxisd r(tilt, Vec3::UnitX());
  for (double x = -0.29; x <= 0.29; x += step)
    for (double y = -0.29; y <= 0.29; y += step) {
      if (std::hypot(x, y) < 0.1) continue;  // the object stands there
      const Vec3 p = r * Vec3(x, y, 0.0) + Vec3(0, 0, height + dz + rng.normal(0, noise));
      pts.push_back(p.cast<float>());
    }
  return pts;
}

SupportPlaneRequest request(double height, double band) {
  SupportPlaneRequest q;
  q.height = height;
  q.band = band;
  q.noise = 0.001;
  return q;
}

TEST(SupportPlane, RecoversTiltAndHeightBesideAnObject) {
  Rng rng(3);
  PointCloud pts = tiltedTable(0.43, 0.004, 0.006, 0.001, 0.01, rng);
  const std::size_t table_points = pts.size();
  // The object's lower part: a vertical cylinder of radius 0.08 from the table up.
  for (int i = 0; i < 2000; ++i) {
    const double a = 0.0031 * i, z = 0.43 + 0.3 * (i % 100) / 100.0;
    pts.emplace_back(static_cast<float>(0.08 * std::cos(a)), static_cast<float>(0.08 * std::sin(a)), static_cast<float>(z));
  }
  const SupportPlane plane = fitSupportPlane(pts, request(0.43, 0.05));
  ASSERT_TRUE(plane.fitted);
  // The true plane: normal R * z = (0, -sin 0.004, cos 0.004), through (0, 0, 0.436).
  const Vec3 normal(0.0, -std::sin(0.004), std::cos(0.004));
  EXPECT_LT(std::acos(std::min(1.0, plane.normal.dot(normal))), 3e-4);  // radians
  EXPECT_NEAR(plane.height(Vec3(0, 0, 0.436)), 0.0, 3e-4);
  EXPECT_NEAR(plane.sigma, 0.001, 2e-4);
  EXPECT_GT(plane.inliers, table_points * 9 / 10);
  EXPECT_LT(plane.inliers, table_points + 200);  // few of the cylinder's points
}

TEST(SupportPlane, TheTableNotAFlatFaceAboveIt) {
  Rng rng(5);
  PointCloud pts = tiltedTable(0.43, 0.0, 0.0, 0.001, 0.01, rng);
  const std::size_t n = pts.size();
  // A plate 2 cm above the table with 80 % as many points.
  for (std::size_t i = 0; i < n * 8 / 10; ++i)
    pts.emplace_back(static_cast<float>(-0.2 + 0.4 * (i % 97) / 97.0), static_cast<float>(-0.2 + 0.4 * (i / 97 % 97) / 97.0),
                     static_cast<float>(0.45 + rng.normal(0, 0.001)));
  const SupportPlane plane = fitSupportPlane(pts, request(0.43, 0.05));
  ASSERT_TRUE(plane.fitted);
  EXPECT_NEAR(plane.offset / plane.normal.z(), 0.43, 5e-4);
}

TEST(SupportPlane, TooFewPointsGiveTheKnownPlane) {
  Rng rng(7);
  PointCloud pts = tiltedTable(0.43, 0.01, 0.004, 0.001, 0.1, rng);  // 6 x 6 points minus the middle
  ASSERT_LT(pts.size(), 100u);
  const SupportPlane plane = fitSupportPlane(pts, request(0.43, 0.05));
  EXPECT_FALSE(plane.fitted);
  EXPECT_EQ(plane.normal, Vec3::UnitZ());
  EXPECT_DOUBLE_EQ(plane.offset, 0.43);
  // Points outside the band or the footprint are not candidates.
  PointCloud far;
  for (int i = 0; i < 500; ++i) far.emplace_back(0.5f + 0.001f * i, 0.0f, 0.43f);  // beside the table
  for (int i = 0; i < 500; ++i) far.emplace_back(0.001f * i, 0.0f, 0.50f);         // above the band
  EXPECT_FALSE(fitSupportPlane(far, request(0.43, 0.05)).fitted);
}

}  // namespace
}  // namespace vantage::registration
