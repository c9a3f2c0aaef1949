#pragma once
/// @file
/// Depth images as point clouds: a 16-bit grayscale PNG (the format of ROS depth_image_proc,
/// OpenNI and RealSense recordings: one unsigned value per pixel, depth along the optical axis).

#include <filesystem>
#include <string>

#include "vantage/core/types.h"

namespace vantage {

/// Pinhole intrinsics of a depth image, pixels (OpenCV convention: pixel (u, v) is column u,
/// row v, counted from 0 at the top left; its centre lies at (u, v)).
struct DepthIntrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
};

/// Pixel (u, v) at depth d along the optical axis, in Vantage's sensor frame (+x the optical
/// axis, y left, z up): (d, -(u - cx) d / fx, -(v - cy) d / fy). The one rule that turns pixels
/// into points and rays (depth images, organized clouds' NaN pixels).
Vec3 pixelPoint(const DepthIntrinsics& intrinsics, double u, double v, double depth);
/// Throws vantage::Error prefixed with `what` unless fx, fy are finite and > 0 and cx, cy finite.
void checkIntrinsics(const DepthIntrinsics& intrinsics, const std::string& what);

/// The points of a 16-bit grayscale PNG depth image, in Vantage's sensor frame (+x the optical
/// axis, y left, z up; robot::RobotModel::sensorPose): pixel (u, v) with raw value r > 0 lies at
/// depth d = r * depth_scale metres along the optical axis, at x = d, y = -(u - cx) d / fx,
/// z = -(v - cy) d / fy. Pixels of value 0 (no measurement) give no point. Throws vantage::Error
/// naming the file when it is not a PNG, not 16-bit grayscale, or the intrinsics are not finite
/// and positive (fx, fy, depth_scale).
PointCloud readDepthPng(const std::filesystem::path& path, const DepthIntrinsics& intrinsics, double depth_scale);

}  // namespace vantage
