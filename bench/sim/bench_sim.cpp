// Full scans of the default scene (the bunny on the table) from about 1 m.
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "vantage/sim/simulator.h"

namespace {

using namespace vantage;

struct Fixture {
  sim::Scene scene;
  std::unique_ptr<sim::Simulator> simulator;
  std::unique_ptr<sim::Simulator> exact;  ///< noise_sigma = 0
  Pose pose;
};

const Fixture* fixture() {
  static const std::unique_ptr<Fixture> f = [] {
    auto out = std::make_unique<Fixture>();
    const std::filesystem::path data = std::filesystem::path(VANTAGE_SOURCE_DIR) / "data";
    SceneConfig config;
    if (!std::filesystem::exists(data / "objects" / "bunny.ply")) return std::unique_ptr<Fixture>();
    out->scene = sim::buildScene(config, data);
    out->simulator = std::make_unique<sim::Simulator>(out->scene, SensorConfig{});
    SensorConfig exact;
    exact.noise_sigma = 0.0;
    out->exact = std::make_unique<sim::Simulator>(out->scene, exact);
    out->pose = poseFromXyzRpy(-1.0, 0.0, 0.78, 0.0, std::atan2(0.2, 1.0), 0.0);
    return out;
  }();
  return f.get();
}

void reportHits(benchmark::State& state, const sensor::Scan& scan, const Fixture& f) {
  std::size_t object = 0;
  for (auto g : scan.geometry_of_point) object += g == sim::kGeometryObject ? 1 : 0;
  state.counters["rays"] = f.simulator->sensor().rayCount();
  state.counters["object_rays"] = static_cast<double>(object);
  state.counters["hits"] = static_cast<double>(scan.points_world.size());
  state.SetItemsProcessed(state.iterations() * f.simulator->sensor().rayCount());
}

void BM_BunnyScan(benchmark::State& state) {
  const Fixture* f = fixture();
  if (f == nullptr) {
    state.SkipWithError("data/objects/bunny.ply absent: run scripts/setup.sh");
    return;
  }
  Rng rng(1);
  sensor::Scan scan;
  for (auto _ : state) {
    scan = f->simulator->scan(f->pose, rng);
    benchmark::DoNotOptimize(scan.range.data());
  }
  reportHits(state, scan, *f);
}

void BM_BunnyScanOneThread(benchmark::State& state) {
  const Fixture* f = fixture();
  if (f == nullptr) {
    state.SkipWithError("data/objects/bunny.ply absent: run scripts/setup.sh");
    return;
  }
  tbb::task_arena arena(1);
  Rng rng(1);
  sensor::Scan scan;
  for (auto _ : state) {
    arena.execute([&] { scan = f->simulator->scan(f->pose, rng); });
    benchmark::DoNotOptimize(scan.range.data());
  }
  reportHits(state, scan, *f);
}

void BM_BunnyScanExactOneThread(benchmark::State& state) {
  const Fixture* f = fixture();
  if (f == nullptr) {
    state.SkipWithError("data/objects/bunny.ply absent: run scripts/setup.sh");
    return;
  }
  tbb::task_arena arena(1);
  Rng rng(1);
  sensor::Scan scan;
  for (auto _ : state) {
    arena.execute([&] { scan = f->exact->scan(f->pose, rng); });
    benchmark::DoNotOptimize(scan.range.data());
  }
  reportHits(state, scan, *f);
}

void BM_BunnyCastOnly(benchmark::State& state) {
  const Fixture* f = fixture();
  if (f == nullptr) {
    state.SkipWithError("data/objects/bunny.ply absent: run scripts/setup.sh");
    return;
  }
  sim::CastRequest request;
  request.frame = f->pose;
  request.directions = f->simulator->sensor().directions();
  request.far = 5.0;
  sim::CastResult result;
  for (auto _ : state) {
    f->simulator->caster().cast(request, result);
    benchmark::DoNotOptimize(result.range.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(request.directions.size()));
}

void BM_BunnyCastOnlyOneThread(benchmark::State& state) {
  const Fixture* f = fixture();
  if (f == nullptr) {
    state.SkipWithError("data/objects/bunny.ply absent: run scripts/setup.sh");
    return;
  }
  sim::CastRequest request;
  request.frame = f->pose;
  request.directions = f->simulator->sensor().directions();
  request.far = 5.0;
  sim::CastResult result;
  tbb::task_arena arena(1);
  for (auto _ : state) {
    arena.execute([&] { f->simulator->caster().cast(request, result); });
    benchmark::DoNotOptimize(result.range.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<long>(request.directions.size()));
}

void BM_BuildBunnyScene(benchmark::State& state) {
  const Fixture* f = fixture();
  if (f == nullptr) {
    state.SkipWithError("data/objects/bunny.ply absent: run scripts/setup.sh");
    return;
  }
  for (auto _ : state) {
    sim::Simulator simulator(f->scene, SensorConfig{});
    benchmark::DoNotOptimize(&simulator);
  }
}

BENCHMARK(BM_BunnyScan)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_BunnyScanOneThread)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_BunnyScanExactOneThread)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_BunnyCastOnly)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_BunnyCastOnlyOneThread)->Unit(benchmark::kMicrosecond)->UseRealTime();
BENCHMARK(BM_BuildBunnyScene)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
