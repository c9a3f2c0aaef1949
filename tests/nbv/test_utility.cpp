// The utility g = p r d I (paper, equation 1) on a map worked out by hand.
#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>

#include "vantage/core/error.h"
#include "vantage/map/dense_grid.h"
#include "vantage/metrics/metric.h"
#include "vantage/nbv/utility.h"

namespace vantage::nbv {
namespace {

using map::DenseGrid;
using map::VoxelClass;

double h(double p) { return -p * std::log(p) - (1 - p) * std::log(1 - p); }

/// A 6 x 3 x 3 grid of 0.1 m cells; along the middle row y = z = 1 the cells are
/// free, free, visible unknown, unknown, occupied, unknown. Everything else is free.
std::shared_ptr<const DenseGrid> handGrid() {
  auto g = std::make_shared<DenseGrid>();
  g->origin = Vec3::Zero();
  g->resolution = 0.1;
  g->nx = 6;
  g->ny = 3;
  g->nz = 3;
  g->cls.assign(g->size(), VoxelClass::kFree);
  g->flags.assign(g->size(), map::kFlagInBox);
  g->probability.assign(g->size(), 0.3f);
  const VoxelClass row[6] = {VoxelClass::kFree,     VoxelClass::kFree,     VoxelClass::kUnknown,
                             VoxelClass::kUnknown,  VoxelClass::kOccupied, VoxelClass::kUnknown};
  const float p[6] = {0.3f, 0.3f, 0.5f, 0.5f, 0.9f, 0.5f};
  for (int i = 0; i < 6; ++i) {
    g->cls[g->index(i, 1, 1)] = row[i];
    g->probability[g->index(i, 1, 1)] = p[i];
  }
  g->flags[g->index(2, 1, 1)] |= map::kFlagVisibleUnknown;
  g->entropy.resize(g->size());
  for (std::size_t c = 0; c < g->size(); ++c) g->entropy[c] = static_cast<float>(h(g->probability[c]));
  return g;
}

SensorConfig oneRay() {
  SensorConfig s;
  s.width = 1;
  s.height = 1;
  return s;
}

/// The sensor 0.5 m before the grid, looking along +x through the middle row.
const Pose kView = poseFromXyzRpy(-0.5, 0.15, 0.15, 0, 0, 0);

TEST(Utility, FactorsByHand) {
  UtilityConfig u;  // FIG, min overlap 0.5, d = 1
  const UtilityEvaluator eval(handGrid(), oneRay(), u, 1.8);
  const UtilityFactors f = eval.factors(kView, 0.0);
  // The ray crosses cells 0..4 and stops at the occupied cell 4: unknown cells 2 and 3 (FIG = 2 ln 2),
  // one visible unknown and one occupied cell (overlap 1 / (1 + 1)).
  EXPECT_DOUBLE_EQ(f.overlap, 0.5);
  EXPECT_DOUBLE_EQ(f.registration, 1.0);
  EXPECT_DOUBLE_EQ(f.distance, 1.0);
  EXPECT_NEAR(f.information, 2 * std::log(2.0), 1e-6);
  EXPECT_NEAR(f.utility, 2 * std::log(2.0), 1e-6);
  EXPECT_EQ(f.unknown_cells, 2);
}

TEST(Utility, RegistrationFactorCutsTheCascade) {
  UtilityConfig u;
  u.min_overlap = 0.6;  // 0.5 < 0.6: r = 0, so g = 0 whatever I is
  const UtilityEvaluator eval(handGrid(), oneRay(), u, 1.8);
  const UtilityFactors f = eval.factors(kView, 0.0);
  EXPECT_DOUBLE_EQ(f.registration, 0.0);
  EXPECT_DOUBLE_EQ(f.utility, 0.0);
  EXPECT_NEAR(f.information, 2 * std::log(2.0), 1e-6);  // still reported
}

TEST(Utility, ScreeningIsOptimisticAboutRegistration) {
  // One ray: the screening pass traces the same ray (every stride keeps the single ray), so its
  // I equals the evaluation's; only r differs. Overlap 0.5 against min_overlap 0.7: the
  // evaluation says r = 0, the screening lets overlaps from 0.7 - 0.25 = 0.45 through.
  UtilityConfig u;
  u.min_overlap = 0.7;
  const UtilityEvaluator eval(handGrid(), oneRay(), u, 1.8);
  ASSERT_TRUE(eval.screens());
  const VertexQuery q{nullptr, kView, 0.0};
  double score = -1, estimate = -1;
  eval.evaluate(std::span(&q, 1), std::span(&score, 1));
  eval.screen(std::span(&q, 1), std::span(&estimate, 1));
  EXPECT_DOUBLE_EQ(score, 0.0);
  EXPECT_NEAR(estimate, 2 * std::log(2.0), 1e-6);
  // Beyond the slack (0.5 < 0.8 - 0.25) the estimate is 0 too.
  u.min_overlap = 0.8;
  const UtilityEvaluator strict(handGrid(), oneRay(), u, 1.8);
  strict.screen(std::span(&q, 1), std::span(&estimate, 1));
  EXPECT_DOUBLE_EQ(estimate, 0.0);
}

TEST(Utility, ScreeningOffWithFullRaysOrZeroSpacing) {
  UtilityConfig u;
  EXPECT_TRUE(UtilityEvaluator(handGrid(), oneRay(), u, 1.8).screens());
  u.full_rays = true;
  EXPECT_FALSE(UtilityEvaluator(handGrid(), oneRay(), u, 1.8).screens());
  u.full_rays = false;
  u.screen_spacing = 0.0;
  const UtilityEvaluator off(handGrid(), oneRay(), u, 1.8);
  EXPECT_FALSE(off.screens());
  // Without screening, screen() is evaluate().
  u.min_overlap = 0.7;
  const UtilityEvaluator off_strict(handGrid(), oneRay(), u, 1.8);
  const VertexQuery q{nullptr, kView, 0.0};
  double estimate = -1;
  off_strict.screen(std::span(&q, 1), std::span(&estimate, 1));
  EXPECT_DOUBLE_EQ(estimate, 0.0);
}

TEST(Utility, RaySpacingSetsTheDistanceAdaptedRays) {
  // Without screening, evaluate() traces the distance-adapted rays: with ray_spacing far below
  // the sensor's own spacing they are every ray (the score equals full_rays'); with a huge one the
  // sparsest subset misses unknown cells the dense rays see.
  SensorConfig s;
  s.width = 64;
  s.height = 48;
  UtilityConfig u;
  u.min_overlap = 0.3;  // away from 0, so an adaptive trace that sees no occupied cell is not re-traced
  u.screen_spacing = 0.0;
  // The hand grid with every free cell unknown: each ray adds the unknown cells it crosses.
  auto g = std::make_shared<DenseGrid>(*handGrid());
  for (std::size_t c = 0; c < g->size(); ++c) {
    if (g->cls[c] != VoxelClass::kFree) continue;
    g->cls[c] = VoxelClass::kUnknown;
    g->probability[c] = 0.5f;
    g->entropy[c] = static_cast<float>(h(0.5));
  }
  const std::shared_ptr<const DenseGrid> grid = g;
  // 1.2 m before the grid: the sparsest subset's rays lie ~0.3 m apart there.
  const VertexQuery q{nullptr, poseFromXyzRpy(-1.2, 0.15, 0.15, 0, 0, 0), 0.0};
  const auto score = [&](const UtilityConfig& c) {
    double v = -1;
    UtilityEvaluator(grid, s, c, 1.8).evaluate(std::span(&q, 1), std::span(&v, 1));
    return v;
  };
  UtilityConfig full = u;
  full.full_rays = true;
  u.ray_spacing = 1e-3;
  const double dense = score(u);
  EXPECT_EQ(dense, score(full));
  u.ray_spacing = 100.0;
  const double sparse = score(u);
  EXPECT_GT(dense, 0.0);
  EXPECT_LT(sparse, dense);
}

TEST(Utility, ScreeningUsesSparserRays) {
  // A screening pass with rays 2 voxels apart instead of 0.75: at the same distance its
  // stride is larger and it traces fewer rays (640 x 480 sensor, 1 cm voxels, 0.7 m).
  const SensorConfig s;
  const metrics::ViewRays fine(s, 0.75), coarse(s, 2.0);
  const auto& a = fine.adaptive(0.7, 0.01);
  const auto& b = coarse.adaptive(0.7, 0.01);
  EXPECT_GT(b.stride, a.stride);
  EXPECT_LT(b.count, a.count);
  // The spacing bound holds for both: stride * spacing at 0.7 m within the allowance.
  EXPECT_LE(b.spacing_per_metre * 0.7, 2.0 * 0.01 + 1e-12);
  EXPECT_LE(a.spacing_per_metre * 0.7, 0.75 * 0.01 + 1e-12);
}

TEST(Utility, DistanceFactors) {
  UtilityConfig u;
  EXPECT_DOUBLE_EQ(distanceFactor(u, 7.0), 1.0);
  u.distance = "inverse";
  u.distance_lambda = 2.0;
  EXPECT_DOUBLE_EQ(distanceFactor(u, 1.5), 0.25);
  u.distance = "exp";
  EXPECT_DOUBLE_EQ(distanceFactor(u, 1.5), std::exp(-3.0));
  u.distance = "far";
  EXPECT_THROW(distanceFactor(u, 1.0), Error);

  u.distance = "inverse";
  const UtilityEvaluator eval(handGrid(), oneRay(), u, 1.8);
  EXPECT_NEAR(eval.factors(kView, 1.5).utility, 0.25 * 2 * std::log(2.0), 1e-6);
}

TEST(Utility, MetricsByHand) {
  UtilityConfig u;
  u.metric = "vuv";
  EXPECT_NEAR(UtilityEvaluator(handGrid(), oneRay(), u, 1.8).factors(kView, 0).utility, 1.0, 1e-12);
  u.metric = "sig";  // every touched cell: 2 H(0.3) + 2 H(0.5) + H(0.9)
  EXPECT_NEAR(UtilityEvaluator(handGrid(), oneRay(), u, 1.8).factors(kView, 0).utility,
              2 * h(0.3) + 2 * std::log(2.0) + h(0.9), 1e-5);
  u.metric = "rsv";  // the cell behind the occupied one is unknown
  EXPECT_NEAR(UtilityEvaluator(handGrid(), oneRay(), u, 1.8).factors(kView, 0).utility, 1.0, 1e-12);
  u.metric = "nope";
  EXPECT_THROW(UtilityEvaluator(handGrid(), oneRay(), u, 1.8), Error);
}

TEST(Utility, UnseenFacesAddWhatTheMetricGivesOneUnknownVoxel) {
  // The ray from -x enters the occupied cell 4 through its lower x face (bit 0).
  auto g = std::make_shared<DenseGrid>(*handGrid());
  g->unseen_faces.assign(g->size(), 0);
  g->unseen_faces[g->index(4, 1, 1)] = 1u << 0;
  UtilityConfig u;
  u.unseen_faces = "thin";
  UtilityFactors f = UtilityEvaluator(g, oneRay(), u, 1.8).factors(kView, 0.0);
  EXPECT_EQ(f.unseen_faces, 1);
  EXPECT_NEAR(f.information, 3 * std::log(2.0), 1e-6);  // FIG 2 ln 2 + one unknown voxel's ln 2
  EXPECT_NEAR(f.utility, 3 * std::log(2.0), 1e-6);
  u.metric = "vuv";  // 1 visible unknown voxel + 1
  EXPECT_NEAR(UtilityEvaluator(g, oneRay(), u, 1.8).factors(kView, 0).utility, 2.0, 1e-12);
  u.metric = "rsv";  // 1 ray with an unknown voxel behind its hit + 1
  EXPECT_NEAR(UtilityEvaluator(g, oneRay(), u, 1.8).factors(kView, 0).utility, 2.0, 1e-12);
  u.metric = "sig";
  EXPECT_NEAR(UtilityEvaluator(g, oneRay(), u, 1.8).factors(kView, 0).utility,
              2 * h(0.3) + 3 * std::log(2.0) + h(0.9), 1e-5);
  // The face the ray enters is not the marked one: nothing added.
  g->unseen_faces[g->index(4, 1, 1)] = 1u << 1;
  u.metric = "fig";
  f = UtilityEvaluator(g, oneRay(), u, 1.8).factors(kView, 0.0);
  EXPECT_EQ(f.unseen_faces, 0);
  EXPECT_NEAR(f.information, 2 * std::log(2.0), 1e-6);
  // With the rule off ("none", the paper) a marked face adds nothing; a bad rule is an error.
  g->unseen_faces[g->index(4, 1, 1)] = 1u << 0;
  u.unseen_faces = "none";
  EXPECT_NEAR(UtilityEvaluator(g, oneRay(), u, 1.8).factors(kView, 0).information, 2 * std::log(2.0), 1e-6);
  u.unseen_faces = "most";
  EXPECT_THROW(UtilityEvaluator(g, oneRay(), u, 1.8), Error);
  // One unknown voxel's worth per metric: H = ln 2 for the entropy sums, 1 for the counts.
  EXPECT_NEAR(unknownVoxelValue(*metrics::makeMetric("fig")), std::log(2.0), 1e-15);
  EXPECT_NEAR(unknownVoxelValue(*metrics::makeMetric("occlusion_aware")), std::log(2.0), 1e-15);
  EXPECT_DOUBLE_EQ(unknownVoxelValue(*metrics::makeMetric("unobserved_voxel")), 1.0);
  EXPECT_DOUBLE_EQ(unknownVoxelValue(*metrics::makeMetric("vuv")), 1.0);
}

TEST(Utility, MaxRangeStopsTheRay) {
  UtilityConfig u;
  // From x = -0.5 a range of 0.75 ends inside cell 2: only one unknown cell is touched, and no
  // occupied one, so the overlap is 0 and the view cannot be registered.
  const UtilityEvaluator eval(handGrid(), oneRay(), u, 0.75);
  const UtilityFactors f = eval.factors(kView, 0.0);
  EXPECT_EQ(f.unknown_cells, 1);
  EXPECT_DOUBLE_EQ(f.overlap, 0.0);
  EXPECT_DOUBLE_EQ(f.utility, 0.0);
}

TEST(Utility, NearFactorDropsTheRaysThatMeetASurfaceWithinTheMinimumRange) {
  // The ray enters the occupied cell 4 at 0.9 m from the sensor.
  UtilityConfig u;
  u.near_factor = true;
  SensorConfig s = oneRay();
  s.min_range = 0.95;  // nearer than the sensor can measure: the ray returns nothing
  UtilityFactors f = UtilityEvaluator(handGrid(), s, u, 1.8).factors(kView, 0.0);
  EXPECT_DOUBLE_EQ(f.registration, 1.0);
  EXPECT_DOUBLE_EQ(f.near, 0.0);
  EXPECT_DOUBLE_EQ(f.utility, 0.0);
  EXPECT_NEAR(f.information, 2 * std::log(2.0), 1e-6);  // still reported
  s.min_range = 0.85;  // the walk over [0, 0.85] ends in cell 3 (0.8 - 0.9 m), unknown: n = 1
  f = UtilityEvaluator(handGrid(), s, u, 1.8).factors(kView, 0.0);
  EXPECT_DOUBLE_EQ(f.near, 1.0);
  EXPECT_NEAR(f.utility, 2 * std::log(2.0), 1e-6);
  // Off (the paper's utility), the surface's distance does not matter.
  u.near_factor = false;
  s.min_range = 0.95;
  f = UtilityEvaluator(handGrid(), s, u, 1.8).factors(kView, 0.0);
  EXPECT_DOUBLE_EQ(f.near, 1.0);
  EXPECT_NEAR(f.utility, 2 * std::log(2.0), 1e-6);
}

TEST(Utility, NearFactorByHand) {
  EXPECT_DOUBLE_EQ(nearFactor(1, 4), 0.75);
  EXPECT_DOUBLE_EQ(nearFactor(0, 7), 1.0);
  EXPECT_DOUBLE_EQ(nearFactor(7, 7), 0.0);
  EXPECT_DOUBLE_EQ(nearFactor(0, 0), 1.0);  // no ray in the grid: nothing to scale
}

TEST(Utility, NearFactorIsTheShareOfRaysThatCanReturn) {
  // Two rays 0.02 rad apart from the boundary of rows y = 1 and y = 2: ray 0 runs along row 2
  // (all free, it leaves the grid), ray 1 along the middle row into the occupied cell 4 at 0.9 m.
  // With a 0.95 m minimum range one of the two rays in the grid is blocked: n = 1/2. FIG counts
  // the unknown cells 2 and 3 of ray 1 (the trace is unchanged), so g = 2 ln 2 / 2.
  UtilityConfig u;
  u.near_factor = true;
  SensorConfig s;
  s.width = 2;
  s.height = 1;
  s.fov_h = 0.02;
  s.min_range = 0.95;
  const Pose view = poseFromXyzRpy(-0.5, 0.2, 0.15, 0, 0, 0);
  const UtilityEvaluator eval(handGrid(), s, u, 1.8);
  const UtilityFactors f = eval.factors(view, 0.0);
  EXPECT_DOUBLE_EQ(f.near, 0.5);
  EXPECT_NEAR(f.information, 2 * std::log(2.0), 1e-6);
  EXPECT_NEAR(f.utility, std::log(2.0), 1e-6);
  // evaluate() and screen() apply the same factor (both rays survive every stride).
  const VertexQuery q{nullptr, view, 0.0};
  double score = -1, estimate = -1;
  eval.evaluate(std::span(&q, 1), std::span(&score, 1));
  eval.screen(std::span(&q, 1), std::span(&estimate, 1));
  EXPECT_NEAR(score, std::log(2.0), 1e-6);
  EXPECT_NEAR(estimate, std::log(2.0), 1e-6);
}

TEST(Utility, BatchEqualsSingleAndIgnoresThreadCount) {
  UtilityConfig u;
  SensorConfig s;  // the full 176 x 144 sensor
  const UtilityEvaluator eval(handGrid(), s, u, 1.8);
  std::vector<Pose> poses;
  std::vector<double> dummy(1, 0.0);
  for (int i = 0; i < 40; ++i)
    poses.push_back(poseFromXyzRpy(-0.6 + 0.01 * i, 0.1 + 0.002 * i, 0.12, 0, 0.05 * (i % 5) - 0.1, 0.02 * (i % 7)));
  std::vector<VertexQuery> queries;
  for (const auto& p : poses) queries.push_back({dummy.data(), p, 0.0});
  std::vector<double> a(queries.size()), b(queries.size());
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    eval.evaluate(queries, a);
  }
  eval.evaluate(queries, b);
  int positive = 0;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    positive += a[i] > 0;
    EXPECT_EQ(a[i], b[i]) << i;
    EXPECT_DOUBLE_EQ(a[i], eval.factors(poses[i], 0.0).utility) << i;
  }
  EXPECT_GT(positive, 10);  // the comparison is not between zeros
}

}  // namespace
}  // namespace vantage::nbv
