// Planner hot loops: growing an ORT and nearest-neighbour queries.
//   ./build/bench/planning/vantage_bench_planning

#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/rng.h"
#include "planning/nearest_neighbors.h"
#include "planning/planner.h"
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

}  // namespace
}  // namespace vantage::planning

BENCHMARK_MAIN();
