#pragma once
/// @file
/// Basic geometric vocabulary shared by every module. Units: metres and radians.
/// Frames follow ROS REP-103: world z up; a sensor frame looks along its own +x axis.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <vector>

namespace vantage {

using Vec3 = Eigen::Vector3d;
using Vec3f = Eigen::Vector3f;
using Pose = Eigen::Isometry3d;

/// A point cloud in single precision (metres); the frame is named by whoever holds it.
using PointCloud = std::vector<Vec3f>;

/// Axis-aligned box [min, max] in metres.
struct Aabb {
  Vec3 min = Vec3::Zero();
  Vec3 max = Vec3::Zero();

  [[nodiscard]] Vec3 size() const { return max - min; }
  [[nodiscard]] Vec3 center() const { return 0.5 * (min + max); }
  [[nodiscard]] double volume() const {
    const Vec3 s = size();
    return s.x() * s.y() * s.z();
  }
  [[nodiscard]] bool contains(const Vec3& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
  [[nodiscard]] bool valid() const { return (max.array() > min.array()).all(); }
};

/// Pose from position and roll, pitch, yaw (extrinsic X, Y, Z = R = Rz(yaw) Ry(pitch) Rx(roll)).
/// With the sensor looking along its +x axis, yaw 0 looks along world +x and a positive pitch
/// looks down.
inline Pose poseFromXyzRpy(double x, double y, double z, double roll, double pitch, double yaw) {
  Pose pose = Pose::Identity();
  pose.linear() = (Eigen::AngleAxisd(yaw, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                   Eigen::AngleAxisd(roll, Vec3::UnitX()))
                      .toRotationMatrix();
  pose.translation() = Vec3(x, y, z);
  return pose;
}

/// Wraps an angle to [-pi, pi).
inline double wrapAngle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a < 0) a += 2.0 * kPi;
  return a - kPi;
}

}  // namespace vantage
