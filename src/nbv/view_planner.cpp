#include "vantage/nbv/view_planner.h"

#include <utility>

#include "vantage/core/error.h"
#include "vantage/core/paths.h"
#include "vantage/core/timer.h"
#include "vantage/map/thin_parts.h"
#include "vantage/metrics/metric.h"
#include "vantage/nbv/state_check.h"

namespace vantage::nbv {

ViewPlanner::ViewPlanner(const Config& config, robot::RobotModel robot) : config_(config) {
  validateConfig(config_);
  // Names first, so that a typo fails at once.
  planner_ = planning::makePlanner(config_.planner.planner);
  (void)metrics::makeMetric(config_.utility.metric);
  (void)distanceFactor(config_.utility, 0.0);
  known_ = vantage::knownObstacles(config_.scene);
  context_ = std::make_unique<robot::RobotPlanningContext>(std::move(robot), config_.robot, known_,
                                                           config_.scene.floor);
  map_ = std::make_unique<map::PartialModel>(config_.map, known_);
}

ViewPlanner::ViewPlanner(const Config& config)
    : ViewPlanner(config, robot::loadRobot(config.robot, dataDir())) {}

ViewPlanner::~ViewPlanner() = default;
ViewPlanner::ViewPlanner(ViewPlanner&&) noexcept = default;
ViewPlanner& ViewPlanner::operator=(ViewPlanner&&) noexcept = default;

void ViewPlanner::setMap(map::PartialModel model) {
  map_ = std::make_unique<map::PartialModel>(std::move(model));
  dirty_ = true;
}

void ViewPlanner::loadMap(const std::filesystem::path& path) {
  setMap(map::PartialModel::load(path, config_.map, known_));
}

void ViewPlanner::setMap(const octomap::OcTree& tree) {
  setMap(map::PartialModel::fromOcTree(tree, config_.map, known_));
}

map::IntegrationStats ViewPlanner::integrate(const Vec3& origin, const PointCloud& endpoints,
                                             const std::vector<std::uint8_t>& hit) {
  dirty_ = true;  // even a throwing call may have changed nothing; rebuilding is always safe
  return map_->integrate(origin, endpoints, hit);
}

map::IntegrationStats ViewPlanner::integrate(const Vec3& origin, const PointCloud& points) {
  return integrate(origin, points, std::vector<std::uint8_t>(points.size(), 1));
}

map::IntegrationStats ViewPlanner::integrateCloud(const SensorCloud& cloud, const std::string& what) {
  const WorldScan scan = cloudToWorld(cloud, config_.sensor, config_.map.max_range, what);
  return integrate(scan.origin, scan.endpoints, scan.hit);
}

RefreshTimes ViewPlanner::refresh() {
  RefreshTimes t;
  if (!dirty_) return t;
  Stopwatch w;
  {
    map::DenseGrid grid = map_->snapshot();
    map::markUnseenFaces(grid, map::parseUnseenFaces(config_.utility.unseen_faces));
    grid_ = std::make_shared<const map::DenseGrid>(std::move(grid));
  }
  t.snapshot_s = w.seconds();
  w = Stopwatch();
  context_->setMap(*grid_);
  t.distance_field_s = w.seconds();
  evaluator_ =
      std::make_unique<UtilityEvaluator>(grid_, config_.sensor, config_.utility, config_.map.max_range);
  dirty_ = false;
  t.rebuilt = true;
  return t;
}

std::shared_ptr<const map::DenseGrid> ViewPlanner::snapshot() {
  refresh();
  return grid_;
}

const robot::RobotPlanningContext& ViewPlanner::context() {
  refresh();
  return *context_;
}

const UtilityEvaluator& ViewPlanner::evaluator() {
  refresh();
  return *evaluator_;
}

void ViewPlanner::setUtility(const UtilityConfig& utility) {
  if (utility == config_.utility) return;  // nothing to rebuild (the bench sets it around every timed plan)
  Config next = config_;
  next.utility = utility;
  validateConfig(next, "utility");
  (void)metrics::makeMetric(utility.metric);
  (void)distanceFactor(utility, 0.0);
  const map::UnseenFaces faces = map::parseUnseenFaces(utility.unseen_faces);
  const bool faces_changed = utility.unseen_faces != config_.utility.unseen_faces;
  config_ = std::move(next);
  gain_reference_ = 0.0;  // scores of another utility do not compare
  if (grid_ && faces_changed) {  // the same snapshot with the other rule's faces
    map::DenseGrid grid = *grid_;
    map::markUnseenFaces(grid, faces);
    grid_ = std::make_shared<const map::DenseGrid>(std::move(grid));
  }
  if (grid_)
    evaluator_ =
        std::make_unique<UtilityEvaluator>(grid_, config_.sensor, config_.utility, config_.map.max_range);
}

void ViewPlanner::checkState(const std::vector<double>& state, const char* what) const {
  checkStateAgainstLimits(context_->model(), state, what);
}

planning::PlanResult ViewPlanner::plan(const std::vector<double>& state, std::uint64_t seed) {
  return plan(planning::makePlanRequest(config_.planner, state, seed));
}

planning::PlanResult ViewPlanner::plan(const planning::PlanRequest& request) {
  checkState(request.start, "plan: the start state");
  refresh();
  planning::PlanResult result;
  context_->resetRejections();
  if (request.adaptive && request.adaptive_growth > 0.0 && !(request.adaptive_reference > 0.0) &&
      gain_reference_ > 0.0) {
    planning::PlanRequest with_reference = request;
    with_reference.adaptive_reference = gain_reference_;
    result = planner_->plan(*context_, *evaluator_, with_reference);
  } else {
    result = planner_->plan(*context_, *evaluator_, request);
  }
  if (!(gain_reference_ > 0.0) && result.status == planning::PlanStatus::kSuccess) gain_reference_ = result.best_score;
  result.stats.rejections = context_->rejections();
  return result;
}

StateScore ViewPlanner::score(const std::vector<double>& state, double path_length, double motion_time) {
  checkState(state, "score: the state");
  refresh();
  StateScore s;
  s.valid = context_->isStateValid(state.data());
  s.sensor_pose = context_->sensorPose(state.data());
  s.factors = evaluator_->factors(s.sensor_pose, path_length, motion_time);
  return s;
}

bool ViewPlanner::isStateValid(const std::vector<double>& state) {
  checkState(state, "isStateValid: the state");
  refresh();
  return context_->isStateValid(state.data());
}

Pose ViewPlanner::sensorPose(const std::vector<double>& state) const {
  checkState(state, "sensorPose: the state");
  return context_->sensorPose(state.data());
}

}  // namespace vantage::nbv
