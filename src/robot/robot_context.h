#pragma once
/// @file
/// PlanningContext for a URDF robot: the model, its state space, steering under the motion
/// constraints (a differential drive never moves sideways), collision checking and the joint
/// velocity limits.

#include <atomic>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/planning_context.h"
#include "vantage/core/scene_layout.h"
#include "vantage/map/dense_grid.h"
#include "vantage/robot/collision_checker.h"
#include "vantage/robot/robot_model.h"
#include "vantage/robot/state_space.h"
#include "vantage/robot/steering.h"

namespace vantage::robot {

/// Upper bounds on the speed of the robot's points along an edge, in metres per unit of the
/// edge's progress t (as interpolate() replays it). A differential-drive base first drives its
/// arc (t < arc_fraction) then turns in place: each part has its own bound; without a drive,
/// arc_fraction = 1 and `arc` holds for the whole edge.
struct MotionRate {
  double arc = 0.0;           ///< metres per unit t while t < arc_fraction
  double turn = 0.0;          ///< metres per unit t while t >= arc_fraction
  double arc_fraction = 1.0;  ///< in [0, 1]
  /// The larger of the two bounds (over the whole edge).
  [[nodiscard]] double max() const;
  /// The largest t' >= t (possibly > 1 or +inf) such that no point moves `distance` metres or
  /// more from progress t to t' under these bounds.
  [[nodiscard]] double advance(double t, double distance) const;
};

class RobotPlanningContext final : public PlanningContext {
 public:
  /// known_obstacles: boxes such as tableBox(scene); floor: a floor plane at z = 0; weights: one
  /// distance weight per state coordinate (empty: 1 for every metre and radian). Uses
  /// config.collision_check, collision_resolution, collision_tolerance and collision_margin;
  /// config.initial_state (if not empty) must have model.dof() values. Throws vantage::Error on
  /// bad values.
  RobotPlanningContext(RobotModel model, const RobotConfig& config, std::vector<Aabb> known_obstacles,
                       bool floor, std::vector<double> weights = {});

  /// Rebuilds the obstacles from the partial model: occupied cells and unknown cells inside W_box.
  void setMap(const map::DenseGrid& grid) { checker_.setMap(grid); }
  void clearMap() { checker_.clearMap(); }
  /// The environment map's obstacle cells (CollisionChecker::setEnvironment).
  void setEnvironment(const Vec3& origin, double resolution, int nx, int ny, int nz, const std::uint8_t* obstacle) {
    checker_.setEnvironment(origin, resolution, nx, ny, nz, obstacle);
  }
  void clearEnvironment() { checker_.clearEnvironment(); }
  /// Adds a collision object (CollisionChecker::addObject); resets the rejection counts.
  void addObject(CollisionObject object) {
    checker_.addObject(std::move(object));
    rejected_ = RejectionCounts(checker_.numCauses());
  }
  /// Removes every collision object; resets the rejection counts.
  void clearObjects() {
    checker_.clearObjects();
    rejected_ = RejectionCounts(checker_.numCauses());
  }

  [[nodiscard]] const RobotModel& model() const { return checker_.model(); }
  [[nodiscard]] const StateSpace& stateSpace() const { return steering_.space(); }
  [[nodiscard]] const Steering& steering() const { return steering_; }
  [[nodiscard]] const CollisionChecker& collisionChecker() const { return checker_; }
  /// config.initial_state, or the robot's default state.
  [[nodiscard]] const std::vector<double>& initialState() const { return initial_; }
  /// Speed bounds of the robot's points along the edge from -> to: per moving joint its rate
  /// |d_i| (per unit t) times CollisionChecker::jointReach(); a differential base adds, on its
  /// arc, its speed L / arc_fraction plus its turn rate |2 phi| / arc_fraction times theta's
  /// reach, and in the turn in place |turn| / (1 - arc_fraction) times theta's reach.
  [[nodiscard]] MotionRate motionRate(const double* from, const double* to) const;
  /// Per self body pair of the collision checker (numSelfBodyPairs() values), an upper bound, metres
  /// per unit t, on how fast the gaps between its spheres change along the edge: joint rates as in
  /// motionRate() summed over the joints between the two bodies (a differential base, if among
  /// them, at the larger of its arc and turn rates).
  void selfPairRates(const double* from, const double* to, double* out) const;
  /// Number of states the "discrete" check tests along the edge (besides `from`): enough that no
  /// point of any link moves more than collision_resolution between two checked states.
  [[nodiscard]] int motionCheckCount(const double* from, const double* to) const;
  /// True when edges are checked by conservative advancement (collision_check "continuous").
  [[nodiscard]] bool continuousChecking() const { return continuous_; }
  /// "continuous" only: the number of clearance evaluations of the last isMotionValid() call on
  /// this thread (for benchmarks).
  [[nodiscard]] static int lastClearanceEvaluations();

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
  /// Within the limits and clearance(x) > collision_tolerance: the rule isMotionValid() applies
  /// along an edge, so every valid state starts short valid edges unless an obstacle or a limit is
  /// within the tolerance.
  [[nodiscard]] bool isStateValid(const double* x) const override;
  /// "continuous": conservative advancement from t = 0 (`from` assumed valid): at the state x(t),
  /// the world clearance c and the self gaps g (CollisionChecker::stepBound); c <= tolerance or
  /// g / 2 <= tolerance (i.e. clearance(x(t)) <= collision_tolerance) rejects the edge; else t =
  /// the smaller of the progress at which a point could first have moved c
  /// (motionRate().advance(t, c)) and t + g / (rate of the joints between the pair's links,
  /// CollisionChecker::selfPairRates; for a differential base the larger of its two parts'
  /// rates), over the moving self pairs; after t >= 1 `to` must
  /// be within the limits and have clearance > collision_tolerance too (so every state an
  /// accepted edge reaches can start edges of its own). "discrete": isStateValid at every state
  /// k / motionCheckCount() and at `to`.
  [[nodiscard]] bool isMotionValid(const double* from, const double* to) const override;
  [[nodiscard]] Pose sensorPose(const double* x) const override { return model().sensorPose(x); }
  /// The sum of edgePhases()' durations (MotionRamp::duration()). Without acceleration limits
  /// and without a differential drive: the time of the slowest joint, max |d_i| / v_i.
  [[nodiscard]] double motionTime(const double* from, const double* to) const override;
  /// One phase for the whole edge; a differential base makes two where it both drives its arc and
  /// turns in place (the robot stops between them). Per phase, every coordinate that moves D
  /// (metres or radians) within it gives cruise_time >= D / v and acceleration <= a / D, the
  /// base's arc counting as its length L (v, a: the lower of the x and y limits) and its turn
  /// |2 phi| (theta's), the turn in place as |turn| (theta's). Acceleration limits: accelerations().
  int edgePhases(const double* from, const double* to, EdgePhase* out) const override;
  void edgeDerivatives(const double* from, const double* to, double t, double* d1, double* d2) const override {
    steering_.derivatives(from, to, t, d1, d2);
  }
  /// The joint names.
  [[nodiscard]] std::vector<std::string> coordinateNames() const override;
  /// Per coordinate its acceleration limit (rad/s^2 or m/s^2; 0: none): robot.max_acceleration
  /// where it is > 0, else the URDF's `<limit acceleration>`, else none.
  [[nodiscard]] const std::vector<double>& accelerations() const { return acceleration_; }
  /// The causes CollisionChecker::causeName names (the floor, the table, the map, the joint limits,
  /// a pair of links).
  [[nodiscard]] std::vector<std::pair<std::string, long long>> rejections() const override;
  void resetRejections() const override;

 private:
  /// Counts per cause id, atomic (edges are checked from several threads); copies start at zero.
  struct RejectionCounts {
    std::unique_ptr<std::atomic<long long>[]> counts;
    int size = 0;
    RejectionCounts() = default;
    explicit RejectionCounts(int n);
    RejectionCounts(const RejectionCounts& other) : RejectionCounts(other.size) {}
    RejectionCounts& operator=(const RejectionCounts& other);
    RejectionCounts(RejectionCounts&&) noexcept = default;
    RejectionCounts& operator=(RejectionCounts&&) noexcept = default;
    void add(int cause) const {
      if (cause >= 0 && cause < size) counts[cause].fetch_add(1, std::memory_order_relaxed);
    }
  };
  CollisionChecker checker_;
  Steering steering_;
  double resolution_;
  double tolerance_;
  bool continuous_;
  std::vector<double> initial_;
  std::vector<double> acceleration_;
  RejectionCounts rejected_;
};

}  // namespace vantage::robot
