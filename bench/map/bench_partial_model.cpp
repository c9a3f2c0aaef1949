// Partial-model hot paths: integrating one full sensor scan, and the per-scan snapshot.
// The scan is generated analytically: a 176 x 144 perspective sensor 1 m from the box centre
// looking at a sphere of radius 0.15 m there; rays that miss it end at 5 m (cut at max_range).
#include <benchmark/benchmark.h>

#include <octomap/OcTree.h>

#include "vantage/map/detail/octree_access.h"
#include "vantage/map/partial_model.h"
#include "vantage/map/thin_parts.h"

using namespace vantage;

namespace {

struct Scan {
  Vec3 origin;
  PointCloud endpoints;
  std::vector<std::uint8_t> hit;
};

Scan sphereScan() {
  const SensorConfig s;
  const Vec3 centre(0.0, 0.0, 0.69);
  const double radius = 0.15;
  Scan scan;
  scan.origin = centre + Vec3(1.0, 0.0, 0.0);
  for (int v = 0; v < s.height; ++v)
    for (int u = 0; u < s.width; ++u) {
      const double ay = s.fov_h * ((u + 0.5) / s.width - 0.5), az = s.fov_v * ((v + 0.5) / s.height - 0.5);
      const Vec3 d = Vec3(-1.0, std::tan(ay), std::tan(az)).normalized();
      const Vec3 oc = scan.origin - centre;
      const double b = oc.dot(d), c = oc.squaredNorm() - radius * radius, disc = b * b - c;
      const bool h = disc >= 0.0;
      const double t = h ? -b - std::sqrt(disc) : s.max_range;
      scan.endpoints.push_back((scan.origin + t * d).cast<float>());
      scan.hit.push_back(h);
    }
  return scan;
}

const Aabb kTable{Vec3(-0.3, -0.3, 0.0), Vec3(0.3, 0.3, 0.43)};

void BM_Integrate25kRays(benchmark::State& state) {
  const Scan scan = sphereScan();
  map::PartialModel model(MapConfig{}, {kTable});
  map::IntegrationStats st;
  for (auto _ : state) {
    st = model.integrate(scan.origin, scan.endpoints, scan.hit);
    benchmark::DoNotOptimize(st);
  }
  state.counters["rays"] = static_cast<double>(scan.endpoints.size());
  state.counters["voxels_free"] = static_cast<double>(st.voxels_free);
  state.counters["voxels_occ"] = static_cast<double>(st.voxels_occupied);
}
BENCHMARK(BM_Integrate25kRays)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_IntegrateFirstScanFreshModel(benchmark::State& state) {
  const Scan scan = sphereScan();
  for (auto _ : state) {
    state.PauseTiming();
    map::PartialModel model(MapConfig{}, {kTable});
    state.ResumeTiming();
    benchmark::DoNotOptimize(model.integrate(scan.origin, scan.endpoints, scan.hit));
  }
}
BENCHMARK(BM_IntegrateFirstScanFreshModel)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

// Reference only (not the same work): OctoMap's insertPointCloud with the hit rays alone
// (it cannot integrate misses) over the whole ray, no W_box clipping.
void BM_OctoMapInsertPointCloudBaseline(benchmark::State& state) {
  const Scan scan = sphereScan();
  octomap::Pointcloud pc;
  for (std::size_t i = 0; i < scan.endpoints.size(); ++i)
    if (scan.hit[i]) pc.push_back(scan.endpoints[i].x(), scan.endpoints[i].y(), scan.endpoints[i].z());
  octomap::OcTree tree(0.02);
  for (auto _ : state) {
    tree.insertPointCloud(pc, octomap::point3d(scan.origin.x(), scan.origin.y(), scan.origin.z()), 1.8, true, true);
    tree.updateInnerOccupancy();
  }
  state.counters["hit_rays"] = static_cast<double>(pc.size());
}
BENCHMARK(BM_OctoMapInsertPointCloudBaseline)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

void BM_Snapshot(benchmark::State& state) {
  const Scan scan = sphereScan();
  map::PartialModel model(MapConfig{}, {kTable});
  model.integrate(scan.origin, scan.endpoints, scan.hit);
  for (auto _ : state) benchmark::DoNotOptimize(model.snapshot());
}
BENCHMARK(BM_Snapshot)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

// The snapshot of the default model after the sphere scan.
map::DenseGrid scannedGrid() {
  const Scan scan = sphereScan();
  map::PartialModel model(MapConfig{}, {kTable});
  model.integrate(scan.origin, scan.endpoints, scan.hit);
  return model.snapshot();
}

// The free-space cubes the snapshot builds (part of BM_Snapshot), alone.
void BM_FreeCubes(benchmark::State& state) {
  map::DenseGrid g = scannedGrid();
  for (auto _ : state) {
    map::buildFreeCubes(g);
    benchmark::DoNotOptimize(g.free_cube.data());
  }
  state.counters["cells"] = static_cast<double>(g.size());
}
BENCHMARK(BM_FreeCubes)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

// The unseen faces the planner's snapshot carries (utility.unseen_faces: thin), alone.
void BM_MarkUnseenFaces(benchmark::State& state) {
  map::DenseGrid g = scannedGrid();
  for (auto _ : state) {
    map::markUnseenFaces(g, map::UnseenFaces::kThin);
    benchmark::DoNotOptimize(g.unseen_faces.data());
  }
  state.counters["cells"] = static_cast<double>(g.size());
}
BENCHMARK(BM_MarkUnseenFaces)->Unit(benchmark::kMillisecond)->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
