#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "vantage/core/config.h"
#include "vantage/core/paths.h"
#include "vantage/core/rng.h"
#include "vantage/recon/observation.h"
#include "vantage/recon/world.h"
#include "vantage/registration/object_cloud.h"

namespace vantage::recon {
namespace {

// A sensor at `position` looking at the object's middle (+x forward, z up).
Pose lookingAt(const Vec3& position, const Vec3& target) {
  const Vec3 x = (target - position).normalized();
  const Vec3 y = Vec3::UnitZ().cross(x).normalized();
  Pose p = Pose::Identity();
  p.linear().col(0) = x;
  p.linear().col(1) = y;
  p.linear().col(2) = x.cross(y);
  p.translation() = position;
  return p;
}

struct TwoViews : ::testing::Test {
  Config config;
  std::unique_ptr<World> world;
  registration::ObjectCloud target;
  const Vec3 centre{0.0, 0.0, 0.58};

  void SetUp() override {
    applyOverride(config, "robot.translation_error=0.005");
    applyOverride(config, "robot.rotation_error=0.005");
    world = std::make_unique<World>(config, dataDir());
    // P_obj from one exact scan.
    Rng rng(1);
    const Pose first = lookingAt(Vec3(1.1, 0.0, 1.0), centre);
    const sensor::Scan z = world->simulator->scan(first, rng);
    target.append(world->objectPoints(z.points_world), first.translation());
    ASSERT_GT(target.size(), 1000u);
  }

  // The second view (35 degrees round the object) scanned at `actual` but believed at `believed`:
  // the believed cloud, levelled by the table as observe() does, registered to P_obj. Returns the
  // largest distance of a corrected object point from where it really is, metres.
  double registeredError(const Pose& believed, const Pose& actual, ModelRegistration* out) {
    Rng rng(2);
    const sensor::Scan z = world->simulator->scan(actual, rng);
    PointCloud points(z.points_sensor.size());
    PointCloud truth(z.points_sensor.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      points[i] = (believed * z.points_sensor[i].cast<double>()).cast<float>();
      truth[i] = (actual * z.points_sensor[i].cast<double>()).cast<float>();
    }
    const registration::SupportPlane table = world->tablePlane(points, tableBand(config));
    EXPECT_TRUE(table.fitted);
    const Vec3 o = believed.translation();
    const Pose level = tableLevelling(table, o, world->scene.table_height);
    PointCloud object;
    PointCloud object_truth;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const Vec3 p = level * points[i].cast<double>();
      if (world->config.map.object_box.contains(truth[i].cast<double>()) &&
          truth[i].z() > world->scene.table_height + 0.01) {
        object.push_back(p.cast<float>());
        object_truth.push_back(truth[i]);
      }
    }
    *out = registerToModel(config, object, o, level, /*planar=*/true, target);
    double worst = 0.0;
    const Pose c = out->accepted ? out->icp.transform : Pose::Identity();
    for (std::size_t i = 0; i < object.size(); ++i)
      worst = std::max(worst, ((c * object[i].cast<double>()) - object_truth[i].cast<double>()).norm());
    return worst;
  }
};

TEST_F(TwoViews, AKnownPoseErrorIsRecovered) {
  const Pose actual = lookingAt(Vec3(0.9, 0.63, 1.0), centre);
  // 6 mm and 5 mrad off about every axis: about 1.2 sigma of the configured error.
  Pose believed = actual;
  believed.translation() += Vec3(0.004, -0.003, 0.003);
  believed.linear() = Eigen::AngleAxisd(0.005, Vec3(1, 1, 1).normalized()).toRotationMatrix() * actual.linear();
  ModelRegistration reg;
  const double worst = registeredError(believed, actual, &reg);
  ASSERT_TRUE(reg.accepted) << reg.outcome;
  // Stated tolerance: every object point ends within 2 mm of its true place (the error moved them
  // by up to 10 mm).
  EXPECT_LT(worst, 0.002);
  EXPECT_LE(correctionSigmas(config, reg.correction, believed.translation()), config.registration.gate);
}

TEST_F(TwoViews, ExactPosesAreNotMoved) {
  // With exact poses the gate's floors bound any correction: 5 x 0.2 mm and 5 x 0.2 mrad.
  applyOverride(config, "robot.translation_error=0");
  applyOverride(config, "robot.rotation_error=0");
  const Pose actual = lookingAt(Vec3(0.9, 0.63, 1.0), centre);
  Rng rng(2);
  const sensor::Scan z = world->simulator->scan(actual, rng);
  const PointCloud object = world->objectPoints(z.points_world);
  const ModelRegistration reg = registerToModel(config, object, actual.translation(), Pose::Identity(), false, target);
  // The exact scan stays where it is: whatever ICP proposes, the correction applied moves no
  // object point by more than the floors allow (1 mm plus 1 mrad at the point's distance).
  const Pose applied = reg.accepted ? reg.correction : Pose::Identity();
  for (const Vec3f& p : object) {
    const Vec3 q = p.cast<double>();
    const double lever = (q - actual.translation()).norm();
    EXPECT_LE((applied * q - q).norm(), 0.001 + 0.001 * lever + 1e-9);
  }
  EXPECT_LE((applied * actual.translation() - actual.translation()).norm(), 0.001 + 1e-9);
  EXPECT_LE(Eigen::AngleAxisd(applied.linear()).angle(), 0.001 + 1e-9);
}

}  // namespace
}  // namespace vantage::recon
