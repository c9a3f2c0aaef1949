#include "planning/nearest_neighbors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "core/types.h"

namespace vantage::planning {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Reference: the formula written out independently.
double refDistance(const std::vector<double>& w, const std::vector<bool>& wraps, const double* a, const double* b) {
  double s = 0.0;
  for (std::size_t i = 0; i < w.size(); ++i) {
    double d = b[i] - a[i];
    if (wraps[i]) {
      d = std::remainder(d, 2.0 * kPi);  // nearest representative, |d| <= pi
    }
    s += (w[i] * d) * (w[i] * d);
  }
  return std::sqrt(s);
}

double bruteNearest(const std::vector<double>& pts, int n, const std::vector<double>& w,
                    const std::vector<bool>& wraps, const double* q) {
  const int dim = static_cast<int>(w.size());
  double best = std::numeric_limits<double>::infinity();
  for (int j = 0; j < n; ++j) best = std::min(best, refDistance(w, wraps, pts.data() + j * dim, q));
  return best;
}

void randomPoint(Rng& rng, const std::vector<bool>& wraps, double* x, double seam_fraction = 0.0) {
  for (std::size_t i = 0; i < wraps.size(); ++i) {
    if (wraps[i]) {
      // Some points hug the seam at +-pi from either side.
      if (rng.uniform() < seam_fraction) {
        x[i] = (rng.uniform() < 0.5 ? -kPi + 0.05 * rng.uniform() : kPi - 0.05 * rng.uniform());
      } else {
        x[i] = rng.uniform(-kPi, kPi);
      }
    } else {
      x[i] = rng.uniform(-1.0, 1.0);
    }
  }
}

TEST(NearestNeighbors, EmptyReturnsMinusOne) {
  NearestNeighbors nn({1.0, 1.0}, {false, true});
  const double q[2] = {0.0, 0.0};
  double d = 0.0;
  EXPECT_EQ(nn.nearest(q, &d), -1);
  EXPECT_TRUE(std::isinf(d));
}

TEST(NearestNeighbors, RejectsBadWeights) {
  EXPECT_THROW(NearestNeighbors({1.0, 0.0}, {false, false}), Error);
  EXPECT_THROW(NearestNeighbors({1.0, 1.0}, {false}), Error);
  EXPECT_THROW(NearestNeighbors({}, {}), Error);
}

TEST(NearestNeighbors, WrapAcrossSeamIsShort) {
  // 1-D angle: pi - 0.1 and -pi + 0.1 are 0.2 apart, not 2 pi - 0.2.
  NearestNeighbors nn({1.0}, {true});
  const double a[1] = {kPi - 0.1}, b[1] = {0.5};
  nn.add(a);
  nn.add(b);
  const double q[1] = {-kPi + 0.1};
  double d = 0.0;
  EXPECT_EQ(nn.nearest(q, &d), 0);
  EXPECT_NEAR(d, 0.2, 1e-12);
  // An unnormalised query angle (3 pi - 0.1 == pi - 0.1) is wrapped too.
  const double q2[1] = {3.0 * kPi - 0.1};
  EXPECT_EQ(nn.nearest(q2, &d), 0);
  EXPECT_NEAR(d, 0.0, 1e-9);
}

// Incremental insertion: after every insertion, queries agree with brute force (distance).
TEST(NearestNeighbors, IncrementalMatchesBruteForce8D) {
  const std::vector<double> w{1.0, 1.0, 1.0, 0.3, 0.5, 0.5, 0.5, 2.0};
  const std::vector<bool> wraps{false, false, false, true, false, false, true, false};
  NearestNeighbors nn(w, wraps);
  Rng rng(42);
  std::vector<double> pts;
  double x[8], q[8];
  for (int n = 1; n <= 1200; ++n) {
    randomPoint(rng, wraps, x, 0.3);
    pts.insert(pts.end(), x, x + 8);
    nn.add(x);
    ASSERT_EQ(nn.size(), n);
    for (int k = 0; k < 3; ++k) {
      randomPoint(rng, wraps, q, 0.5);
      double d = 0.0;
      const int idx = nn.nearest(q, &d);
      ASSERT_GE(idx, 0);
      ASSERT_LT(idx, n);
      const double ref = bruteNearest(pts, n, w, wraps, q);
      ASSERT_NEAR(d, ref, 1e-12) << "n=" << n;
      ASSERT_NEAR(refDistance(w, wraps, pts.data() + idx * 8, q), ref, 1e-12);
    }
  }
}

// Many points clustered at the seam: a bound that ignored wrapping would prune the true
// nearest on the other side.
TEST(NearestNeighbors, SeamClusterMatchesBruteForce) {
  const std::vector<double> w{1.0, 0.1};
  const std::vector<bool> wraps{true, false};
  NearestNeighbors nn(w, wraps);
  Rng rng(3);
  std::vector<double> pts;
  for (int n = 0; n < 6000; ++n) {
    double x[2] = {rng.uniform() < 0.5 ? -kPi + 0.3 * rng.uniform() : kPi - 0.3 * rng.uniform(), rng.uniform(-1, 1)};
    if (n % 7 == 0) x[0] = rng.uniform(-kPi, kPi);
    pts.insert(pts.end(), x, x + 2);
    nn.add(x);
  }
  for (int k = 0; k < 2000; ++k) {
    double q[2] = {rng.uniform() < 0.5 ? -kPi + 0.01 * rng.uniform() : kPi - 0.01 * rng.uniform(), rng.uniform(-1, 1)};
    double d = 0.0;
    const int idx = nn.nearest(q, &d);
    const double ref = bruteNearest(pts, nn.size(), w, wraps, q);
    ASSERT_NEAR(d, ref, 1e-12);
    ASSERT_NEAR(refDistance(w, wraps, pts.data() + idx * 2, q), ref, 1e-12);
  }
}

// Enough points for several levels of trees (64 * 2^k) of some depth.
TEST(NearestNeighbors, LargeSetMatchesBruteForce) {
  const std::vector<double> w{1.0, 1.0, 1.0, 0.3, 0.5, 0.5, 0.5, 0.5};
  const std::vector<bool> wraps{false, false, false, true, false, false, false, false};
  NearestNeighbors nn(w, wraps);
  Rng rng(9);
  std::vector<double> pts;
  double x[8];
  for (int n = 0; n < 20000; ++n) {
    randomPoint(rng, wraps, x, 0.1);
    pts.insert(pts.end(), x, x + 8);
    nn.add(x);
  }
  for (int k = 0; k < 300; ++k) {
    randomPoint(rng, wraps, x, 0.3);
    double d = 0.0;
    const int idx = nn.nearest(x, &d);
    const double ref = bruteNearest(pts, nn.size(), w, wraps, x);
    ASSERT_NEAR(d, ref, 1e-12);
    ASSERT_NEAR(refDistance(w, wraps, pts.data() + idx * 8, x), ref, 1e-12);
  }
}

TEST(NearestNeighbors, DuplicatesAndDistanceFormula) {
  const std::vector<double> w{2.0, 1.0, 0.5};
  const std::vector<bool> wraps{false, true, false};
  NearestNeighbors nn(w, wraps);
  const double p[3] = {0.25, 1.0, -0.5};
  for (int i = 0; i < 500; ++i) nn.add(p);  // identical points: one leaf, no infinite split
  const double q[3] = {0.5, 1.0 + 2.0 * kPi + 0.5, 0.5};
  double d = 0.0;
  EXPECT_GE(nn.nearest(q, &d), 0);
  // sqrt((2 * 0.25)^2 + (1 * 0.5)^2 + (0.5 * 1)^2) = sqrt(0.75)
  EXPECT_NEAR(d, std::sqrt(0.75), 1e-12);
  EXPECT_NEAR(nn.distance(p, q), std::sqrt(0.75), 1e-12);
}

}  // namespace
}  // namespace vantage::planning
