#include "vantage/planning/nearest_neighbors.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "vantage/core/error.h"
#include "vantage/core/rng.h"
#include "vantage/core/types.h"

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

// Checks one query against brute force: the distance and the returned point's own distance.
void expectExact(const NearestNeighbors& nn, const std::vector<double>& pts, const std::vector<double>& w,
                 const std::vector<bool>& wraps, const double* q) {
  const int dim = static_cast<int>(w.size());
  double d = -1.0;
  const int idx = nn.nearest(q, &d);
  ASSERT_GE(idx, 0);
  ASSERT_LT(idx, nn.size());
  const double ref = bruteNearest(pts, nn.size(), w, wraps, q);
  ASSERT_NEAR(d, ref, 1e-12) << "n=" << nn.size();
  ASSERT_NEAR(refDistance(w, wraps, pts.data() + static_cast<std::size_t>(idx) * dim, q), ref, 1e-12)
      << "n=" << nn.size();
}

// An ORT-like growth in an 8-D box with a wrapped heading: sample uniformly, take the nearest
// vertex, step 0.3 toward the sample (the shorter way round on the heading) and add the new
// vertex. Every query is checked, so the tree shapes of leaf splits and rebuilds are covered.
TEST(NearestNeighbors, OrtLikeGrowthMatchesBruteForce) {
  const std::vector<double> w{1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
  const std::vector<bool> wraps{false, false, true, false, false, false, false, false};
  const double lo[8] = {-1.9, -1.9, -kPi, -1.57, 0.0, -2.09, -3.32, -1.57};
  const double hi[8] = {1.9, 1.9, kPi, 1.57, 2.09, 1.92, 0.44, 1.57};
  NearestNeighbors nn(w, wraps);
  Rng rng(17);
  std::vector<double> pts{-1.7, 0.0, 0.0, 0.0, 1.57, -1.57, 0.0, 0.0};
  nn.add(pts.data());
  double q[8], x[8];
  for (int it = 0; nn.size() < 2500; ++it) {
    for (int i = 0; i < 8; ++i) q[i] = rng.uniform(lo[i], hi[i]);
    expectExact(nn, pts, w, wraps, q);
    const int near = nn.nearest(q);
    const double* a = pts.data() + static_cast<std::size_t>(near) * 8;
    double diff[8];
    for (int i = 0; i < 8; ++i) diff[i] = wraps[i] ? std::remainder(q[i] - a[i], 2.0 * kPi) : q[i] - a[i];
    const double len = refDistance(w, wraps, a, q);
    const double t = len > 0.3 ? 0.3 / len : 1.0;
    for (int i = 0; i < 8; ++i) {
      x[i] = a[i] + t * diff[i];
      if (wraps[i]) x[i] = std::remainder(x[i], 2.0 * kPi);
    }
    if (it % 5 == 0) continue;  // as if the edge collided: a query without an insertion
    pts.insert(pts.end(), x, x + 8);
    nn.add(x);
  }
}

// Around every size where the structure changes shape (a leaf filling up, a full rebuild), many
// queries, some of them exactly on the seam.
TEST(NearestNeighbors, SizeBoundariesMatchBruteForce) {
  const std::vector<double> w{1.0, 0.7, 0.3, 1.3};
  const std::vector<bool> wraps{false, true, false, true};
  const std::vector<int> sizes{1, 2, 31, 32, 33, 63, 64, 65, 127, 128, 129, 255, 256, 257, 511, 512, 513};
  NearestNeighbors nn(w, wraps);
  Rng rng(5);
  std::vector<double> pts;
  double x[4];
  for (int target : sizes) {
    while (nn.size() < target) {
      randomPoint(rng, wraps, x, 0.3);
      pts.insert(pts.end(), x, x + 4);
      nn.add(x);
    }
    ASSERT_EQ(nn.size(), target);
    for (int k = 0; k < 150; ++k) {
      randomPoint(rng, wraps, x, 0.5);
      if (k % 10 == 0) x[1] = -kPi;
      if (k % 10 == 1) x[3] = kPi;  // == -pi after wrapping
      expectExact(nn, pts, w, wraps, x);
    }
  }
}

// Queries and points hugging +-pi on a wrapped dimension of an 8-D space, both sides, and
// query angles given outside [-pi, pi).
TEST(NearestNeighbors, WrappedQueriesNearPiMatchBruteForce) {
  const std::vector<double> w{1.0, 1.0, 0.3, 0.5, 0.5, 0.5, 0.5, 0.5};
  const std::vector<bool> wraps{false, false, true, false, false, false, false, true};
  NearestNeighbors nn(w, wraps);
  Rng rng(23);
  std::vector<double> pts;
  double x[8];
  for (int n = 0; n < 3000; ++n) {
    randomPoint(rng, wraps, x, 0.6);
    if (n % 97 == 0) x[2] = -kPi;
    pts.insert(pts.end(), x, x + 8);
    nn.add(x);
  }
  for (int k = 0; k < 400; ++k) {
    randomPoint(rng, wraps, x, 1.0);
    if (k % 4 == 0) x[2] = kPi - 1e-12;
    if (k % 4 == 1) x[2] = -kPi;
    expectExact(nn, pts, w, wraps, x);
    // The same query with both angles shifted by whole turns.
    double shifted[8];
    std::copy_n(x, 8, shifted);
    shifted[2] += 4.0 * kPi;
    shifted[7] -= 2.0 * kPi;
    double d0 = 0.0, d1 = 0.0;
    nn.nearest(x, &d0);
    nn.nearest(shifted, &d1);
    ASSERT_NEAR(d0, d1, 1e-9);
  }
}

// Many copies of a few points (more copies than a leaf holds), mixed with distinct points:
// leaves of identical points must split by count, and queries stay exact.
TEST(NearestNeighbors, DuplicatePointsMatchBruteForce) {
  const std::vector<double> w{1.0, 0.5, 2.0};
  const std::vector<bool> wraps{false, true, false};
  NearestNeighbors nn(w, wraps);
  Rng rng(31);
  std::vector<double> pts;
  const double a[3] = {0.1, 3.0, -0.2}, b[3] = {-0.5, -3.0, 0.7};
  double x[3];
  for (int n = 0; n < 3000; ++n) {
    const double* p = a;
    if (n % 3 == 1) p = b;
    if (n % 3 == 2) {
      randomPoint(rng, wraps, x);
      p = x;
    }
    pts.insert(pts.end(), p, p + 3);
    nn.add(p);
    if (n % 50 == 0) {
      randomPoint(rng, wraps, x, 0.5);
      expectExact(nn, pts, w, wraps, x);
      expectExact(nn, pts, w, wraps, a);
    }
  }
  double d = -1.0;
  const int idx = nn.nearest(b, &d);
  EXPECT_EQ(d, 0.0);
  EXPECT_EQ(pts[static_cast<std::size_t>(idx) * 3], b[0]);
}

// Points inserted in sorted order (each one beyond all before it) keep splitting the same
// edge of the tree; queries stay exact and the answers are the same after clear() and refill.
TEST(NearestNeighbors, SortedInsertionAndClearMatchBruteForce) {
  const std::vector<double> w{1.0, 1.0};
  const std::vector<bool> wraps{false, false};
  NearestNeighbors nn(w, wraps);
  std::vector<double> pts;
  for (int n = 0; n < 5000; ++n) {
    const double x[2] = {1e-3 * n, std::sin(0.01 * n)};
    pts.insert(pts.end(), x, x + 2);
    nn.add(x);
  }
  Rng rng(2);
  std::vector<int> first;
  for (int k = 0; k < 300; ++k) {
    const double q[2] = {rng.uniform(-1.0, 6.0), rng.uniform(-1.5, 1.5)};
    expectExact(nn, pts, w, wraps, q);
    first.push_back(nn.nearest(q));
  }
  nn.clear();
  EXPECT_EQ(nn.size(), 0);
  EXPECT_EQ(nn.nearest(pts.data()), -1);
  for (int n = 0; n < 5000; ++n) nn.add(pts.data() + 2 * n);
  Rng rng2(2);
  for (int k = 0; k < 300; ++k) {
    const double q[2] = {rng2.uniform(-1.0, 6.0), rng2.uniform(-1.5, 1.5)};
    ASSERT_EQ(nn.nearest(q), first[k]);  // deterministic
  }
}

// Points closer together than float resolution: the answer is still the exact nearest.
TEST(NearestNeighbors, FinerThanFloatResolutionIsExact) {
  NearestNeighbors nn({1.0, 1.0}, {false, true});
  for (int k = 0; k < 200; ++k) {
    const double x[2] = {1000.0 + 1e-9 * k, 3.0 + 1e-12 * k};
    nn.add(x);
  }
  for (int k = 0; k < 200; k += 7) {
    const double q[2] = {1000.0 + 1e-9 * (k + 0.3), 3.0 + 1e-12 * k};
    EXPECT_EQ(nn.nearest(q), k);
  }
  // Float rounding ranks these two the wrong way round (q and b round to the same float, a to
  // the next one up): b is found first, and the filter must still let a through.
  NearestNeighbors two({1.0}, {false});
  const double ulp = 0x1.0p-14;  // float spacing at 1000
  const double pb[1] = {1000.0 - 0.2 * ulp}, pa[1] = {1000.0 + 0.51 * ulp}, pq[1] = {1000.0 + 0.49 * ulp};
  two.add(pb);
  two.add(pa);
  EXPECT_EQ(two.nearest(pq), 1);
  // Near +pi on the wrapped axis, across the seam: -pi + 1e-10 is 2e-10 from pi - 1e-10.
  NearestNeighbors seam({1.0}, {true});
  const double a[1] = {kPi - 3e-10}, b[1] = {kPi - 1e-10}, c[1] = {-kPi + 4e-10};
  seam.add(a);
  seam.add(b);
  seam.add(c);
  const double q[1] = {-kPi + 1e-10};
  double d = 0.0;
  EXPECT_EQ(seam.nearest(q, &d), 1);
  EXPECT_NEAR(d, 2e-10, 1e-15);
}

// Coordinates and weights far beyond float range still give exact answers.
TEST(NearestNeighbors, HugeCoordinatesAndWeightsMatchBruteForce) {
  const std::vector<double> w{1e20, 1.0, 1e-20};
  const std::vector<bool> wraps{false, true, false};
  NearestNeighbors nn(w, wraps);
  Rng rng(8);
  std::vector<double> pts;
  for (int n = 0; n < 500; ++n) {
    const double x[3] = {rng.uniform(-1.0, 1.0), rng.uniform(-kPi, kPi), rng.uniform(-1e60, 1e60)};
    pts.insert(pts.end(), x, x + 3);
    nn.add(x);
  }
  // Beyond float range on one axis with a tiny weight: as floats, f0's difference is +inf,
  // yet its weighted distance (1e-22 * 1e39 = 1e17) beats f1's (2e17).
  NearestNeighbors far({1e-22, 1.0}, {false, false});
  const double f1[2] = {0.0, 2e17}, f0[2] = {1e39, 0.0}, fq[2] = {0.0, 0.0};
  far.add(f1);
  far.add(f0);
  EXPECT_EQ(far.nearest(fq), 1);
  for (int k = 0; k < 100; ++k) {
    const double q[3] = {rng.uniform(-1.0, 1.0), rng.uniform(-kPi, kPi), rng.uniform(-1e60, 1e60)};
    double d = 0.0;
    const int idx = nn.nearest(q, &d);
    const double ref = bruteNearest(pts, nn.size(), w, wraps, q);
    ASSERT_NEAR(d, ref, 1e-12 * ref);
    ASSERT_NEAR(refDistance(w, wraps, pts.data() + idx * 3, q), ref, 1e-12 * ref);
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
