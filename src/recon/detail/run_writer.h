#pragma once
/// @file
/// Writes a run folder (docs/run-format.md). Every file is written atomically.

#include <filesystem>
#include <string>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/map/dense_grid.h"
#include "vantage/recon/reconstruction.h"

namespace vantage::map { class PartialModel; }
namespace vantage::sim { struct Scene; }
namespace vantage::robot { class RobotModel; }
namespace vantage::planning { struct PlanResult; }
namespace vantage { class PlanningContext; }

namespace vantage::recon {

class RunWriter {
 public:
  /// Creates `dir` and writes the files that do not change during the run (robot.json, object.ply).
  RunWriter(std::filesystem::path dir, const Config& config, const sim::Scene& scene, const robot::RobotModel& robot);

  /// Keeps the object points of `scan` for cloud.ply and, if `write_file`, writes scans/NNN/points.ply.
  void writeScanPoints(int scan, const PointCloud& points, bool write_file);
  void writeGrid(int scan, const map::DenseGrid& grid);
  void writeTree(int scan, const planning::PlanResult& plan, const PlanningContext& context);
  /// run.json with every record so far; `state` is "running" or "finished".
  void writeRun(const std::vector<IterationRecord>& records, const RunSummary& summary, const std::string& state);
  /// map.ot, map.bt and cloud.ply.
  void writeFinal(const map::PartialModel& model);

  [[nodiscard]] const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path scanDir(int scan) const;

  std::filesystem::path dir_;
  Config config_;
  std::string robot_name_;
  std::vector<std::string> joint_names_;
  Aabb table_box_;
  std::string started_;  ///< UTC, ISO 8601: when the run began (run.json provenance.date)
  std::vector<PointCloud> scan_points_;
};

}  // namespace vantage::recon
