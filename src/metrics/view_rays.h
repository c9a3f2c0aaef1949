#pragma once
/// @file
/// The sensor's ray directions in its own frame (looks along +x, y left, z up), as full sets and
/// as strided subsets for distance-adapted evaluation of candidate views.

#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/types.h"
#include "vantage/map/dense_grid.h"

namespace vantage::metrics {

/// One set of sensor-frame unit ray directions, contiguous floats x0 y0 z0 x1 y1 z1 ...
struct RaySet {
  int stride = 1;            ///< every stride-th column and row of the sensor (plus the last ones)
  int count = 0;             ///< number of rays
  std::vector<float> dirs;   ///< 3 * count floats, unit vectors in the sensor frame
  /// Largest lateral distance between neighbouring rays of this set per metre of range
  /// (metres per metre), reached at the image centre.
  double spacing_per_metre = 0.0;
  /// The set is a cols x rows image, ray index = row * cols + col. tan_h[col] = y / x and
  /// tan_v[row] = z / x of the (unnormalised) sensor-frame direction, both decreasing with the
  /// index, so the rays that can reach a region seen under a tangent rectangle form a
  /// sub-rectangle of the image (used to skip rays that cannot enter the grid).
  int cols = 0, rows = 0;
  std::vector<double> tan_h, tan_v;
};

/// The ray sets of one sensor: the full set (stride 1) and subsets at strides 2, 3, ...
/// Ray (col, row) of a width x height sensor has direction
/// normalize(1, tan(fov_h/2) (1 - 2 col/(w-1)), tan(fov_v/2) (1 - 2 row/(h-1))), so the rays span
/// the field of view edge to edge (a single column or row looks straight ahead).
/// A strided subset keeps columns 0, s, 2s, ... and the last column (likewise rows), so it still
/// spans the whole field of view.
class ViewRays {
 public:
  /// `max_spacing_voxels`: the adaptive subset keeps neighbouring rays at most this many voxels
  /// apart at the nearest point of the grid. `max_stride`: largest stride precomputed.
  /// Throws vantage::Error on a sensor with no rays, a field of view outside (0, pi) or a
  /// non-positive spacing/stride.
  explicit ViewRays(const SensorConfig& sensor, double max_spacing_voxels = 0.75, int max_stride = 16);

  /// Every sensor ray.
  [[nodiscard]] const RaySet& full() const { return sets_.front(); }
  /// The subset at `stride` (1 .. maxStride()); throws vantage::Error otherwise.
  [[nodiscard]] const RaySet& atStride(int stride) const;
  [[nodiscard]] int maxStride() const { return static_cast<int>(sets_.size()); }
  [[nodiscard]] double maxSpacingVoxels() const { return max_spacing_voxels_; }

  /// The largest stride whose ray spacing at `distance` metres is at most
  /// maxSpacingVoxels() * `resolution` metres (stride 1 when distance <= 0).
  [[nodiscard]] const RaySet& adaptive(double distance, double resolution) const;
  /// adaptive() at the distance from `sensor_origin` to the FARTHEST point of the grid box,
  /// capped at `max_range` (the tracing range): the spacing bound then holds wherever a ray can
  /// still touch the box, not only at its near face.
  [[nodiscard]] const RaySet& forView(const map::DenseGrid& grid, const Vec3& sensor_origin, double max_range) const;

 private:
  std::vector<RaySet> sets_;
  double max_spacing_voxels_ = 0.75;
};

/// Distance in metres from `p` to the nearest point of `box` (0 when inside).
double distanceToBox(const Aabb& box, const Vec3& p);

/// Distance from `p` to the farthest point of `box`, metres.
double farthestDistanceToBox(const Aabb& box, const Vec3& p);

/// Half-open column and row ranges of a RaySet image.
struct PixelRect {
  int col_begin = 0, col_end = 0, row_begin = 0, row_end = 0;
  [[nodiscard]] bool empty() const { return col_begin >= col_end || row_begin >= row_end; }
  [[nodiscard]] long long count() const {
    return empty() ? 0 : static_cast<long long>(col_end - col_begin) * (row_end - row_begin);
  }
};

/// The rays of `rays` that can enter `box` within `max_range` from a sensor at `sensor_pose`
/// lie in the returned rectangle (a conservative bound: the box corners projected on the sensor's
/// tangent plane, padded; the whole image when the sensor is beside or inside the box; an empty
/// rectangle when the box lies behind the sensor, beyond max_range, or outside the field of view).
PixelRect raysReaching(const RaySet& rays, const Pose& sensor_pose, const Aabb& box, double max_range);

}  // namespace vantage::metrics
