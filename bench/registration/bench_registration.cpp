// Registration hot loops: appending a scan to P_obj and point-to-plane ICP.
//   ./build/bench/registration/vantage_bench_registration

#include <benchmark/benchmark.h>

#include <cmath>

#include "vantage/core/config.h"
#include "vantage/core/rng.h"
#include "vantage/registration/icp.h"
#include "vantage/registration/object_cloud.h"

namespace vantage::registration {
namespace {

// A sphere of radius 0.15 m, points at random (about the density of one range scan per patch).
PointCloud spherePoints(int n, std::uint64_t seed, double noise) {
  Rng rng(seed);
  PointCloud c;
  c.reserve(n);
  for (int i = 0; i < n; ++i) {
    Vec3 d(rng.normal(), rng.normal(), rng.normal());
    d.normalize();
    // A bumpy radius so that rotations are observable.
    const double r = 0.15 + 0.01 * std::sin(5 * d.x()) * std::cos(4 * d.y()) + rng.normal(0.0, noise);
    c.push_back((r * d).cast<float>());
  }
  return c;
}

void BM_AppendScan(benchmark::State& state) {
  const PointCloud base = spherePoints(100000, 1, 0.0);
  const PointCloud scan = spherePoints(25000, 2, 0.0);
  for (auto _ : state) {
    state.PauseTiming();
    ObjectCloud cloud;
    cloud.append(base);
    state.ResumeTiming();
    benchmark::DoNotOptimize(cloud.append(scan));
  }
}
BENCHMARK(BM_AppendScan)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_IcpPointToPlane(benchmark::State& state) {
  ObjectCloud cloud;
  cloud.append(spherePoints(100000, 1, 0.0));
  const Pose truth = Eigen::Translation3d(0.01, -0.005, 0.008) * Eigen::AngleAxisd(0.03, Vec3(1, 1, 0).normalized());
  PointCloud scan;
  for (const auto& p : spherePoints(static_cast<int>(state.range(0)), 3, 0.001)) {
    scan.push_back((truth.inverse() * p.cast<double>()).cast<float>());
  }
  RegistrationConfig config;
  config.max_correspondence = 0.03;
  int iterations = 0;
  bool converged = true;
  for (auto _ : state) {
    const IcpResult r = registerPointToPlane(scan, cloud, Pose::Identity(), config);
    iterations = r.iterations;
    converged = converged && r.converged;
  }
  state.counters["iterations"] = iterations;
  state.counters["converged"] = converged ? 1 : 0;
}
BENCHMARK(BM_IcpPointToPlane)->Arg(25000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace vantage::registration

BENCHMARK_MAIN();
