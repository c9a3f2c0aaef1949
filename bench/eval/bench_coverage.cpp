// Surface coverage of a 25k-point cloud against 100k ground-truth points on a sphere of
// radius 0.15 m (the k-d tree is built once, outside the timed loop).
#include <benchmark/benchmark.h>

#include <cmath>

#include "vantage/core/rng.h"
#include "vantage/eval/coverage.h"

using namespace vantage;

namespace {

PointCloud spherePoints(std::size_t n, double radius, double noise, bool half, Rng& rng) {
  PointCloud p;
  p.reserve(n);
  while (p.size() < n) {
    Vec3 d(rng.normal(), rng.normal(), rng.normal());
    if (d.norm() < 1e-9) continue;
    d.normalize();
    if (half && d.x() < 0) d.x() = -d.x();
    p.push_back((Vec3(0, 0, 0.69) + (radius + rng.normal(0.0, noise)) * d).cast<float>());
  }
  return p;
}

void BM_Coverage25kVs100k(benchmark::State& state) {
  Rng rng(1);
  const PointCloud gt = spherePoints(100000, 0.15, 0.0, false, rng);
  const PointCloud cloud = spherePoints(25000, 0.15, 0.001, true, rng);
  const eval::CoverageEvaluator ev(gt, 0.003);
  double c = 0;
  for (auto _ : state) benchmark::DoNotOptimize(c = ev.coverage(cloud));
  state.counters["coverage"] = c;
}
BENCHMARK(BM_Coverage25kVs100k)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_BuildEvaluator100k(benchmark::State& state) {
  Rng rng(1);
  const PointCloud gt = spherePoints(100000, 0.15, 0.0, false, rng);
  for (auto _ : state) benchmark::DoNotOptimize(eval::CoverageEvaluator(gt, 0.003));
}
BENCHMARK(BM_BuildEvaluator100k)->Unit(benchmark::kMillisecond)->Repetitions(3)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
