#pragma once
/// @file
/// PlanningContext for a URDF robot: the model, its state space, steering under the motion
/// constraints (a differential drive never moves sideways), collision checking and the joint
/// velocity limits.

#include <vector>

#include "core/config.h"
#include "core/planning_context.h"
#include "map/dense_grid.h"
#include "robot/collision_checker.h"
#include "robot/robot_model.h"
#include "robot/state_space.h"
#include "robot/steering.h"

namespace vantage::robot {

/// The table of the scene as a box: table_size_x by table_size_y centred at the origin, from the
/// floor to table_height (metres).
Aabb tableBox(const SceneConfig& scene);

class RobotPlanningContext final : public PlanningContext {
 public:
  /// known_obstacles: boxes such as tableBox(scene); floor: a floor plane at z = 0; weights: one
  /// distance weight per state coordinate (empty: 1 for every metre and radian). Uses
  /// config.collision_resolution and config.collision_margin; config.initial_state (if not empty)
  /// must have model.dof() values.
  RobotPlanningContext(RobotModel model, const RobotConfig& config, std::vector<Aabb> known_obstacles,
                       bool floor, std::vector<double> weights = {});

  /// Rebuilds the obstacles from the partial model: occupied cells and unknown cells inside W_box.
  void setMap(const map::DenseGrid& grid) { checker_.setMap(grid); }
  void clearMap() { checker_.clearMap(); }

  [[nodiscard]] const RobotModel& model() const { return checker_.model(); }
  [[nodiscard]] const StateSpace& stateSpace() const { return steering_.space(); }
  [[nodiscard]] const Steering& steering() const { return steering_; }
  [[nodiscard]] const CollisionChecker& collisionChecker() const { return checker_; }
  /// config.initial_state, or the robot's default state.
  [[nodiscard]] const std::vector<double>& initialState() const { return initial_; }
  /// Number of states isMotionValid checks along the edge (besides `from`): enough that no point
  /// of any link moves more than collision_resolution between two checked states.
  [[nodiscard]] int motionCheckCount(const double* from, const double* to) const;

  // PlanningContext.
  [[nodiscard]] int dimension() const override { return stateSpace().dimension(); }
  void sampleUniform(Rng& rng, double* out) const override { stateSpace().sampleUniform(rng, out); }
  [[nodiscard]] double distance(const double* a, const double* b) const override {
    return stateSpace().distance(a, b);
  }
  [[nodiscard]] const std::vector<double>& distanceWeights() const override { return stateSpace().weights(); }
  [[nodiscard]] const std::vector<bool>& wrapsAround() const override { return stateSpace().wraps(); }
  bool steer(const double* from, const double* toward, double max_step, double* out) const override {
    return steering_.steer(from, toward, max_step, out);
  }
  void interpolate(const double* from, const double* to, double t, double* out) const override {
    steering_.interpolate(from, to, t, out);
  }
  [[nodiscard]] bool isStateValid(const double* x) const override {
    return stateSpace().satisfiesBounds(x) && checker_.isCollisionFree(x);
  }
  [[nodiscard]] bool isMotionValid(const double* from, const double* to) const override;
  [[nodiscard]] Pose sensorPose(const double* x) const override { return model().sensorPose(x); }
  /// The time of the slowest joint: |d_i| / v_i per joint; a differential base takes
  /// max(L / v, |2 phi| / omega) on its arc plus |turn| / omega (v: the lower of the x and y
  /// velocity limits, omega: theta's).
  [[nodiscard]] double motionTime(const double* from, const double* to) const override;

 private:
  CollisionChecker checker_;
  Steering steering_;
  double resolution_;
  std::vector<double> initial_;
};

}  // namespace vantage::robot
