#pragma once
/// @file
/// The timing rule of a robot's motion along a planned edge: a rest-to-rest ramp (trapezoid, or
/// triangle when the ramp cannot reach the cruise rate) of the edge's progress, shared by
/// PlanningContext::motionTime (which the time-aware utility and t_move read) and the trajectory
/// a plan carries (planning::Trajectory), so both give the same seconds.

#include <limits>

namespace vantage {

/// One rest-to-rest motion of a progress coordinate u from 0 to 1: at most the cruise rate
/// 1 / cruise_time (progress per second) and the acceleration `acceleration` (progress per s^2;
/// +infinity: no limit, the rate jumps to the cruise rate and back). Every coordinate moving
/// straight with u (a joint by D metres or radians, limits v and a) gives
/// cruise_time = max D / v and acceleration = min a / D over the coordinates, which is the
/// synchronized profile: each joint's velocity and acceleration stay within its limits at every
/// instant, and the slowest of them (in either limit) sets the pace.
struct MotionRamp {
  double cruise_time = 0.0;  ///< seconds at the velocity limits alone, >= 0
  double acceleration = std::numeric_limits<double>::infinity();  ///< progress per s^2, > 0

  /// Seconds from rest to rest: cruise_time + 1 / (cruise_time a) when a cruise_time^2 >= 1 (a
  /// trapezoid: d / v + v / a with d = 1, v = 1 / cruise_time), else 2 / sqrt(a) (a triangle:
  /// 2 sqrt(d / a)); exactly cruise_time without an acceleration limit or when cruise_time is 0.
  [[nodiscard]] double duration() const;
  /// Seconds of the acceleration phase (the deceleration phase lasts as long); 0 without a limit.
  [[nodiscard]] double rampTime() const;
  /// The largest progress rate reached, progress per second.
  [[nodiscard]] double peakRate() const;
  /// Progress u, its rate and its acceleration at `time` seconds after the start (clamped to
  /// [0, duration()]). At a corner of the profile the values are those of the phase that starts
  /// there (at 0 the acceleration is +a, at the end everything but u is 0). Without a limit the
  /// rate is the cruise rate inside (0, duration()) and 0 at both ends.
  void at(double time, double& u, double& rate, double& acceleration_out) const;
};

}  // namespace vantage
