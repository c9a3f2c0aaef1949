#include <gtest/gtest.h>

#include <cmath>

#include "vantage/core/rng.h"
#include "vantage/core/types.h"

TEST(Rng, SameSeedSameSequence) {
  vantage::Rng a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const auto x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
  }
  EXPECT_TRUE(differs);
}

TEST(Rng, UniformMomentsAndRange) {
  vantage::Rng rng(1);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double u = rng.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
  }
  EXPECT_NEAR(sum / n, 0.5, 0.005);
  EXPECT_NEAR(sum2 / n - 0.25, 1.0 / 12.0, 0.003);
}

TEST(Rng, NormalMoments) {
  vantage::Rng rng(3);
  double sum = 0, sum2 = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) {
    const double g = rng.normal();
    sum += g;
    sum2 += g * g;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(sum2 / n, 1.0, 0.01);
}

TEST(Rng, SplitStreamsAreReproducibleAndDistinct) {
  const vantage::Rng base(9);
  vantage::Rng s1 = base.split(1), s1b = base.split(1), s2 = base.split(2);
  const auto a = s1.next();
  EXPECT_EQ(a, s1b.next());
  EXPECT_NE(a, s2.next());
}

TEST(Types, PoseConventions) {
  // Yaw 0 looks along +x; positive pitch looks down; yaw pi/2 looks along +y.
  const auto down = vantage::poseFromXyzRpy(0, 0, 0, 0, 0.3, 0);
  const vantage::Vec3 v = down.linear() * vantage::Vec3::UnitX();
  EXPECT_NEAR(v.z(), -std::sin(0.3), 1e-12);
  EXPECT_NEAR(v.x(), std::cos(0.3), 1e-12);
  const auto left = vantage::poseFromXyzRpy(1, 2, 3, 0, 0, M_PI / 2);
  EXPECT_NEAR((left.linear() * vantage::Vec3::UnitX()).y(), 1.0, 1e-12);
  EXPECT_NEAR(left.translation().z(), 3.0, 0.0);
}

TEST(Types, WrapAngle) {
  EXPECT_NEAR(vantage::wrapAngle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(vantage::wrapAngle(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(vantage::wrapAngle(0.5), 0.5, 1e-15);
}
