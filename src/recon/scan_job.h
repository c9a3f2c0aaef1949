#pragma once
/// @file
/// `vantage scan`: take scans from given sensor poses, integrate them in order, and report the
/// coverage they reach (no robot, no planning).

#include <filesystem>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/types.h"
#include "vantage/map/partial_model.h"

namespace vantage::recon {

struct ScanJobResult {
  std::vector<std::size_t> points_per_scan;  ///< hits of each scan
  std::size_t object_points = 0;             ///< points inside W_box above the table, all scans
  double coverage = 0.0;                     ///< surface coverage in [0, 1]
  double voxel_coverage = 0.0;
  map::VoxelCounts counts;                   ///< voxel classes inside W_box
  double unknown_volume_m3 = 0.0;
  std::size_t ground_truth_points = 0;
};

/// Scans from each pose in order (noise drawn from `config.recon.seed`). With `out_dir`, writes
/// scan.ply (every hit, coloured by scan), map.ot and summary.json there, atomically.
ScanJobResult runScanJob(const Config& config, const std::vector<Pose>& sensor_poses,
                         const std::filesystem::path& out_dir = {});

/// summary.json of a scan job.
std::string scanSummaryJson(const Config& config, const std::vector<Pose>& poses, const ScanJobResult& result);

}  // namespace vantage::recon
