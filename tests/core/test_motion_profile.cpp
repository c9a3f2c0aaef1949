#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "vantage/core/motion_profile.h"

namespace vantage {
namespace {

// One joint moving d = 1 m at v = 0.5 m/s, a = 1 m/s^2: d >= v^2 / a = 0.25, a trapezoid of
// t = d / v + v / a = 2 + 0.5 = 2.5 s; it accelerates for v / a = 0.5 s over 0.125 m. In the
// ramp's terms: cruise_time = d / v = 2 s, acceleration = a / d = 1 (progress per s^2).
TEST(MotionRamp, TrapezoidOfOneJointByHand) {
  const MotionRamp r{2.0, 1.0};
  EXPECT_DOUBLE_EQ(r.duration(), 2.5);
  EXPECT_DOUBLE_EQ(r.rampTime(), 0.5);
  EXPECT_DOUBLE_EQ(r.peakRate(), 0.5);  // 0.5 m/s on 1 m
  double u = 0, rate = 0, acc = 0;
  r.at(0.0, u, rate, acc);
  EXPECT_EQ(u, 0.0);
  EXPECT_EQ(rate, 0.0);
  EXPECT_EQ(acc, 1.0);  // the ramp that starts here
  r.at(0.25, u, rate, acc);
  EXPECT_DOUBLE_EQ(u, 0.5 * 1.0 * 0.25 * 0.25);
  EXPECT_DOUBLE_EQ(rate, 0.25);
  EXPECT_EQ(acc, 1.0);
  r.at(0.5, u, rate, acc);  // end of the acceleration: 0.125 m at 0.5 m/s, cruising
  EXPECT_DOUBLE_EQ(u, 0.125);
  EXPECT_DOUBLE_EQ(rate, 0.5);
  EXPECT_EQ(acc, 0.0);
  r.at(1.25, u, rate, acc);  // the middle: half way
  EXPECT_DOUBLE_EQ(u, 0.5);
  r.at(2.0, u, rate, acc);  // start of the deceleration: 0.875 m
  EXPECT_DOUBLE_EQ(u, 0.875);
  EXPECT_DOUBLE_EQ(rate, 0.5);
  EXPECT_EQ(acc, -1.0);
  r.at(2.25, u, rate, acc);
  EXPECT_DOUBLE_EQ(u, 1.0 - 0.5 * 0.25 * 0.25);
  EXPECT_DOUBLE_EQ(rate, 0.25);
  r.at(2.5, u, rate, acc);
  EXPECT_EQ(u, 1.0);
  EXPECT_EQ(rate, 0.0);
  EXPECT_EQ(acc, 0.0);
}

// d = 0.1 m, v = 0.5 m/s, a = 1 m/s^2: d < v^2 / a = 0.25, a triangle of t = 2 sqrt(d / a) =
// 2 sqrt(0.1) = 0.6324555 s, peak sqrt(a d) = 0.3162278 m/s at its middle, never the 0.5 m/s limit.
TEST(MotionRamp, TriangleOfOneJointByHand) {
  const double d = 0.1, v = 0.5, a = 1.0;
  const MotionRamp r{d / v, a / d};
  EXPECT_NEAR(r.duration(), 2.0 * std::sqrt(0.1), 1e-15);
  EXPECT_NEAR(r.duration(), 0.63245553203, 1e-11);
  EXPECT_NEAR(r.rampTime(), std::sqrt(0.1), 1e-15);
  EXPECT_NEAR(r.peakRate() * d, std::sqrt(0.1), 1e-15);  // m/s
  EXPECT_LT(r.peakRate() * d, v);
  double u = 0, rate = 0, acc = 0;
  r.at(r.rampTime(), u, rate, acc);  // the peak: half the distance, decelerating from here
  EXPECT_NEAR(u, 0.5, 1e-15);
  EXPECT_NEAR(rate * d, std::sqrt(0.1), 1e-15);
  EXPECT_NEAR(acc * d, -a, 1e-12);
}

// The switch between the two forms: d = v^2 / a exactly gives the same time either way (2 v / a).
TEST(MotionRamp, TrapezoidAndTriangleMeetAtTheirBoundary) {
  const double d = 0.25, v = 0.5, a = 1.0;
  const MotionRamp r{d / v, a / d};
  EXPECT_NEAR(r.duration(), 1.0, 1e-15);
  const MotionRamp shorter{0.9999 * d / v, a / (0.9999 * d)};  // triangle
  EXPECT_NEAR(shorter.duration(), 2.0 * std::sqrt(0.9999 * d / a), 1e-15);
}

TEST(MotionRamp, WithoutAccelerationLimitTheTimeIsTheVelocityLimitedOneExactly) {
  const double t = 0.1 + 0.2;  // not a round number
  const MotionRamp r{t};
  EXPECT_EQ(r.duration(), t);
  EXPECT_EQ(r.rampTime(), 0.0);
  double u = 0, rate = 0, acc = 0;
  r.at(0.5 * t, u, rate, acc);
  EXPECT_DOUBLE_EQ(u, 0.5);
  EXPECT_DOUBLE_EQ(rate, 1.0 / t);
  EXPECT_EQ(acc, 0.0);
  EXPECT_EQ(MotionRamp{}.duration(), 0.0);
}

}  // namespace
}  // namespace vantage
