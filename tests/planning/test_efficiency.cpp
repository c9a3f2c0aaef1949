// Issue 16: path shortcutting, the RRT*-style ORT (ort_star), the adaptive tree size and the
// view-space bias, each against invariants: valid paths within limits, costs never above the
// plain ORT's, the same result for the same seed whatever the thread count or batch size, and on
// a maze with a closed-form optimum, costs falling toward it as K grows.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <tbb/global_control.h>

#include "toy_contexts.h"
#include "vantage/core/rng.h"
#include "vantage/planning/detail/plan_common.h"
#include "vantage/planning/nearest_neighbors.h"
#include "vantage/planning/planner.h"

namespace vantage::planning {
namespace {

using test::BoxSpace8D;
using test::FunctionEvaluator;
using test::PointRobot2D;

// One wall from the floor to y = 8 between x = 4 and 5: from the start (1, 1) to the far side
// the shortest path bends around the wall's top corners (4, 8) and (5, 8).
PointRobot2D wallWorld() { return PointRobot2D({{4.0, 0.0, 5.0, 8.0}}); }

// Length of the shortest path from (1, 1) to p in wallWorld() (p to the right of the wall).
double optimalLength(const double* p) {
  const double a = std::hypot(4.0 - 1.0, 8.0 - 1.0);
  if (p[1] >= 8.0) {
    // Straight to the top-left corner, then straight to p if it is in sight of it.
    return a + std::hypot(p[0] - 4.0, p[1] - 8.0);
  }
  return a + 1.0 + std::hypot(p[0] - 5.0, p[1] - 8.0);
}

// Scores rise toward the goal (9, 1) behind the wall.
double towardGoal(const double* x) { return 1.0 / (1.0 + std::hypot(x[0] - 9.0, x[1] - 1.0)); }

PlanRequest wallRequest(int vertices, std::uint64_t seed) {
  PlanRequest r;
  r.start = {1.0, 1.0};
  r.vertices = vertices;
  r.step = 0.5;
  r.seed = seed;
  return r;
}

template <class Context>
void expectValidPath(const Context& ctx, const PlanRequest& req, const PlanResult& res) {
  ASSERT_EQ(res.status, PlanStatus::kSuccess);
  ASSERT_GE(res.path.size(), 2u);
  EXPECT_EQ(res.path.front(), req.start);
  EXPECT_EQ(res.path.back(), res.best_state);
  double time = 0.0;
  for (std::size_t i = 1; i < res.path.size(); ++i) {
    EXPECT_TRUE(ctx.inBounds(res.path[i].data())) << "state " << i;
    EXPECT_TRUE(ctx.isMotionValid(res.path[i - 1].data(), res.path[i].data())) << "edge " << i;
    EXPECT_TRUE(ctx.fineMotionValid(res.path[i - 1].data(), res.path[i].data())) << "edge " << i;
    time += ctx.motionTime(res.path[i - 1].data(), res.path[i].data());
  }
  EXPECT_NEAR(res.motion_time, time, 1e-9);
}

// Cost-to-come (motion time) of every vertex along its tree path.
std::vector<double> treeCosts(const PlanningContext& ctx, const PlanResult& r) {
  std::vector<double> c(r.vertexCount(), 0.0);
  for (int v = 1; v < r.vertexCount(); ++v) {
    EXPECT_LT(r.parent[v], v);
    c[v] = c[r.parent[v]] + ctx.motionTime(r.state(r.parent[v]), r.state(v));
  }
  return c;
}

TEST(NearestNeighbors, NearestKIsTheBruteForceOrder) {
  const BoxSpace8D ctx;
  NearestNeighbors nn(ctx.distanceWeights(), ctx.wrapsAround());
  Rng rng(5);
  std::vector<std::vector<double>> pts;
  for (int i = 0; i < 3000; ++i) {
    std::vector<double> x(8);
    ctx.sampleUniform(rng, x.data());
    pts.push_back(x);
    nn.add(x.data());
  }
  std::vector<int> got;
  for (int q = 0; q < 50; ++q) {
    std::vector<double> x(8);
    ctx.sampleUniform(rng, x.data());
    const int k = 1 + q % 40;
    nn.nearestK(x.data(), k, got);
    std::vector<std::pair<double, int>> all;
    for (int i = 0; i < static_cast<int>(pts.size()); ++i) all.push_back({nn.distance(x.data(), pts[i].data()), i});
    std::sort(all.begin(), all.end());
    ASSERT_EQ(static_cast<int>(got.size()), k);
    for (int i = 0; i < k; ++i) EXPECT_DOUBLE_EQ(nn.distance(x.data(), pts[got[i]].data()), all[i].first) << q << " " << i;
  }
}

TEST(Shortcut, PathStaysValidEndsStayAndTimeNeverRises) {
  const PointRobot2D ctx = wallWorld();
  const FunctionEvaluator eval(towardGoal);
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    PlanRequest req = wallRequest(1500, seed);
    const PlanResult plain = makeOrtPlanner()->plan(ctx, eval, req);
    req.shortcut = true;
    const PlanResult cut = makeOrtPlanner()->plan(ctx, eval, req);
    expectValidPath(ctx, req, cut);
    EXPECT_EQ(cut.best_state, plain.best_state);
    EXPECT_EQ(cut.states, plain.states);  // the tree is untouched
    EXPECT_LE(cut.motion_time, plain.motion_time * (1.0 + 1e-12));
    EXPECT_DOUBLE_EQ(cut.tree_motion_time, plain.motion_time);
    EXPECT_LT(cut.motion_time, 0.9 * plain.motion_time) << "seed " << seed;  // RRT paths are jagged
    // Never shorter than the closed-form optimum.
    EXPECT_GE(cut.path_length, optimalLength(cut.best_state.data()) * (1.0 - 1e-9));
  }
}

TEST(Shortcut, SameSeedSamePathAnyThreadCount) {
  const PointRobot2D ctx = wallWorld();
  const FunctionEvaluator eval(towardGoal);
  PlanRequest req = wallRequest(1200, 3);
  req.shortcut = true;
  std::vector<std::vector<double>> paths[2];
  for (int t : {1, 2}) {
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, t);
    paths[t - 1] = makeOrtPlanner()->plan(ctx, eval, req).path;
  }
  EXPECT_EQ(paths[0], paths[1]);
  req.seed = 4;
  EXPECT_NE(makeOrtPlanner()->plan(ctx, eval, req).path, paths[0]);
}

TEST(OrtStar, SameStatesAsTheOrtAndNoVertexCostsMore) {
  const PointRobot2D maze({{3.0, 0.0, 3.5, 7.0}, {6.0, 3.0, 6.5, 10.0}});
  const BoxSpace8D box(std::vector<BoxSpace8D::Box>{{{-0.2, -0.2, -0.2}, {0.2, 0.2, 0.2}}});
  const FunctionEvaluator eval2([](const double* x) { return x[0] + 0.1 * x[1]; });
  PlanRequest r2 = wallRequest(1500, 2);
  PlanRequest r8;
  r8.start.assign(8, 0.5);
  r8.vertices = 1500;
  r8.step = 0.3;
  r8.seed = 9;
  const std::pair<const PlanningContext*, PlanRequest> cases[] = {{&maze, r2}, {&box, r8}};
  for (const auto& [ctx, req] : cases) {
    const PlanResult ort = makeOrtPlanner()->plan(*ctx, eval2, req);
    const PlanResult star = makeOrtStarPlanner()->plan(*ctx, eval2, req);
    ASSERT_EQ(star.status, PlanStatus::kSuccess);
    EXPECT_GT(star.stats.rewired, 0);
    // Renumbered depth first, so compare the sets of states: the same vertices, other parents.
    auto sorted = [](const PlanResult& r) {
      std::vector<std::vector<double>> s;
      for (int v = 0; v < r.vertexCount(); ++v) s.emplace_back(r.state(v), r.state(v) + r.dimension);
      std::sort(s.begin(), s.end());
      return s;
    };
    EXPECT_EQ(sorted(star), sorted(ort));
    EXPECT_EQ(star.best_state, ort.best_state);
    const auto c_ort = treeCosts(*ctx, ort), c_star = treeCosts(*ctx, star);
    std::map<std::vector<double>, double> by_state;
    for (int v = 0; v < ort.vertexCount(); ++v) by_state[std::vector<double>(ort.state(v), ort.state(v) + ort.dimension)] = c_ort[v];
    double sum_ort = 0.0, sum_star = 0.0;
    for (int v = 0; v < star.vertexCount(); ++v) {
      const double c = by_state.at(std::vector<double>(star.state(v), star.state(v) + star.dimension));
      EXPECT_LE(c_star[v], c * (1.0 + 1e-9) + 1e-12) << v;
      sum_ort += c;
      sum_star += c_star[v];
    }
    EXPECT_LT(sum_star, 0.97 * sum_ort);
    EXPECT_LE(star.motion_time, ort.motion_time * (1.0 + 1e-9));
    for (std::size_t i = 1; i < star.path.size(); ++i)
      EXPECT_TRUE(ctx->isMotionValid(star.path[i - 1].data(), star.path[i].data()));
  }
}

TEST(OrtStar, SameSeedSameTreeAnyThreadCountAndBatch) {
  const PointRobot2D ctx = wallWorld();
  const FunctionEvaluator eval(towardGoal);
  PlanRequest req = wallRequest(1000, 5);
  req.shortcut = true;
  std::vector<PlanResult> results;
  for (int t : {1, 2})
    for (int b : {1, 7, 32}) {
      tbb::global_control threads(tbb::global_control::max_allowed_parallelism, t);
      req.extension_batch = b;
      results.push_back(makeOrtStarPlanner()->plan(ctx, eval, req));
    }
  for (const auto& r : results) {
    EXPECT_EQ(r.states, results[0].states);
    EXPECT_EQ(r.parent, results[0].parent);
    EXPECT_EQ(r.path, results[0].path);
  }
}

// On the wall world the cost of the path to the best vertex falls toward the closed-form optimum
// as K grows (RRT*'s asymptotic optimality), and ort_star's is well below the ORT's.
TEST(OrtStar, CostFallsTowardTheOptimumAsKGrows) {
  const PointRobot2D ctx = wallWorld();
  const FunctionEvaluator eval(towardGoal);
  std::vector<double> ratio_star, ratio_ort;
  for (int k : {500, 2000, 8000}) {
    double s_star = 0.0, s_ort = 0.0;
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      const PlanRequest req = wallRequest(k, seed);
      const PlanResult star = makeOrtStarPlanner()->plan(ctx, eval, req);
      const PlanResult ort = makeOrtPlanner()->plan(ctx, eval, req);
      ASSERT_EQ(star.status, PlanStatus::kSuccess);
      s_star += star.path_length / optimalLength(star.best_state.data());
      s_ort += ort.path_length / optimalLength(ort.best_state.data());
      EXPECT_GE(star.path_length, optimalLength(star.best_state.data()) * (1.0 - 1e-9));
    }
    ratio_star.push_back(s_star / 3);
    ratio_ort.push_back(s_ort / 3);
  }
  EXPECT_LT(ratio_star[2], ratio_star[0]);
  EXPECT_LT(ratio_star[2], 1.08) << "ort_star at K = 8000 is " << ratio_star[2] << " times the optimum";
  for (std::size_t i = 0; i < ratio_star.size(); ++i) EXPECT_LT(ratio_star[i], ratio_ort[i]);
}

TEST(Adaptive, StopsWhenTheBestStopsGrowingWithinMinAndMax) {
  const PointRobot2D ctx = wallWorld();
  // A score that saturates: the best is found early, so growth stops soon after min_vertices.
  const FunctionEvaluator flat([](const double* x) { return x[0] < 3.0 ? 1.0 + 0.001 * x[0] : 0.5; });
  PlanRequest req = wallRequest(100, 2);
  req.adaptive = true;
  req.min_vertices = 600;
  req.max_vertices = 6000;
  req.patience = 500;
  req.adaptive_check = 100;
  const PlanResult r = makeOrtPlanner()->plan(ctx, flat, req);
  ASSERT_EQ(r.status, PlanStatus::kSuccess);
  EXPECT_GE(r.stats.vertices_added, 600);
  EXPECT_LT(r.stats.vertices_added, 2000);
  EXPECT_EQ(r.stats.vertices_added % 100, 0);
  // A score that keeps growing toward the far goal: it grows to max_vertices.
  const FunctionEvaluator far(towardGoal);
  req.max_vertices = 3000;
  const PlanResult g = makeOrtPlanner()->plan(ctx, far, req);
  EXPECT_GT(g.stats.vertices_added, r.stats.vertices_added);
  EXPECT_LE(g.stats.vertices_added, 3000);
  // The same tree for every thread count and extension batch (checkpoints wait for the scores).
  for (int t : {1, 2})
    for (int b : {1, 32}) {
      tbb::global_control threads(tbb::global_control::max_allowed_parallelism, t);
      PlanRequest q = req;
      q.extension_batch = b;
      const PlanResult again = makeOrtPlanner()->plan(ctx, far, q);
      EXPECT_EQ(again.states, g.states);
      EXPECT_EQ(again.best, g.best);
    }
}

// adaptive_growth: the minimum rises to min_vertices * (reference / best)^growth, bounded by
// max_vertices; without a reference, with growth 0 or with a best at the reference, the tree is
// the plain adaptive one.
TEST(Adaptive, GrowthRaisesTheMinimumAsTheBestFallsBelowTheReference) {
  const PointRobot2D ctx = wallWorld();
  const FunctionEvaluator flat([](const double* x) { return x[0] < 3.0 ? 1.0 + 0.001 * x[0] : 0.5; });
  PlanRequest req = wallRequest(100, 2);
  req.adaptive = true;
  req.min_vertices = 600;
  req.max_vertices = 6000;
  req.patience = 500;
  req.adaptive_check = 100;
  const PlanResult plain = makeOrtPlanner()->plan(ctx, flat, req);
  ASSERT_EQ(plain.status, PlanStatus::kSuccess);
  ASSERT_LT(plain.stats.vertices_added, 2000);
  const auto grown = [&](double growth, double reference) {
    PlanRequest q = req;
    q.adaptive_growth = growth;
    q.adaptive_reference = reference;
    return makeOrtPlanner()->plan(ctx, flat, q);
  };
  EXPECT_EQ(grown(0.5, 0.0).states, plain.states);   // no reference
  EXPECT_EQ(grown(0.0, 10.0).states, plain.states);  // growth off
  EXPECT_EQ(grown(0.5, 1.0).states, plain.states);   // the best (about 1.003) is at the reference
  // A tenth of the reference: at least 600 * 10^0.5 = 1,897 vertices, then the plain rule (the best
  // has long saturated, so it stops at the first checkpoint past the minimum).
  const PlanResult tenth = grown(0.5, 10.0);
  ASSERT_EQ(tenth.status, PlanStatus::kSuccess);
  const double need = 600.0 * std::sqrt(10.0 / tenth.best_score);
  EXPECT_GE(tenth.stats.vertices_added, need);
  EXPECT_LT(tenth.stats.vertices_added, need + req.patience + req.adaptive_check);
  EXPECT_GT(tenth.stats.vertices_added, plain.stats.vertices_added);
  // The tree grows on from the plain one: the same first vertices.
  EXPECT_TRUE(std::equal(plain.states.begin(), plain.states.end(), tenth.states.begin()));
  // Larger growth, a larger minimum; never beyond max_vertices.
  EXPECT_GT(grown(1.0, 10.0).stats.vertices_added, tenth.stats.vertices_added);
  EXPECT_EQ(grown(1.0, 1000.0).stats.vertices_added, req.max_vertices);
  // The same tree for every thread count and extension batch.
  for (int t : {1, 2})
    for (int b : {1, 32}) {
      tbb::global_control threads(tbb::global_control::max_allowed_parallelism, t);
      PlanRequest q = req;
      q.adaptive_growth = 0.5;
      q.adaptive_reference = 10.0;
      q.extension_batch = b;
      const PlanResult again = makeOrtPlanner()->plan(ctx, flat, q);
      EXPECT_EQ(again.states, tenth.states);
      EXPECT_EQ(again.best, tenth.best);
    }
}

TEST(ViewBias, DeterministicDrawsNearViewNovelVerticesAndValidPaths) {
  const BoxSpace8D ctx(std::vector<BoxSpace8D::Box>{{{-0.2, -0.2, -0.2}, {0.2, 0.2, 0.2}}});
  const FunctionEvaluator eval([](const double* x) { return 1.0 + x[0] + x[1]; });
  PlanRequest req;
  req.start.assign(8, 0.5);
  req.vertices = 1500;
  req.step = 0.3;
  req.seed = 4;
  req.view_bias = 0.5;
  req.view_cell = 0.2;
  req.view_epoch = 64;
  std::vector<PlanResult> results;
  for (int t : {1, 2})
    for (int b : {1, 5, 32, 200}) {
      tbb::global_control threads(tbb::global_control::max_allowed_parallelism, t);
      PlanRequest q = req;
      q.extension_batch = b;
      results.push_back(makeOrtPlanner()->plan(ctx, eval, q));
    }
  for (const auto& r : results) {
    EXPECT_EQ(r.states, results[0].states);
    EXPECT_EQ(r.best, results[0].best);
  }
  const PlanResult& r = results[0];
  EXPECT_GT(r.stats.view_samples, 0.4 * r.stats.attempts);
  EXPECT_LT(r.stats.view_samples, 0.6 * r.stats.attempts);
  for (std::size_t i = 1; i < r.path.size(); ++i) EXPECT_TRUE(ctx.fineMotionValid(r.path[i - 1].data(), r.path[i].data()));
  // Without the bias the ORT is the paper's (no draw from the bias generator).
  req.view_bias = 0.0;
  const PlanResult plain = makeOrtPlanner()->plan(ctx, eval, req);
  EXPECT_EQ(plain.stats.view_samples, 0);
  EXPECT_NE(plain.states, r.states);
}

}  // namespace
}  // namespace vantage::planning
