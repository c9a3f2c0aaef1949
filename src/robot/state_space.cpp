#include "vantage/robot/state_space.h"

#include <algorithm>
#include <cmath>

#include "vantage/core/error.h"

namespace vantage::robot {

StateSpace::StateSpace(std::vector<double> lower, std::vector<double> upper, std::vector<bool> wraps,
                       std::vector<double> weights)
    : lower_(std::move(lower)),
      upper_(std::move(upper)),
      weights_(std::move(weights)),
      wraps_(std::move(wraps)) {
  const std::size_t n = lower_.size();
  if (n == 0 || upper_.size() != n || wraps_.size() != n || weights_.size() != n) {
    throw Error("StateSpace: lower, upper, wraps and weights need one entry per coordinate (got " +
                std::to_string(lower_.size()) + ", " + std::to_string(upper_.size()) + ", " +
                std::to_string(wraps_.size()) + ", " + std::to_string(weights_.size()) + ")");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!(upper_[i] > lower_[i])) {
      throw Error("StateSpace: coordinate " + std::to_string(i) + " has bounds [" +
                  std::to_string(lower_[i]) + ", " + std::to_string(upper_[i]) +
                  "]; upper must exceed lower");
    }
    if (!(weights_[i] > 0.0) || !std::isfinite(weights_[i])) {
      throw Error("StateSpace: weight " + std::to_string(i) + " is " + std::to_string(weights_[i]) +
                  "; weights must be positive");
    }
  }
}

StateSpace StateSpace::fromModel(const RobotModel& model, std::vector<double> weights) {
  std::vector<double> lower, upper;
  std::vector<bool> wraps;
  for (const Joint& j : model.joints()) {
    lower.push_back(j.lower);
    upper.push_back(j.upper);
    wraps.push_back(j.wraps());
  }
  if (weights.empty()) weights.assign(lower.size(), 1.0);
  if (weights.size() != lower.size()) {
    throw Error("state space weights: " + std::to_string(weights.size()) + " values given; robot '" +
                model.name() + "' has " + std::to_string(lower.size()) + " moving joints");
  }
  return StateSpace(std::move(lower), std::move(upper), std::move(wraps), std::move(weights));
}

double StateSpace::difference(int i, double a, double b) const {
  const double d = b - a;
  return wraps_[i] ? wrapAngle(d) : d;
}

double StateSpace::distance(const double* a, const double* b) const {
  double s = 0.0;
  for (int i = 0; i < dimension(); ++i) {
    const double d = weights_[i] * difference(i, a[i], b[i]);
    s += d * d;
  }
  return std::sqrt(s);
}

void StateSpace::interpolate(const double* a, const double* b, double t, double* out) const {
  for (int i = 0; i < dimension(); ++i) {
    const double v = a[i] + t * difference(i, a[i], b[i]);
    out[i] = wraps_[i] ? wrapAngle(v) : v;
  }
}

void StateSpace::sampleUniform(Rng& rng, double* out) const {
  for (int i = 0; i < dimension(); ++i) out[i] = rng.uniform(lower_[i], upper_[i]);
}

bool StateSpace::satisfiesBounds(const double* x) const {
  for (int i = 0; i < dimension(); ++i) {
    if (!std::isfinite(x[i])) return false;
    if (!wraps_[i] && (x[i] < lower_[i] || x[i] > upper_[i])) return false;
  }
  return true;
}

void StateSpace::enforceBounds(double* x) const {
  for (int i = 0; i < dimension(); ++i)
    x[i] = wraps_[i] ? wrapAngle(x[i]) : std::clamp(x[i], lower_[i], upper_[i]);
}

}  // namespace vantage::robot
