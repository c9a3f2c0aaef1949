// Per-view evaluation of the information metrics on a grid that looks like the partial model
// after the first scan: W_box [-0.4, 0.4]^2 x [0.43, 0.95] at 0.02 m plus a one-cell border
// (42 x 42 x 29 cells, with free_cube as the snapshot has it), a sphere of radius 0.15 m at the centre whose front half was seen
// (occupied shell), free space in front of it on the scanned side, unknown behind it.
//
// Before the Google Benchmark runs, main() prints: the paper-style OctoMap baseline (castRay +
// computeRayKeys into a KeySet per ray, FIG summed over the set) against the dense trace, with
// both medians and their ratio; and the accuracy of the adaptive ray subset against full rays
// (relative FIG / VUV error) over 100 random views around the object.
#include <benchmark/benchmark.h>

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "vantage/core/rng.h"
#include "vantage/core/timer.h"
#include "hand_grid.h"
#include "vantage/metrics/metric.h"
#include "vantage/metrics/trace.h"

namespace vm = vantage::metrics;
using vantage::Pose;
using vantage::Vec3;

namespace {

const Vec3 kCentre(0.0, 0.0, 0.69);
constexpr double kRadius = 0.15;
constexpr double kMaxRange = 1.8;

// Ray-sphere: the smallest t > 0 at which o + t d (unit d) meets the sphere, or +inf.
double sphereHit(const Vec3& o, const Vec3& d) {
  const Vec3 oc = o - kCentre;
  const double b = oc.dot(d), c = oc.squaredNorm() - kRadius * kRadius, disc = b * b - c;
  if (disc < 0) return INFINITY;
  const double t = -b - std::sqrt(disc);
  return t > 0 ? t : INFINITY;
}

vantage::map::DenseGrid sceneGrid() {
  vantage::map::DenseGrid g = vm::testing::makeGrid(42, 42, 29, 0.02, Vec3(-0.42, -0.42, 0.40));
  const Vec3 first_scan(-1.0, 0.0, 0.69);  // the first scan looked along +x
  for (int k = 0; k < g.nz; ++k) {
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const Vec3 q = g.cellCenter(i, j, k);
        float& p = g.probability[g.index(i, j, k)];
        const bool border = i == 0 || j == 0 || k == 0 || i == g.nx - 1 || j == g.ny - 1 || k == g.nz - 1;
        if (border) {  // known: the table top below the box, free space elsewhere
          p = (k == 0 && std::abs(q.x()) < 0.3 && std::abs(q.y()) < 0.3) ? 0.9f : 0.15f;
          continue;
        }
        const double r = (q - kCentre).norm();
        const Vec3 d = (q - first_scan).normalized();
        const double t = (q - first_scan).norm();
        if (std::abs(r - kRadius) <= 0.012 && q.x() <= 0.0) {
          p = 0.85f;  // the seen front half of the shell
        } else if (q.x() < 0.0 && sphereHit(first_scan, d) > t) {
          p = 0.2f;  // free in front, on the scanned side
        } else {
          p = 0.5f;
        }
      }
    }
  }
  vm::testing::finalize(g, true);
  vantage::map::buildFreeCubes(g);  // as PartialModel::snapshot() does: unique-cell walks skip free space
  return g;
}

Pose lookAt(const Vec3& from, const Vec3& target, double roll = 0.0) {
  const Vec3 d = target - from;
  return vantage::poseFromXyzRpy(from.x(), from.y(), from.z(), roll, -std::atan2(d.z(), std::hypot(d.x(), d.y())),
                                 std::atan2(d.y(), d.x()));
}

// The benchmark view: ~1 m from the centre, from the scanned side, slightly above.
Pose benchView() { return lookAt(kCentre + 1.0 * Vec3(-1.0, -0.6, 0.35).normalized(), kCentre); }

// The scene grid with every face of every occupied W_box cell marked unseen (utility.unseen_faces'
// worst case: every ray that stops checks and finds its entry face).
vantage::map::DenseGrid withUnseenFaces(vantage::map::DenseGrid g) {
  g.unseen_faces.assign(g.size(), 0);
  for (std::size_t c = 0; c < g.size(); ++c)
    if (g.cls[c] == vantage::map::VoxelClass::kOccupied && (g.flags[c] & vantage::map::kFlagInBox))
      g.unseen_faces[c] = vantage::map::kAllFaces;
  return g;
}

struct Fixture {
  vantage::map::DenseGrid grid = sceneGrid();
  vantage::map::DenseGrid faces = withUnseenFaces(grid);
  vm::ViewRays rays{vantage::SensorConfig{}};
};
const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// ---- Paper-style baseline: an OctoMap OcTree with the same cells, per ray castRay +
// computeRayKeys into a KeySet, FIG over the set.
std::unique_ptr<octomap::OcTree> buildOctree(const vantage::map::DenseGrid& g) {
  auto tree = std::make_unique<octomap::OcTree>(g.resolution);
  tree->setOccupancyThres(0.55);  // p in [0.45, 0.55] is unknown, not an obstacle for castRay
  for (int k = 0; k < g.nz; ++k) {
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const Vec3 c = g.cellCenter(i, j, k);
        const double p = g.probability[g.index(i, j, k)];
        tree->setNodeValue(octomap::point3d(c.x(), c.y(), c.z()), static_cast<float>(std::log(p / (1 - p))), true);
      }
    }
  }
  tree->updateInnerOccupancy();
  return tree;
}

double octomapFig(const octomap::OcTree& tree, const Pose& pose, const vm::RaySet& rays) {
  const Vec3 o = pose.translation();
  const octomap::point3d origin(o.x(), o.y(), o.z());
  octomap::KeySet keys;
  octomap::KeyRay ray;
  for (int r = 0; r < rays.count; ++r) {
    const Vec3 d = pose.linear() * Vec3(rays.dirs[3 * r], rays.dirs[3 * r + 1], rays.dirs[3 * r + 2]).cast<double>();
    const octomap::point3d dir(d.x(), d.y(), d.z());
    octomap::point3d end;
    const bool hit = tree.castRay(origin, dir, end, true, kMaxRange);
    if (!hit) end = origin + dir * static_cast<float>(kMaxRange);
    if (tree.computeRayKeys(origin, end, ray)) keys.insert(ray.begin(), ray.end());
    if (hit) keys.insert(tree.coordToKey(end));
  }
  double fig = 0.0;
  for (const octomap::OcTreeKey& key : keys) {
    const octomap::OcTreeNode* node = tree.search(key);
    if (node == nullptr) continue;  // outside the grid: not part of W_box
    const double p = node->getOccupancy();
    if (p >= 0.45 && p <= 0.55) fig += vm::testing::entropyOf(p);
  }
  return fig;
}

template <class F>
double medianSeconds(int runs, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < runs; ++i) {
    vantage::Stopwatch w;
    f();
    t.push_back(w.seconds());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1))];
}

void printComparison() {
  const Fixture& f = fixture();
  const Pose view = benchView();
  std::size_t unknown = 0, occupied = 0, vuv = 0;
  for (std::size_t c = 0; c < f.grid.size(); ++c) {
    unknown += f.grid.cls[c] == vantage::map::VoxelClass::kUnknown;
    occupied += f.grid.cls[c] == vantage::map::VoxelClass::kOccupied;
    vuv += (f.grid.flags[c] & vantage::map::kFlagVisibleUnknown) != 0;
  }
  std::printf("grid %d x %d x %d (%zu cells): %zu unknown, %zu occupied, %zu visible unknown\n", f.grid.nx, f.grid.ny,
              f.grid.nz, f.grid.size(), unknown, occupied, vuv);

  vm::TraceScratch scratch;
  const vm::ViewStats full = vm::trace(f.grid, view, f.rays, kMaxRange, scratch, vm::RayChoice::kFull);
  const vm::RaySet& sub = f.rays.forView(f.grid, view.translation(), kMaxRange);
  const vm::ViewStats adaptive = vm::trace(f.grid, view, sub, kMaxRange, scratch);
  const auto tree = buildOctree(f.grid);
  const double ofig = octomapFig(*tree, view, f.rays.full());
  const double t_oct = medianSeconds(5, [&] { benchmark::DoNotOptimize(octomapFig(*tree, view, f.rays.full())); });
  const double t_full = medianSeconds(101, [&] {
    benchmark::DoNotOptimize(vm::trace(f.grid, view, f.rays, kMaxRange, scratch, vm::RayChoice::kFull));
  });
  const double t_adapt = medianSeconds(501, [&] {
    benchmark::DoNotOptimize(vm::trace(f.grid, view, f.rays, kMaxRange, scratch, vm::RayChoice::kAdaptive));
  });
  std::printf("view %.2f m from the centre: full %lld rays, adaptive stride %d (%d rays)\n",
              (view.translation() - kCentre).norm(), static_cast<long long>(full.rays), sub.stride, sub.count);
  std::printf("FIG  octomap KeySet %.3f | dense full %.3f | dense adaptive %.3f (nats)\n", ofig, full.fig, adaptive.fig);
  std::printf("     full: touched %lld unknown %lld occupied %lld vuv %lld rsv %lld sig %.1f steps %lld\n",
              static_cast<long long>(full.touched), static_cast<long long>(full.unknown),
              static_cast<long long>(full.occupied), static_cast<long long>(full.vuv),
              static_cast<long long>(full.rsv), full.sig, static_cast<long long>(full.steps));
  std::printf("median per view: octomap %.2f ms | dense full %.3f ms | dense adaptive %.3f ms\n", 1e3 * t_oct,
              1e3 * t_full, 1e3 * t_adapt);
  std::printf("speed-up over octomap: full x%.0f, adaptive x%.0f\n", t_oct / t_full, t_oct / t_adapt);

  // Adaptive accuracy over random views around the object, for the default spacing and two
  // denser ones.
  for (const double spacing : {0.75, 0.5, 0.35}) {
    const vm::ViewRays rays(vantage::SensorConfig{}, spacing);
    vantage::Rng rng(2024);
    std::vector<double> fig_err, vuv_err, strides, ray_frac;
    for (int v = 0; v < 100; ++v) {
      Vec3 u;
      do {
        u = Vec3(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-0.3, 1));
      } while (u.norm() > 1.0 || u.norm() < 0.2);
      const Vec3 from = kCentre + rng.uniform(0.7, 1.3) * u.normalized();
      const Vec3 target = kCentre + Vec3(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
      const Pose pose = lookAt(from, target, rng.uniform(-0.3, 0.3));
      const vm::ViewStats a = vm::trace(f.grid, pose, rays, kMaxRange, scratch, vm::RayChoice::kFull);
      const vm::ViewStats b = vm::trace(f.grid, pose, rays, kMaxRange, scratch, vm::RayChoice::kAdaptive);
      strides.push_back(rays.forView(f.grid, pose.translation(), kMaxRange).stride);
      ray_frac.push_back(static_cast<double>(b.rays) / static_cast<double>(a.rays));
      if (a.fig > 0) fig_err.push_back(std::abs(b.fig - a.fig) / a.fig);
      if (a.vuv > 0) vuv_err.push_back(std::abs(static_cast<double>(b.vuv - a.vuv)) / static_cast<double>(a.vuv));
    }
    std::printf("adaptive (max_spacing_voxels %.2f) vs full, 100 random views 0.7-1.3 m: stride median %.0f [%.0f, %.0f], "
                "rays %.1f %% of full\n",
                spacing, quantile(strides, 0.5), quantile(strides, 0.0), quantile(strides, 1.0),
                100 * quantile(ray_frac, 0.5));
    std::printf("  relative FIG error: median %.4f, p90 %.4f, max %.4f (%zu views)\n", quantile(fig_err, 0.5),
                quantile(fig_err, 0.9), quantile(fig_err, 1.0), fig_err.size());
    std::printf("  relative VUV error: median %.4f, p90 %.4f, max %.4f (%zu views)\n", quantile(vuv_err, 0.5),
                quantile(vuv_err, 0.9), quantile(vuv_err, 1.0), vuv_err.size());
  }
  std::fflush(stdout);
}

// Trace plus one metric, per view.
void BM_Metric(benchmark::State& state, const std::string& name, vm::RayChoice choice) {
  const Fixture& f = fixture();
  const auto metric = vm::makeMetric(name);
  const Pose view = benchView();
  vm::TraceScratch scratch;
  double sum = 0.0;
  std::int64_t rays = 0;
  for (auto _ : state) {
    const vm::ViewStats s = vm::trace(f.grid, view, f.rays, kMaxRange, scratch, choice, metric->fields());
    sum += metric->value(s);
    rays = s.rays;
  }
  benchmark::DoNotOptimize(sum);
  state.counters["rays"] = static_cast<double>(rays);
}

// The plain reference walk against the fast one on the same view and rays: ns per cell step.
void BM_Walk(benchmark::State& state, bool fast, vm::RayChoice choice) {
  const Fixture& f = fixture();
  const Pose view = benchView();
  const vm::RaySet& set =
      choice == vm::RayChoice::kFull ? f.rays.full() : f.rays.forView(f.grid, view.translation(), kMaxRange);
  vm::TraceScratch scratch;
  std::int64_t steps = 0;
  for (auto _ : state) {
    const vm::ViewStats s = fast ? vm::trace(f.grid, view, set, kMaxRange, scratch)
                                 : vm::tracePlain(f.grid, view, set, kMaxRange, scratch);
    steps += s.steps;
    benchmark::DoNotOptimize(s.fig);
  }
  // Divide the time per iteration by this for ns per cell step.
  state.counters["steps"] = static_cast<double>(steps) / static_cast<double>(std::max<std::int64_t>(1, state.iterations()));
}

// The unique-cell walk (FIG, VUV, RSV) with every sensor ray, AVX-512 against the scalar code on
// the same view: the same cells, the same result.
// `faces`: on the grid whose occupied cells all have unseen faces (against the same grid without).
void BM_UniqueWalk(benchmark::State& state, bool avx512, bool faces) {
  const Fixture& f = fixture();
  const Pose view = benchView();
  vm::TraceScratch scratch;
  scratch.use_avx512 = avx512;
  std::int64_t visits = 0, unseen = 0;
  for (auto _ : state) {
    const vm::ViewStats s =
        vm::trace(faces ? f.faces : f.grid, view, f.rays.full(), kMaxRange, scratch, vm::TraceFields::kUniqueCells);
    visits = s.visits;
    unseen = s.unseen_faces;
    benchmark::DoNotOptimize(s.fig);
  }
  state.counters["visits"] = static_cast<double>(visits);
  state.counters["unseen_faces"] = static_cast<double>(unseen);
}

void BM_OctomapFig(benchmark::State& state) {
  const Fixture& f = fixture();
  const auto tree = buildOctree(f.grid);
  const Pose view = benchView();
  for (auto _ : state) benchmark::DoNotOptimize(octomapFig(*tree, view, f.rays.full()));
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  printComparison();
  for (const std::string& name : vm::metricNames()) {
    benchmark::RegisterBenchmark(("BM_Metric/" + name + "/full").c_str(), BM_Metric, name, vm::RayChoice::kFull)
        ->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_Metric/" + name + "/adaptive").c_str(), BM_Metric, name, vm::RayChoice::kAdaptive)
        ->Unit(benchmark::kMillisecond);
  }
  for (const bool fast : {false, true})
    for (const auto choice : {vm::RayChoice::kFull, vm::RayChoice::kAdaptive})
      benchmark::RegisterBenchmark((std::string("BM_Walk/") + (fast ? "fast" : "plain") + "/" +
                                    (choice == vm::RayChoice::kFull ? "full" : "adaptive"))
                                       .c_str(),
                                   BM_Walk, fast, choice)
          ->Unit(benchmark::kMillisecond)
          ->Repetitions(3)
          ->ReportAggregatesOnly(true);
  for (const bool avx512 : {false, true}) {
    if (avx512 && !vm::detail::avx512Available()) {
      std::printf("BM_UniqueWalk/avx512 not run: this CPU has no AVX-512\n");
      continue;
    }
    for (const bool faces : {false, true})
      benchmark::RegisterBenchmark((std::string(avx512 ? "BM_UniqueWalk/avx512/full" : "BM_UniqueWalk/scalar/full") +
                                    (faces ? "/unseen_faces" : ""))
                                       .c_str(),
                                   BM_UniqueWalk, avx512, faces)
          ->Unit(benchmark::kMicrosecond)
          ->Repetitions(3)
          ->ReportAggregatesOnly(true);
  }
  benchmark::RegisterBenchmark("BM_OctomapFig/full", BM_OctomapFig)->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
