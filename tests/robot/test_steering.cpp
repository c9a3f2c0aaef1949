#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "vantage/core/error.h"
#include "vantage/robot/state_space.h"
#include "vantage/robot/steering.h"
#include "test_util.h"

namespace vantage::robot {
namespace {

using test::mobileManipulator;

Steering mmSteering() {
  const RobotModel& m = mobileManipulator();
  return Steering(StateSpace::fromModel(m), m.differentialDrive());
}

TEST(StateSpace, BoundsWrapDistance) {
  const StateSpace s = StateSpace::fromModel(mobileManipulator(), {2, 2, 0.5, 1, 1, 1, 1, 1});
  EXPECT_EQ(s.dimension(), 8);
  EXPECT_TRUE(s.wraps()[2]);
  EXPECT_FALSE(s.wraps()[0]);
  EXPECT_EQ(s.lower()[4], 0.0);
  EXPECT_EQ(s.upper()[4], 2.09);
  const double a[8] = {0, 0, 3.0, 0, 0, 0, 0, 0};
  const double b[8] = {0.3, 0.4, -3.0, 0, 0, 0, 0, 0.2};
  // theta difference wraps: -3 - 3 = -6 -> 2 pi - 6 = 0.2832.
  const double dth = 2 * M_PI - 6.0;
  EXPECT_NEAR(s.difference(2, 3.0, -3.0), dth, 1e-12);
  EXPECT_NEAR(s.distance(a, b), std::sqrt(0.6 * 0.6 + 0.8 * 0.8 + 0.25 * dth * dth + 0.04), 1e-12);
  // Interpolation takes the short way round the wrap.
  double mid[8];
  s.interpolate(a, b, 0.5, mid);
  EXPECT_NEAR(mid[2], wrapAngle(3.0 + 0.5 * dth), 1e-12);
  const double out_of_bounds[8] = {0, 0, 10.0, 0, -0.1, 0, 0, 0};
  EXPECT_FALSE(s.satisfiesBounds(out_of_bounds));
  double fixed[8] = {0, 0, 10.0, 0, -0.1, 0, 0, 0};
  s.enforceBounds(fixed);
  EXPECT_TRUE(s.satisfiesBounds(fixed));
  EXPECT_EQ(fixed[4], 0.0);
  EXPECT_NEAR(fixed[2], wrapAngle(10.0), 1e-12);
}

TEST(StateSpace, SameSeedSameSamplesWithinBounds) {
  const StateSpace s = StateSpace::fromModel(mobileManipulator());
  Rng r1(42), r2(42), r3(43);
  double a[8], b[8], c[8];
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    s.sampleUniform(r1, a);
    s.sampleUniform(r2, b);
    s.sampleUniform(r3, c);
    for (int k = 0; k < 8; ++k) {
      EXPECT_EQ(a[k], b[k]);
      differs = differs || a[k] != c[k];
    }
    EXPECT_TRUE(s.satisfiesBounds(a));
  }
  EXPECT_TRUE(differs);
}

TEST(StateSpace, RejectsBadInput) {
  EXPECT_THROW(StateSpace({0}, {1}, {false}, {0.0}), Error);
  EXPECT_THROW(StateSpace({1}, {0}, {false}, {1.0}), Error);
  EXPECT_THROW(StateSpace::fromModel(mobileManipulator(), {1, 1}), Error);
}

// Lateral velocity of the base at progress t (central difference), relative to its speed.
double lateralRatio(const Steering& st, const double* from, const double* to, double t) {
  const double h = 1e-7;
  double a[8], b[8], c[8];
  st.interpolate(from, to, t - h, a);
  st.interpolate(from, to, t + h, b);
  st.interpolate(from, to, t, c);
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double speed = std::hypot(dx, dy);
  if (speed < 1e-12) return 0.0;  // turning in place
  return std::abs(-std::sin(c[2]) * dx + std::cos(c[2]) * dy) / speed;
}

TEST(Steering, BoundedStepsWithoutSidewaysMotion) {
  const Steering st = mmSteering();
  const StateSpace& s = st.space();
  Rng rng(7);
  int moved = 0, arcs = 0, backward = 0;
  for (int trial = 0; trial < 300; ++trial) {
    double from[8], toward[8], out[8];
    s.sampleUniform(rng, from);
    s.sampleUniform(rng, toward);
    if (trial % 3 == 0) {  // nearby targets too, so some steps reach them
      for (int k = 0; k < 8; ++k) toward[k] = from[k] + 0.1 * (toward[k] - from[k]);
      s.enforceBounds(toward);
    }
    const double step = 0.05 + 0.5 * rng.uniform();
    ASSERT_TRUE(st.steer(from, toward, step, out));
    ++moved;
    EXPECT_LE(s.distance(from, out), step + 1e-9);
    EXPECT_GT(s.distance(from, out), 0.0);
    for (int k = 3; k < 8; ++k) {
      EXPECT_GE(out[k], s.lower()[k]);
      EXPECT_LE(out[k], s.upper()[k]);
    }
    const BaseMotion bm = st.baseMotion(from, out);
    arcs += std::abs(bm.phi) > 0.05;
    backward += bm.direction < 0;
    for (int i = 1; i < 200; ++i) {
      const double t = i / 200.0;
      if (std::abs(t - bm.arc_fraction) < 1e-5) continue;  // the corner between arc and turn
      ASSERT_LT(lateralRatio(st, from, out, t), 1e-5) << "trial " << trial << " t " << t;
    }
  }
  EXPECT_EQ(moved, 300);
  EXPECT_GT(arcs, 30);      // curved base edges were exercised
  EXPECT_GT(backward, 30);  // and backward driving
}

TEST(Steering, SidewaysTargetIsReachedByArcNotByStrafing) {
  const Steering st = mmSteering();
  const double from[8] = {0, 0, 0, 0, 1, 0, 0, 0};
  const double to[8] = {0, 0.2, 0, 0, 1, 0, 0, 0};  // 0.2 m to the left, same heading
  double mid[8];
  st.interpolate(from, to, 0.25, mid);
  // Half circle of diameter 0.2 to the left (heading turns by pi), then a turn in place back.
  const BaseMotion bm = st.baseMotion(from, to);
  EXPECT_NEAR(bm.phi, M_PI / 2, 1e-12);
  EXPECT_NEAR(bm.arc_length, M_PI * 0.1, 1e-12);
  EXPECT_NEAR(std::abs(bm.turn), M_PI, 1e-12);
  EXPECT_GT(mid[0], 0.01);  // it leaves the straight line: x > 0 on the way
  for (double t : {0.1, 0.2, 0.3, 0.4}) EXPECT_LT(lateralRatio(st, from, to, t), 1e-5);
  // Straight ahead and straight back are straight lines.
  const double ahead[8] = {0.3, 0, 0, 0, 1, 0, 0, 0};
  const double back[8] = {-0.3, 0, 0, 0, 1, 0, 0, 0};
  EXPECT_NEAR(st.baseMotion(from, ahead).arc_length, 0.3, 1e-12);
  EXPECT_EQ(st.baseMotion(from, back).direction, -1.0);
  st.interpolate(from, back, 0.5, mid);
  EXPECT_NEAR(mid[0], -0.15, 1e-12);
  EXPECT_NEAR(mid[1], 0.0, 1e-12);
  EXPECT_NEAR(mid[2], 0.0, 1e-12);
}

TEST(Steering, EndpointsExactAndStepIsAPrefix) {
  const Steering st = mmSteering();
  const StateSpace& s = st.space();
  Rng rng(11);
  for (int trial = 0; trial < 100; ++trial) {
    double from[8], toward[8], out[8], x[8];
    s.sampleUniform(rng, from);
    s.sampleUniform(rng, toward);
    ASSERT_TRUE(st.steer(from, toward, 0.3, out));
    st.interpolate(from, out, 0.0, x);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(x[k], from[k]);
    st.interpolate(from, out, 1.0, x);
    for (int k = 0; k < 8; ++k) EXPECT_EQ(x[k], out[k]);
    // The base end pose of the step lies on the full edge's motion: the step's arc is the start
    // of the full edge's arc (the same circle through `from`, tangent to its heading).
    const BaseMotion full = st.baseMotion(from, toward);
    const BaseMotion part = st.baseMotion(from, out);
    if (part.chord > 1e-3) {
      EXPECT_EQ(part.direction, full.direction);
      const double k_part = 2 * std::sin(part.phi) / part.chord, k_full = 2 * std::sin(full.phi) / full.chord;
      EXPECT_NEAR(k_part, k_full, 1e-6 * (1 + std::abs(k_full)));
    }
  }
  const double a[8] = {0, 0, 0, 0, 1, 0, 0, 0};
  double out[8];
  EXPECT_FALSE(st.steer(a, a, 0.3, out));
  EXPECT_FALSE(st.steer(a, a, 0.0, out));
}

TEST(Steering, WithoutDriveIsStraight) {
  const StateSpace s({-1, -1}, {1, 1}, {false, false}, {1, 1});
  const Steering st(s, DifferentialDrive{});
  const double a[2] = {0, 0}, b[2] = {1, 1};
  double out[2];
  ASSERT_TRUE(st.steer(a, b, 0.5, out));
  EXPECT_NEAR(out[0], 0.5 / std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(out[1], 0.5 / std::sqrt(2.0), 1e-6);
  EXPECT_LE(s.distance(a, out), 0.5);
}

}  // namespace
}  // namespace vantage::robot
