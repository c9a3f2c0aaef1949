#pragma once
/// @file
/// Checks a user-given robot state against the robot before anything uses it.

#include <string>
#include <vector>

#include "vantage/robot/robot_model.h"

namespace vantage::nbv {

/// Throws vantage::Error (prefixed with `what`, e.g. "robot.initial_state" or "--state") when
/// `state` has the wrong number of values (the message lists the joints) or a joint lies outside
/// its limits (continuous joints wrap and are never out of limits).
void checkStateAgainstLimits(const robot::RobotModel& robot, const std::vector<double>& state,
                             const std::string& what);

}  // namespace vantage::nbv
