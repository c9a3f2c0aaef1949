#include "metrics/view_rays.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace vantage::metrics {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Sensor indices 0, s, 2s, ... and always the last one, so a subset spans the field of view.
std::vector<int> stridedIndices(int n, int s) {
  std::vector<int> out;
  for (int i = 0; i < n; i += s) out.push_back(i);
  if (out.back() != n - 1) out.push_back(n - 1);
  return out;
}

// Tangent-plane coordinate of index i of n across [-tan_half, tan_half], +tan_half at index 0.
double tangentAt(int i, int n, double tan_half) {
  if (n == 1) return 0.0;
  return tan_half * (1.0 - 2.0 * i / (n - 1));
}

}  // namespace

ViewRays::ViewRays(const SensorConfig& sensor, double max_spacing_voxels, int max_stride)
    : max_spacing_voxels_(max_spacing_voxels) {
  if (sensor.width < 1 || sensor.height < 1) {
    throw Error("ViewRays: sensor.width and sensor.height must be >= 1, got " + std::to_string(sensor.width) + " x " +
                std::to_string(sensor.height));
  }
  for (const auto& [key, fov] : {std::pair{"sensor.fov_h", sensor.fov_h}, std::pair{"sensor.fov_v", sensor.fov_v}}) {
    if (!(fov > 0.0 && fov < kPi)) {
      throw Error(std::string("ViewRays: ") + key + " must be in (0, pi) radians, got " + std::to_string(fov));
    }
  }
  if (!(max_spacing_voxels > 0.0)) {
    throw Error("ViewRays: max_spacing_voxels must be > 0, got " + std::to_string(max_spacing_voxels));
  }
  if (max_stride < 1) throw Error("ViewRays: max_stride must be >= 1, got " + std::to_string(max_stride));

  const double th = std::tan(0.5 * sensor.fov_h), tv = std::tan(0.5 * sensor.fov_v);
  // Neighbouring rays are farthest apart at the image centre: the tangent-plane pitch there.
  const double pitch_h = sensor.width > 1 ? 2.0 * th / (sensor.width - 1) : 0.0;
  const double pitch_v = sensor.height > 1 ? 2.0 * tv / (sensor.height - 1) : 0.0;
  const int largest = std::min(max_stride, std::max(sensor.width, sensor.height));
  for (int s = 1; s <= largest; ++s) {
    RaySet set;
    set.stride = s;
    const std::vector<int> cols = stridedIndices(sensor.width, s), rows = stridedIndices(sensor.height, s);
    set.count = static_cast<int>(cols.size() * rows.size());
    set.dirs.reserve(3 * static_cast<std::size_t>(set.count));
    for (int row : rows) {
      for (int col : cols) {
        const Vec3 d = Vec3(1.0, tangentAt(col, sensor.width, th), tangentAt(row, sensor.height, tv)).normalized();
        set.dirs.push_back(static_cast<float>(d.x()));
        set.dirs.push_back(static_cast<float>(d.y()));
        set.dirs.push_back(static_cast<float>(d.z()));
      }
    }
    set.spacing_per_metre = s * std::max(pitch_h, pitch_v);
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
      if (sets_[i].spacing_per_metre * distance <= allowed) best = i;
      else break;
    }
  }
  return sets_[best];
}

const RaySet& ViewRays::forView(const map::DenseGrid& grid, const Vec3& sensor_origin, double max_range) const {
  return adaptive(std::min(farthestDistanceToBox(grid.bounds(), sensor_origin), max_range), grid.resolution);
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
