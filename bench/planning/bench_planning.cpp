// Planner hot loops: growing an ORT and nearest-neighbour queries.
//   ./build/bench/planning/vantage_bench_planning
// The BM_Replay* benchmarks replay the exact sequence of nearest() and add() calls of an ORT
// grown with the mobile manipulator (K = 20,000, default step, seed 1, table and floor, no map):
//   ./build/bench/planning/vantage_bench_planning --benchmark_filter=Replay
// (us_per_attempt: CPU microseconds per planner attempt, i.e. one nearest() plus, for about
// 87% of attempts, one add(); parent_mismatch: answers that differ from the planner's parent.)

#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/rng.h"
#include "vantage/planning/nearest_neighbors.h"
#include "vantage/planning/planner.h"
#include "vantage/robot/robot_context.h"
#include "toy_contexts.h"

namespace vantage::planning {
namespace {

using test::BoxSpace8D;

class TrivialEvaluator : public VertexEvaluator {
 public:
  void evaluate(std::span<const VertexQuery> queries, std::span<double> scores) const override {
    for (std::size_t i = 0; i < queries.size(); ++i) scores[i] = 1.0 + queries[i].state[0];
  }
};

BoxSpace8D benchContext() {
  return BoxSpace8D({{{-0.3, -0.3, -0.3}, {0.3, 0.3, 0.3}},
                     {{0.5, -1.0, -1.0}, {0.7, 0.6, 1.0}},
                     {{-1.0, 0.4, -1.0}, {-0.2, 0.5, 0.5}}});
}

void BM_OrtGrow(benchmark::State& state) {
  const BoxSpace8D ctx = benchContext();
  const TrivialEvaluator eval;
  PlanRequest req;
  req.start = {-0.8, -0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  req.vertices = static_cast<int>(state.range(0));
  req.step = 0.3;
  auto planner = makeOrtPlanner();
  PlanStats sum;
  for (auto _ : state) {
    const PlanResult res = planner->plan(ctx, eval, req);
    benchmark::DoNotOptimize(res.best);
    sum.seconds_total += res.stats.seconds_total;
    sum.seconds_sampling += res.stats.seconds_sampling;
    sum.seconds_nearest += res.stats.seconds_nearest;
    sum.seconds_steering += res.stats.seconds_steering;
    sum.seconds_collision += res.stats.seconds_collision;
    sum.seconds_evaluation += res.stats.seconds_evaluation;
    sum.attempts += res.stats.attempts;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["ms_total"] = 1e3 * sum.seconds_total / n;
  state.counters["ms_sampling"] = 1e3 * sum.seconds_sampling / n;
  state.counters["ms_nn"] = 1e3 * sum.seconds_nearest / n;
  state.counters["ms_steer"] = 1e3 * sum.seconds_steering / n;
  state.counters["ms_collision"] = 1e3 * sum.seconds_collision / n;
  state.counters["ms_eval"] = 1e3 * sum.seconds_evaluation / n;
  state.counters["attempts"] = static_cast<double>(sum.attempts) / n;
}
BENCHMARK(BM_OrtGrow)->Arg(20000)->Unit(benchmark::kMillisecond)->Iterations(3);

// The issue-16 variants on the same 8-D toy space, K = 10,000: 0 ORT, 1 ORT + shortcut,
// 2 ort_star, 3 ort_star + shortcut, 4 ORT with view bias 0.3. Counters: the path's motion time
// (toy units) before and after shortcutting.
void BM_OrtVariant(benchmark::State& state) {
  const BoxSpace8D ctx = benchContext();
  const TrivialEvaluator eval;
  PlanRequest req;
  req.start = {-0.8, -0.8, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  req.vertices = 10000;
  req.step = 0.3;
  const int v = static_cast<int>(state.range(0));
  req.shortcut = v == 1 || v == 3;
  req.view_bias = v == 4 ? 0.3 : 0.0;
  auto planner = v == 2 || v == 3 ? makeOrtStarPlanner() : makeOrtPlanner();
  double motion = 0.0, tree = 0.0;
  for (auto _ : state) {
    const PlanResult res = planner->plan(ctx, eval, req);
    benchmark::DoNotOptimize(res.best);
    motion += res.motion_time;
    tree += res.tree_motion_time;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["motion"] = motion / n;
  state.counters["tree_motion"] = tree / n;
}
BENCHMARK(BM_OrtVariant)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->Iterations(3);

const std::vector<double> kWeights{1.0, 1.0, 1.0, 0.3, 0.5, 0.5, 0.5, 0.5};
const std::vector<bool> kWraps{false, false, false, true, false, false, false, false};

std::vector<double> randomPoints(int n, std::uint64_t seed) {
  const BoxSpace8D ctx;
  Rng rng(seed);
  std::vector<double> pts(static_cast<std::size_t>(n) * 8);
  for (int i = 0; i < n; ++i) ctx.sampleUniform(rng, pts.data() + static_cast<std::size_t>(i) * 8);
  return pts;
}

void BM_NearestTree(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto pts = randomPoints(n, 1);
  const auto queries = randomPoints(1024, 2);
  NearestNeighbors nn(kWeights, kWraps);
  for (int i = 0; i < n; ++i) nn.add(pts.data() + static_cast<std::size_t>(i) * 8);
  std::size_t q = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(nn.nearest(queries.data() + (q++ % 1024) * 8));
  }
}
BENCHMARK(BM_NearestTree)->Arg(10000)->Arg(40000);

void BM_NearestBrute(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto pts = randomPoints(n, 1);
  const auto queries = randomPoints(1024, 2);
  const BoxSpace8D ctx;
  std::size_t q = 0;
  for (auto _ : state) {
    const double* x = queries.data() + (q++ % 1024) * 8;
    // The plain scan over the flat array with the same wrapped weighted metric.
    double best = std::numeric_limits<double>::infinity();
    int idx = -1;
    for (int i = 0; i < n; ++i) {
      const double* p = pts.data() + static_cast<std::size_t>(i) * 8;
      double s = 0.0;
      for (int k = 0; k < 8; ++k) {
        double d = p[k] - x[k];
        if (k == 3) d = d >= test::kPi ? d - 2 * test::kPi : (d < -test::kPi ? d + 2 * test::kPi : d);
        s += kWeights[k] * kWeights[k] * d * d;
      }
      if (s < best) {
        best = s;
        idx = i;
      }
    }
    benchmark::DoNotOptimize(idx);
  }
}
BENCHMARK(BM_NearestBrute)->Arg(10000)->Arg(40000);

// Insertion plus one query per insertion, as the tree grows (amortised per point).
void BM_NearestIncremental(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const auto pts = randomPoints(n, 1);
  const auto queries = randomPoints(n, 3);
  for (auto _ : state) {
    NearestNeighbors nn(kWeights, kWraps);
    for (int i = 0; i < n; ++i) {
      benchmark::DoNotOptimize(nn.nearest(queries.data() + static_cast<std::size_t>(i) * 8));
      nn.add(pts.data() + static_cast<std::size_t>(i) * 8);
    }
  }
  state.SetItemsProcessed(state.iterations() * n);
}
BENCHMARK(BM_NearestIncremental)->Arg(40000)->Unit(benchmark::kMillisecond)->Iterations(2);

// ---- Replay of a real ORT's nearest-neighbour workload -----------------------------------

// Forwards to a PlanningContext and records the samples (the nearest() queries) and which
// attempts ended with a vertex being added (isMotionValid() == true: the planner adds x_new).
class RecordingContext final : public PlanningContext {
 public:
  explicit RecordingContext(const PlanningContext& inner) : inner_(inner) {}
  int dimension() const override { return inner_.dimension(); }
  void sampleUniform(Rng& rng, double* out) const override {
    inner_.sampleUniform(rng, out);
    queries.insert(queries.end(), out, out + inner_.dimension());
    added.push_back(0);
  }
  double distance(const double* a, const double* b) const override { return inner_.distance(a, b); }
  const std::vector<double>& distanceWeights() const override { return inner_.distanceWeights(); }
  const std::vector<bool>& wrapsAround() const override { return inner_.wrapsAround(); }
  bool steer(const double* from, const double* toward, double max_step, double* out) const override {
    return inner_.steer(from, toward, max_step, out);
  }
  void interpolate(const double* from, const double* to, double t, double* out) const override {
    inner_.interpolate(from, to, t, out);
  }
  bool isStateValid(const double* x) const override { return inner_.isStateValid(x); }
  bool isMotionValid(const double* from, const double* to) const override {
    const bool ok = inner_.isMotionValid(from, to);
    if (ok && !added.empty()) added.back() = 1;
    return ok;
  }
  Pose sensorPose(const double* x) const override { return inner_.sensorPose(x); }
  double motionTime(const double* from, const double* to) const override { return inner_.motionTime(from, to); }

  mutable std::vector<double> queries;  // one state per attempt
  mutable std::vector<char> added;      // per attempt: a vertex was added after the query

 private:
  const PlanningContext& inner_;
};

struct OrtTrace {
  int dim = 0;
  std::vector<double> weights;
  std::vector<bool> wraps;
  std::vector<double> queries;   // attempts x dim
  std::vector<char> added;       // attempts
  std::vector<double> vertices;  // (1 + K) x dim, the root first, in insertion order
  std::vector<int> parent;       // parent[v]: the nearest vertex the planner found for v
  [[nodiscard]] std::size_t attempts() const { return added.size(); }
};

const OrtTrace& ortTrace() {
  static const OrtTrace trace = [] {
    const robot::RobotModel model =
        robot::loadRobot("mobile_manipulator", std::filesystem::path(VANTAGE_SOURCE_DIR) / "data");
    const robot::RobotPlanningContext robot_ctx(model, RobotConfig{}, {vantage::tableBox(SceneConfig{})}, true);
    RecordingContext ctx(robot_ctx);
    const TrivialEvaluator eval;
    PlanRequest req;
    req.start = robot_ctx.initialState();
    req.vertices = 20000;
    req.step = PlannerConfig{}.step;
    req.seed = 1;
    const PlanResult res = makeOrtPlanner()->plan(ctx, eval, req);
    OrtTrace t;
    t.dim = ctx.dimension();
    t.weights = ctx.distanceWeights();
    t.wraps = ctx.wrapsAround();
    // Only the growth loop samples: one sample per attempt, each followed by one nearest().
    const auto n_att = static_cast<std::size_t>(res.stats.attempts);
    if (ctx.added.size() != n_att) throw std::runtime_error("ORT trace: samples and attempts differ");
    t.queries = ctx.queries;
    t.added = ctx.added;
    t.vertices = res.states;
    t.parent = res.parent;
    std::size_t adds = 0;
    for (char a : t.added) adds += a;
    if (adds + 1 != res.parent.size()) throw std::runtime_error("ORT trace: added vertices do not match the tree");
    return t;
  }();
  return trace;
}

// Replays the trace through NearestNeighbors; returns how many answers differ from the
// planner's recorded parent (only exact ties may differ).
int replayTrace(const OrtTrace& t, NearestNeighbors& nn) {
  nn.clear();
  nn.add(t.vertices.data());
  int next = 1, mismatches = 0;
  for (std::size_t a = 0; a < t.attempts(); ++a) {
    const int near = nn.nearest(t.queries.data() + a * t.dim);
    if (t.added[a]) {
      mismatches += near != t.parent[next];
      nn.add(t.vertices.data() + static_cast<std::size_t>(next) * t.dim);
      ++next;
    }
  }
  return mismatches;
}

// The whole replay: every nearest() and add() of the planner, in its order (its ms_nn).
void BM_ReplayOrtNearest(benchmark::State& state) {
  const OrtTrace& t = ortTrace();
  NearestNeighbors nn(t.weights, t.wraps);
  int mismatches = 0;
  for (auto _ : state) mismatches = replayTrace(t, nn);
  state.counters["attempts"] = static_cast<double>(t.attempts());
  state.counters["vertices"] = static_cast<double>(t.vertices.size() / t.dim);
  state.counters["parent_mismatch"] = mismatches;
  // CPU microseconds per attempt (one query, plus one add for the successful ones).
  state.counters["us_per_attempt"] = benchmark::Counter(
      static_cast<double>(t.attempts()) * static_cast<double>(state.iterations()) * 1e-6,
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ReplayOrtNearest)->Unit(benchmark::kMillisecond)->Iterations(5);

// Only the insertions of the replay (tree rebuilds), for the split between add and query.
void BM_ReplayOrtAddOnly(benchmark::State& state) {
  const OrtTrace& t = ortTrace();
  NearestNeighbors nn(t.weights, t.wraps);
  const std::size_t n = t.vertices.size() / t.dim;
  for (auto _ : state) {
    nn.clear();
    for (std::size_t v = 0; v < n; ++v) nn.add(t.vertices.data() + v * t.dim);
    benchmark::DoNotOptimize(nn.size());
  }
}
BENCHMARK(BM_ReplayOrtAddOnly)->Unit(benchmark::kMillisecond)->Iterations(5);

// Brute force on the same replay, every 16th query (the figure is per scanned query).
void BM_ReplayOrtBrute(benchmark::State& state) {
  const OrtTrace& t = ortTrace();
  std::vector<double> w2(t.dim);
  for (int i = 0; i < t.dim; ++i) w2[i] = t.weights[i] * t.weights[i];
  constexpr std::size_t kEvery = 16;
  std::size_t queries = 0;
  for (auto _ : state) {
    std::size_t n = 1;
    for (std::size_t a = 0; a < t.attempts(); ++a) {
      if (a % kEvery == 0) {
        const double* q = t.queries.data() + a * t.dim;
        double best = std::numeric_limits<double>::infinity();
        int idx = -1;
        for (std::size_t j = 0; j < n; ++j) {
          const double* p = t.vertices.data() + j * t.dim;
          double s = 0.0;
          for (int k = 0; k < t.dim; ++k) {
            double d = std::abs(p[k] - q[k]);
            if (t.wraps[k]) d = std::min(d, 2.0 * test::kPi - d);
            s += w2[k] * d * d;
          }
          if (s < best) {
            best = s;
            idx = static_cast<int>(j);
          }
        }
        benchmark::DoNotOptimize(idx);
        ++queries;
      }
      n += t.added[a];
    }
  }
  state.counters["us_per_query"] = benchmark::Counter(
      static_cast<double>(queries) * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_ReplayOrtBrute)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace vantage::planning

BENCHMARK_MAIN();
