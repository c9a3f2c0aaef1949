#pragma once
#include <filesystem>

#include "core/config.h"
#include "robot/robot_context.h"

namespace vantage::robot::test {

inline std::filesystem::path dataDir() {
  return std::filesystem::path(VANTAGE_SOURCE_DIR) / "data";
}

inline const RobotModel& mobileManipulator() {
  static const RobotModel model = loadRobot("mobile_manipulator", dataDir());
  return model;
}

/// The default scene's context: table box and floor, empty map.
inline RobotPlanningContext defaultContext(const RobotConfig& config = {}) {
  return RobotPlanningContext(mobileManipulator(), config, {tableBox(SceneConfig{})}, true);
}

}  // namespace vantage::robot::test
