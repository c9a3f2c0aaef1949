#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <functional>
#include <set>
#include <string>
#include <thread>

#include <tbb/global_control.h>

#include "toy_contexts.h"
#include "vantage/core/config.h"
#include "vantage/core/error.h"
#include "vantage/planning/planner.h"

namespace vantage::planning {
namespace {

using test::BoxSpace8D;
using test::FunctionEvaluator;
using test::PointRobot2D;
using test::ScreeningEvaluator;

// A maze-like 2-D world: two walls with gaps between the start (left) and the right side.
PointRobot2D mazeWorld() {
  return PointRobot2D({{3.0, 0.0, 3.5, 7.0}, {6.0, 3.0, 6.5, 10.0}, {1.0, 8.0, 2.0, 9.0}});
}

PlanRequest request2D(int vertices, std::uint64_t seed = 1) {
  PlanRequest r;
  r.start = {1.0, 1.0};
  r.vertices = vertices;
  r.step = 0.5;
  r.seed = seed;
  return r;
}

// Invariants every successful result must satisfy.
template <class Context>
void checkPath(const Context& ctx, const PlanRequest& req, const PlanResult& res) {
  ASSERT_EQ(res.status, PlanStatus::kSuccess);
  ASSERT_GE(res.best, 1);
  ASSERT_GE(res.path.size(), 2u);
  EXPECT_EQ(res.path.front(), req.start);
  EXPECT_EQ(res.path.back(), res.best_state);
  const std::vector<double> best(res.state(res.best), res.state(res.best) + res.dimension);
  EXPECT_EQ(best, res.best_state);
  double length = 0.0;
  for (std::size_t i = 1; i < res.path.size(); ++i) {
    const double* a = res.path[i - 1].data();
    const double* b = res.path[i].data();
    EXPECT_TRUE(ctx.inBounds(b));
    EXPECT_TRUE(ctx.fineMotionValid(a, b)) << "edge " << i;
    EXPECT_LE(ctx.distance(a, b), req.step * (1.0 + 1e-9)) << "edge " << i;
    length += ctx.distance(a, b);
  }
  EXPECT_NEAR(res.path_length, length, 1e-9);
  double time = 0.0;
  for (std::size_t i = 1; i < res.path.size(); ++i)
    time += ctx.motionTime(res.path[i - 1].data(), res.path[i].data());
  EXPECT_NEAR(res.motion_time, time, 1e-9);
  EXPECT_GT(res.motion_time, 0.0);
}

TEST(PlannerRegistry, NamesAndUnknown) {
  const auto names = plannerNames();
  ASSERT_GE(names.size(), 2u);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 2),
            (std::vector<std::string>{"ort", "rs"}));
  EXPECT_EQ(makePlanner("ort")->name(), "ort");
  EXPECT_EQ(makePlanner("rs")->name(), "rs");
  try {
    (void)makePlanner("prm");
    FAIL() << "no exception";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("prm"), std::string::npos);
    EXPECT_NE(msg.find("'ort'"), std::string::npos);
    EXPECT_NE(msg.find("'rs'"), std::string::npos);
  }
}

TEST(PlannerRegistry, StatusNames) {
  EXPECT_EQ(toString(PlanStatus::kSuccess), "success");
  EXPECT_EQ(toString(PlanStatus::kNoInformation), "no_information");
  EXPECT_EQ(toString(PlanStatus::kUnreachable), "unreachable");
}

TEST(PlanRequest, FromConfig) {
  PlannerConfig c;
  c.vertices = 123;
  c.step = 0.7;
  c.time_budget_s = 2.5;
  c.max_failed_extensions = 9;
  c.rs_connect_tries = 4;
  c.rs_connect_rounds = 2;
  c.rs_rrt_iterations = 77;
  c.screen = false;
  c.screen_keep = 0.25;
  c.screen_min = 3;
  c.screen_max = 30;
  const PlanRequest r = makePlanRequest(c, {1.0, 2.0}, 99);
  EXPECT_EQ(r.start, (std::vector<double>{1.0, 2.0}));
  EXPECT_EQ(r.vertices, 123);
  EXPECT_EQ(r.step, 0.7);
  EXPECT_EQ(r.time_budget_s, 2.5);
  EXPECT_EQ(r.max_failed_extensions, 9);
  EXPECT_EQ(r.rs_connect_tries, 4);
  EXPECT_EQ(r.rs_connect_rounds, 2);
  EXPECT_EQ(r.rs_rrt_iterations, 77);
  EXPECT_FALSE(r.screen);
  EXPECT_EQ(r.screen_keep, 0.25);
  EXPECT_EQ(r.screen_min, 3);
  EXPECT_EQ(r.screen_max, 30);
  EXPECT_EQ(r.seed, 99u);
}

TEST(PlanRequest, MalformedThrows) {
  const PointRobot2D ctx;
  const FunctionEvaluator eval([](const double*) { return 1.0; });
  for (const auto& name : {"ort", "rs"}) {
    auto planner = makePlanner(name);
    PlanRequest r = request2D(10);
    r.start = {1.0};
    EXPECT_THROW((void)planner->plan(ctx, eval, r), Error) << name;
    r = request2D(10);
    r.step = 0.0;
    EXPECT_THROW((void)planner->plan(ctx, eval, r), Error) << name;
    r = request2D(0);
    EXPECT_THROW((void)planner->plan(ctx, eval, r), Error) << name;
    r = request2D(10);
    r.batch_size = 0;
    EXPECT_THROW((void)planner->plan(ctx, eval, r), Error) << name;
    r = request2D(10);
    r.extension_batch = 0;
    EXPECT_THROW((void)planner->plan(ctx, eval, r), Error) << name;
    r = request2D(10);
    r.rs_connect_rounds = 0;
    EXPECT_THROW((void)planner->plan(ctx, eval, r), Error) << name;
    r = request2D(10);
    r.screen_keep = 1.5;
    EXPECT_THROW((void)planner->plan(ctx, eval, r), Error) << name;
    r = request2D(10);
    r.screen_min = 0;
    EXPECT_THROW((void)planner->plan(ctx, eval, r), Error) << name;
    r = request2D(10);
    r.screen_min = 50;
    r.screen_max = 40;
    EXPECT_THROW((void)planner->plan(ctx, eval, r), Error) << name;
  }
}

// Score grows toward the upper right: the best is far from the start, behind the walls.
double towardCorner(const double* x) {
  return x[0] + x[1];
}

TEST(Ort, PathIsValidAndEndsAtBest) {
  const PointRobot2D ctx = mazeWorld();
  const FunctionEvaluator eval(towardCorner);
  const PlanRequest req = request2D(3000);
  const PlanResult res = makeOrtPlanner()->plan(ctx, eval, req);
  checkPath(ctx, req, res);
  EXPECT_EQ(res.stats.vertices_added, 3000);
  EXPECT_EQ(res.vertexCount(), 3001);
  EXPECT_EQ(res.stats.evaluated, 3000);
  // The best lies beyond both walls (x > 6.5), so the path had to go around them.
  EXPECT_GT(res.best_state[0], 6.5);
  // Every tree edge is valid too, parents precede children, sensor positions follow the state.
  for (int v = 1; v < res.vertexCount(); ++v) {
    const int p = res.parent[v];
    ASSERT_GE(p, 0);
    ASSERT_LT(p, v);
    EXPECT_TRUE(ctx.fineMotionValid(res.state(p), res.state(v), 200));
    EXPECT_FLOAT_EQ(res.sensor_position[v].x(), static_cast<float>(res.state(v)[0]));
    EXPECT_FLOAT_EQ(res.sensor_position[v].z(), 1.0f);
  }
  EXPECT_EQ(res.parent[0], -1);
}

TEST(Ort, BestIsArgmaxTiesToLowestIndex) {
  const PointRobot2D ctx = mazeWorld();
  // A quantised score has many ties.
  const FunctionEvaluator eval([](const double* x) { return std::floor(x[0]); });
  const PlanRequest req = request2D(1500);
  const PlanResult res = makeOrtPlanner()->plan(ctx, eval, req);
  ASSERT_EQ(res.status, PlanStatus::kSuccess);
  const auto begin = res.score.begin() + 1;
  const double top = *std::max_element(begin, res.score.end());
  EXPECT_EQ(res.best_score, top);
  EXPECT_EQ(res.best, static_cast<int>(std::find(begin, res.score.end(), top) - res.score.begin()));
  for (int v = 1; v < res.vertexCount(); ++v) EXPECT_EQ(res.score[v], std::floor(res.state(v)[0]));
  EXPECT_EQ(res.score[0], 0.0);
}

TEST(Ort, SameSeedSameTreeAnyBatchSize) {
  const PointRobot2D ctx = mazeWorld();
  const FunctionEvaluator e1(towardCorner), e64(towardCorner);
  PlanRequest req = request2D(700, 5);
  req.batch_size = 1;
  const PlanResult a = makeOrtPlanner()->plan(ctx, e1, req);
  req.batch_size = 64;
  const PlanResult b = makeOrtPlanner()->plan(ctx, e64, req);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.parent, b.parent);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.path, b.path);
  // The evaluator really was called in batches of at most batch_size.
  EXPECT_EQ(e1.call_sizes.size(), 700u);
  EXPECT_EQ(e64.call_sizes.size(), 11u);  // 10 x 64 + 60
  EXPECT_EQ(*std::max_element(e64.call_sizes.begin(), e64.call_sizes.end()), 64);
  // Another seed grows another tree.
  req.seed = 6;
  const PlanResult c = makeOrtPlanner()->plan(ctx, e64, req);
  EXPECT_NE(a.states, c.states);
}

// Extensions speculated in batches (nearest vertex, steer and edge check in parallel, then
// committed in order) grow exactly the one-at-a-time tree: same vertices, parents, scores and
// counts for every batch size and thread count, in a maze (edges rejected) and in a wrapping 8-D
// space; and the batches really had to redo extensions whose nearest vertex was new.
TEST(Ort, SpeculatedExtensionsGrowTheOneAtATimeTree) {
  const PointRobot2D maze = mazeWorld();
  const BoxSpace8D box({{{-0.3, -0.3, -0.3}, {0.3, 0.3, 0.3}}, {{0.5, -1.0, -1.0}, {0.7, 0.6, 1.0}}});
  const FunctionEvaluator eval2([](const double* x) { return towardCorner(x); });
  const FunctionEvaluator eval8([](const double* x) { return 2.0 + std::cos(x[3] - 3.1) + x[0]; });
  PlanRequest req2 = request2D(900, 8);
  PlanRequest req8;
  req8.start = {-0.8, -0.8, 0.0, -3.0, 0.0, 0.0, 0.0, 0.0};
  req8.vertices = 1500;
  req8.step = 0.3;
  const std::pair<const PlanningContext*, PlanRequest> cases[] = {{&maze, req2}, {&box, req8}};
  int index = 0;
  for (const auto& [ctx, base] : cases) {
    const FunctionEvaluator& eval = index++ == 0 ? eval2 : eval8;
    PlanRequest req = base;
    req.extension_batch = 1;
    const PlanResult one = makeOrtPlanner()->plan(*ctx, eval, req);
    EXPECT_EQ(one.stats.extensions_redone, 0);
    EXPECT_GT(one.stats.collisions_rejected + one.stats.steer_failures, 0) << index;
    for (const int batch : {2, 7, 32, 200}) {
      for (const int threads : {1, 2}) {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
        req.extension_batch = batch;
        const PlanResult r = makeOrtPlanner()->plan(*ctx, eval, req);
        EXPECT_EQ(r.states, one.states) << index << " " << batch << " " << threads;
        EXPECT_EQ(r.parent, one.parent) << batch;
        EXPECT_EQ(r.score, one.score) << batch;
        EXPECT_EQ(r.best, one.best) << batch;
        EXPECT_EQ(r.path, one.path) << batch;
        EXPECT_EQ(r.stats.attempts, one.stats.attempts) << batch;
        EXPECT_EQ(r.stats.steer_failures, one.stats.steer_failures) << batch;
        EXPECT_EQ(r.stats.collisions_rejected, one.stats.collisions_rejected) << batch;
        EXPECT_EQ(r.stats.vertices_added, one.stats.vertices_added) << batch;
        EXPECT_GT(r.stats.extensions_redone, 0) << batch;  // the redo path is exercised
      }
    }
  }
}

// Batches are scored in the background while the tree grows: an evaluator that takes long (so
// growth runs far ahead), a single thread (so every batch runs at finish()), and the plain run
// all give the same tree and scores, and every vertex is scored exactly once.
class SlowEvaluator : public VertexEvaluator {
 public:
  void evaluate(std::span<const VertexQuery> queries, std::span<double> scores) const override {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    for (std::size_t i = 0; i < queries.size(); ++i) scores[i] = towardCorner(queries[i].state);
    calls.fetch_add(1);
    scored.fetch_add(static_cast<long long>(queries.size()));
  }
  mutable std::atomic<int> calls{0};
  mutable std::atomic<long long> scored{0};
};

TEST(Ort, BackgroundScoringSameResultWhateverTheTiming) {
  const PointRobot2D ctx = mazeWorld();
  PlanRequest req = request2D(700, 5);
  req.batch_size = 16;
  const FunctionEvaluator fast(towardCorner);
  const PlanResult a = makeOrtPlanner()->plan(ctx, fast, req);
  const SlowEvaluator slow;
  const PlanResult b = makeOrtPlanner()->plan(ctx, slow, req);
  PlanResult c;
  {
    const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    c = makeOrtPlanner()->plan(ctx, fast, req);
  }
  for (const PlanResult* r : {&b, static_cast<const PlanResult*>(&c)}) {
    EXPECT_EQ(a.states, r->states);
    EXPECT_EQ(a.parent, r->parent);
    EXPECT_EQ(a.score, r->score);
    EXPECT_EQ(a.best, r->best);
    EXPECT_EQ(a.stats.evaluated, r->stats.evaluated);
  }
  EXPECT_EQ(slow.calls.load(), 44);  // 43 x 16 + 12
  EXPECT_EQ(slow.scored.load(), 700);
  EXPECT_EQ(b.stats.evaluated, 700);
  for (int v = 1; v < b.vertexCount(); ++v) ASSERT_EQ(b.score[v], towardCorner(b.state(v))) << v;
}

// An evaluator that fails in the middle of a plan: the planner rethrows its error (the batch
// scored in the background does not get lost or crash the process).
class FailingEvaluator : public VertexEvaluator {
 public:
  void evaluate(std::span<const VertexQuery> queries, std::span<double> scores) const override {
    if (calls.fetch_add(1) == 3) throw Error("evaluator failed on its fourth batch");
    for (std::size_t i = 0; i < queries.size(); ++i) scores[i] = 1.0;
  }
  mutable std::atomic<int> calls{0};
};

TEST(Ort, EvaluatorErrorInBackgroundReachesTheCaller) {
  const PointRobot2D ctx = mazeWorld();
  PlanRequest req = request2D(300, 2);
  req.batch_size = 16;
  const FailingEvaluator failing;
  try {
    (void)makeOrtPlanner()->plan(ctx, failing, req);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fourth batch"), std::string::npos) << e.what();
  }
  EXPECT_GE(failing.calls.load(), 4);
  EXPECT_LE(failing.calls.load(), 5);  // the batch after the failing one at most
}

// The candidates a screening plan must score in full, worked out from the estimates alone:
// highest estimate first (ties to the earliest vertex), the first `lo`, then while the estimate
// reaches keep * top, at most `hi`; only positive estimates.
std::vector<int> expectedCandidates(const PlanResult& res, const std::function<double(const double*)>& g,
                                    int lo, int hi, double keep) {
  std::vector<int> order;
  for (int v = 1; v < res.vertexCount(); ++v)
    if (g(res.state(v)) > 0) order.push_back(v);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return g(res.state(a)) > g(res.state(b)); });
  std::vector<int> out;
  for (std::size_t i = 0; i < order.size() && static_cast<int>(i) < hi; ++i) {
    if (static_cast<int>(i) >= lo && g(res.state(order[i])) < keep * g(res.state(order.front()))) break;
    out.push_back(order[i]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Screening is optimistic: when every candidate scores 0 in full (here the 30 best estimates lie
// where the full score is 0), the planner tries the next-best estimates, round after round,
// instead of reporting no information.
TEST(Ort, ScreeningTriesFurtherCandidatesWhileAllScoreZero) {
  const PointRobot2D ctx = mazeWorld();
  PlanRequest req = request2D(600, 3);
  req.screen_min = 10;
  req.screen_max = 10;
  req.screen_keep = 1.0;
  const FunctionEvaluator probe(towardCorner);
  const PlanResult tree = makeOrtPlanner()->plan(ctx, probe, req);  // the same tree, to set the cut
  std::vector<double> estimates;
  for (int v = 1; v < tree.vertexCount(); ++v) estimates.push_back(towardCorner(tree.state(v)));
  std::sort(estimates.begin(), estimates.end(), std::greater<>());
  const double cut = estimates[29];  // the 30 highest estimates score 0 in full
  const auto full = [cut](const double* x) { return towardCorner(x) >= cut ? 0.0 : 1.0 + towardCorner(x); };
  const ScreeningEvaluator eval(full, towardCorner);
  const PlanResult res = makeOrtPlanner()->plan(ctx, eval, req);
  checkPath(ctx, req, res);
  EXPECT_EQ(res.stats.screen_rounds, 4);  // rounds of 10: three with only zeros, the fourth finds one
  EXPECT_EQ(res.stats.evaluated, 40);
  // The best is the highest full score among the 40 scored, all below the cut.
  EXPECT_LT(towardCorner(res.best_state.data()), cut);
  EXPECT_EQ(res.best_score, full(res.best_state.data()));
  EXPECT_GT(res.best_score, 1.0);
  // With full scores that are all 0 the planner gives up after 16 rounds (not after scoring all
  // 600 vertices in full).
  const ScreeningEvaluator none([](const double*) { return 0.0; }, towardCorner);
  const PlanResult empty = makeOrtPlanner()->plan(ctx, none, req);
  EXPECT_EQ(empty.status, PlanStatus::kNoInformation);
  EXPECT_EQ(empty.stats.screen_rounds, 16);
  EXPECT_EQ(empty.stats.evaluated, 160);
}

TEST(Ort, ScreeningScoresTheCandidatesInFull) {
  const PointRobot2D ctx = mazeWorld();
  // The estimate is the score rounded down to whole units: right order, many ties.
  const auto g = [](const double* x) { return std::floor(towardCorner(x)); };
  const ScreeningEvaluator eval(towardCorner, g);
  PlanRequest req = request2D(1000, 3);
  req.screen_min = 10;
  req.screen_max = 40;
  req.screen_keep = 0.9;
  const PlanResult res = makeOrtPlanner()->plan(ctx, eval, req);
  checkPath(ctx, req, res);
  const std::vector<int> cand = expectedCandidates(res, g, 10, 40, 0.9);
  ASSERT_GE(cand.size(), 10u);
  std::vector<int> exact;
  for (int v = 1; v < res.vertexCount(); ++v) {
    if (res.exact[v]) {
      exact.push_back(v);
      EXPECT_EQ(res.score[v], towardCorner(res.state(v))) << v;
    } else {
      EXPECT_EQ(res.score[v], g(res.state(v))) << v;
    }
  }
  EXPECT_EQ(exact, cand);
  EXPECT_EQ(res.stats.screened, 1000);
  EXPECT_EQ(res.stats.evaluated, static_cast<long long>(cand.size()));
  EXPECT_EQ(eval.screened, 1000);
  EXPECT_EQ(eval.evaluated, static_cast<long long>(cand.size()));
  // The best is the highest full score among the candidates, ties to the earliest.
  int best = cand.front();
  for (int v : cand)
    if (towardCorner(res.state(v)) > towardCorner(res.state(best))) best = v;
  EXPECT_EQ(res.best, best);
  EXPECT_EQ(res.best_score, towardCorner(res.state(best)));
}

TEST(Ort, ScreeningChoosesAmongCandidatesOnlyAndNeverChangesTheTree) {
  const PointRobot2D ctx = mazeWorld();
  // A misleading estimate: high left of x = 3, low beyond, while the score grows to the right.
  const auto decoy = [](const double* x) { return x[0] < 3.0 ? 10.0 : 1.0; };
  const ScreeningEvaluator eval(towardCorner, decoy);
  PlanRequest req = request2D(1500, 4);
  req.screen_min = 20;
  req.screen_max = 50;
  const PlanResult screened = makeOrtPlanner()->plan(ctx, eval, req);
  req.screen = false;
  const PlanResult full = makeOrtPlanner()->plan(ctx, eval, req);
  // Growth never depends on scores: the same tree either way.
  EXPECT_EQ(screened.states, full.states);
  EXPECT_EQ(screened.parent, full.parent);
  ASSERT_EQ(screened.status, PlanStatus::kSuccess);
  ASSERT_EQ(full.status, PlanStatus::kSuccess);
  // More than 50 vertices lie left of x = 3, so every candidate is there, and so is the best.
  EXPECT_LT(screened.best_state[0], 3.0);
  EXPECT_EQ(std::count(screened.exact.begin(), screened.exact.end(), 1), 50);
  // Without screening every vertex is scored in full and the best is the global argmax.
  EXPECT_EQ(std::count(full.exact.begin() + 1, full.exact.end(), 1), 1500);
  EXPECT_EQ(full.stats.screened, 0);
  EXPECT_GT(full.best_state[0], 6.5);
  EXPECT_GT(full.best_score, screened.best_score);
}

TEST(Ort, ScreeningSameResultAnyBatchSize) {
  const PointRobot2D ctx = mazeWorld();
  const auto g = [](const double* x) { return std::floor(2.0 * x[1]); };
  const ScreeningEvaluator e1(towardCorner, g), e64(towardCorner, g);
  PlanRequest req = request2D(600, 9);
  req.batch_size = 1;
  const PlanResult a = makeOrtPlanner()->plan(ctx, e1, req);
  req.batch_size = 64;
  const PlanResult b = makeOrtPlanner()->plan(ctx, e64, req);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.exact, b.exact);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.path, b.path);
}

TEST(Ort, WrappingSpace8D) {
  const BoxSpace8D ctx({{{-0.3, -0.3, -0.3}, {0.3, 0.3, 0.3}}, {{0.5, -1.0, -1.0}, {0.7, 0.6, 1.0}}});
  // Best heading is near the seam (+-pi): reaching it is shorter across the seam.
  const FunctionEvaluator eval([](const double* x) { return 2.0 + std::cos(x[3] - 3.1) + x[0]; });
  PlanRequest req;
  req.start = {-0.8, -0.8, 0.0, -3.0, 0.0, 0.0, 0.0, 0.0};
  req.vertices = 2000;
  req.step = 0.3;
  const PlanResult res = makeOrtPlanner()->plan(ctx, eval, req);
  checkPath(ctx, req, res);
  for (int v = 0; v < res.vertexCount(); ++v) {
    EXPECT_GE(res.state(v)[3], -test::kPi);
    EXPECT_LT(res.state(v)[3], test::kPi);
  }
}

TEST(Ort, InvalidStart) {
  const PointRobot2D ctx = mazeWorld();
  const FunctionEvaluator eval(towardCorner);
  for (const auto& name : {"ort", "rs"}) {
    PlanRequest req = request2D(100);
    req.start = {3.2, 1.0};  // inside a wall
    const PlanResult res = makePlanner(name)->plan(ctx, eval, req);
    EXPECT_EQ(res.status, PlanStatus::kInvalidStart) << name;
    EXPECT_EQ(res.best, -1);
    EXPECT_TRUE(res.path.empty());
    EXPECT_TRUE(eval.call_sizes.empty());
  }
}

TEST(Planners, EnclosedStartNoValidState) {
  // Obstacles cover the whole square except a 2 mm pocket around the start.
  const PointRobot2D ctx(
      {{0.0, 0.0, 10.0, 0.999}, {0.0, 1.001, 10.0, 10.0}, {0.0, 0.0, 0.999, 10.0}, {1.001, 0.0, 10.0, 10.0}});
  const FunctionEvaluator eval(towardCorner);
  const PlanRequest req = request2D(2000);
  const PlanResult ort = makeOrtPlanner()->plan(ctx, eval, req);
  EXPECT_EQ(ort.status, PlanStatus::kNoValidState);
  EXPECT_EQ(ort.stats.vertices_added, 0);
  EXPECT_EQ(ort.stats.attempts, 10LL * req.vertices);  // stopped by the failure bound
  EXPECT_EQ(ort.vertexCount(), 1);
  const PlanResult rs = makeRsPlanner()->plan(ctx, eval, req);
  EXPECT_EQ(rs.status, PlanStatus::kNoValidState);
  EXPECT_EQ(rs.stats.attempts, req.vertices);
  EXPECT_TRUE(eval.call_sizes.empty());
}

TEST(Ort, MaxFailedExtensionsBound) {
  const PointRobot2D ctx(
      {{0.0, 0.0, 10.0, 0.999}, {0.0, 1.001, 10.0, 10.0}, {0.0, 0.0, 0.999, 10.0}, {1.001, 0.0, 10.0, 10.0}});
  const FunctionEvaluator eval(towardCorner);
  PlanRequest req = request2D(2000);
  req.max_failed_extensions = 37;
  const PlanResult res = makeOrtPlanner()->plan(ctx, eval, req);
  EXPECT_EQ(res.stats.attempts, 37);
  EXPECT_EQ(res.stats.collisions_rejected + res.stats.steer_failures, 37);
}

TEST(Planners, AllZeroScoresNoInformation) {
  const PointRobot2D ctx = mazeWorld();
  const FunctionEvaluator eval([](const double*) { return 0.0; });
  for (const auto& name : {"ort", "rs"}) {
    const PlanResult res = makePlanner(name)->plan(ctx, eval, request2D(300));
    EXPECT_EQ(res.status, PlanStatus::kNoInformation) << name;
    EXPECT_EQ(res.best, -1);
    EXPECT_TRUE(res.path.empty());
    EXPECT_GT(res.stats.evaluated, 0);
    EXPECT_EQ(res.best_score, 0.0);
  }
}

// A closed hollow box (four walls) at [6, 8]^2: samples inside are valid but unreachable.
PointRobot2D closedBoxWorld() {
  return PointRobot2D({{6.0, 6.0, 8.0, 6.1},
                       {6.0, 7.9, 8.0, 8.0},
                       {6.0, 6.0, 6.1, 8.0},
                       {7.9, 6.0, 8.0, 8.0},
                       {3.0, 0.0, 3.5, 5.0}});
}
bool insideClosedBox(const double* x) {
  return x[0] > 6.1 && x[0] < 7.9 && x[1] > 6.1 && x[1] < 7.9;
}

TEST(Rs, SkipsUnreachableBetterSampleAndConnectsNextBest) {
  const PointRobot2D ctx = closedBoxWorld();
  // Inside the closed box scores highest; outside, the score grows with x + y.
  const FunctionEvaluator eval([](const double* x) { return insideClosedBox(x) ? 100.0 : towardCorner(x); });
  PlanRequest req = request2D(400, 11);
  req.rs_rrt_iterations = 1500;
  const PlanResult res = makeRsPlanner()->plan(ctx, eval, req);
  int inside = 0;
  int best_outside = -1;
  for (int v = 1; v < res.vertexCount(); ++v) {
    EXPECT_TRUE(ctx.isStateValid(res.state(v)));
    EXPECT_EQ(res.parent[v], -1);
    if (insideClosedBox(res.state(v))) {
      ++inside;
    } else if (best_outside < 0 || res.score[v] > res.score[best_outside]) {
      best_outside = v;
    }
  }
  ASSERT_GE(inside, 1) << "the test needs at least one unreachable better sample";
  ASSERT_LT(inside, req.rs_connect_tries);
  checkPath(ctx, req, res);
  EXPECT_FALSE(insideClosedBox(res.best_state.data()));
  EXPECT_EQ(res.best, best_outside);
  EXPECT_LT(res.best_score, 100.0);
  EXPECT_EQ(res.stats.attempts, req.vertices);
  EXPECT_EQ(res.stats.vertices_added, res.vertexCount() - 1);
}

// More unreachable best samples than one round of connection tries: with one round the plan
// fails, with further rounds it tries the next best and connects the best reachable sample.
TEST(Rs, FurtherRoundsConnectWhenARoundsSamplesAreAllUnreachable) {
  const PointRobot2D ctx = closedBoxWorld();
  const FunctionEvaluator eval([](const double* x) { return insideClosedBox(x) ? 100.0 : towardCorner(x); });
  PlanRequest req = request2D(400, 11);
  req.rs_rrt_iterations = 300;
  req.rs_connect_rounds = 1;
  const PlanResult probe = makeRsPlanner()->plan(ctx, eval, req);  // the samples do not depend on tries
  int inside = 0;
  for (int v = 1; v < probe.vertexCount(); ++v) inside += insideClosedBox(probe.state(v));
  ASSERT_GE(inside, 2) << "the test needs at least two unreachable better samples";
  req.rs_connect_tries = (inside + 1) / 2;  // one round cannot reach past them; two can
  const PlanResult one = makeRsPlanner()->plan(ctx, eval, req);
  EXPECT_EQ(one.status, PlanStatus::kUnreachable);
  EXPECT_EQ(one.stats.connect_attempts, req.rs_connect_tries);
  req.rs_connect_rounds = 4;
  const PlanResult more = makeRsPlanner()->plan(ctx, eval, req);
  checkPath(ctx, req, more);
  EXPECT_FALSE(insideClosedBox(more.best_state.data()));
  EXPECT_EQ(more.stats.connect_attempts, inside + 1);  // every inside sample first, then the best outside
  int best_outside = -1;
  for (int v = 1; v < more.vertexCount(); ++v)
    if (!insideClosedBox(more.state(v)) && (best_outside < 0 || more.score[v] > more.score[best_outside]))
      best_outside = v;
  EXPECT_EQ(more.best, best_outside);
  EXPECT_EQ(more.states, one.states);  // the same samples
}

TEST(Rs, ConnectsAroundWalls) {
  const PointRobot2D ctx = mazeWorld();
  const FunctionEvaluator eval(towardCorner);
  PlanRequest req = request2D(300, 2);
  const PlanResult res = makeRsPlanner()->plan(ctx, eval, req);
  checkPath(ctx, req, res);
  // The best sample overall is beyond both walls and reachable, so it is the one chosen.
  const double top = *std::max_element(res.score.begin() + 1, res.score.end());
  EXPECT_EQ(res.best_score, top);
  EXPECT_GT(res.best_state[0], 6.5);
  // Same seed, same result.
  const PlanResult again = makeRsPlanner()->plan(ctx, eval, req);
  EXPECT_EQ(again.path, res.path);
  EXPECT_EQ(again.states, res.states);
}

TEST(Rs, StartInsideClosedBoxIsUnreachable) {
  const PointRobot2D ctx = closedBoxWorld();
  const FunctionEvaluator eval([](const double* x) { return insideClosedBox(x) ? 0.0 : 1.0; });
  PlanRequest req = request2D(200, 4);
  req.start = {7.0, 7.0};
  req.rs_connect_tries = 3;
  req.rs_rrt_iterations = 500;
  const PlanResult res = makeRsPlanner()->plan(ctx, eval, req);
  EXPECT_EQ(res.status, PlanStatus::kUnreachable);
  EXPECT_EQ(res.best, -1);
  EXPECT_TRUE(res.path.empty());
}

TEST(Rs, ScreeningScoresAtLeastTheConnectionTries) {
  const PointRobot2D ctx = mazeWorld();
  const auto g = [](const double* x) { return std::floor(towardCorner(x)); };
  const ScreeningEvaluator eval(towardCorner, g);
  PlanRequest req = request2D(400, 2);
  req.rs_connect_tries = 25;
  req.screen_min = 5;
  req.screen_max = 10;
  req.screen_keep = 1.0;
  const PlanResult res = makeRsPlanner()->plan(ctx, eval, req);
  checkPath(ctx, req, res);
  // screen_max is raised to the 25 connection tries; keep = 1 adds nothing beyond them.
  EXPECT_EQ(res.exact, [&] {
    std::vector<std::uint8_t> e(res.vertexCount(), 0);
    for (int v : expectedCandidates(res, g, 25, 25, 1.0)) e[v] = 1;
    return e;
  }());
  EXPECT_EQ(res.stats.evaluated, 25);
  EXPECT_TRUE(res.exact[res.best]);
  // The connected sample is the best-scored candidate (this world connects the best one).
  for (int v = 1; v < res.vertexCount(); ++v)
    if (res.exact[v]) {
      EXPECT_LE(res.score[v], res.best_score) << v;
    }
}

TEST(Rs, BatchSizeDoesNotChangeResult) {
  const PointRobot2D ctx = mazeWorld();
  const FunctionEvaluator e1(towardCorner), e64(towardCorner);
  PlanRequest req = request2D(300, 8);
  req.batch_size = 1;
  const PlanResult a = makeRsPlanner()->plan(ctx, e1, req);
  req.batch_size = 64;
  const PlanResult b = makeRsPlanner()->plan(ctx, e64, req);
  EXPECT_EQ(a.states, b.states);
  EXPECT_EQ(a.score, b.score);
  EXPECT_EQ(a.path, b.path);
  EXPECT_GT(e1.call_sizes.size(), e64.call_sizes.size());
}

}  // namespace
}  // namespace vantage::planning

namespace vantage::planning {
namespace {

TEST(PlannerRegistry, APlannerRegisteredAtRunTimeIsSelectableByName) {
  registerPlanner("test_ort_copy", [] { return makeOrtPlanner(); });
  const auto names = plannerNames();
  EXPECT_EQ(names.back(), "test_ort_copy");
  const test::PointRobot2D ctx;
  const test::FunctionEvaluator eval([](const double* x) { return x[0] + x[1]; });
  PlanRequest req;
  req.start = {5.0, 5.0};
  req.vertices = 300;
  const PlanResult a = makePlanner("test_ort_copy")->plan(ctx, eval, req);
  const PlanResult b = makePlanner("ort")->plan(ctx, eval, req);
  EXPECT_EQ(a.states, b.states);
  EXPECT_THROW(registerPlanner("test_ort_copy", [] { return makeOrtPlanner(); }), Error);  // taken
  EXPECT_THROW(registerPlanner("ort", [] { return makeRsPlanner(); }), Error);
  EXPECT_THROW(registerPlanner("bad name", [] { return makeOrtPlanner(); }), Error);
  EXPECT_THROW(registerPlanner("empty_factory", PlannerFactory{}), Error);
  registerPlanner("test_null", [] { return std::unique_ptr<Planner>(); });
  EXPECT_THROW((void)makePlanner("test_null"), Error);
}

TEST(Planners, ShouldStopEndsTheQueryWithAValidResult) {
  const test::PointRobot2D ctx;
  const test::FunctionEvaluator eval([](const double* x) { return x[0]; });
  for (const auto& name : {"ort", "rs"}) {
    PlanRequest req;
    req.start = {5.0, 5.0};
    req.vertices = 100000;
    int asked = 0;
    req.should_stop = [&asked] { return ++asked > 200; };
    const PlanResult res = makePlanner(name)->plan(ctx, eval, req);
    EXPECT_TRUE(res.stats.stopped_early) << name;
    EXPECT_LT(res.stats.attempts, 1000) << name;
    EXPECT_GT(asked, 200) << name;
    if (res.status == PlanStatus::kSuccess) {
      EXPECT_EQ(res.path.front(), req.start);
      EXPECT_EQ(res.path.back(), res.best_state);
    }
    // Never asked to stop: the whole K, and not stopped early.
    req.vertices = 300;
    req.should_stop = [] { return false; };
    const PlanResult full = makePlanner(name)->plan(ctx, eval, req);
    EXPECT_FALSE(full.stats.stopped_early) << name;
  }
}

TEST(Planners, TimeBudgetStopsGrowth) {
  const test::PointRobot2D ctx;
  const test::FunctionEvaluator eval([](const double* x) { return x[0]; });
  for (const auto& name : {"ort", "rs"}) {
    PlanRequest req;
    req.start = {5.0, 5.0};
    req.vertices = 100000000;  // far more than the budget allows
    req.time_budget_s = 0.02;
    const PlanResult res = makePlanner(name)->plan(ctx, eval, req);
    EXPECT_LT(res.stats.vertices_added, req.vertices) << name;
    EXPECT_LT(res.stats.seconds_total, 5.0) << name;  // a loose bound: it did stop
    EXPECT_TRUE(res.stats.stopped_early) << name;
  }
}

}  // namespace
}  // namespace vantage::planning

namespace vantage::planning {
namespace {

TEST(PlannerParams, EachPlannerNamesTheParametersItReads) {
  std::set<std::string> all;
  for (const auto& p : requestParams()) all.insert(std::string(p.name));
  for (const auto& name : {"ort", "rs"}) {
    for (auto p : makePlanner(name)->paramNames()) EXPECT_EQ(all.count(std::string(p)), 1u) << name << ": " << p;
  }
  const auto ort = makePlanner("ort")->paramNames(), rs = makePlanner("rs")->paramNames();
  EXPECT_NE(std::find(ort.begin(), ort.end(), "extension_batch"), ort.end());
  EXPECT_EQ(std::find(ort.begin(), ort.end(), "rs_connect_tries"), ort.end());
  EXPECT_NE(std::find(rs.begin(), rs.end(), "rs_connect_tries"), rs.end());
  EXPECT_EQ(std::find(rs.begin(), rs.end(), "extension_batch"), rs.end());
}

TEST(PlannerParams, SetAndGetByNameWithTheRangeChecked) {
  PlanRequest r;
  setParam(r, "vertices", 1234);
  EXPECT_EQ(r.vertices, 1234);
  EXPECT_EQ(getParam(r, "vertices"), 1234.0);
  setParam(r, "step", 0.25);
  EXPECT_EQ(r.step, 0.25);
  setParam(r, "screen", 0);
  EXPECT_FALSE(r.screen);
  setParam(r, "rs_connect_rounds", 7);
  EXPECT_EQ(r.rs_connect_rounds, 7);
  auto message = [&](const char* name, double v) {
    try {
      setParam(r, name, v);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("vertices", 0).find("vertices is 0; need a whole number >= 1"), std::string::npos)
      << message("vertices", 0);
  EXPECT_NE(message("vertices", 2.5).find("whole number"), std::string::npos);
  EXPECT_NE(message("step", 0).find("step is 0; need a finite value > 0"), std::string::npos) << message("step", 0);
  EXPECT_NE(message("screen_keep", 1.5).find("in [0, 1]"), std::string::npos) << message("screen_keep", 1.5);
  EXPECT_NE(message("screen", 2).find("0 or 1"), std::string::npos);
  EXPECT_NE(message("time_budget_s", -1).find("0: no limit"), std::string::npos);
  EXPECT_NE(message("nope", 1).find("valid parameters: vertices, step"), std::string::npos) << message("nope", 1);
  EXPECT_EQ(r.vertices, 1234);  // failed calls change nothing
  EXPECT_EQ(r.step, 0.25);
}

}  // namespace
}  // namespace vantage::planning
