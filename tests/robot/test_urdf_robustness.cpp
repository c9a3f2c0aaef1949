// Untrusted URDF (issue 14): numbers must be finite, urdfdom's errors are errors, and the file's
// size, nesting and link count are bounded.
#include <gtest/gtest.h>

#include <string>

#include "vantage/core/error.h"
#include "vantage/robot/robot_model.h"

namespace vantage::robot {
namespace {

std::string robot(const std::string& collision_origin, const std::string& radius = "0.05",
                  const std::string& joint_origin = "0 0 1", const std::string& velocity = "2") {
  return R"(<robot name="r"><link name="root"/>
    <link name="sensor"><collision><origin xyz=")" + collision_origin + R"(" rpy="0 0 0"/>
      <geometry><sphere radius=")" + radius + R"("/></geometry></collision></link>
    <joint name="j" type="revolute"><parent link="root"/><child link="sensor"/>
      <origin xyz=")" + joint_origin + R"("/><axis xyz="0 0 1"/><limit lower="-1" upper="1" velocity=")" + velocity +
         R"(" effort="1"/></joint></robot>)";
}

std::string errorOf(const std::string& urdf) {
  try {
    (void)parseRobot(urdf, "r.urdf");
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(UrdfRobustness, ValidRobotParses) { EXPECT_EQ(parseRobot(robot("0 0 0"), "r.urdf").dof(), 1); }

TEST(UrdfRobustness, NonFiniteNumbersAreErrors) {
  for (const std::string& bad : {errorOf(robot("nan 0 0")), errorOf(robot("0 inf 0")), errorOf(robot("0 0 0", "nan")),
                                 errorOf(robot("0 0 0", "inf")), errorOf(robot("0 0 0", "0.05", "0 nan 1")),
                                 errorOf(robot("0 0 0", "0.05", "0 0 1", "inf"))}) {
    EXPECT_NE(bad.find("robot URDF 'r.urdf'"), std::string::npos) << bad;
  }
}

TEST(UrdfRobustness, InitialStateMustBeFinite) {
  std::string u = robot("0 0 0");
  u.insert(u.rfind("</robot>"), R"(<vantage:initial_state values="nan"/>)");
  EXPECT_NE(errorOf(u).find("initial_state"), std::string::npos) << errorOf(u);
}

TEST(UrdfRobustness, DeepNestingAndHugeFiles) {
  std::string deep = "<robot name=\"r\">";
  for (int i = 0; i < 100000; ++i) deep += "<a>";
  EXPECT_NE(errorOf(deep).find("nested"), std::string::npos);
  EXPECT_NE(errorOf(std::string(17 << 20, ' ')).find("MB"), std::string::npos);
  EXPECT_NE(errorOf(std::string("<robot>\0</robot>", 16)).find("NUL"), std::string::npos);
}

TEST(UrdfRobustness, TooManyLinks) {
  std::string u = "<robot name=\"r\"><link name=\"l0\"/>";
  for (int i = 1; i <= 1200; ++i)
    u += "<link name=\"l" + std::to_string(i) + "\"/><joint name=\"j" + std::to_string(i) + "\" type=\"fixed\"><parent link=\"l" +
         std::to_string(i - 1) + "\"/><child link=\"l" + std::to_string(i) + "\"/></joint>";
  u += "</robot>";
  EXPECT_NE(errorOf(u).find("links"), std::string::npos) << errorOf(u);
}

TEST(UrdfRobustness, NotARegularFile) { EXPECT_THROW((void)loadRobot("/dev/zero", "/nonexistent"), Error); }

}  // namespace
}  // namespace vantage::robot
