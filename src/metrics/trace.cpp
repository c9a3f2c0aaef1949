#include "metrics/trace.h"

#include <algorithm>
#include <cmath>
#include <limits>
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

std::uint8_t nextGeneration(const map::DenseGrid& grid, TraceScratch& scratch) {
  if (scratch.marks.size() != grid.size()) {
    scratch.marks.assign(grid.size(), 0);
    scratch.generation = 0;
  }
  if (++scratch.generation == 0) {  // wrapped: old marks could collide
    std::fill(scratch.marks.begin(), scratch.marks.end(), std::uint8_t{0});
    scratch.generation = 1;
  }
  return scratch.generation;
}

}  // namespace

ViewStats tracePlain(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays, double max_range,
                     TraceScratch& scratch) {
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

namespace {

// The fast walk; kPerRay adds the per-ray sums (SIG, occlusion aware, unobserved voxel).
template <bool kPerRay>
ViewStats traceFast(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays, double max_range,
                    TraceScratch& scratch) {
  ViewStats s;
  s.rays = rays.count;
  const PixelRect rect = raysReaching(rays, sensor_pose, grid.bounds(), max_range);
  if (rect.empty() || grid.size() == 0) return s;
  const std::uint8_t gen = nextGeneration(grid, scratch);
  std::uint8_t* marks = scratch.marks.data();
  const map::VoxelClass* cls = grid.cls.data();
  const std::uint8_t* flags = grid.flags.data();
  const float* prob = grid.probability.data();
  const float* ent = grid.entropy.data();

  const Eigen::Matrix3d rot = sensor_pose.linear();
  const Vec3 origin = sensor_pose.translation();
  const double inv_res = 1.0 / grid.resolution;
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  const std::int64_t stride[3] = {1, grid.nx, static_cast<std::int64_t>(grid.nx) * grid.ny};
  double p[3];
  for (int a = 0; a < 3; ++a) p[a] = (origin[a] - grid.origin[a]) * inv_res;
  constexpr double kNever = 1e300;
  static constexpr double kFixedScale = 1099511627776.0;  // 2^40 per metre
  static constexpr double kFixedCap = 2097152.0;         // 2^21 m: 2^61 in fixed point
  const std::int64_t range_fixed = static_cast<std::int64_t>(std::min(max_range, kFixedCap) * kFixedScale + 0.5);

  double fig = 0.0, sig = 0.0, oa = 0.0, uv = 0.0;
  std::int64_t vuv = 0, rsv = 0, occupied = 0, unknown = 0, touched = 0, in_grid = 0, steps = 0;
  for (int row = rect.row_begin; row < rect.row_end; ++row) {
    const float* dir = rays.dirs.data() + 3 * (static_cast<std::size_t>(row) * rays.cols + rect.col_begin);
    for (int col = rect.col_begin; col < rect.col_end; ++col, dir += 3) {
      const Vec3 dw = rot * Vec3(dir[0], dir[1], dir[2]);
      // The same arithmetic as detail::walkRay, so the same cells in the same order.
      double d[3];
      for (int a = 0; a < 3; ++a) d[a] = dw[a] * inv_res;
      double t0 = 0.0, t1 = max_range;
      bool miss = false;
      double invs[3] = {0.0, 0.0, 0.0};
      for (int a = 0; a < 3; ++a) {
        if (d[a] == 0.0) {
          if (p[a] < 0.0 || p[a] >= n[a]) miss = true;
          continue;
        }
        const double inv = 1.0 / d[a];
        invs[a] = inv;
        double ta = -p[a] * inv, tb = (n[a] - p[a]) * inv;
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
      }
      if (miss || !(t0 < t1)) continue;
      int c[3], step[3];
      double t_max[3], t_delta[3];
      std::int64_t dcell[3];
      for (int a = 0; a < 3; ++a) {
        // floor() without a libm call: exact for the in-grid range (|x| < 2^31), and clamped.
        const double entry = p[a] + t0 * d[a];
        int ca = entry > -1e9 && entry < 1e9 ? static_cast<int>(entry) : (entry > 0 ? n[a] : 0);
        if (static_cast<double>(ca) > entry) --ca;
        ca = std::min(std::max(ca, 0), n[a] - 1);
        c[a] = ca;
        if (d[a] > 0.0) {
          step[a] = 1;
          t_max[a] = (ca + 1 - p[a]) / d[a];
          t_delta[a] = invs[a];  // 1 / d, as walkRay computes it
        } else if (d[a] < 0.0) {
          step[a] = -1;
          t_max[a] = (ca - p[a]) / d[a];
          t_delta[a] = -invs[a];
        } else {
          // Never selected: larger than every finite crossing (finite, so 0 * it is 0 below).
          step[a] = 0;
          t_max[a] = kNever;
          t_delta[a] = kNever;
        }
        dcell[a] = step[a] * stride[a];
      }
      // Steps left along each axis before the ray would leave the grid.
      std::int64_t lx = step[0] > 0 ? n[0] - 1 - c[0] : step[0] < 0 ? c[0] : 1 << 30;
      std::int64_t ly = step[1] > 0 ? n[1] - 1 - c[1] : step[1] < 0 ? c[1] : 1 << 30;
      std::int64_t lz = step[2] > 0 ? n[2] - 1 - c[2] : step[2] < 0 ? c[2] : 1 << 30;
      // The walk state in scalars (no stack array on the loop-carried chain), axis choice and
      // updates branch-free: same selection rule and same sums as detail::walkRay.
      // Fixed point: ray parameters in units of 2^-40 m (about 1e-12 m), so the axis choice and
      // the updates are integer compares, conditional moves and adds (a 5-cycle loop-carried
      // chain instead of a floating-point one). Values are clamped below 2^61 so sums never
      // overflow; an axis that far away is never chosen.
      const auto fixed = [&](double t) {
        return static_cast<std::int64_t>(std::min(t, kFixedCap) * kFixedScale + 0.5);
      };
      std::int64_t tx = fixed(t_max[0]), ty = fixed(t_max[1]), tz = fixed(t_max[2]);
      const std::int64_t dtx = fixed(t_delta[0]), dty = fixed(t_delta[1]), dtz = fixed(t_delta[2]);
      std::int64_t cell = c[0] + stride[1] * c[1] + stride[2] * c[2];
      double visibility = 1.0;
      std::int64_t ray_steps = 0;
      for (;;) {
        const bool x_lt_y = tx < ty;
        const std::int64_t txy = x_lt_y ? tx : ty;  // walkRay's tie rule: y before x, z before both
        const bool sz = !(txy < tz);
        const bool sx = x_lt_y & !sz, sy = !x_lt_y & !sz;
        const std::int64_t t_cur = sz ? tz : txy;
        const std::size_t ci = static_cast<std::size_t>(cell);
        ++ray_steps;
        const map::VoxelClass k = cls[ci];
        const double h = ent[ci];
        const bool unk = k == map::VoxelClass::kUnknown;
        if constexpr (kPerRay) {
          sig += h;
          const double vis_unk = visibility * static_cast<double>(unk);
          oa += vis_unk * h;
          uv += vis_unk;
        }
        const bool fresh = marks[ci] != gen;
        marks[ci] = gen;
        touched += fresh;
        const bool fresh_unk = fresh & unk;
        fig += h * static_cast<double>(fresh_unk);
        unknown += fresh_unk;
        vuv += fresh & ((flags[ci] & map::kFlagVisibleUnknown) != 0);
        const std::int64_t dc = sx ? dcell[0] : sy ? dcell[1] : dcell[2];
        if (k == map::VoxelClass::kOccupied) {
          occupied += fresh;  // a ray stops at its first occupied cell
          const std::int64_t left = sx ? lx : sy ? ly : lz;
          const int st = sx ? step[0] : sy ? step[1] : step[2];
          if (st != 0 && left > 0 && cls[static_cast<std::size_t>(cell + dc)] == map::VoxelClass::kUnknown) ++rsv;
          break;
        }
        if constexpr (kPerRay) visibility *= 1.0 - prob[ci];
        if (t_cur >= range_fixed) break;
        lx -= sx;
        ly -= sy;
        lz -= sz;
        if ((lx | ly | lz) < 0) break;
        cell += dc;
        tx += dtx & -static_cast<std::int64_t>(sx);
        ty += dty & -static_cast<std::int64_t>(sy);
        tz += dtz & -static_cast<std::int64_t>(sz);
      }
      steps += ray_steps;
      ++in_grid;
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

}  // namespace

ViewStats trace(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays, double max_range,
                TraceScratch& scratch, TraceFields fields) {
  checkGrid(grid, max_range);
  // A hand-made set without its image layout: no culling possible.
  if (rays.cols * rays.rows != rays.count || rays.tan_h.size() != static_cast<std::size_t>(rays.cols) ||
      rays.tan_v.size() != static_cast<std::size_t>(rays.rows)) {
    return tracePlain(grid, sensor_pose, rays, max_range, scratch);
  }
  return fields == TraceFields::kAll ? traceFast<true>(grid, sensor_pose, rays, max_range, scratch)
                                     : traceFast<false>(grid, sensor_pose, rays, max_range, scratch);
}

ViewStats trace(const map::DenseGrid& grid, const Pose& sensor_pose, const ViewRays& rays, double max_range,
                TraceScratch& scratch, RayChoice choice, TraceFields fields) {
  const RaySet& set =
      choice == RayChoice::kFull ? rays.full() : rays.forView(grid, sensor_pose.translation(), max_range);
  ViewStats stats = trace(grid, sensor_pose, set, max_range, scratch, fields);
  stats.ray_weight = static_cast<double>(rays.full().count) / static_cast<double>(set.count);
  return stats;
}

double overlap(const ViewStats& stats) {
  const auto total = stats.occupied + stats.vuv;
  return total == 0 ? 0.0 : static_cast<double>(stats.occupied) / static_cast<double>(total);
}

}  // namespace vantage::metrics
