#include "vantage/recon/scan_job.h"

#include <nlohmann/json.hpp>

#include "vantage/core/atomic_file.h"
#include "vantage/core/error.h"
#include "vantage/core/paths.h"
#include "vantage/core/ply.h"
#include "vantage/core/rng.h"
#include "vantage/core/scene_layout.h"
#include "vantage/recon/detail/colors.h"
#include "vantage/recon/world.h"

namespace vantage::recon {

ScanJobResult runScanJob(const Config& config, const std::vector<Pose>& sensor_poses,
                         const std::filesystem::path& out_dir) {
  validateConfig(config);
  if (sensor_poses.empty()) throw Error("scan: give at least one --pose X Y Z ROLL PITCH YAW");
  World world(config, dataDir());
  map::PartialModel model(world.config.map, knownObstacles(config.scene));
  Rng rng(config.recon.seed);
  ScanJobResult result;
  PointCloud all_points;
  std::vector<std::array<std::uint8_t, 3>> colors;
  PointCloud object_points;
  for (std::size_t i = 0; i < sensor_poses.size(); ++i) {
    const sensor::Scan scan = world.simulator->scan(sensor_poses[i], rng);
    const auto rays = world.integrationRays(scan);
    model.integrate(rays.origin, rays.endpoints, rays.hit);
    result.points_per_scan.push_back(scan.points_world.size());
    const auto object = world.objectPoints(scan.points_world);
    object_points.insert(object_points.end(), object.begin(), object.end());
    all_points.insert(all_points.end(), scan.points_world.begin(), scan.points_world.end());
    colors.insert(colors.end(), scan.points_world.size(), scanColor(static_cast<int>(i)));
  }
  world.coverage->add(object_points);
  result.object_points = object_points.size();
  result.coverage = world.coverage->current();
  result.voxel_coverage = world.coverage->voxelCoverage(model);
  result.counts = model.counts();
  result.unknown_volume_m3 = model.unknownVolume();
  result.ground_truth_points = world.ground_truth.size();
  if (!out_dir.empty()) {
    writePointCloudPly(out_dir / "scan.ply", all_points, colors);
    model.save(out_dir / "map.ot");
    writeFileAtomic(out_dir / "summary.json", scanSummaryJson(config, sensor_poses, result));
  }
  return result;
}

std::string scanSummaryJson(const Config& config, const std::vector<Pose>& poses, const ScanJobResult& r) {
  nlohmann::json j;
  j["object"] = config.scene.object;
  j["scans"] = poses.size();
  j["points_per_scan"] = r.points_per_scan;
  j["points"] = [&] {
    std::size_t n = 0;
    for (auto p : r.points_per_scan) n += p;
    return n;
  }();
  j["object_points"] = r.object_points;
  j["ground_truth_points"] = r.ground_truth_points;
  j["coverage"] = r.coverage;
  j["coverage_threshold_m"] = config.eval.coverage_threshold;
  j["voxel_coverage"] = r.voxel_coverage;
  j["voxels"] = {{"free", r.counts.free},
                 {"unknown", r.counts.unknown},
                 {"occupied", r.counts.occupied},
                 {"visible_unknown", r.counts.visible_unknown}};
  j["unknown_volume_m3"] = r.unknown_volume_m3;
  nlohmann::json jp = nlohmann::json::array();
  for (const auto& p : poses) {
    const Eigen::Quaterniond q(p.linear());
    jp.push_back({p.translation().x(), p.translation().y(), p.translation().z(), q.x(), q.y(), q.z(), q.w()});
  }
  j["sensor_poses"] = jp;
  return j.dump(2) + "\n";
}

}  // namespace vantage::recon
