// The near part of a view's rays: the rays that meet a surface nearer than the sensor's minimum
// range, walked with the same traversal as the plain reference walk (detail::walkRay).
#include "vantage/metrics/near_range.h"

#include <algorithm>

#include "vantage/metrics/detail/ray_walk.h"
#include "vantage/metrics/detail/trace_internal.h"

namespace vantage::metrics {

Aabb occupiedBounds(const map::DenseGrid& grid) {
  int lo[3] = {grid.nx, grid.ny, grid.nz}, hi[3] = {-1, -1, -1};
  std::size_t c = 0;
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i, ++c) {
        if (grid.cls[c] != map::VoxelClass::kOccupied) continue;
        const int ijk[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) {
          lo[a] = std::min(lo[a], ijk[a]);
          hi[a] = std::max(hi[a], ijk[a]);
        }
      }
  if (hi[0] < 0) return {Vec3::Ones(), Vec3::Zero()};  // empty: min > max
  const Vec3 l(lo[0], lo[1], lo[2]), h(hi[0] + 1, hi[1] + 1, hi[2] + 1);
  return {grid.origin + grid.resolution * l, grid.origin + grid.resolution * h};
}

std::int64_t nearBlockedRays(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays,
                             double near_range, const Aabb& occupied) {
  if (!(near_range > 0.0)) return 0;
  detail::checkGrid(grid, near_range);
  const Vec3 origin = sensor_pose.translation();
  // Only the rays that can reach an occupied cell within near_range.
  const Aabb box = grid.bounds();
  Aabb near;
  for (int a = 0; a < 3; ++a) {
    near.min[a] = std::max({box.min[a], occupied.min[a], origin[a] - near_range});
    near.max[a] = std::min({box.max[a], occupied.max[a], origin[a] + near_range});
    if (!(near.min[a] < near.max[a])) return 0;
  }
  if (distanceToBox(near, origin) >= near_range) return 0;
  const PixelRect rect = raysReaching(rays, sensor_pose, near, near_range);
  if (rect.empty()) return 0;
  const Eigen::Matrix3d rot = sensor_pose.linear();
  const map::VoxelClass* cls = grid.cls.data();
  std::int64_t blocked = 0;
  for (int row = rect.row_begin; row < rect.row_end; ++row) {
    for (int col = rect.col_begin; col < rect.col_end; ++col) {
      const float* dir = rays.dirs.data() + 3 * (static_cast<std::size_t>(row) * rays.cols + col);
      const Vec3 d = detail::rotateDirection(rot, dir[0], dir[1], dir[2]);
      const detail::WalkResult w = detail::walkRay(grid, origin, d, near_range, [&](std::size_t c) {
        return cls[c] != map::VoxelClass::kOccupied;
      });
      if (w.end == detail::WalkEnd::kStopped) ++blocked;
    }
  }
  return blocked;
}

std::int64_t nearBlockedRays(const map::DenseGrid& grid, const Pose& sensor_pose, const ViewRays& rays,
                             double max_range, double near_range, const Aabb& occupied, RayChoice choice) {
  const RaySet& set =
      choice == RayChoice::kFull ? rays.full() : rays.forView(grid, sensor_pose.translation(), max_range);
  return nearBlockedRays(grid, sensor_pose, set, near_range, occupied);
}

}  // namespace vantage::metrics
