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
  s.visits = steps;
  return s;
}

namespace {

// Per-axis step counters of the fast walk, packed in one 64-bit word: 20 bits and a guard bit.
constexpr int kFieldBits = 21;
constexpr std::int64_t kFieldFull = (std::int64_t{1} << (kFieldBits - 1)) - 1;
constexpr std::int64_t kFieldMask = (std::int64_t{1} << kFieldBits) - 1;
constexpr std::int64_t kGuards =
    (kFieldFull + 1) | ((kFieldFull + 1) << kFieldBits) | ((kFieldFull + 1) << (2 * kFieldBits));

// Field `axis` of the packed counters.
inline std::int64_t packedField(std::int64_t packed, int axis) {
  return (packed >> (kFieldBits * axis)) & kFieldMask;
}

// Free space is skipped only where the cube ahead lets the ray move at least this many cells along
// each axis: a shorter skip costs more than the steps it saves.
constexpr int kMinSkipCells = 3;

// The number of crossings t + m dt (m = 0, 1, ...) before `limit`, exactly (fixed point). The
// floating-point ceiling is off by at most one (inv_dt is within 1e-10 of 1 / dt and a skip
// counts at most 255 crossings), and one predictable correction makes it exact.
inline std::int64_t crossingsBefore(std::int64_t t, std::int64_t dt, double inv_dt, std::int64_t limit) {
  const std::int64_t diff = limit - t;
  std::int64_t m = diff > 0 ? static_cast<std::int64_t>(static_cast<double>(diff) * inv_dt) + 1 : 0;
  if (m > 0 && t + (m - 1) * dt >= limit) {
    --m;
  } else if (t + m * dt < limit) {
    ++m;
  }
  return m;
}

// The fast walk; kPerRay adds the per-ray sums (SIG, occlusion aware, unobserved voxel).
// kSkip (unique-cell walks on a grid with free_cube): from a free cell whose cube of free cells
// ahead of the ray (map::DenseGrid::free_cube) lets it move kMinSkipCells or more cells along
// every axis, the walk jumps to the last cell it would visit inside the cube, with the state
// stepping would have reached (fixed-point crossings are exact sums), so every non-free cell is
// visited as without skipping; the skipped cells are free.
template <bool kPerRay, bool kSkip>
ViewStats traceFast(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays, double max_range,
                    TraceScratch& scratch) {
  ViewStats s;
  s.rays = rays.count;
  const PixelRect rect = raysReaching(rays, sensor_pose, grid.bounds(), max_range);
  if (rect.empty() || grid.size() == 0) return s;
  if (grid.nx > kFieldFull || grid.ny > kFieldFull || grid.nz > kFieldFull) {
    return tracePlain(grid, sensor_pose, rays, max_range, scratch);  // beyond the packed counters
  }
  const std::uint8_t gen = nextGeneration(grid, scratch);
  std::uint8_t* marks = scratch.marks.data();
  const map::VoxelClass* cls = grid.cls.data();
  const std::uint8_t* flags = grid.flags.data();
  const float* prob = grid.probability.data();
  const float* ent = grid.entropy.data();
  const std::uint8_t* cubes = kSkip ? grid.free_cube.data() : nullptr;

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
  std::int64_t vuv = 0, rsv = 0, occupied = 0, unknown = 0, touched = 0, in_grid = 0, steps = 0, skipped = 0;
  // The walks' set-up is done a row of rays at a time into a buffer, then the row is walked: the
  // set-up (divisions, clipping) of neighbouring rays is independent, so it overlaps in the CPU
  // instead of waiting behind each walk's final, unpredictable branch.
  const auto fixed = [&](double t) {
    return static_cast<std::int64_t>(std::min(t, kFixedCap) * kFixedScale + 0.5);
  };
  const int row_len = rect.col_end - rect.col_begin;
  scratch.ray_starts.resize(static_cast<std::size_t>(row_len));
  detail::RayStart* starts = scratch.ray_starts.data();
  for (int row = rect.row_begin; row < rect.row_end; ++row) {
    const float* dir = rays.dirs.data() + 3 * (static_cast<std::size_t>(row) * rays.cols + rect.col_begin);
    int walks = 0;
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
      detail::RayStart& w = starts[walks++];
      int c[3];
      w.packed = 0;
      for (int a = 0; a < 3; ++a) {
        // floor() without a libm call: exact for the in-grid range (|x| < 2^31), and clamped.
        const double entry = p[a] + t0 * d[a];
        int ca = entry > -1e9 && entry < 1e9 ? static_cast<int>(entry) : (entry > 0 ? n[a] : 0);
        if (static_cast<double>(ca) > entry) --ca;
        ca = std::min(std::max(ca, 0), n[a] - 1);
        c[a] = ca;
        double t_max, t_delta;
        int step;
        if (d[a] > 0.0) {
          step = 1;
          t_max = (ca + 1 - p[a]) * invs[a];  // as walkRay computes them
          t_delta = invs[a];
        } else if (d[a] < 0.0) {
          step = -1;
          t_max = (ca - p[a]) * invs[a];
          t_delta = -invs[a];
        } else {
          // Never selected: larger than every finite crossing (finite, so 0 * it is 0 below).
          step = 0;
          t_max = kNever;
          t_delta = kNever;
        }
        w.dcell[a] = step * stride[a];
        // Fixed point: ray parameters in units of 2^-40 m (about 1e-12 m), so the axis choice
        // and the updates are integer compares, conditional moves and adds. Values are clamped
        // below 2^61 so sums never overflow; an axis that far away is never chosen.
        w.t[a] = fixed(t_max);
        w.dt[a] = fixed(t_delta);
        // 1 / dt for the skip's crossing counts: an estimate is enough (they are corrected).
        if constexpr (kSkip) w.inv_dt[a] = std::abs(d[a]) * (1.0 / kFixedScale);
        // Steps left along this axis before the ray would leave the grid, packed into one word:
        // field a (kFieldBits wide) starts at kFieldFull - left and the chosen axis's field is
        // incremented per step; the ray leaves the grid when a field reaches kFieldFull + 1, i.e.
        // sets its guard bit (the field's top bit). An axis that never steps starts full
        // (choosing it would end the walk; it is never chosen).
        const std::int64_t left = step > 0 ? n[a] - 1 - ca : step < 0 ? ca : 0;
        w.packed |= (kFieldFull - left) << (kFieldBits * a);
      }
      w.cell = c[0] + stride[1] * c[1] + stride[2] * c[2];
      w.octant = (w.dcell[0] < 0 ? 1 : 0) | (w.dcell[1] < 0 ? 2 : 0) | (w.dcell[2] < 0 ? 4 : 0);
    }
    static constexpr std::int64_t inc[3] = {1, std::int64_t{1} << kFieldBits, std::int64_t{1} << (2 * kFieldBits)};
    for (int r = 0; r < walks; ++r) {
      const detail::RayStart& w = starts[r];
      // The walk state in scalars (no stack array on the loop-carried chain), axis choice and
      // updates branch-free: same selection rule and same sums as detail::walkRay.
      std::int64_t tx = w.t[0], ty = w.t[1], tz = w.t[2];
      const std::int64_t dtx = w.dt[0], dty = w.dt[1], dtz = w.dt[2];
      [[maybe_unused]] const double inv_dtx = w.inv_dt[0], inv_dty = w.inv_dt[1], inv_dtz = w.inv_dt[2];
      const std::int64_t* dcell = w.dcell;
      std::int64_t cell = w.cell;
      std::int64_t packed = w.packed;
      const std::int64_t packed_start = w.packed;
      [[maybe_unused]] const std::uint8_t* cube = kSkip ? cubes + static_cast<std::size_t>(w.octant) * grid.size() : nullptr;
      double visibility = 1.0;
      // The ray stops at its first occupied cell; RSV counts the stop when the next cell along the
      // ray lies inside the grid and is unknown.
      const auto stopAtOccupied = [&](bool fresh, int axis) {
        occupied += fresh;
        if (((packed + inc[axis]) & kGuards) == 0 &&
            cls[static_cast<std::size_t>(cell + dcell[axis])] == map::VoxelClass::kUnknown) {
          ++rsv;
        }
      };
      for (;;) {
        const bool x_lt_y = tx < ty;
        const std::int64_t txy = x_lt_y ? tx : ty;  // walkRay's tie rule: y before x, z before both
        const bool sz = !(txy < tz);
        const bool sx = x_lt_y & !sz, sy = !x_lt_y & !sz;
        const std::int64_t t_cur = sz ? tz : txy;
        const int axis = sz ? 2 : (x_lt_y ? 0 : 1);
        const std::size_t ci = static_cast<std::size_t>(cell);
        const map::VoxelClass k = cls[ci];
        if constexpr (kPerRay) {
          // Every cell counts: branch-free bookkeeping.
          const bool unk = k == map::VoxelClass::kUnknown;
          const double h = ent[ci];
          sig += h;
          const double vis_unk = visibility * static_cast<double>(unk);
          oa += vis_unk * h;
          uv += vis_unk;
          const bool fresh = marks[ci] != gen;
          marks[ci] = gen;
          touched += fresh;
          const bool fresh_unk = fresh & unk;
          fig += static_cast<double>(h) * static_cast<double>(fresh_unk);
          unknown += fresh_unk;
          vuv += fresh & ((flags[ci] & map::kFlagVisibleUnknown) != 0);
          if (k == map::VoxelClass::kOccupied) {
            stopAtOccupied(fresh, axis);
            break;
          }
        } else if (k != map::VoxelClass::kFree) {
          // Only unknown and occupied cells count (free cells carry no unique-cell field, and
          // most visits are to free cells): marks and sums behind a well-predicted branch.
          const bool fresh = marks[ci] != gen;
          marks[ci] = gen;
          if (k == map::VoxelClass::kUnknown) {
            if (fresh) {
              fig += ent[ci];
              ++unknown;
              vuv += (flags[ci] & map::kFlagVisibleUnknown) != 0;  // set on unknown cells only
            }
          } else {
            stopAtOccupied(fresh, axis);
            break;
          }
        }
        if constexpr (kPerRay) visibility *= 1.0 - prob[ci];
        if (t_cur >= range_fixed) break;
        if constexpr (kSkip) {
          // Every grid cell within r cells ahead of this one along each axis is free.
          const int r = cube[ci] - 1;
          if (r >= kMinSkipCells) {
            // Process at once every crossing before the ray leaves the cube, reaches max_range or
            // would leave the grid (then the next visit is the last cell inside).
            std::int64_t limit = range_fixed;
            const std::int64_t rx = std::min<std::int64_t>(r, kFieldFull - packedField(packed, 0));
            const std::int64_t ry = std::min<std::int64_t>(r, kFieldFull - packedField(packed, 1));
            const std::int64_t rz = std::min<std::int64_t>(r, kFieldFull - packedField(packed, 2));
            // (An axis whose crossings lie more than max_range apart binds only when it has no
            // step left; otherwise r dt might overflow and lies beyond max_range anyway.)
            if (dtx < range_fixed || rx == 0) limit = std::min(limit, tx + rx * dtx);
            if (dty < range_fixed || ry == 0) limit = std::min(limit, ty + ry * dty);
            if (dtz < range_fixed || rz == 0) limit = std::min(limit, tz + rz * dtz);
            if (limit > t_cur) {  // else the next crossing leaves the grid: step as usual
              const std::int64_t mx = crossingsBefore(tx, dtx, inv_dtx, limit);
              const std::int64_t my = crossingsBefore(ty, dty, inv_dty, limit);
              const std::int64_t mz = crossingsBefore(tz, dtz, inv_dtz, limit);
              tx += mx * dtx;
              ty += my * dty;
              tz += mz * dtz;
              cell += mx * dcell[0] + my * dcell[1] + mz * dcell[2];
              packed += mx * inc[0] + my * inc[1] + mz * inc[2];
              skipped += mx + my + mz - 1;  // the cells between this one and the next visited
              continue;
            }
          }
        }
        packed += inc[axis];
        if (packed & kGuards) break;
        cell += dcell[axis];
        tx += dtx & -static_cast<std::int64_t>(sx);
        ty += dty & -static_cast<std::int64_t>(sy);
        tz += dtz & -static_cast<std::int64_t>(sz);
      }
      // Every step but the last advanced exactly one field by one; a walk that left the grid
      // advanced once more without a visit.
      std::int64_t advanced = 0;
      for (int a = 0; a < 3; ++a) {
        advanced += packedField(packed, a) - packedField(packed_start, a);
      }
      const bool left_grid = (packed & kGuards) != 0;
      steps += left_grid ? advanced : advanced + 1;
    }
    in_grid += walks;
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
  s.visits = steps - skipped;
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
  if (fields == TraceFields::kAll) return traceFast<true, false>(grid, sensor_pose, rays, max_range, scratch);
  if (grid.free_cube.size() == 8 * grid.size()) return traceFast<false, true>(grid, sensor_pose, rays, max_range, scratch);
  return traceFast<false, false>(grid, sensor_pose, rays, max_range, scratch);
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
