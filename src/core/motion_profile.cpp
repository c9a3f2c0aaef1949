#include "vantage/core/motion_profile.h"

#include <algorithm>
#include <cmath>

namespace vantage {

namespace {
bool limited(const MotionRamp& r) { return std::isfinite(r.acceleration) && r.cruise_time > 0.0; }
bool triangle(const MotionRamp& r) { return r.acceleration * r.cruise_time * r.cruise_time < 1.0; }
}  // namespace

double MotionRamp::duration() const {
  if (!limited(*this)) return cruise_time;
  if (triangle(*this)) return 2.0 / std::sqrt(acceleration);
  return cruise_time + 1.0 / (cruise_time * acceleration);
}

double MotionRamp::rampTime() const {
  if (!limited(*this)) return 0.0;
  if (triangle(*this)) return 1.0 / std::sqrt(acceleration);
  return 1.0 / (cruise_time * acceleration);
}

double MotionRamp::peakRate() const {
  if (cruise_time <= 0.0) return 0.0;
  if (!limited(*this)) return 1.0 / cruise_time;
  return acceleration * rampTime();
}

void MotionRamp::at(double time, double& u, double& rate, double& acceleration_out) const {
  const double total = duration();
  acceleration_out = 0.0;
  if (total <= 0.0 || time <= 0.0) {
    u = total <= 0.0 && time > 0.0 ? 1.0 : 0.0;
    rate = 0.0;
    if (total > 0.0 && limited(*this)) acceleration_out = acceleration;  // the ramp starting here
    return;
  }
  if (time >= total) {
    u = 1.0;
    rate = 0.0;
    return;
  }
  if (!limited(*this)) {
    u = time / total;
    rate = 1.0 / cruise_time;
    return;
  }
  const double ramp = rampTime();
  const double peak = peakRate();
  if (time < ramp) {
    u = 0.5 * acceleration * time * time;
    rate = acceleration * time;
    acceleration_out = acceleration;
  } else if (time < total - ramp) {
    u = 0.5 * peak * ramp + peak * (time - ramp);
    rate = peak;
  } else {
    const double left = total - time;
    u = 1.0 - 0.5 * acceleration * left * left;
    rate = acceleration * left;
    acceleration_out = -acceleration;
  }
  u = std::clamp(u, 0.0, 1.0);
}

}  // namespace vantage
