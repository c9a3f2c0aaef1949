#include "robot/robot_context.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vantage::robot {

Aabb tableBox(const SceneConfig& scene) {
  return {Vec3(-0.5 * scene.table_size_x, -0.5 * scene.table_size_y, 0.0),
          Vec3(0.5 * scene.table_size_x, 0.5 * scene.table_size_y, scene.table_height)};
}

RobotPlanningContext::RobotPlanningContext(RobotModel model, const RobotConfig& config,
                                           std::vector<Aabb> known_obstacles, bool floor,
                                           std::vector<double> weights)
    : resolution_(config.collision_resolution) {
  if (!(resolution_ > 0.0)) {
    throw Error("robot.collision_resolution is " + std::to_string(resolution_) + "; it must be > 0 metres");
  }
  StateSpace space = StateSpace::fromModel(model, std::move(weights));
  const DifferentialDrive drive = model.differentialDrive();
  initial_ = config.initial_state.empty() ? model.defaultState() : config.initial_state;
  if (static_cast<int>(initial_.size()) != model.dof()) {
    throw Error("robot.initial_state has " + std::to_string(initial_.size()) + " values; robot '" +
                model.name() + "' (" + model.source() + ") has " + std::to_string(model.dof()) +
                " moving joints");
  }
  checker_ = CollisionChecker(std::move(model), CollisionWorld{std::move(known_obstacles), floor},
                              config.collision_margin);
  steering_ = Steering(std::move(space), drive);
}

int RobotPlanningContext::motionCheckCount(const double* from, const double* to) const {
  const StateSpace& space = stateSpace();
  const DifferentialDrive& dd = steering_.drive();
  const std::vector<double>& reach = checker_.jointReach();
  // Upper bound of how far a robot point moves per unit of t: the sum over joints of their rate
  // (per unit t) times their reach.
  double rate = 0.0;
  for (int i = 0; i < space.dimension(); ++i) {
    if (dd.enabled() && (i == dd.x || i == dd.y || i == dd.theta)) continue;
    rate += std::abs(space.difference(i, from[i], to[i])) * reach[i];
  }
  if (dd.enabled()) {
    const BaseMotion bm = steering_.baseMotion(from, to);
    const double ts = bm.arc_fraction;
    double trans_rate = 0.0, rot_rate = 0.0;
    if (ts > 0.0) {
      trans_rate = bm.arc_length / ts;
      rot_rate = std::abs(bm.arc_turn) / ts;
    }
    if (ts < 1.0) rot_rate = std::max(rot_rate, std::abs(bm.turn) / (1.0 - ts));
    rate += trans_rate + rot_rate * reach[dd.theta];
  }
  const double n = std::ceil(rate / resolution_);
  return static_cast<int>(std::clamp(n, 1.0, 1e7));
}

bool RobotPlanningContext::isMotionValid(const double* from, const double* to) const {
  if (!isStateValid(to)) return false;
  const int n = motionCheckCount(from, to);
  thread_local std::vector<double> x;
  x.resize(dimension());
  for (int k = 1; k < n; ++k) {
    steering_.interpolate(from, to, static_cast<double>(k) / n, x.data());
    if (!isStateValid(x.data())) return false;
  }
  return true;
}

double RobotPlanningContext::motionTime(const double* from, const double* to) const {
  const StateSpace& space = stateSpace();
  const DifferentialDrive& dd = steering_.drive();
  const auto& joints = model().joints();
  double time = 0.0;
  for (int i = 0; i < space.dimension(); ++i) {
    if (dd.enabled() && (i == dd.x || i == dd.y || i == dd.theta)) continue;
    time = std::max(time, std::abs(space.difference(i, from[i], to[i])) / joints[i].max_velocity);
  }
  if (dd.enabled()) {
    const BaseMotion bm = steering_.baseMotion(from, to);
    const double v = std::min(joints[dd.x].max_velocity, joints[dd.y].max_velocity);
    const double w = joints[dd.theta].max_velocity;
    const double base = std::max(bm.arc_length / v, std::abs(bm.arc_turn) / w) + std::abs(bm.turn) / w;
    time = std::max(time, base);
  }
  return time;
}

}  // namespace vantage::robot
