#include "vantage/metrics/trace.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "vantage/core/error.h"
#include "vantage/metrics/detail/ray_walk.h"
#include "vantage/metrics/detail/trace_internal.h"

namespace vantage::metrics {

void detail::RayStarts::reserve(std::size_t n) {
  const std::size_t size = (n + 15) / 8 * 8;  // whole registers, and one to spare
  if (cell.size() >= size) return;
  for (auto* v : {&cell, &packed, &octant, &t[0], &t[1], &t[2], &dt[0], &dt[1], &dt[2], &dcell[0], &dcell[1],
                  &dcell[2]}) {
    v->resize(size);
  }
  for (auto& v : inv_dt) v.resize(size);
}

namespace detail {

void checkGrid(const map::DenseGrid& grid, double max_range) {
  if (grid.nx < 0 || grid.ny < 0 || grid.nz < 0 || !(grid.resolution > 0.0)) {
    throw Error("metrics::trace: grid dimensions must be >= 0 and resolution > 0, got " +
                std::to_string(grid.nx) + " x " + std::to_string(grid.ny) + " x " + std::to_string(grid.nz) +
                " at " + std::to_string(grid.resolution) + " m");
  }
  const std::size_t n = grid.size();
  if (grid.cls.size() != n || grid.flags.size() != n || grid.probability.size() != n ||
      grid.entropy.size() != n || (!grid.unseen_faces.empty() && grid.unseen_faces.size() != n)) {
    throw Error("metrics::trace: grid arrays (cls " + std::to_string(grid.cls.size()) + ", flags " +
                std::to_string(grid.flags.size()) + ", probability " +
                std::to_string(grid.probability.size()) + ", entropy " + std::to_string(grid.entropy.size()) +
                ", unseen_faces " + std::to_string(grid.unseen_faces.size()) +
                ") must all hold nx*ny*nz = " + std::to_string(n) + " cells (unseen_faces may be empty)");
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

// Sets up the walks of `count` rays (sensor-frame directions, x y z per ray): the rays whose
// segment [0, max_range] enters the grid are written to `out` from index 0 in order; returns
// how many. The same arithmetic as detail::walkRay, so the same cells in the same order.
int setupRowScalar(const SetupView& v, const float* dir, int count, RayStarts& out) {
  int walks = 0;
  for (int i = 0; i < count; ++i, dir += 3) {
    const Vec3 dw = detail::rotateDirection(v.rot, dir[0], dir[1], dir[2]);
    double d[3];
    for (int a = 0; a < 3; ++a) d[a] = dw[a] * v.inv_res;
    double t0 = 0.0, t1 = v.max_range;
    bool miss = false;
    double invs[3] = {0.0, 0.0, 0.0};
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0.0) {
        if (v.p[a] < 0.0 || v.p[a] >= v.n[a]) miss = true;
        continue;
      }
      const double inv = 1.0 / d[a];
      invs[a] = inv;
      double ta = -v.p[a] * inv, tb = (v.n[a] - v.p[a]) * inv;
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    if (miss || !(t0 < t1)) continue;
    const std::size_t w = static_cast<std::size_t>(walks++);
    std::int64_t cell = 0, packed = 0, octant = 0;
    for (int a = 0; a < 3; ++a) {
      // floor() without a libm call: exact for the in-grid range (|x| < 2^31), and clamped.
      const double entry = v.p[a] + t0 * d[a];
      int ca = entry > -1e9 && entry < 1e9 ? static_cast<int>(entry) : (entry > 0 ? v.n[a] : 0);
      if (static_cast<double>(ca) > entry) --ca;
      ca = std::min(std::max(ca, 0), v.n[a] - 1);
      cell += v.stride[a] * ca;
      double t_max = kNever, t_delta = kNever;
      std::int64_t left = 0, dcell = 0;
      if (d[a] > 0.0) {
        t_max = (ca + 1 - v.p[a]) * invs[a];  // as walkRay computes them
        t_delta = invs[a];
        left = v.n[a] - 1 - ca;
        dcell = v.stride[a];
      } else if (d[a] < 0.0) {
        t_max = (ca - v.p[a]) * invs[a];
        t_delta = -invs[a];
        left = ca;
        dcell = -v.stride[a];
        octant |= std::int64_t{1} << a;
      }
      out.t[a][w] = toFixed(t_max);
      out.dt[a][w] = toFixed(t_delta);
      out.dcell[a][w] = dcell;
      // 1 / dt for the skip's crossing counts: an estimate is enough (they are corrected).
      out.inv_dt[a][w] = std::abs(d[a]) * (1.0 / kFixedScale);
      // Steps left along this axis before the ray would leave the grid, packed into one word:
      // field a (kFieldBits wide) starts at kFieldFull - left and the chosen axis's field is
      // incremented per step; the ray leaves the grid when a field reaches kFieldFull + 1, i.e.
      // sets its guard bit (the field's top bit). An axis that never steps starts full
      // (choosing it would end the walk; it is never chosen).
      packed |= (kFieldFull - left) << (kFieldBits * a);
    }
    out.cell[w] = cell;
    out.packed[w] = packed;
    out.octant[w] = octant;
  }
  return walks;
}

}  // namespace detail

using namespace detail;

bool detail::avx512Available() {
#ifdef VANTAGE_HAVE_AVX512
  return cpuHasAvx512();
#else
  return false;
#endif
}

namespace {

// The fast walk; kPerRay adds the per-ray sums (SIG, occlusion aware, unobserved voxel).
// kSkip (unique-cell walks on a grid with free_cube): from a free cell whose cube of free cells
// ahead of the ray (map::DenseGrid::free_cube) lets it move kMinSkipCells or more cells along
// every axis, the walk jumps to the last cell it would visit inside the cube, with the state
// stepping would have reached (fixed-point crossings are exact sums), so every non-free cell is
// visited as without skipping; the skipped cells are free.
template <bool kPerRay, bool kSkip, bool kTouched = kPerRay>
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
  const std::uint8_t* unseen = grid.unseen_faces.empty() ? nullptr : grid.unseen_faces.data();
  const std::int64_t nx = grid.nx, nxy = static_cast<std::int64_t>(grid.nx) * grid.ny;
  std::vector<std::int64_t>& face_hits = scratch.face_hits;
  face_hits.clear();

  SetupView view;
  view.rot = sensor_pose.linear();
  const Vec3 origin = sensor_pose.translation();
  view.inv_res = 1.0 / grid.resolution;
  view.max_range = max_range;
  view.n[0] = grid.nx;
  view.n[1] = grid.ny;
  view.n[2] = grid.nz;
  view.stride[0] = 1;
  view.stride[1] = grid.nx;
  view.stride[2] = static_cast<std::int64_t>(grid.nx) * grid.ny;
  for (int a = 0; a < 3; ++a) view.p[a] = (origin[a] - grid.origin[a]) * view.inv_res;
  const std::int64_t range_fixed = toFixed(max_range);
#ifdef VANTAGE_HAVE_AVX512
  const bool use_avx512 = scratch.use_avx512 && cpuHasAvx512();
#endif

  double fig = 0.0, sig = 0.0, oa = 0.0, uv = 0.0;
  std::int64_t vuv = 0, rsv = 0, occupied = 0, unknown = 0, touched = 0, in_grid = 0, steps = 0, skipped = 0;
  // The walks' set-up is done a row of rays at a time into arrays, then the row is walked: the
  // set-up (divisions, clipping) of neighbouring rays is independent, so it vectorises and
  // overlaps instead of waiting behind each walk's final, unpredictable branch.
  const int row_len = rect.col_end - rect.col_begin;
  detail::RayStarts& starts = scratch.ray_starts;
  starts.reserve(static_cast<std::size_t>(row_len));
  static constexpr std::int64_t inc[3] = {1, std::int64_t{1} << kFieldBits,
                                          std::int64_t{1} << (2 * kFieldBits)};
#ifdef VANTAGE_HAVE_AVX512
  // The unique-cell walk with skipping and the all-fields walk have vectorised versions; their
  // lanes note non-free cells, at most one per cell of a ray.
  constexpr bool kVectorWalk = kSkip != kPerRay;
  UniqueWalk unique{
      cls,         flags, ent, cubes,   static_cast<std::int64_t>(grid.size()),
      range_fixed, marks, gen, nullptr, static_cast<std::int64_t>(grid.nx) + grid.ny + grid.nz + 2};
  unique.unseen = unseen;
  unique.face_hits = &face_hits;
  unique.starts = &starts;
  unique.nx = nx;
  unique.nxy = nxy;
  if constexpr (kVectorWalk) {
    if (use_avx512) {
      starts.events.resize(static_cast<std::size_t>(16 * unique.capacity));
      unique.events = starts.events.data();
      if constexpr (kPerRay) unique.prob = prob;
      if constexpr (kTouched) {
        // Visit marks of free cells, 32 bits per cell (the lanes scatter them).
        if (scratch.free_marks.size() != grid.size()) {
          scratch.free_marks.assign(grid.size(), 0);
          scratch.free_generation = 0;
        }
        if (++scratch.free_generation == 0) {
          std::fill(scratch.free_marks.begin(), scratch.free_marks.end(), 0u);
          scratch.free_generation = 1;
        }
        unique.free_marks = scratch.free_marks.data();
        unique.free_gen = scratch.free_generation;
      }
    }
  }
#endif
  for (int row = rect.row_begin; row < rect.row_end; ++row) {
    const float* dir = rays.dirs.data() + 3 * (static_cast<std::size_t>(row) * rays.cols + rect.col_begin);
#ifdef VANTAGE_HAVE_AVX512
    const int walks =
        use_avx512 ? setupRowAvx512(view, dir, row_len, starts) : setupRowScalar(view, dir, row_len, starts);
    if constexpr (kVectorWalk) {
      if (use_avx512) {
        walkRowAvx512<kPerRay, kTouched>(unique, starts, walks);
        in_grid += walks;
        continue;
      }
    }
#else
    const int walks = setupRowScalar(view, dir, row_len, starts);
#endif
    for (int r = 0; r < walks; ++r) {
      // The walk state in scalars (no stack array on the loop-carried chain), axis choice and
      // updates branch-free: same selection rule and same sums as detail::walkRay.
      std::int64_t tx = starts.t[0][r], ty = starts.t[1][r], tz = starts.t[2][r];
      const std::int64_t dtx = starts.dt[0][r], dty = starts.dt[1][r], dtz = starts.dt[2][r];
      [[maybe_unused]] const double inv_dtx = starts.inv_dt[0][r], inv_dty = starts.inv_dt[1][r],
                                    inv_dtz = starts.inv_dt[2][r];
      const std::int64_t dcell[3] = {starts.dcell[0][r], starts.dcell[1][r], starts.dcell[2][r]};
      std::int64_t cell = starts.cell[r];
      std::int64_t packed = starts.packed[r];
      const std::int64_t packed_start = packed;
      [[maybe_unused]] const std::uint8_t* cube =
          kSkip ? cubes + static_cast<std::size_t>(starts.octant[r]) * grid.size() : nullptr;
      double visibility = 1.0;
      [[maybe_unused]] double ray_sig = 0.0, ray_oa = 0.0, ray_uv = 0.0;  // added to the view's at the end
      // The ray stops at its first occupied cell; RSV counts the stop when the next cell along the
      // ray lies inside the grid and is unknown.
      const auto stopAtOccupied = [&](bool fresh, int axis) {
        occupied += fresh;
        if (unseen != nullptr && unseen[cell] != 0) {
          const int face = entryFace(starts, static_cast<std::size_t>(r), cell, nx, nxy);
          if (face >= 0 && (unseen[cell] >> face & 1u) != 0) face_hits.push_back(cell);
        }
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
          ray_sig += h;
          const double vis_unk = visibility * static_cast<double>(unk);
          ray_oa += vis_unk * h;
          ray_uv += vis_unk;
          const bool fresh = marks[ci] != gen;
          marks[ci] = gen;
          if constexpr (kTouched) touched += fresh;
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
      if constexpr (kPerRay) {
        sig += ray_sig;
        oa += ray_oa;
        uv += ray_uv;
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
#ifdef VANTAGE_HAVE_AVX512
  // The vectorised walk's sums (all zero when it did not run). It saw the rays in the same order
  // as the scalar walk would have, and one of the two ran for the whole view.
  fig += unique.fig;
  sig += unique.sig;
  oa += unique.oa;
  uv += unique.uv;
  if constexpr (kTouched) touched += unique.touched_free + unique.unknown + unique.occupied;
  vuv += unique.vuv;
  rsv += unique.rsv;
  occupied += unique.occupied;
  unknown += unique.unknown;
  steps += unique.steps;
  skipped += unique.steps - unique.visits;
#endif
  s.fig = fig;
  s.sig = sig;
  s.occlusion_aware = oa;
  s.unobserved_voxel = uv;
  s.vuv = vuv;
  s.rsv = rsv;
  s.occupied = occupied;
  s.unseen_faces = countDistinct(face_hits);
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
  if (fields == TraceFields::kPerRaySums) {
    return traceFast<true, false, false>(grid, sensor_pose, rays, max_range, scratch);
  }
  if (grid.free_cube.size() == 8 * grid.size())
    return traceFast<false, true>(grid, sensor_pose, rays, max_range, scratch);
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
