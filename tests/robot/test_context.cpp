#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <thread>
#include <vector>

#include "vantage/core/error.h"
#include "vantage/robot/robot_context.h"
#include "test_util.h"

namespace vantage::robot {
namespace {

using test::defaultContext;
using test::mobileManipulator;

// Fraction of a w x h grid of the sensor's frustum rays (0.77 x 0.61 rad) that pass through the
// box within max_range (slab test).
double frustumFractionThroughBox(const Pose& sensor, const Aabb& box, double max_range) {
  const int w = 33, h = 27;
  int hits = 0;
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const double az = 0.77 * ((c + 0.5) / w - 0.5), el = 0.61 * ((r + 0.5) / h - 0.5);
      const Vec3 dir = sensor.linear() * Vec3(1.0, std::tan(az), std::tan(el)).normalized();
      double t0 = 0.0, t1 = max_range;
      for (int a = 0; a < 3; ++a) {
        const double o = sensor.translation()[a];
        if (std::abs(dir[a]) < 1e-12) {
          if (o < box.min[a] || o > box.max[a]) t0 = 1e9;
          continue;
        }
        double ta = (box.min[a] - o) / dir[a], tb = (box.max[a] - o) / dir[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      hits += t0 < t1;
    }
  return static_cast<double>(hits) / (w * h);
}

TEST(RobotContext, InitialStateIsValidAndSeesTheObjectBox) {
  const RobotPlanningContext ctx = defaultContext();
  const std::vector<double>& q = ctx.initialState();
  ASSERT_EQ(q.size(), 8u);
  EXPECT_TRUE(ctx.stateSpace().satisfiesBounds(q.data()));
  EXPECT_EQ(ctx.collisionChecker().firstContact(q.data()), Contact::kNone);
  EXPECT_TRUE(ctx.isStateValid(q.data()));
  const Pose sensor = ctx.sensorPose(q.data());
  // Looks along world +x (towards the object at the origin) with z up.
  EXPECT_GT(sensor.linear().col(0).dot(Vec3::UnitX()), 0.99);
  EXPECT_GT(sensor.linear().col(2).dot(Vec3::UnitZ()), 0.99);
  const Aabb w_box = MapConfig{}.object_box;
  EXPECT_GT(frustumFractionThroughBox(sensor, w_box, 1.8), 0.8);
}

TEST(RobotContext, FreeFlyerInitialStateIsValidAndSeesTheObjectBox) {
  const RobotPlanningContext ctx(loadRobot("free_flyer", test::dataDir()), RobotConfig{}, {tableBox(SceneConfig{})}, true);
  const std::vector<double>& q = ctx.initialState();
  ASSERT_EQ(q.size(), 6u);
  EXPECT_TRUE(ctx.isStateValid(q.data()));
  EXPECT_GT(frustumFractionThroughBox(ctx.sensorPose(q.data()), MapConfig{}.object_box, 1.8), 0.8);
}

TEST(RobotContext, JointLimitsArePartOfValidity) {
  const RobotPlanningContext ctx = defaultContext();
  std::vector<double> q = ctx.initialState();
  q[4] = -0.05;  // joint 2 below its lower limit 0
  EXPECT_FALSE(ctx.isStateValid(q.data()));
  q = ctx.initialState();
  q[0] = -1.95;  // base x beyond -1.9
  EXPECT_FALSE(ctx.isStateValid(q.data()));
  q = ctx.initialState();
  q[2] = 7.0;  // theta wraps: any angle is a valid heading
  EXPECT_TRUE(ctx.isStateValid(q.data()));
}

TEST(RobotContext, ArmInsideTheTableIsInvalid) {
  const RobotPlanningContext ctx = defaultContext();
  // Base 0.55 m in front of the table centre, arm reaching down to the table top (0.43 m).
  const std::vector<double> q = {-0.55, 0, 0, 0, 1.2, -1.2, -1.3, 0};
  std::vector<Pose> poses(ctx.model().numLinks());
  ctx.model().linkPoses(q.data(), poses.data());
  const Vec3 flange = poses[ctx.model().linkIndex("arm_link5")].translation();
  EXPECT_LT(flange.z(), 0.43);  // the flange is below the table top ...
  EXPECT_GT(flange.x(), -0.3);  // ... and over the table
  EXPECT_EQ(ctx.collisionChecker().firstContact(q.data()), Contact::kBox);
  EXPECT_FALSE(ctx.isStateValid(q.data()));
  // Without the table the same state is valid.
  const RobotPlanningContext no_table(mobileManipulator(), RobotConfig{}, {}, true);
  EXPECT_TRUE(no_table.isStateValid(q.data()));
}

TEST(RobotContext, FloorAppliesToTheArmNotToTheBase) {
  const RobotPlanningContext ctx = defaultContext();
  // The base's spheres reach below z = 0 (it stands on the floor): still valid.
  EXPECT_TRUE(ctx.isStateValid(ctx.initialState().data()));
  const auto& bodies = ctx.collisionChecker().bodies();
  const int base = ctx.model().linkIndex("base_link");
  for (const auto& b : bodies) EXPECT_EQ(b.floor_exempt, b.link <= base);
  // The free flyer's body is not exempt: at z = 0.02 it hits the floor.
  const RobotPlanningContext flyer(loadRobot("free_flyer", test::dataDir()), RobotConfig{}, {}, true);
  const double low[6] = {1, 1, 0.02, 0, 0, 0}, high[6] = {1, 1, 0.5, 0, 0, 0};
  EXPECT_EQ(flyer.collisionChecker().firstContact(low), Contact::kFloor);
  EXPECT_TRUE(flyer.isStateValid(high));
}

TEST(RobotContext, DiscreteAcceptedEdgesAreValidAtTenTimesFinerResolution) {
  RobotConfig config;
  config.collision_check = "discrete";
  config.collision_resolution = 0.02;
  RobotPlanningContext ctx = defaultContext(config);
  ctx.setMap(test::objectGrid());
  Rng rng(21);
  std::vector<double> from(8), toward(8), to(8), x(8);
  int accepted = 0, rejected = 0;
  for (int trial = 0; trial < 400 && accepted < 60; ++trial) {
    // Start near the object so that edges meet the table and the map.
    ctx.sampleUniform(rng, from.data());
    from[0] *= 0.5, from[1] *= 0.5;
    if (!ctx.isStateValid(from.data())) continue;
    ctx.sampleUniform(rng, toward.data());
    if (!ctx.steer(from.data(), toward.data(), 0.6, to.data())) continue;
    if (!ctx.isMotionValid(from.data(), to.data())) {
      ++rejected;
      continue;
    }
    ++accepted;
    const int n = 10 * ctx.motionCheckCount(from.data(), to.data());
    for (int k = 0; k <= n; ++k) {
      ctx.interpolate(from.data(), to.data(), static_cast<double>(k) / n, x.data());
      ASSERT_TRUE(ctx.isStateValid(x.data())) << "trial " << trial << " k " << k << "/" << n;
    }
  }
  EXPECT_GE(accepted, 20);
  EXPECT_GE(rejected, 5);
}

TEST(RobotContext, NoSpherePointMovesMoreThanTheResolutionBetweenChecks) {
  RobotConfig config;
  config.collision_resolution = 0.03;
  const RobotPlanningContext ctx = defaultContext(config);
  const auto& checker = ctx.collisionChecker();
  Rng rng(8);
  std::vector<double> from(8), toward(8), to(8), a(8), b(8);
  std::vector<Vec3> ca(checker.spheres().size()), cb(checker.spheres().size());
  for (int trial = 0; trial < 50; ++trial) {
    ctx.sampleUniform(rng, from.data());
    ctx.sampleUniform(rng, toward.data());
    ASSERT_TRUE(ctx.steer(from.data(), toward.data(), 0.8, to.data()));
    const int n = ctx.motionCheckCount(from.data(), to.data());
    EXPECT_GE(n, 1);
    for (int k = 0; k < n; ++k) {
      ctx.interpolate(from.data(), to.data(), static_cast<double>(k) / n, a.data());
      ctx.interpolate(from.data(), to.data(), static_cast<double>(k + 1) / n, b.data());
      checker.sphereCenters(a.data(), ca.data());
      checker.sphereCenters(b.data(), cb.data());
      for (std::size_t s = 0; s < ca.size(); ++s) {
        // A sphere's surface points move at most its centre's motion plus radius times rotation;
        // the centres alone must already respect the bound.
        ASSERT_LE((ca[s] - cb[s]).norm(), config.collision_resolution + 1e-9);
      }
    }
  }
}

TEST(RobotContext, MotionTimeFromVelocityLimits) {
  const RobotPlanningContext ctx = defaultContext();
  const double a[8] = {0, 0, 0, 0, 1, 0, 0, 0};
  const double ahead[8] = {0.5, 0, 0, 0, 1, 0, 0, 0};  // 0.5 m at 0.5 m/s
  EXPECT_NEAR(ctx.motionTime(a, ahead), 1.0, 1e-12);
  const double turn[8] = {0, 0, 0.8, 0, 1, 0, 0, 0};  // 0.8 rad in place at 1 rad/s
  EXPECT_NEAR(ctx.motionTime(a, turn), 0.8, 1e-12);
  const double arm[8] = {0, 0, 0, 0.3, 1.6, 0, 0, 0};  // slowest joint: 0.6 rad at 1 rad/s
  EXPECT_NEAR(ctx.motionTime(a, arm), 0.6, 1e-12);
  const double side[8] = {0, 0.2, 0, 0, 1, 0, 0, 0};  // half circle (0.1 pi m, pi rad) then pi back
  EXPECT_NEAR(ctx.motionTime(a, side), std::max(0.1 * M_PI / 0.5, M_PI) + M_PI, 1e-9);
}

TEST(RobotContext, ConstMethodsAgreeAcrossThreads) {
  RobotPlanningContext ctx = defaultContext();
  ctx.setMap(test::objectGrid());
  std::vector<std::vector<double>> states(2000, std::vector<double>(8));
  Rng rng(4);
  for (auto& s : states) ctx.sampleUniform(rng, s.data());
  std::vector<char> serial(states.size()), parallel(states.size());
  for (std::size_t i = 0; i < states.size(); ++i) serial[i] = ctx.isStateValid(states[i].data());
  std::thread t1([&] {
    for (std::size_t i = 0; i < states.size(); i += 2) parallel[i] = ctx.isStateValid(states[i].data());
  });
  std::thread t2([&] {
    for (std::size_t i = 1; i < states.size(); i += 2) parallel[i] = ctx.isStateValid(states[i].data());
  });
  t1.join();
  t2.join();
  EXPECT_EQ(serial, parallel);
  const auto valid = std::count(serial.begin(), serial.end(), 1);
  EXPECT_GT(valid, 200);
  EXPECT_LT(valid, 1900);
}

TEST(RobotContext, BadInitialStateAndConfig) {
  RobotConfig config;
  config.initial_state = {0, 0, 0};
  EXPECT_THROW(defaultContext(config), Error);
  config = RobotConfig{};
  config.collision_resolution = 0.0;
  EXPECT_THROW(defaultContext(config), Error);
}

}  // namespace
}  // namespace vantage::robot
