#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "vantage/core/error.h"
#include "vantage/robot/robot_model.h"
#include "test_util.h"

namespace vantage::robot {
namespace {

using test::dataDir;
using test::mobileManipulator;

Pose rotX(double a) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(a, Vec3::UnitX()).toRotationMatrix();
  return p;
}
Pose rotY(double a) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(a, Vec3::UnitY()).toRotationMatrix();
  return p;
}
Pose rotZ(double a) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
  return p;
}
Pose trans(double x, double y, double z) {
  Pose p = Pose::Identity();
  p.translation() = Vec3(x, y, z);
  return p;
}

void expectPoseNear(const Pose& a, const Pose& b, double tol = 1e-9) {
  EXPECT_LT((a.translation() - b.translation()).norm(), tol)
      << a.translation().transpose() << " vs " << b.translation().transpose();
  EXPECT_LT((a.linear() - b.linear()).norm(), tol);
}

// Link frames of the mobile manipulator straight from the SPEC's facts (modified DH, Craig).
std::vector<Pose> dhFrames(const std::vector<double>& q) {
  const double alpha[5] = {0, 1.57, 0, 0, -1.57};
  const double a[5] = {0, 0, 0.19, 0.139, 0};
  const double d[5] = {0, 0, 0, 0, 0.1473};
  Pose t = trans(q[0], q[1], 0) * rotZ(q[2]) * trans(0.23, 0, 0.775) * rotY(1.579);
  std::vector<Pose> frames;
  for (int i = 0; i < 5; ++i) {
    t = t * rotX(alpha[i]) * trans(a[i], 0, 0) * rotZ(q[3 + i]) * trans(0, 0, d[i]);
    frames.push_back(t);
  }
  return frames;
}

TEST(RobotModel, MobileManipulatorStructure) {
  const RobotModel& m = mobileManipulator();
  ASSERT_EQ(m.dof(), 8);
  const char* names[8] = {"base_x",     "base_y",     "base_theta", "arm_joint1",
                          "arm_joint2", "arm_joint3", "arm_joint4", "arm_joint5"};
  for (int i = 0; i < 8; ++i) EXPECT_EQ(m.joints()[i].name, names[i]);
  EXPECT_EQ(m.differentialDrive().x, 0);
  EXPECT_EQ(m.differentialDrive().y, 1);
  EXPECT_EQ(m.differentialDrive().theta, 2);
  EXPECT_TRUE(m.joints()[2].wraps());
  EXPECT_EQ(m.joints()[0].lower, -1.9);
  EXPECT_EQ(m.joints()[0].upper, 1.9);
  const double lo[5] = {-1.57, 0, -2.09, -3.32, -1.57}, hi[5] = {1.57, 2.09, 1.92, 0.44, 1.57};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(m.joints()[3 + i].lower, lo[i]);
    EXPECT_EQ(m.joints()[3 + i].upper, hi[i]);
    EXPECT_GT(m.joints()[3 + i].max_velocity, 0.0);
  }
  const std::vector<double> init = {-1.7, 0, 0, 0, 1.57, -1.57, 0, 0};
  EXPECT_EQ(m.defaultState(), init);
  EXPECT_EQ(m.links()[m.sensorLink()].name, "sensor");
}

TEST(RobotModel, ForwardKinematicsMatchesDhFacts) {
  const RobotModel& m = mobileManipulator();
  const std::vector<std::vector<double>> qs = {
      {0, 0, 0, 0, 0, 0, 0, 0},           {0, 0, 0, 0.5, 0, 0, 0, 0},      {0, 0, 0, 0, 1.0, 0, 0, 0},
      {0, 0, 0, 0, 0, 0, -1.2, 0},        {1.0, -0.5, 2.0, 0, 0, 0, 0, 0}, {-1.7, 0, 0, 0, 1.57, -1.57, 0, 0},
      {0.3, 0.2, -2.5, 1, 2, -1, -3, 1.2}};
  std::vector<Pose> poses(m.numLinks());
  for (const auto& q : qs) {
    m.linkPoses(q.data(), poses.data());
    const std::vector<Pose> dh = dhFrames(q);
    for (int i = 0; i < 5; ++i) {
      const int link = m.linkIndex("arm_link" + std::to_string(i + 1));
      ASSERT_GE(link, 0);
      // The URDF rounds sin/cos of 1.57 to 8 decimals in joint 5's origin.
      expectPoseNear(poses[link], dh[i], 1e-7);
      expectPoseNear(m.linkPose(link, q.data()), poses[link], 1e-12);
    }
    // Sensor: flange * (-0.030, 0.078, -0.135) * yaw pi * the optical-axis fix rpy (pi, -pi/2, 0).
    const Pose sensor = dh[4] * trans(-0.030, 0.078, -0.135) * rotZ(M_PI) * rotY(-M_PI / 2) * rotX(M_PI);
    expectPoseNear(m.sensorPose(q.data()), sensor, 1e-7);
  }
}

TEST(RobotModel, ForwardKinematicsClosedForms) {
  const RobotModel& m = mobileManipulator();
  std::vector<Pose> poses(m.numLinks());
  const int l4 = m.linkIndex("arm_link4"), l5 = m.linkIndex("arm_link5");
  const double p = 1.579;
  // All zeros: the arm (x of the mount frame) points along (cos p, 0, -sin p) from the mount; the
  // wrist (d5 = 0.1473) along the mount's z axis (sin p, 0, cos p).
  std::vector<double> q(8, 0.0);
  m.linkPoses(q.data(), poses.data());
  const Vec3 mount(0.23, 0, 0.775);
  const Vec3 f4 = mount + 0.329 * Vec3(std::cos(p), 0, -std::sin(p));
  EXPECT_LT((poses[l4].translation() - f4).norm(), 1e-9);
  EXPECT_LT((poses[l5].translation() - (f4 + 0.1473 * Vec3(std::sin(p), 0, std::cos(p)))).norm(), 1e-6);
  // Joint 1 alone rotates the arm about the mount's z axis: frame 4 moves to
  // mount + 0.329 (cos q1 x_m + sin q1 y_m).
  q[3] = 0.5;
  m.linkPoses(q.data(), poses.data());
  const Vec3 f4b =
      mount + 0.329 * (std::cos(0.5) * Vec3(std::cos(p), 0, -std::sin(p)) + std::sin(0.5) * Vec3::UnitY());
  EXPECT_LT((poses[l4].translation() - f4b).norm(), 1e-9);
  // The base pose (x, y, theta) carries everything: mount at (x, y) + Rz(theta) (0.23, 0, 0.775).
  q = {1.0, 2.0, M_PI / 2, 0, 0, 0, 0, 0};
  EXPECT_LT((m.linkPose(m.linkIndex("arm_link1"), q.data()).translation() - Vec3(1.0, 2.23, 0.775)).norm(),
            1e-9);
}

TEST(RobotModel, TinyTwoLinkUrdf) {
  const std::string urdf = R"(<robot name="tiny">
    <link name="root"/> <link name="a"/> <link name="b"/> <link name="sensor"/>
    <joint name="j1" type="revolute"><parent link="root"/><child link="a"/>
      <origin xyz="0 0 1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="2" effort="1"/></joint>
    <joint name="j2" type="prismatic"><parent link="a"/><child link="b"/>
      <origin xyz="1 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.5" velocity="0.1" effort="1"/></joint>
    <joint name="js" type="fixed"><parent link="b"/><child link="sensor"/>
      <origin xyz="0 0 0.1" rpy="0 0.5 0"/></joint>
  </robot>)";
  const RobotModel m = parseRobot(urdf, "tiny.urdf");
  ASSERT_EQ(m.dof(), 2);
  EXPECT_EQ(m.joints()[0].name, "j1");
  EXPECT_EQ(m.joints()[1].type, JointType::kPrismatic);
  EXPECT_EQ(m.joints()[1].max_velocity, 0.1);
  EXPECT_FALSE(m.differentialDrive().enabled());
  // Defaults: 0 clamped into the limits.
  EXPECT_EQ(m.defaultState(), (std::vector<double>{0.0, 0.0}));
  const double q[2] = {M_PI / 2, 0.25};
  // b: (0, 0, 1) + Rz(pi/2) (1.25, 0, 0) = (0, 1.25, 1); sensor 0.1 above, pitched 0.5 about the
  // rotated y axis: its x axis = Rz(pi/2) (cos 0.5, 0, -sin 0.5).
  const Pose s = m.sensorPose(q);
  EXPECT_LT((s.translation() - Vec3(0, 1.25, 1.1)).norm(), 1e-12);
  EXPECT_LT((s.linear().col(0) - Vec3(0, std::cos(0.5), -std::sin(0.5))).norm(), 1e-12);
  std::vector<Pose> poses(m.numLinks());
  m.linkPoses(q, poses.data());
  EXPECT_LT((poses[m.linkIndex("b")].translation() - Vec3(0, 1.25, 1)).norm(), 1e-12);
}

TEST(RobotModel, FreeFlyerIsAnXyzRpyPose) {
  const RobotModel m = loadRobot("free_flyer", dataDir());
  ASSERT_EQ(m.dof(), 6);
  const double q[6] = {0.3, -0.4, 1.1, 2.5, 0.4, -0.7};
  const Pose expected = poseFromXyzRpy(0.3, -0.4, 1.1, -0.7, 0.4, 2.5);
  expectPoseNear(m.sensorPose(q), expected, 1e-12);
}

void expectErrorMentions(const std::string& urdf, const std::string& needle) {
  try {
    (void)parseRobot(urdf, "bad_robot.urdf");
    ADD_FAILURE() << "no error for " << needle;
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("bad_robot.urdf"), std::string::npos) << msg;
    EXPECT_NE(msg.find(needle), std::string::npos) << msg;
  }
}

TEST(RobotModel, BadUrdfErrors) {
  expectErrorMentions("<robot name='x'><link name='a'>", "malformed XML");
  expectErrorMentions("<robot name='x'><link name='a'/></robot>", "no sensor link");
  expectErrorMentions(R"(<robot name="x"><link name="w"/><link name="sensor"/>
      <joint name="f" type="floating"><parent link="w"/><child link="sensor"/></joint></robot>)",
                      "joint 'f' is floating");
  expectErrorMentions(R"(<robot name="x"><link name="w"/><link name="sensor"/>
      <joint name="p" type="planar"><parent link="w"/><child link="sensor"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)",
                      "joint 'p' is planar");
  expectErrorMentions(R"(<robot name="x"><link name="w"/><link name="sensor"/>
      <joint name="c" type="continuous"><parent link="w"/><child link="sensor"/><limit velocity="-1" effort="1"/></joint></robot>)",
                      "joint 'c' has <limit velocity=\"-1\">");
  expectErrorMentions(R"(<robot name="x"><link name="w"/><link name="sensor"/>
      <joint name="c" type="prismatic"><parent link="w"/><child link="sensor"/><axis xyz="0 1 0"/>
      <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <vantage:differential_drive x="c" y="c" theta="c"/></robot>)",
                      "differential_drive");
  expectErrorMentions(R"(<robot name="x"><link name="w"/><link name="sensor"/>
      <joint name="r" type="revolute"><parent link="w"/><child link="sensor"/></joint></robot>)",
                      "invalid URDF: ");
  expectErrorMentions(R"(<robot name="x"><link name="sensor"/><vantage:initial_state values="1 2"/></robot>)",
                      "initial_state");
  try {
    (void)loadRobot("/nonexistent/robot.urdf", dataDir());
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
}

}  // namespace
}  // namespace vantage::robot
