// URDF robots (robot/robot_model.h).
#include "fuzz_common.h"
#include "vantage/core/error.h"
#include "vantage/robot/robot_model.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 1 << 16) return 0;
  try {
    const vantage::robot::RobotModel robot = vantage::robot::parseRobot(vantage::fuzz::text(data, size), "fuzz.urdf");
    std::vector<double> q(static_cast<std::size_t>(robot.dof()), 0.0);
    (void)robot.sensorPose(q.data());
  } catch (const vantage::Error&) {
  }
  return 0;
}
