#include "vantage/recon/world.h"

#include <algorithm>

#include "vantage/core/rng.h"
#include "vantage/eval/coverage.h"
#include "vantage/eval/observability.h"

namespace vantage::recon {
namespace {

/// Points closer than this above the table top are taken as the table, not the object (metres;
/// four sigma of the default range noise).
constexpr double kTableClearance = 0.004;

}  // namespace

World::World(const Config& c, const std::filesystem::path& data_dir) : config(c) {
  scene = sim::buildScene(config, data_dir);
  config = sim::resolveObjectBox(config, scene);  // W_box settled once, before a map sees it
  simulator = std::make_unique<sim::Simulator>(scene, config.sensor);
  std::vector<std::uint8_t> observable;
  if (config.eval.gt_max_incidence > 0.0) {
    eval::ObservabilityRequest request;
    request.min_free_distance = std::max(config.sensor.min_range, 1e-3);
    request.max_incidence = config.eval.gt_max_incidence;
    observable = eval::observableFaces(scene.object, {&scene.table, scene.floor ? &scene.floor_mesh : nullptr}, request);
  }
  Rng gt_rng(config.eval.gt_seed);
  ground_truth = eval::sampleSurface(scene.object.vertices, scene.object.triangles, config.eval.gt_density,
                                     scene.table_height, gt_rng, observable);
  coverage = std::make_unique<eval::CoverageEvaluator>(ground_truth, config.eval.coverage_threshold);
}

PointCloud World::objectPoints(const PointCloud& world_points) const {
  Aabb box = config.map.object_box;
  box.min.z() = std::max(box.min.z(), scene.table_height + kTableClearance);
  PointCloud out;
  out.reserve(world_points.size() / 4);
  for (const auto& p : world_points)
    if (box.contains(p.cast<double>())) out.push_back(p);
  return out;
}

sensor::IntegrationRays World::integrationRays(const sensor::Scan& scan) const {
  return sensor::integrationRays(scan, simulator->sensor(), config.map.max_range, config.map.integrate_misses);
}

}  // namespace vantage::recon
