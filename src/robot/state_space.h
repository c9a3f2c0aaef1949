#pragma once
/// @file
/// The box-bounded state space of a robot: bounds from the joint limits, wrap-around for
/// continuous joints, the weighted distance sqrt(sum_i (w_i d_i)^2) (d_i wrapped to [-pi, pi)
/// on continuous joints), straight interpolation and seeded uniform sampling.

#include <vector>

#include "vantage/core/rng.h"
#include "vantage/robot/robot_model.h"

namespace vantage::robot {

class StateSpace {
 public:
  StateSpace() = default;
  /// lower/upper: bounds per coordinate; wraps: continuous coordinates (bounds [-pi, pi));
  /// weights: w_i > 0 (1 per metre or radian by default). Throws vantage::Error on mismatched
  /// sizes, empty or inverted bounds, or non-positive weights.
  StateSpace(std::vector<double> lower, std::vector<double> upper, std::vector<bool> wraps,
             std::vector<double> weights);
  /// Bounds and wrap-around from the robot's joints; weights empty: 1 for every coordinate.
  static StateSpace fromModel(const RobotModel& model, std::vector<double> weights = {});

  [[nodiscard]] int dimension() const { return static_cast<int>(lower_.size()); }
  [[nodiscard]] const std::vector<double>& lower() const { return lower_; }
  [[nodiscard]] const std::vector<double>& upper() const { return upper_; }
  [[nodiscard]] const std::vector<bool>& wraps() const { return wraps_; }
  [[nodiscard]] const std::vector<double>& weights() const { return weights_; }

  /// b_i - a_i, wrapped to [-pi, pi) on continuous coordinates.
  [[nodiscard]] double difference(int i, double a, double b) const;
  /// sqrt(sum_i (w_i d_i)^2).
  [[nodiscard]] double distance(const double* a, const double* b) const;
  /// Per coordinate a_i + t d_i (wrapped back into [-pi, pi) on continuous coordinates).
  void interpolate(const double* a, const double* b, double t, double* out) const;
  /// Uniform within the bounds.
  void sampleUniform(Rng& rng, double* out) const;
  /// Within the bounds (continuous coordinates: any finite value).
  [[nodiscard]] bool satisfiesBounds(const double* x) const;
  /// Clamps into the bounds and wraps continuous coordinates into [-pi, pi).
  void enforceBounds(double* x) const;

 private:
  std::vector<double> lower_, upper_, weights_;
  std::vector<bool> wraps_;
};

}  // namespace vantage::robot
