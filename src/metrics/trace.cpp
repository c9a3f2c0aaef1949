#include "metrics/trace.h"

#include <algorithm>
#include <string>

#include "core/error.h"
#include "metrics/detail/ray_walk.h"

namespace vantage::metrics {
namespace {

void checkGrid(const map::DenseGrid& grid, double max_range) {
  if (grid.nx < 0 || grid.ny < 0 || grid.nz < 0 || !(grid.resolution > 0.0)) {
    throw Error("metrics::trace: grid dimensions must be >= 0 and resolution > 0, got " + std::to_string(grid.nx) +
                " x " + std::to_string(grid.ny) + " x " + std::to_string(grid.nz) + " at " +
                std::to_string(grid.resolution) + " m");
  }
  const std::size_t n = grid.size();
  if (grid.cls.size() != n || grid.flags.size() != n || grid.probability.size() != n || grid.entropy.size() != n) {
    throw Error("metrics::trace: grid arrays (cls " + std::to_string(grid.cls.size()) + ", flags " +
                std::to_string(grid.flags.size()) + ", probability " + std::to_string(grid.probability.size()) +
                ", entropy " + std::to_string(grid.entropy.size()) + ") must all hold nx*ny*nz = " +
                std::to_string(n) + " cells");
  }
  if (!(max_range > 0.0)) {
    throw Error("metrics::trace: max_range must be > 0 metres, got " + std::to_string(max_range));
  }
}

}  // namespace

ViewStats trace(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays, double max_range,
                TraceScratch& scratch) {
  checkGrid(grid, max_range);
  if (scratch.marks.size() != grid.size()) {
    scratch.marks.assign(grid.size(), 0);
    scratch.generation = 0;
  }
  if (++scratch.generation == 0) {  // wrapped: old marks could collide
    std::fill(scratch.marks.begin(), scratch.marks.end(), 0u);
    scratch.generation = 1;
  }
  const std::uint32_t gen = scratch.generation;
  std::uint32_t* marks = scratch.marks.data();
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
    const Vec3 d = rot * Vec3(dir[0], dir[1], dir[2]);
    double visibility = 1.0;
    std::int64_t ray_steps = 0;
    const detail::WalkResult w = detail::walkRay(grid, origin, d, max_range, [&](std::size_t c) {
      ++ray_steps;
      const map::VoxelClass k = cls[c];
      const double h = ent[c];
      sig += h;
      const bool is_unknown = k == map::VoxelClass::kUnknown;
      if (is_unknown) {
        oa += visibility * h;
        uv += visibility;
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
  return s;
}

ViewStats trace(const map::DenseGrid& grid, const Pose& sensor_pose, const ViewRays& rays, double max_range,
                TraceScratch& scratch, RayChoice choice) {
  const RaySet& set =
      choice == RayChoice::kFull ? rays.full() : rays.forView(grid, sensor_pose.translation(), max_range);
  ViewStats stats = trace(grid, sensor_pose, set, max_range, scratch);
  stats.ray_weight = static_cast<double>(rays.full().count) / static_cast<double>(set.count);
  return stats;
}

double overlap(const ViewStats& stats) {
  const auto total = stats.occupied + stats.vuv;
  return total == 0 ? 0.0 : static_cast<double>(stats.occupied) / static_cast<double>(total);
}

}  // namespace vantage::metrics
