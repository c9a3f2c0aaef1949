#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vantage/core/error.h"
#include "vantage/sensor/scan.h"

namespace vantage::sensor {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// A hand-built 2 x 2 scan: ray 0 hit at 1 m, ray 1 hit at 3 m, ray 2 no return, ray 3 too near.
struct Fixture {
  RangeSensor sensor{[] {
    SensorConfig c;
    c.width = 2;
    c.height = 2;
    return c;
  }()};
  Scan scan;
  Fixture() {
    scan.sensor_pose = poseFromXyzRpy(1.0, 2.0, 0.5, 0.0, 0.3, 1.2);
    scan.range = {1.0f, 3.0f, kNaN, kNaN};
    scan.status = {RayStatus::kHit, RayStatus::kHit, RayStatus::kNoReturn, RayStatus::kTooNear};
    for (int ray : {0, 1}) {
      const Vec3f ps = sensor.direction(ray) * scan.range[static_cast<std::size_t>(ray)];
      scan.points_sensor.push_back(ps);
      scan.points_world.push_back((scan.sensor_pose * ps.cast<double>()).cast<float>());
      scan.ray_of_point.push_back(ray);
      scan.geometry_of_point.push_back(0);
    }
  }
  Vec3 along(int ray, double r) const { return scan.sensor_pose * (sensor.direction(ray).cast<double>() * r); }
};

void expectNear(const Vec3f& a, const Vec3& b) { EXPECT_LT((a.cast<double>() - b).norm(), 1e-5) << a.transpose() << " vs " << b.transpose(); }

TEST(IntegrationRays, TruncationRulesWithMisses) {
  const Fixture f;
  const IntegrationRays rays = integrationRays(f.scan, f.sensor, 1.8, true);
  EXPECT_LT((rays.origin - Vec3(1.0, 2.0, 0.5)).norm(), 1e-12);
  ASSERT_EQ(rays.endpoints.size(), 3u);  // the too-near ray is omitted
  ASSERT_EQ(rays.hit.size(), 3u);
  expectNear(rays.endpoints[0], f.along(0, 1.0));  // hit within max_range: the point
  EXPECT_EQ(rays.hit[0], 1);
  expectNear(rays.endpoints[1], f.along(1, 1.8));  // hit beyond: truncated, free only
  EXPECT_EQ(rays.hit[1], 0);
  expectNear(rays.endpoints[2], f.along(2, 1.8));  // no return: free to max_range
  EXPECT_EQ(rays.hit[2], 0);
  EXPECT_NEAR((rays.endpoints[1].cast<double>() - rays.origin).norm(), 1.8, 1e-5);
}

TEST(IntegrationRays, WithoutMissesAndLongRange) {
  const Fixture f;
  const IntegrationRays a = integrationRays(f.scan, f.sensor, 1.8, false);
  ASSERT_EQ(a.endpoints.size(), 2u);
  EXPECT_EQ(a.hit[0], 1);
  EXPECT_EQ(a.hit[1], 0);
  const IntegrationRays b = integrationRays(f.scan, f.sensor, 5.0, false);
  ASSERT_EQ(b.endpoints.size(), 2u);
  EXPECT_EQ(b.hit[0], 1);
  EXPECT_EQ(b.hit[1], 1);  // 3 m is within 5 m: a measured surface
  expectNear(b.endpoints[1], f.along(1, 3.0));
}

TEST(IntegrationRays, RejectsMismatchedScans) {
  Fixture f;
  EXPECT_THROW((void)integrationRays(f.scan, f.sensor, 0.0, true), Error);
  Scan bad = f.scan;
  bad.range.pop_back();
  EXPECT_THROW((void)integrationRays(bad, f.sensor, 1.8, true), Error);
  bad = f.scan;
  bad.ray_of_point[1] = 2;  // a point on a no-return ray
  EXPECT_THROW((void)integrationRays(bad, f.sensor, 1.8, true), Error);
}

}  // namespace
}  // namespace vantage::sensor
