#include "vantage/recon/plan_job.h"

#include <nlohmann/json.hpp>

#include "vantage/core/atomic_file.h"
#include "vantage/core/error.h"
#include "vantage/core/paths.h"
#include "vantage/map/partial_model.h"
#include "vantage/metrics/metric.h"
#include "vantage/recon/state_check.h"
#include "vantage/recon/utility.h"
#include "vantage/robot/robot_context.h"
#include "vantage/robot/robot_model.h"
#include "vantage/sim/scene.h"

namespace vantage::recon {

planning::PlanResult runPlanJob(const Config& config, const std::filesystem::path& map_path,
                                const std::vector<double>& state, const std::filesystem::path& out_dir) {
  validateConfig(config);
  const auto planner = planning::makePlanner(config.planner.planner);
  (void)metrics::makeMetric(config.utility.metric);
  const auto data = dataDir();
  const sim::Scene scene = sim::buildScene(config.scene, data);
  const robot::RobotModel model = robot::loadRobot(config.robot.urdf, data);
  robot::RobotPlanningContext context(model, config.robot, scene.knownObstacles(), config.scene.floor);
  checkStateAgainstLimits(model, state, "--state");
  const map::PartialModel map_model = map::PartialModel::load(map_path, config.map, scene.knownObstacles());
  const auto grid = std::make_shared<const map::DenseGrid>(map_model.snapshot());
  context.setMap(*grid);
  if (!context.isStateValid(state.data()))
    throw Error("--state is in collision with the floor, the table, the map's occupied or unknown voxels, or itself");
  const UtilityEvaluator evaluator(grid, config.sensor, config.utility, config.map.max_range);
  const auto result = planner->plan(context, evaluator, planning::makePlanRequest(config.planner, state, config.recon.seed));
  if (!out_dir.empty()) {
    nlohmann::json j;
    j["planner"] = config.planner.planner;
    j["metric"] = config.utility.metric;
    j["status"] = std::string(planning::toString(result.status));
    j["best"] = result.best;
    j["best_state"] = result.best_state;
    j["best_score"] = result.best_score;
    j["path"] = result.path;
    j["path_length"] = result.path_length;
    j["motion_time_s"] = result.motion_time;
    nlohmann::json vertices = nlohmann::json::array();
    for (int v = 0; v < result.vertexCount(); ++v) {
      const auto& p = result.sensor_position[static_cast<std::size_t>(v)];
      vertices.push_back({{"state", std::vector<double>(result.state(v), result.state(v) + result.dimension)},
                          {"parent", result.parent[static_cast<std::size_t>(v)]},
                          {"score", result.score[static_cast<std::size_t>(v)]},
                          {"score_exact", result.exact[static_cast<std::size_t>(v)] != 0},
                          {"sensor_position", {p.x(), p.y(), p.z()}}});
    }
    j["vertices"] = vertices;
    const auto& s = result.stats;
    j["stats"] = {{"attempts", s.attempts},
                  {"vertices_added", s.vertices_added},
                  {"steer_failures", s.steer_failures},
                  {"collisions_rejected", s.collisions_rejected},
                  {"evaluated", s.evaluated},
                  {"screened", s.screened},
                  {"screen_rounds", s.screen_rounds},
                  {"connect_attempts", s.connect_attempts},
                  {"seconds_total", s.seconds_total},
                  {"seconds_sampling", s.seconds_sampling},
                  {"seconds_nearest", s.seconds_nearest},
                  {"seconds_steering", s.seconds_steering},
                  {"seconds_collision", s.seconds_collision},
                  {"seconds_evaluation", s.seconds_evaluation},
                  {"seconds_screening", s.seconds_screening}};
    writeFileAtomic(out_dir / "plan.json", j.dump(1) + "\n");
  }
  return result;
}

}  // namespace vantage::recon
