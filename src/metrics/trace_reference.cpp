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
  const std::uint8_t* unseen = grid.unseen_faces.empty() ? nullptr : grid.unseen_faces.data();
  scratch.face_hits.clear();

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
    std::size_t last_cell = 0;
    const detail::WalkResult w = detail::walkRay(grid, origin, d, max_range, [&](std::size_t c) {
      ++ray_steps;
      last_cell = c;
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
    if (unseen != nullptr && w.end == detail::WalkEnd::kStopped && w.entry_face >= 0 &&
        (unseen[last_cell] >> w.entry_face & 1u) != 0) {
      scratch.face_hits.push_back(static_cast<std::int64_t>(last_cell));
    }
  }
  s.unseen_faces = countDistinct(scratch.face_hits);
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

}  // namespace vantage::metrics
