#include "vantage/nbv/state_check.h"

#include "vantage/core/error.h"

namespace vantage::nbv {

void checkStateAgainstLimits(const robot::RobotModel& robot, const std::vector<double>& state,
                             const std::string& what) {
  const auto& joints = robot.joints();
  if (state.size() != joints.size()) {
    std::string names;
    for (const auto& j : joints) names += (names.empty() ? "" : ", ") + j.name;
    throw Error(what + ": got " + std::to_string(state.size()) + " values, the robot '" + robot.name() +
                "' has " + std::to_string(joints.size()) + " joints (" + names + ")");
  }
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].wraps()) continue;
    if (state[i] < joints[i].lower - 1e-9 || state[i] > joints[i].upper + 1e-9)
      throw Error(what + ": joint '" + joints[i].name + "' = " + std::to_string(state[i]) +
                  " is outside its limits [" + std::to_string(joints[i].lower) + ", " +
                  std::to_string(joints[i].upper) + "]");
  }
}

}  // namespace vantage::nbv
