#pragma once
/// @file
/// `vantage plan`: one NBVS planning call on a saved partial model from a given robot state.

#include <filesystem>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/planning/planner.h"

namespace vantage::nbv {

/// Loads the map (.ot/.bt), checks `state` against the robot's limits and collisions (a
/// vantage::Error says which joint or what is wrong), plans with config.planner and
/// config.utility, and writes out_dir/plan.json if out_dir is given.
/// The trajectory as the JSON object plan.json and run.json carry: {"joint_names": [...],
/// "time_from_start": [s, ...], "positions": [[...], ...], "velocities": [[...], ...],
/// "accelerations": [[...], ...], "waypoint": [path index or -1, ...]} (one row per point).
std::string trajectoryJson(const planning::Trajectory& trajectory);
/// The trajectory trajectoryJson() wrote (run.json, plan.json). Throws vantage::Error naming the
/// field that is missing or of the wrong shape.
planning::Trajectory trajectoryFromJson(const std::string& text);

planning::PlanResult runPlanJob(const Config& config, const std::filesystem::path& map_path,
                                const std::vector<double>& state, const std::filesystem::path& out_dir = {});

}  // namespace vantage::nbv
