#include "vantage/robot/steering.h"

#include <algorithm>
#include <cmath>

namespace vantage::robot {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kHalfPi = kPi / 2;
}  // namespace

Steering::Steering(StateSpace space, DifferentialDrive drive) : space_(std::move(space)), drive_(drive) {}

BaseMotion Steering::baseMotion(const double* from, const double* to) const {
  BaseMotion bm;
  if (!drive_.enabled()) return bm;
  const double x0 = from[drive_.x], y0 = from[drive_.y], th0 = from[drive_.theta];
  const double cx = to[drive_.x] - x0, cy = to[drive_.y] - y0;
  bm.chord = std::hypot(cx, cy);
  if (bm.chord > 1e-12) {
    const double hx = std::cos(th0), hy = std::sin(th0);
    bm.direction = (cx * hx + cy * hy >= 0.0) ? 1.0 : -1.0;
    bm.alpha0 = bm.direction > 0 ? th0 : th0 + kPi;
    bm.phi = std::clamp(wrapAngle(std::atan2(cy, cx) - bm.alpha0), -kHalfPi, kHalfPi);
    const double s = std::sin(bm.phi);
    bm.arc_length = std::abs(bm.phi) < 1e-9 ? bm.chord : bm.chord * bm.phi / s;
    bm.arc_turn = 2.0 * bm.phi;
  } else {
    bm.alpha0 = th0;
  }
  bm.turn = wrapAngle(to[drive_.theta] - (th0 + bm.arc_turn));
  const double w_xy = space_.weights()[drive_.x];
  const double w_th = space_.weights()[drive_.theta];
  const double a = w_xy * bm.arc_length + w_th * std::abs(bm.arc_turn);
  const double b = w_th * std::abs(bm.turn);
  bm.arc_fraction = (a + b) > 0.0 ? a / (a + b) : 1.0;
  return bm;
}

void Steering::interpolateWith(const BaseMotion& bm, const double* from, const double* to, double t,
                               double* out) const {
  const int n = space_.dimension();
  if (t <= 0.0) {
    std::copy(from, from + n, out);
    return;
  }
  if (t >= 1.0) {
    std::copy(to, to + n, out);
    return;
  }
  space_.interpolate(from, to, t, out);
  if (!drive_.enabled()) return;
  const double x0 = from[drive_.x], y0 = from[drive_.y], th0 = from[drive_.theta];
  const double ts = bm.arc_fraction;
  if (t < ts) {
    const double tau = t / ts;
    const double ratio = std::abs(bm.phi) < 1e-9 ? tau : std::sin(bm.phi * tau) / std::sin(bm.phi);
    const double a = bm.alpha0 + bm.phi * tau;  // the chord of an arc is parallel to its mid tangent
    out[drive_.x] = x0 + bm.chord * ratio * std::cos(a);
    out[drive_.y] = y0 + bm.chord * ratio * std::sin(a);
    out[drive_.theta] = wrapAngle(th0 + bm.arc_turn * tau);
  } else {
    const double u = ts < 1.0 ? (t - ts) / (1.0 - ts) : 1.0;
    out[drive_.x] = to[drive_.x];
    out[drive_.y] = to[drive_.y];
    out[drive_.theta] = wrapAngle(th0 + bm.arc_turn + bm.turn * u);
  }
}

void Steering::derivatives(const double* from, const double* to, double t, double* d1, double* d2) const {
  const int n = space_.dimension();
  for (int i = 0; i < n; ++i) {
    d1[i] = space_.difference(i, from[i], to[i]);
    d2[i] = 0.0;
  }
  if (!drive_.enabled()) return;
  const BaseMotion bm = baseMotion(from, to);
  const double ts = bm.arc_fraction;
  d1[drive_.x] = d1[drive_.y] = d1[drive_.theta] = 0.0;
  if (t < ts) {
    // x(t) = x0 + chord sin(phi tau) / sin(phi) cos(alpha0 + phi tau), tau = t / ts: the point
    // moves at arc_length per unit tau along alpha0 + 2 phi tau.
    const double tau = t / ts;
    const double heading = bm.alpha0 + 2.0 * bm.phi * tau;
    const double speed = bm.arc_length / ts, turn_rate = 2.0 * bm.phi / ts;
    d1[drive_.x] = speed * std::cos(heading);
    d1[drive_.y] = speed * std::sin(heading);
    d1[drive_.theta] = bm.arc_turn / ts;
    d2[drive_.x] = -speed * turn_rate * std::sin(heading);
    d2[drive_.y] = speed * turn_rate * std::cos(heading);
  } else if (ts < 1.0) {
    d1[drive_.theta] = bm.turn / (1.0 - ts);
  }
}

void Steering::interpolate(const double* from, const double* to, double t, double* out) const {
  interpolateWith(baseMotion(from, to), from, to, t, out);
}

bool Steering::steer(const double* from, const double* toward, double max_step, double* out) const {
  const int n = space_.dimension();
  if (!(max_step > 0.0)) return false;
  std::copy(toward, toward + n, out);
  space_.enforceBounds(out);
  const double full = space_.distance(from, out);
  if (full < 1e-12) return false;
  if (full <= max_step) return true;
  // Target state of the whole edge, kept aside; `out` is the trial state.
  thread_local std::vector<double> target;
  target.assign(out, out + n);
  const BaseMotion bm = baseMotion(from, target.data());
  // Largest progress s found whose state is within max_step (the distance need not be monotone
  // in s on an arc, so keep the invariant d(lo) <= max_step).
  double lo = 0.0, hi = 1.0;
  const double guess = max_step / full;
  interpolateWith(bm, from, target.data(), guess, out);
  if (space_.distance(from, out) <= max_step) {
    lo = guess;
  } else {
    hi = guess;
  }
  for (int it = 0; it < 40 && hi - lo > 1e-9; ++it) {
    const double mid = 0.5 * (lo + hi);
    interpolateWith(bm, from, target.data(), mid, out);
    if (space_.distance(from, out) <= max_step) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  if (lo <= 0.0) return false;
  interpolateWith(bm, from, target.data(), lo, out);
  return space_.distance(from, out) > 1e-12;
}

}  // namespace vantage::robot
