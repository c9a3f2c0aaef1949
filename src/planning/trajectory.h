#pragma once
/// @file
/// A planned path timed for a robot controller, in the fields of trajectory_msgs/JointTrajectory:
/// per point the joint positions, velocities, accelerations and the time from the start.

#include <string>
#include <vector>

#include "vantage/core/planning_context.h"

namespace vantage::planning {

/// The path's edges timed by PlanningContext::edgePhases(): each phase a synchronized
/// rest-to-rest ramp (trapezoid or triangle of the edge's progress), so the robot stops at every
/// waypoint and every joint stays within its velocity and acceleration limits at every instant.
/// Points: every waypoint, and, where there is an acceleration limit, the ramp's corners (end of
/// the acceleration, start of the deceleration; the peak of a triangle), so that a controller
/// interpolating positions and velocities by cubic splines follows the profile exactly (position
/// is quadratic or linear in time between two corners). At a corner the accelerations are those of
/// the phase that starts there (the last point's are 0). A differential drive also stops between
/// its arc and its turn in place (a point there). Without an acceleration limit the velocities
/// change at once: the points are the waypoints (and the drive's stops) with zero velocities, and
/// a controller must interpolate positions linearly to keep within the velocity limits.
/// Positions are the states interpolate() reaches, continuous joints wrapped to [-pi, pi).
struct Trajectory {
  std::vector<std::string> joint_names;  ///< one per state coordinate (PlanningContext::coordinateNames)
  int dof = 0;                           ///< coordinates per point
  std::vector<double> positions;         ///< points x dof, row-major: radians or metres
  std::vector<double> velocities;        ///< points x dof: rad/s or m/s
  std::vector<double> accelerations;     ///< points x dof: rad/s^2 or m/s^2
  std::vector<double> time_from_start;   ///< seconds per point, non-decreasing; the last is the path's motion time
  std::vector<int> waypoint;             ///< per point: its index in the path, or -1 between waypoints

  [[nodiscard]] int size() const { return static_cast<int>(time_from_start.size()); }
  [[nodiscard]] double duration() const { return time_from_start.empty() ? 0.0 : time_from_start.back(); }
};

/// Times `path` (consecutive states are edges of `context`). The time of each waypoint is the sum
/// of PlanningContext::motionTime() over the edges before it, added in order, so the last equals
/// PlanResult::motion_time exactly. An empty path gives an empty trajectory (joint names set).
Trajectory timePath(const PlanningContext& context, const std::vector<std::vector<double>>& path);

}  // namespace vantage::planning
