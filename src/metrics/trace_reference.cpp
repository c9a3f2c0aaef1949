// The plain reference walk: per ray a branching DDA through every cell (detail::walkRay), the
// fields accumulated as the paper's definitions read. The fast walks are held to its values.
#include <algorithm>
#include <cmath>

#include "vantage/metrics/detail/ray_walk.h"
#include "vantage/metrics/detail/trace_internal.h"
#include "vantage/metrics/trace.h"

namespace vantage::metrics {

using namespace detail;

ViewStats tracePlain(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays,
                     double max_range, TraceScratch& scratch) {
  checkGrid(grid, max_range);
  const std::uint8_t gen = nextGeneration(grid, scratch);
  std::uint8_t* marks = scratch.marks.data();
  const map::VoxelClass* cls = grid.cls.data();
  const std::uint8_t* flags = grid.flags.data();
  const float* prob = grid.probability.data();
  const float* ent = grid.entropy.data();

  ViewStats s;
  s.rays = rays.count;
  const Eigen::Matrix3d rot = sensor_pose.linear();
  const Vec3 origin = sensor_pose.translation();
  const float* dir = rays.dirs.data();

  // Accumulate per view in locals so the visitor's captures stay in registers.
  double fig = 0.0, sig = 0.0, oa = 0.0, uv = 0.0;
  std::int64_t vuv = 0, rsv = 0, occupied = 0, unknown = 0, touched = 0, in_grid = 0, steps = 0;
  for (int r = 0; r < rays.count; ++r, dir += 3) {
    const Vec3 d = detail::rotateDirection(rot, dir[0], dir[1], dir[2]);
    double visibility = 1.0;
    std::int64_t ray_steps = 0;
    // Per-ray sums first, then added to the view's (every trace sums in this order).
    double ray_sig = 0.0, ray_oa = 0.0, ray_uv = 0.0;
    const detail::WalkResult w = detail::walkRay(grid, origin, d, max_range, [&](std::size_t c) {
      ++ray_steps;
      const map::VoxelClass k = cls[c];
      const double h = ent[c];
      ray_sig += h;
      const bool is_unknown = k == map::VoxelClass::kUnknown;
      if (is_unknown) {
        ray_oa += visibility * h;
        ray_uv += visibility;
      }
      if (marks[c] != gen) {
        marks[c] = gen;
        ++touched;
        if (is_unknown) {
          fig += h;
          ++unknown;
        }
        if (flags[c] & map::kFlagVisibleUnknown) ++vuv;
        if (k == map::VoxelClass::kOccupied) ++occupied;
      }
      if (k == map::VoxelClass::kOccupied) return false;
      visibility *= 1.0 - prob[c];
      return true;
    });
    sig += ray_sig;
    oa += ray_oa;
    uv += ray_uv;
    steps += ray_steps;
    if (ray_steps > 0) ++in_grid;
    if (w.end == detail::WalkEnd::kStopped && w.next_cell >= 0 &&
        cls[static_cast<std::size_t>(w.next_cell)] == map::VoxelClass::kUnknown) {
      ++rsv;
    }
  }
  s.fig = fig;
  s.sig = sig;
  s.occlusion_aware = oa;
  s.unobserved_voxel = uv;
  s.vuv = vuv;
  s.rsv = rsv;
  s.occupied = occupied;
  s.unknown = unknown;
  s.touched = touched;
  s.rays_in_grid = in_grid;
  s.steps = steps;
  s.visits = steps;
  return s;
}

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
  checkGrid(grid, near_range);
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
