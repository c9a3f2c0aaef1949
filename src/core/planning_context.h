#pragma once
/// @file
/// The abstract vocabulary between a robot and an NBVS planner (in the manner of OMPL's
/// SpaceInformation): what a planner may ask of the robot, and how it asks for vertex scores.
/// A state is a contiguous array of dimension() doubles. The robot module implements
/// PlanningContext for URDF robots; the planning tests implement it for toy robots; the
/// utility (recon) implements VertexEvaluator.

#include <cmath>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "vantage/core/motion_profile.h"
#include "vantage/core/rng.h"
#include "vantage/core/types.h"

namespace vantage {

/// A piece of an edge timed as one rest-to-rest ramp (MotionRamp) of its own progress u in [0, 1]:
/// the edge's progress t = t_begin + (t_end - t_begin) u, along which every coordinate moves
/// evenly (straight in joint space, or a differential drive's arc of constant curvature, or its
/// turn in place). The robot stops at every phase's end.
struct EdgePhase {
  double t_begin = 0.0;
  double t_end = 1.0;
  MotionRamp ramp;
};
/// The most phases an edge has (a differential drive's arc, then its turn in place).
inline constexpr int kMaxEdgePhases = 2;

/// Planners may call the const queries (distance, steer, interpolate, isStateValid,
/// isMotionValid, sensorPose, motionTime) from several threads at once (the ORT checks a batch of
/// extensions in parallel); implementations keep per-thread scratch. sampleUniform() is called
/// from the planner's thread only, in order.
class PlanningContext {
 public:
  virtual ~PlanningContext() = default;

  [[nodiscard]] virtual int dimension() const = 0;

  /// A state drawn uniformly within the state bounds (not necessarily valid).
  virtual void sampleUniform(Rng& rng, double* out) const = 0;

  /// Weighted distance: sqrt(sum_i (w_i d_i)^2), d_i = b_i - a_i, wrapped to [-pi, pi) where
  /// wrapsAround()[i]. Nearest-neighbour structures rely on exactly this form.
  [[nodiscard]] virtual double distance(const double* a, const double* b) const = 0;
  [[nodiscard]] virtual const std::vector<double>& distanceWeights() const = 0;
  [[nodiscard]] virtual const std::vector<bool>& wrapsAround() const = 0;

  /// NewState of the paper's Algorithm 3: from `from` toward `toward`, a step of at most
  /// `max_step` (weighted distance) that the robot can actually make (a differential drive never
  /// moves sideways). Writes the reached state to `out`; returns false when no motion is
  /// possible. Does not check collisions.
  virtual bool steer(const double* from, const double* toward, double max_step, double* out) const = 0;

  /// The state at fraction t in [0, 1] of the edge from -> to produced by steer() (replays the
  /// robot's motion, e.g. an arc of the differential drive).
  virtual void interpolate(const double* from, const double* to, double t, double* out) const = 0;

  /// Within limits and collision free.
  [[nodiscard]] virtual bool isStateValid(const double* x) const = 0;
  /// Every state along the edge from -> to (as interpolate() replays it) is valid, checked as
  /// the robot's collision settings say (continuously or at a resolution); `from` is assumed
  /// valid.
  [[nodiscard]] virtual bool isMotionValid(const double* from, const double* to) const = 0;

  /// Pose of the sensor frame in the world (looks along its +x axis).
  [[nodiscard]] virtual Pose sensorPose(const double* x) const = 0;

  /// Seconds to move along the edge from -> to under the joint velocity (and acceleration)
  /// limits: the sum of edgePhases()' MotionRamp::duration(), so that a plan's trajectory
  /// (planning::Trajectory) takes exactly these seconds.
  [[nodiscard]] virtual double motionTime(const double* from, const double* to) const = 0;

  /// How the edge from -> to is timed: writes at most kMaxEdgePhases phases, in order, covering
  /// t in [0, 1], and returns their number. By default one phase with cruise_time =
  /// motionTime() and no acceleration limit (a context whose motion is not straight in the
  /// progress, or that has acceleration limits, overrides it and motionTime() together).
  virtual int edgePhases(const double* from, const double* to, EdgePhase* out) const {
    out[0] = EdgePhase{0.0, 1.0, MotionRamp{motionTime(from, to)}};
    return 1;
  }
  /// The first and second derivatives of interpolate(from, to, t) with respect to t, per
  /// coordinate, within the phase that contains t (at a phase boundary, the phase that starts
  /// there). By default a straight edge: d1 = to - from (wrapped to [-pi, pi) where
  /// wrapsAround()), d2 = 0.
  virtual void edgeDerivatives(const double* from, const double* to, double t, double* d1, double* d2) const {
    (void)t;
    const std::vector<bool>& wraps = wrapsAround();
    for (int i = 0; i < dimension(); ++i) {
      double d = to[i] - from[i];
      if (i < static_cast<int>(wraps.size()) && wraps[i]) d = std::remainder(d, 2.0 * 3.14159265358979323846);
      d1[i] = d;
      d2[i] = 0.0;
    }
  }
  /// A name per state coordinate (a robot's joint names); by default "q0", "q1", ...
  [[nodiscard]] virtual std::vector<std::string> coordinateNames() const {
    std::vector<std::string> names;
    for (int i = 0; i < dimension(); ++i) names.push_back("q" + std::to_string(i));
    return names;
  }

  /// What rejected states and edges (isStateValid, isMotionValid returning false) since the last
  /// resetRejections(), as (cause in words, count), most frequent first; empty when the context
  /// does not tell. Counts do not depend on the thread count.
  [[nodiscard]] virtual std::vector<std::pair<std::string, long long>> rejections() const { return {}; }
  virtual void resetRejections() const {}
};

/// One vertex to score: its state, the sensor pose there, and the length and motion time of its
/// tree path from the root (weighted distance and seconds, for the distance factor d(x)).
struct VertexQuery {
  const double* state = nullptr;
  Pose sensor_pose = Pose::Identity();
  double path_length = 0.0;
  double motion_time = 0.0;  ///< seconds along the path (PlanningContext::motionTime summed)
};

/// Scores vertices with the utility g(x) (paper, equation 1). Scores must not depend on the
/// order or grouping of the queries, so planners may batch them and evaluate in parallel.
/// Planners may call evaluate() and screen() from a thread other than their caller's while they
/// go on growing the tree (calls to one evaluator never overlap each other).
class VertexEvaluator {
 public:
  virtual ~VertexEvaluator() = default;
  /// Writes one score per query into `scores` (same size).
  virtual void evaluate(std::span<const VertexQuery> queries, std::span<double> scores) const = 0;

  /// Whether screen() is a cheaper estimate than evaluate() (then a planner may score every
  /// vertex with screen() and evaluate() only the most promising).
  [[nodiscard]] virtual bool screens() const { return false; }
  /// Cheap estimates of the scores, same contract as evaluate() (independent of order and
  /// grouping). Planners use them only to choose which vertices to evaluate(); the best they
  /// return always carries an evaluate() score. By default the scores themselves.
  virtual void screen(std::span<const VertexQuery> queries, std::span<double> estimates) const {
    evaluate(queries, estimates);
  }
  /// Whether scores depend on VertexQuery::path_length or motion_time (a planner that shortens
  /// tree paths after scoring, e.g. by rewiring, then scores those vertices again). By default
  /// true, the safe answer.
  [[nodiscard]] virtual bool dependsOnPath() const { return true; }
};

}  // namespace vantage
