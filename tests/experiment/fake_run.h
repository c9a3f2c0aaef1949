#pragma once
// A stand-in for the reconstruction loop: writes a run.json in the documented format with
// numbers derived only from the config, so experiments can be tested without the real loop.

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include <unistd.h>

#include "vantage_test/temp_dir.h"
#include "vantage/core/atomic_file.h"
#include "vantage/core/config.h"

namespace vantage::experiment::fake {

/// A fresh, empty folder for one test, removed when the test process ends.
using vantage::test::tempDir;

/// A whole (small) file; empty when it cannot be read.
inline std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Coverage after scan i: 1 - exp(-rate i), the rate growing with K and depending on planner and metric.
inline double fakeCoverage(const Config& c, int scan) {
  double rate = 0.35 * (1.0 - std::exp(-c.planner.vertices / 6000.0));
  if (c.planner.planner == "rs") rate *= 0.8;
  if (c.utility.metric == "sig") rate *= 0.7;
  if (c.utility.metric == "rsv") rate *= 0.6;
  if (c.utility.metric == "vuv") rate *= 0.95;
  return (1.0 - std::exp(-rate * scan)) * (0.97 + 0.01 * static_cast<double>(c.recon.seed % 3));
}

/// Writes run_dir/run.json after each of `scans` scans (default: recon.max_scans), the last one
/// with summary.status `final_status`.
inline void writeFakeRun(const Config& c, const std::filesystem::path& dir, int scans = -1,
                         const std::string& final_status = "max_scans") {
  if (scans < 0) scans = c.recon.max_scans;
  nlohmann::json j;
  j["format"] = "vantage-run";
  j["version"] = 1;
  j["config"] = nlohmann::json::parse(configToJson(c));  // as the real run records it
  j["iterations"] = nlohmann::json::array();
  double prev = 0.0;
  for (int i = 1; i <= scans; ++i) {
    const double cov = fakeCoverage(c, i);
    const double t_plan = i == 1 ? 0.0 : c.planner.vertices * 1e-4;
    const double t_move = i == 1 ? 0.0 : 2.0;
    const double t_update = 0.5;
    const double path = i == 1 ? 0.0 : 0.5 + c.planner.vertices / 20000.0;
    nlohmann::json it = {{"scan", i},
                         {"coverage", cov},
                         {"coverage_increment", cov - prev},
                         {"voxel_coverage", cov * 0.9},
                         {"unknown_volume_m3", 0.3 * (1.0 - cov)},
                         {"t_plan_s", t_plan},
                         {"t_move_s", t_move},
                         {"t_update_s", t_update},
                         {"efficiency", (cov - prev) / (t_plan + t_move + t_update)},
                         {"path_length", path},
                         {"best_utility", 100.0 / i},
                         {"state", {0.0, 1.0}},
                         {"sensor_pose", {0, 0, 1, 0, 0, 0, 1}},
                         {"points_added", 1000 * i},
                         {"registration", {{"converged", true}, {"fitness", 0.9}, {"rmse", 0.001}}},
                         {"planner", {{"status", "success"}, {"vertices", c.planner.vertices}}}};
    prev = cov;
    j["iterations"].push_back(it);
    j["summary"] = {{"status", i == scans ? final_status : std::string("running")},
                    {"scans", i},
                    {"final_coverage", cov}};
    writeFileAtomic(dir / "run.json", j.dump(1));
  }
}

}  // namespace vantage::experiment::fake
