// Timed trajectories of plans (planning::timePath) on the URDF robots' contexts: closed forms
// worked by hand, the limits at every point, and the motion time the utility reads.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <vector>

#include "vantage/core/error.h"
#include "vantage/core/motion_profile.h"
#include "vantage/planning/trajectory.h"
#include "vantage/robot/robot_context.h"

namespace vantage::planning {
namespace {

using robot::RobotPlanningContext;

std::filesystem::path dataDir() { return std::filesystem::path(VANTAGE_SOURCE_DIR) / "data"; }

/// The free flyer (x, y, z at 0.5 m/s; yaw, pitch, roll at 1 rad/s) without obstacles.
RobotPlanningContext freeFlyer(std::vector<double> max_acceleration) {
  RobotConfig c;
  c.max_acceleration = std::move(max_acceleration);
  return RobotPlanningContext(robot::loadRobot("free_flyer", dataDir()), c, {}, false);
}

RobotPlanningContext mobileManipulator(std::vector<double> max_acceleration) {
  RobotConfig c;
  c.max_acceleration = std::move(max_acceleration);
  return RobotPlanningContext(robot::loadRobot("mobile_manipulator", dataDir()), c, {}, false);
}

double at(const Trajectory& t, const std::vector<double>& flat, int point, int joint) {
  return flat[static_cast<std::size_t>(point * t.dof + joint)];
}

// x from -1.3 to -0.3 (1 m) at v = 0.5 m/s, a = 1 m/s^2: the trapezoid of 2.5 s worked out in
// test_motion_profile.cpp, at points 0, 0.5, 2.0 and 2.5 s: x = -1.3, -1.175, -0.425, -0.3 with
// velocities 0, 0.5, 0.5, 0 and accelerations +1, 0, -1, 0.
TEST(Trajectory, OneJointTrapezoidByHand) {
  const auto ctx = freeFlyer({1.0});
  const std::vector<double> a{-1.3, 0, 0.69, 0, 0, 0}, b{-0.3, 0, 0.69, 0, 0, 0};
  EXPECT_DOUBLE_EQ(ctx.motionTime(a.data(), b.data()), 2.5);
  const Trajectory t = timePath(ctx, {a, b});
  ASSERT_EQ(t.size(), 4);
  ASSERT_EQ(t.dof, 6);
  EXPECT_EQ(t.joint_names, (std::vector<std::string>{"x", "y", "z", "yaw", "pitch", "roll"}));
  const double times[] = {0.0, 0.5, 2.0, 2.5}, xs[] = {-1.3, -1.175, -0.425, -0.3}, vs[] = {0, 0.5, 0.5, 0},
               as[] = {1, 0, -1, 0};
  for (int p = 0; p < 4; ++p) {
    EXPECT_DOUBLE_EQ(t.time_from_start[p], times[p]) << p;
    EXPECT_NEAR(at(t, t.positions, p, 0), xs[p], 1e-12) << p;
    EXPECT_NEAR(at(t, t.velocities, p, 0), vs[p], 1e-12) << p;
    EXPECT_NEAR(at(t, t.accelerations, p, 0), as[p], 1e-12) << p;
    for (int j = 1; j < 6; ++j) EXPECT_EQ(at(t, t.velocities, p, j), 0.0);
  }
  EXPECT_EQ(t.waypoint, (std::vector<int>{0, -1, -1, 1}));
}

// x by 0.1 m: a triangle of 2 sqrt(0.1) = 0.6324555 s peaking at sqrt(0.1) m/s half way.
TEST(Trajectory, OneJointTriangleByHand) {
  const auto ctx = freeFlyer({1.0});
  const std::vector<double> a{-1.3, 0, 0.69, 0, 0, 0}, b{-1.2, 0, 0.69, 0, 0, 0};
  const Trajectory t = timePath(ctx, {a, b});
  ASSERT_EQ(t.size(), 3);
  EXPECT_NEAR(t.duration(), 0.63245553203, 1e-11);
  EXPECT_NEAR(t.time_from_start[1], 0.31622776602, 1e-11);
  EXPECT_NEAR(at(t, t.positions, 1, 0), -1.25, 1e-12);
  EXPECT_NEAR(at(t, t.velocities, 1, 0), std::sqrt(0.1), 1e-12);
  EXPECT_NEAR(at(t, t.accelerations, 1, 0), -1.0, 1e-12);
  EXPECT_EQ(t.waypoint, (std::vector<int>{0, -1, 1}));
}

// Without an acceleration limit (robot.max_acceleration 0, the default) the times are the
// velocity-limited ones: max |d_i| / v_i per edge, here 1 m / 0.5 m/s = 2 s, then
// max(0.2 m / 0.5, 0.9 rad / 1) = 0.9 s; only the waypoints, at rest.
TEST(Trajectory, WithoutAccelerationTheWaypointsAtTheVelocityLimitedTimes) {
  const auto ctx = freeFlyer({0.0});
  const std::vector<double> a{-1.3, 0, 0.69, 0, 0, 0}, b{-0.3, 0, 0.69, 0, 0, 0}, c{-0.3, 0.2, 0.69, 0.9, 0, 0};
  const Trajectory t = timePath(ctx, {a, b, c});
  ASSERT_EQ(t.size(), 3);
  EXPECT_EQ(t.time_from_start[0], 0.0);
  EXPECT_DOUBLE_EQ(t.time_from_start[1], 2.0);
  EXPECT_DOUBLE_EQ(t.time_from_start[2], 2.9);
  EXPECT_EQ(t.waypoint, (std::vector<int>{0, 1, 2}));
  for (double v : t.velocities) EXPECT_EQ(v, 0.0);
  for (double v : t.accelerations) EXPECT_EQ(v, 0.0);
  for (int j = 0; j < 6; ++j) EXPECT_EQ(at(t, t.positions, 1, j), b[j]);
}

/// Checks every point against each joint's limits: between two points of a straight edge each
/// joint's velocity is linear and its acceleration constant (the value at the earlier point), so
/// the points bound the whole motion.
void expectWithinLimits(const RobotPlanningContext& ctx, const Trajectory& t) {
  const auto& joints = ctx.model().joints();
  for (int p = 0; p < t.size(); ++p)
    for (int j = 0; j < t.dof; ++j) {
      EXPECT_LE(std::abs(at(t, t.velocities, p, j)), joints[j].max_velocity * (1 + 1e-12)) << "point " << p << " joint " << j;
      const double a = ctx.accelerations()[j];
      if (a > 0.0) {
        EXPECT_LE(std::abs(at(t, t.accelerations, p, j)), a * (1 + 1e-12)) << "point " << p << " joint " << j;
      }
    }
  for (int p = 1; p < t.size(); ++p) EXPECT_GE(t.time_from_start[p], t.time_from_start[p - 1]);
}

// Three joints with different limits on one edge. x: 1 m at 0.5 m/s, 1 m/s^2; yaw: 1 rad at
// 1 rad/s, 0.25 rad/s^2; pitch: 0.5 rad at 1 rad/s, 2 rad/s^2. Alone: x 2.5 s (trapezoid), yaw
// 2 sqrt(1 / 0.25) = 4 s (triangle), pitch 1 / 1 ... 0.5 >= 1 / 2: 0.5 + 0.5 = 1 s. Together:
// cruise_time = max(2, 1, 0.5) = 2 s, acceleration = min(1 / 1, 0.25 / 1, 2 / 0.5) = 0.25 per
// s^2, 0.25 * 2^2 = 1 >= 1: a trapezoid of 2 + 1 / (2 * 0.25) = 4 s, ramps of 2 s (so it has no
// cruise: the corner at 2 s is the peak). x peaks at 0.5 m/s (its limit), yaw at 0.5 rad/s with
// 0.25 rad/s^2 (its limit), pitch at 0.25 rad/s with 0.125 rad/s^2.
TEST(Trajectory, JointsAreSynchronizedWithinEveryLimit) {
  const auto ctx = freeFlyer({1.0, 1.0, 1.0, 0.25, 2.0, 1.0});
  const std::vector<double> a{-1.3, 0, 0.69, 0, 0, 0}, b{-0.3, 0, 0.69, 1.0, 0.5, 0};
  const Trajectory t = timePath(ctx, {a, b});
  EXPECT_DOUBLE_EQ(t.duration(), 4.0);
  EXPECT_DOUBLE_EQ(ctx.motionTime(a.data(), b.data()), 4.0);
  ASSERT_EQ(t.size(), 3);
  EXPECT_DOUBLE_EQ(t.time_from_start[1], 2.0);
  EXPECT_NEAR(at(t, t.velocities, 1, 0), 0.5, 1e-12);
  EXPECT_NEAR(at(t, t.velocities, 1, 3), 0.5, 1e-12);
  EXPECT_NEAR(at(t, t.velocities, 1, 4), 0.25, 1e-12);
  EXPECT_NEAR(at(t, t.accelerations, 0, 3), 0.25, 1e-12);
  EXPECT_NEAR(at(t, t.accelerations, 0, 4), 0.125, 1e-12);
  // Every joint is half way at the middle: one profile for all.
  for (int j : {0, 3, 4}) EXPECT_NEAR(at(t, t.positions, 1, j), 0.5 * (a[j] + b[j]), 1e-12) << j;
  expectWithinLimits(ctx, t);
}

// motionTime (what the time-aware utility and t_move read) is the trajectory's duration on
// paths of several edges, with and without limits, with a differential drive too.
TEST(Trajectory, MotionTimeIsTheDuration) {
  for (double acc : {0.0, 0.7}) {
    for (bool drive : {false, true}) {
      const auto ctx = drive ? mobileManipulator({acc}) : freeFlyer({acc});
      Rng rng(7);
      std::vector<std::vector<double>> path;
      std::vector<double> x(static_cast<std::size_t>(ctx.dimension()));
      double sum = 0.0;
      for (int k = 0; k < 6; ++k) {
        ctx.sampleUniform(rng, x.data());
        if (!path.empty()) sum += ctx.motionTime(path.back().data(), x.data());
        path.push_back(x);
      }
      const Trajectory t = timePath(ctx, path);
      EXPECT_EQ(t.duration(), sum) << "acc " << acc << " drive " << drive;
      int waypoints = 0;
      for (int p = 0; p < t.size(); ++p) {
        if (t.waypoint[p] < 0) continue;
        for (int j = 0; j < t.dof; ++j) EXPECT_EQ(at(t, t.positions, p, j), path[t.waypoint[p]][j]);
        for (int j = 0; j < t.dof; ++j) EXPECT_EQ(at(t, t.velocities, p, j), 0.0);
        ++waypoints;
      }
      EXPECT_EQ(waypoints, 6);
      if (!drive) expectWithinLimits(ctx, t);
    }
  }
}

// A differential drive drives its arc, stops, then turns in place, the arm moving with the
// edge's progress all along (interpolate(), as the edge was checked). Base straight ahead by
// L = 0.1 m (0.5 m/s), then a turn of 0.3 rad (1 rad/s); the first arm joint by 0.5 rad (1 rad/s).
// The arc takes the share ts = w L / (w L + w 0.3) of the progress (weights w), so the phases
// take max(ts 0.5 / 1, 0.1 / 0.5) and max((1 - ts) 0.5 / 1, 0.3 / 1) seconds.
TEST(Trajectory, DifferentialDriveStopsBetweenArcAndTurn) {
  const auto ctx = mobileManipulator({0.0});
  const std::vector<double> a{-1.7, 0, 0, 0, 1.57, -1.57, 0, 0};
  std::vector<double> b = a;
  b[0] += 0.1;
  b[2] = 0.3;
  b[3] = 0.5;
  const double ts = ctx.steering().baseMotion(a.data(), b.data()).arc_fraction;
  const auto& w = ctx.distanceWeights();
  EXPECT_NEAR(ts, w[0] * 0.1 / (w[0] * 0.1 + w[2] * 0.3), 1e-12);
  const double expected = std::max(ts * 0.5, 0.1 / 0.5) + std::max((1 - ts) * 0.5, 0.3);
  EXPECT_NEAR(ctx.motionTime(a.data(), b.data()), expected, 1e-12);
  const Trajectory t = timePath(ctx, {a, b});
  ASSERT_EQ(t.size(), 3);  // start, the stop between arc and turn, end
  EXPECT_EQ(t.waypoint[1], -1);
  EXPECT_NEAR(at(t, t.positions, 1, 0), -1.6, 1e-12);  // the arc done
  EXPECT_NEAR(at(t, t.positions, 1, 2), 0.0, 1e-12);   // the turn not begun
  EXPECT_NEAR(at(t, t.positions, 1, 3), ts * 0.5, 1e-12);
  EXPECT_NEAR(t.time_from_start[1], std::max(ts * 0.5, 0.1 / 0.5), 1e-12);
}

// With limits a differential drive's velocities are the motion's: on its cruise along the arc the
// base moves at the finite-difference rate of interpolate().
TEST(Trajectory, DifferentialDriveVelocitiesFollowTheArc) {
  const auto ctx = mobileManipulator({0.5});
  const std::vector<double> a{-1.7, 0, 0, 0, 1.57, -1.57, 0, 0};
  std::vector<double> b = a;
  b[0] += 0.6;
  b[1] += 0.3;
  b[2] = 0.9273;  // about the arc's own end heading: little turn in place
  const Trajectory t = timePath(ctx, {a, b});
  const double ts = ctx.steering().baseMotion(a.data(), b.data()).arc_fraction;
  EXPECT_GT(ts, 0.5);
  EXPECT_EQ(t.duration(), ctx.motionTime(a.data(), b.data()));
  // The arc's corner at the end of its acceleration: compare with d/dt interpolate() times t-rate.
  ASSERT_GE(t.size(), 3);
  EXPECT_EQ(t.waypoint[1], -1);
  EdgePhase phases[kMaxEdgePhases];
  ctx.edgePhases(a.data(), b.data(), phases);
  const MotionRamp& ramp = phases[0].ramp;
  double u = 0, rate = 0, acc = 0;
  ramp.at(ramp.rampTime(), u, rate, acc);
  const double tt = phases[0].t_begin + (phases[0].t_end - phases[0].t_begin) * u;
  const double h = 1e-6;
  std::vector<double> lo(8), hi(8);
  ctx.interpolate(a.data(), b.data(), tt - h, lo.data());
  ctx.interpolate(a.data(), b.data(), tt + h, hi.data());
  const double t_rate = (phases[0].t_end - phases[0].t_begin) * rate;
  for (int j : {0, 1, 2, 3})
    EXPECT_NEAR(at(t, t.velocities, 1, j), (hi[j] - lo[j]) / (2 * h) * t_rate, 1e-6) << j;
  // Speed along the arc within the lower of the x and y limits (0.5 m/s).
  EXPECT_LE(std::hypot(at(t, t.velocities, 1, 0), at(t, t.velocities, 1, 1)), 0.5 * (1 + 1e-12));
}

TEST(Trajectory, BadAccelerationNamesTheKey) {
  for (const auto& bad : std::vector<std::vector<double>>{{-1.0},
                                                          {std::numeric_limits<double>::quiet_NaN()},
                                                          {1.0, 2.0},
                                                          {},
                                                          {1, 1, 1, 1, 1, std::numeric_limits<double>::infinity()}}) {
    try {
      (void)freeFlyer(bad);
      ADD_FAILURE() << "accepted " << bad.size() << " values";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("robot.max_acceleration"), std::string::npos) << e.what();
    }
  }
}

// The URDF's non-standard <limit acceleration>: taken where robot.max_acceleration is 0.
TEST(Trajectory, UrdfAccelerationAttribute) {
  const std::string urdf = R"(<robot name="one">
  <link name="base"/><link name="sensor"/>
  <joint name="slide" type="prismatic"><parent link="base"/><child link="sensor"/><axis xyz="1 0 0"/>
    <limit lower="-2" upper="2" velocity="0.5" effort="1" acceleration="1.0"/></joint>
</robot>)";
  const robot::RobotModel model = robot::parseRobot(urdf, "one.urdf", robot::UrdfOptions{});
  EXPECT_EQ(model.joints()[0].max_acceleration, 1.0);
  RobotConfig c;
  const RobotPlanningContext from_urdf(model, c, {}, false);
  EXPECT_EQ(from_urdf.accelerations()[0], 1.0);
  const std::vector<double> a{-1.0}, b{0.0};
  EXPECT_DOUBLE_EQ(from_urdf.motionTime(a.data(), b.data()), 2.5);  // the trapezoid above
  c.max_acceleration = {4.0};
  const RobotPlanningContext from_config(model, c, {}, false);
  EXPECT_EQ(from_config.accelerations()[0], 4.0);
  EXPECT_DOUBLE_EQ(from_config.motionTime(a.data(), b.data()), 2.0 + 0.5 / 4.0);
  const std::string bad = std::string(urdf).replace(urdf.find("acceleration=\"1.0\""), 18, "acceleration=\"-3\"");
  try {
    (void)robot::parseRobot(bad, "one.urdf", robot::UrdfOptions{});
    ADD_FAILURE() << "accepted a negative acceleration";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("acceleration"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("one.urdf"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vantage::planning
