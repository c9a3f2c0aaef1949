#include "vantage/metrics/view_rays.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "vantage/core/error.h"
#include "vantage/sensor/range_sensor.h"

namespace vantage::metrics {
namespace {}  // namespace

ViewRays::ViewRays(const SensorConfig& config, double max_spacing_voxels, int max_stride)
    : max_spacing_voxels_(max_spacing_voxels) {
  // The simulator's ray model (one for both): it validates the sensor section too.
  const sensor::RangeSensor sensor(config);
  if (!(max_spacing_voxels > 0.0)) {
    throw Error("ViewRays: max_spacing_voxels must be > 0, got " + std::to_string(max_spacing_voxels));
  }
  if (max_stride < 1) throw Error("ViewRays: max_stride must be >= 1, got " + std::to_string(max_stride));

  const int width = sensor.width(), height = sensor.height();
  // Neighbouring rays are farthest apart at the image centre: the tangent-plane pitch there.
  const double pitch_h = width > 1 ? 2.0 * sensor.tanHalfFovH() / (width - 1) : 0.0;
  const double pitch_v = height > 1 ? 2.0 * sensor.tanHalfFovV() / (height - 1) : 0.0;
  const int largest = std::min(max_stride, std::max(width, height));
  for (int s = 1; s <= largest; ++s) {
    RaySet set;
    set.stride = s;
    const std::vector<int> cols = sensor::strideIndices(width, s), rows = sensor::strideIndices(height, s);
    set.count = static_cast<int>(cols.size() * rows.size());
    set.dirs.reserve(3 * static_cast<std::size_t>(set.count));
    for (int row : rows) {
      for (int col : cols) {
        const Vec3f& d = sensor.direction(sensor.rayIndex(col, row));
        set.dirs.insert(set.dirs.end(), {d.x(), d.y(), d.z()});
      }
    }
    set.spacing_per_metre = s * std::max(pitch_h, pitch_v);
    set.cols = static_cast<int>(cols.size());
    set.rows = static_cast<int>(rows.size());
    for (int col : cols) set.tan_h.push_back(sensor.tangentOfColumn(col));
    for (int row : rows) set.tan_v.push_back(sensor.tangentOfRow(row));
    sets_.push_back(std::move(set));
  }
}

const RaySet& ViewRays::atStride(int stride) const {
  if (stride < 1 || stride > maxStride()) {
    throw Error("ViewRays::atStride: stride must be in [1, " + std::to_string(maxStride()) + "], got " +
                std::to_string(stride));
  }
  return sets_[static_cast<std::size_t>(stride - 1)];
}

const RaySet& ViewRays::adaptive(double distance, double resolution) const {
  const double allowed = max_spacing_voxels_ * resolution;
  std::size_t best = 0;
  if (distance > 0.0) {
    for (std::size_t i = 1; i < sets_.size(); ++i) {
      if (sets_[i].spacing_per_metre * distance <= allowed)
        best = i;
      else
        break;
    }
  }
  return sets_[best];
}

const RaySet& ViewRays::forView(const map::DenseGrid& grid, const Vec3& sensor_origin,
                                double max_range) const {
  return adaptive(std::min(farthestDistanceToBox(grid.bounds(), sensor_origin), max_range), grid.resolution);
}

PixelRect raysReaching(const RaySet& rays, const Pose& sensor_pose, const Aabb& box, double max_range) {
  PixelRect all{0, rays.cols, 0, rays.rows};
  if (distanceToBox(box, sensor_pose.translation()) >= max_range) return {};
  // Corners in the sensor frame; every ray point has x > 0 (directions have x > 0).
  const Eigen::Matrix3d rt = sensor_pose.linear().transpose();
  const Vec3 o = sensor_pose.translation();
  // Below this depth (metres) a corner's tangent is ill-conditioned: use the whole image.
  constexpr double kMinDepth = 1e-3;
  constexpr double kPad = 1e-6;  // tangent padding against rounding in the walk
  double a_lo = 1e300, a_hi = -1e300, b_lo = 1e300, b_hi = -1e300;
  int in_front = 0;
  for (int c = 0; c < 8; ++c) {
    const Vec3 w((c & 1) ? box.max.x() : box.min.x(), (c & 2) ? box.max.y() : box.min.y(),
                 (c & 4) ? box.max.z() : box.min.z());
    const Vec3 q = rt * (w - o);
    if (q.x() < kMinDepth) continue;
    ++in_front;
    const double a = q.y() / q.x(), b = q.z() / q.x();
    a_lo = std::min(a_lo, a);
    a_hi = std::max(a_hi, a);
    b_lo = std::min(b_lo, b);
    b_hi = std::max(b_hi, b);
  }
  if (in_front == 0) {
    // The whole box lies at depth < kMinDepth: behind the sensor, unless it straddles the plane.
    bool any_positive = false;
    for (int c = 0; c < 8; ++c) {
      const Vec3 w((c & 1) ? box.max.x() : box.min.x(), (c & 2) ? box.max.y() : box.min.y(),
                   (c & 4) ? box.max.z() : box.min.z());
      if ((rt * (w - o)).x() > 0.0) any_positive = true;
    }
    return any_positive ? all : PixelRect{};
  }
  if (in_front < 8) return all;
  a_lo -= kPad * (1.0 + std::abs(a_lo));
  a_hi += kPad * (1.0 + std::abs(a_hi));
  b_lo -= kPad * (1.0 + std::abs(b_lo));
  b_hi += kPad * (1.0 + std::abs(b_hi));
  PixelRect r;
  // tan_h and tan_v decrease with the index.
  r.col_begin = 0;
  while (r.col_begin < rays.cols && rays.tan_h[static_cast<std::size_t>(r.col_begin)] > a_hi) ++r.col_begin;
  r.col_end = rays.cols;
  while (r.col_end > r.col_begin && rays.tan_h[static_cast<std::size_t>(r.col_end - 1)] < a_lo) --r.col_end;
  r.row_begin = 0;
  while (r.row_begin < rays.rows && rays.tan_v[static_cast<std::size_t>(r.row_begin)] > b_hi) ++r.row_begin;
  r.row_end = rays.rows;
  while (r.row_end > r.row_begin && rays.tan_v[static_cast<std::size_t>(r.row_end - 1)] < b_lo) --r.row_end;
  if (r.empty()) return {};
  return r;
}

double farthestDistanceToBox(const Aabb& box, const Vec3& p) {
  return (p - box.min).cwiseAbs().cwiseMax((p - box.max).cwiseAbs()).norm();
}

double distanceToBox(const Aabb& box, const Vec3& p) {
  const Vec3 below = (box.min - p).cwiseMax(0.0);
  const Vec3 above = (p - box.max).cwiseMax(0.0);
  return (below + above).norm();
}

}  // namespace vantage::metrics
