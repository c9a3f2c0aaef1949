#pragma once
/// @file
/// A robot read from URDF: its moving joints (the state, in the order the URDF file declares
/// them), the kinematic tree of links with their collision geometry, the sensor frame and forward
/// kinematics over plain Eigen transforms. urdfdom is used inside robot_model.cpp only.
///
/// Vantage reads a few extra elements under `<robot>` (urdfdom ignores them; declare
/// `xmlns:vantage="https://vantage.invalid/urdf"` on `<robot>` to keep the file valid XML with
/// namespaces):
/// - `<vantage:differential_drive x="J" y="J" theta="J"/>`: the three named joints form a
///   differential-drive base. Requirements: J_x is prismatic along its +x axis and its parent
///   link is the root; J_y is prismatic along +y and the child link of J_x is its parent; J_theta
///   is continuous (or revolute) about +z and the child link of J_y is its parent; all three
///   origins are the identity. The state (x, y, theta) is then the planar pose of the base in the
///   world, and steering moves it only as a differential drive can (no sideways motion).
/// - `<vantage:sensor link="NAME"/>`: the sensor link (default `sensor`). The sensor frame looks
///   along its +x axis, y left, z up.
/// - `<vantage:initial_state values="q1 q2 ..."/>`: the robot's default initial state (one value
///   per moving joint, in state order). Without it: every joint at 0, clamped into its limits.

#include <filesystem>
#include <string>
#include <vector>

#include "vantage/core/types.h"

namespace vantage::robot {

enum class JointType {
  kRevolute,    ///< rotation about the axis within [lower, upper], radians
  kContinuous,  ///< rotation about the axis, wraps around; state range [-pi, pi)
  kPrismatic,   ///< translation along the axis within [lower, upper], metres
};

/// One moving joint: one coordinate of the state.
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  Vec3 axis = Vec3::UnitX();  ///< unit axis in the joint (= child link) frame
  double lower = 0.0;         ///< radians or metres (continuous: -pi)
  double upper = 0.0;         ///< radians or metres (continuous: +pi)
  double max_velocity = 1.0;  ///< rad/s or m/s (URDF `<limit velocity>`)
  [[nodiscard]] bool wraps() const { return type == JointType::kContinuous; }
};

enum class ShapeType { kSphere, kBox, kCylinder };

/// Collision geometry of a link (URDF `<collision>`), in the link frame.
struct CollisionShape {
  ShapeType type = ShapeType::kSphere;
  Pose origin = Pose::Identity();  ///< shape frame in the link frame
  Vec3 size = Vec3::Zero();        ///< box: full edge lengths, metres
  double radius = 0.0;             ///< sphere, cylinder: metres
  double length = 0.0;             ///< cylinder: along the shape's z axis, metres
};

/// A link of the kinematic tree. links() lists parents before children; links()[0] is the root,
/// whose frame is the world frame.
struct Link {
  std::string name;
  int parent = -1;                 ///< index into links(); -1 for the root
  Pose origin = Pose::Identity();  ///< joint frame in the parent link frame (URDF joint `<origin>`)
  int joint = -1;                  ///< state index of the moving joint to the parent; -1: fixed or root
  std::vector<CollisionShape> collision;
};

/// State indices of a differential-drive base (see the file comment); -1 when there is none.
struct DifferentialDrive {
  int x = -1;
  int y = -1;
  int theta = -1;
  [[nodiscard]] bool enabled() const { return x >= 0; }
};

class RobotModel {
 public:
  [[nodiscard]] const std::string& name() const { return name_; }
  /// The file (or source name) the robot was read from.
  [[nodiscard]] const std::string& source() const { return source_; }
  /// Number of moving joints = state dimension.
  [[nodiscard]] int dof() const { return static_cast<int>(joints_.size()); }
  /// Moving joints in state order (the order of the URDF file's non-fixed `<joint>` elements).
  [[nodiscard]] const std::vector<Joint>& joints() const { return joints_; }
  [[nodiscard]] const std::vector<Link>& links() const { return links_; }
  [[nodiscard]] int numLinks() const { return static_cast<int>(links_.size()); }
  /// Index of the link named `name` in links(), or -1.
  [[nodiscard]] int linkIndex(const std::string& name) const;
  [[nodiscard]] int sensorLink() const { return sensor_link_; }
  [[nodiscard]] const DifferentialDrive& differentialDrive() const { return drive_; }
  /// Default initial state (dof() values).
  [[nodiscard]] const std::vector<double>& defaultState() const { return default_state_; }

  /// World poses of all links (out has numLinks() entries) for joint vector q (dof() values).
  /// No allocation; safe to call from several threads.
  void linkPoses(const double* q, Pose* out) const;
  /// World pose of link `link` (walks its chain only).
  [[nodiscard]] Pose linkPose(int link, const double* q) const;
  /// World pose of the sensor frame (+x optical axis, y left, z up).
  [[nodiscard]] Pose sensorPose(const double* q) const { return linkPose(sensor_link_, q); }

  /// Transform of joint `joint` (state index) at value v: rotation about / translation along its axis.
  [[nodiscard]] Pose jointMotion(int joint, double v) const;

 private:
  friend RobotModel parseRobot(const std::string&, const std::string&);
  std::string name_;
  std::string source_;
  std::vector<Joint> joints_;
  std::vector<Link> links_;
  std::vector<std::vector<int>> chains_;  ///< per link: the links from the root's first child down to it
  /// Per link, the forward-kinematics step in plain form (filled by parseRobot).
  struct FkStep {
    Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< of the joint origin
    Vec3 translation = Vec3::Zero();                         ///< of the joint origin
    bool identity_origin = true;
    int kind = 0;  ///< 0 fixed, 1 rot x, 2 rot y, 3 rot z, 4 rot about axis, 5 prismatic
  };
  std::vector<FkStep> fk_;
  void step(int link, const double* q, const Pose& parent, Pose& out) const;
  void buildFk();
  int sensor_link_ = -1;
  DifferentialDrive drive_;
  std::vector<double> default_state_;
};

/// Parses URDF text. `source` names it in errors (e.g. the file path). Throws vantage::Error for
/// malformed XML or URDF, a missing sensor link, unsupported joints (floating, planar, mimic) and
/// bad vantage extension elements; the message names `source`.
RobotModel parseRobot(const std::string& urdf_xml, const std::string& source);

/// Loads a robot: "mobile_manipulator" and "free_flyer" resolve to data_dir/robots/NAME.urdf;
/// anything else is a URDF file path. Throws vantage::Error naming the file.
RobotModel loadRobot(const std::string& name_or_path, const std::filesystem::path& data_dir);

}  // namespace vantage::robot
