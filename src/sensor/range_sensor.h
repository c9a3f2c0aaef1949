#pragma once
/// @file
/// The perspective range sensor model: a grid of unit ray directions sharing one origin, in the
/// sensor frame (looks along +x, y left, z up).

#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/types.h"

namespace vantage::sensor {

/// A perspective range sensor (SPEC section 3). Ray index = row * width + col; col 0 is the
/// leftmost ray (+y side), row 0 the top row (+z side). The grid spans the field of view edge to
/// edge: ray (col, row) points along normalize(1, tan(fov_h/2) (1 - 2 col/(width-1)),
/// tan(fov_v/2) (1 - 2 row/(height-1))); a single column (row) is centred.
/// Indices 0, stride, 2 stride, ... of an axis of n rays, and always the last (n - 1), so that the
/// subset spans the field of view. stride >= 1, n >= 1.
std::vector<int> strideIndices(int n, int stride);

class RangeSensor {
 public:
  /// Validates `config` (sizes >= 1, 0 < fov < pi, 0 <= min_range < max_range, sigma >= 0);
  /// throws vantage::Error naming the key, the value and the allowed range.
  explicit RangeSensor(const SensorConfig& config);

  [[nodiscard]] const SensorConfig& config() const { return config_; }
  [[nodiscard]] int width() const { return config_.width; }
  [[nodiscard]] int height() const { return config_.height; }
  [[nodiscard]] int rayCount() const { return config_.width * config_.height; }
  [[nodiscard]] int rayIndex(int col, int row) const { return row * config_.width + col; }
  [[nodiscard]] int colOf(int ray) const { return ray % config_.width; }
  [[nodiscard]] int rowOf(int ray) const { return ray / config_.width; }
  [[nodiscard]] double minRange() const { return config_.min_range; }  ///< metres
  [[nodiscard]] double maxRange() const { return config_.max_range; }  ///< metres

  /// Unit ray directions in the sensor frame, indexed by ray.
  [[nodiscard]] const std::vector<Vec3f>& directions() const { return directions_; }
  [[nodiscard]] const Vec3f& direction(int ray) const { return directions_[static_cast<std::size_t>(ray)]; }

  /// Largest angle between two 4-neighbour rays of the grid, radians (the spacing at the image
  /// centre: the grid is uniform in tan(angle)). 0 for a single ray.
  [[nodiscard]] double maxAngularSpacing() const { return max_spacing_; }
  /// Smallest angle between two 4-neighbour rays, radians (at the image border).
  [[nodiscard]] double minAngularSpacing() const { return min_spacing_; }
  /// Largest angle between horizontal (same row) neighbours, radians; 0 if width == 1.
  [[nodiscard]] double maxHorizontalSpacing() const { return max_spacing_h_; }
  /// Largest angle between vertical (same column) neighbours, radians; 0 if height == 1.
  [[nodiscard]] double maxVerticalSpacing() const { return max_spacing_v_; }
  /// Largest distance between neighbouring rays at the same range `range` (metres):
  /// 2 range sin(maxAngularSpacing() / 2), metres.
  [[nodiscard]] double maxFootprintSpacing(double range) const;

  /// Every `stride`-th column and row (always including the last column and row, so the
  /// subset spans the whole field of view), as ray indices in increasing order. stride >= 1.
  [[nodiscard]] std::vector<int> strideSubset(int stride) const;

  /// tan(fov_h / 2) and tan(fov_v / 2): the half extents of the image on the tangent plane x = 1.
  [[nodiscard]] double tanHalfFovH() const { return tan_half_h_; }
  [[nodiscard]] double tanHalfFovV() const { return tan_half_v_; }
  /// Tangent-plane coordinate of column `col` (y of the ray through x = 1): +tanHalfFovH() at
  /// column 0, -tanHalfFovH() at the last, 0 for a single column. Row likewise (z).
  [[nodiscard]] double tangentOfColumn(int col) const;
  [[nodiscard]] double tangentOfRow(int row) const;

 private:
  SensorConfig config_;
  std::vector<Vec3f> directions_;
  double tan_half_h_ = 0.0;
  double tan_half_v_ = 0.0;
  double max_spacing_ = 0.0;
  double min_spacing_ = 0.0;
  double max_spacing_h_ = 0.0;
  double max_spacing_v_ = 0.0;
};

}  // namespace vantage::sensor
