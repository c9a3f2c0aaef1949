#pragma once
/// @file
/// Amanatides-Woo voxel traversal of one ray through a DenseGrid, clipped to the grid box.
/// Header-only so the per-cell visitor inlines into the caller's loop (no virtual call, no
/// allocation per ray or per cell).

#include <cmath>
#include <cstdint>
#include <limits>

#include "vantage/core/types.h"
#include "vantage/map/dense_grid.h"

namespace vantage::metrics::detail {

/// Why a walk ended.
enum class WalkEnd : std::uint8_t {
  kMissed,    ///< the segment [0, max_range] never enters the grid
  kStopped,   ///< the visitor asked to stop (e.g. an occupied cell)
  kMaxRange,  ///< the next cell would be entered at or beyond max_range
  kLeftGrid,  ///< the ray left the grid
};

struct WalkResult {
  WalkEnd end = WalkEnd::kMissed;
  /// After kStopped: flat index of the cell the ray would enter next, or -1 when that cell lies
  /// outside the grid.
  std::int64_t next_cell = -1;
  /// After kStopped: the face of the stopped cell the ray entered it through
  /// (map::DenseGrid::seen_faces numbering: 2a lower, 2a + 1 upper face along axis a), or -1 when
  /// the walk started in that cell.
  int entry_face = -1;
};

/// `rot` applied to the sensor-frame direction (x, y, z), each component summed in this fixed
/// order, so every trace (plain, scalar or vectorised set-up) turns a ray into the same bits.
inline Vec3 rotateDirection(const Eigen::Matrix3d& rot, double x, double y, double z) {
  return Vec3((rot(0, 0) * x + rot(0, 1) * y) + rot(0, 2) * z, (rot(1, 0) * x + rot(1, 1) * y) + rot(1, 2) * z,
              (rot(2, 0) * x + rot(2, 1) * y) + rot(2, 2) * z);
}

/// Visits, in order, every cell that the open segment from `origin` (world, metres) along the
/// unit direction `dir` up to `max_range` metres passes through, starting at the first cell inside
/// the grid. `visit(std::size_t flat_index)` returns false to stop the walk at that cell.
/// Exact cell sequence up to floating-point ties (a ray through an edge or corner steps one axis
/// at a time, so it also visits one of the cells beside the edge).
template <class Visit>
inline WalkResult walkRay(const map::DenseGrid& grid, const Vec3& origin, const Vec3& dir, double max_range,
                          Visit&& visit) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double inv_res = 1.0 / grid.resolution;
  const int n[3] = {grid.nx, grid.ny, grid.nz};
  double p[3], d[3];  // origin in cell units; direction in cells per metre
  for (int a = 0; a < 3; ++a) {
    p[a] = (origin[a] - grid.origin[a]) * inv_res;
    d[a] = dir[a] * inv_res;
  }
  // Slab clip of [0, max_range] against the grid box.
  double t0 = 0.0, t1 = max_range;
  double inv[3] = {0.0, 0.0, 0.0};
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0.0) {
      if (p[a] < 0.0 || p[a] >= n[a]) return {};
      continue;
    }
    inv[a] = 1.0 / d[a];
    double ta = -p[a] * inv[a], tb = (n[a] - p[a]) * inv[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 < t1)) return {};

  int c[3], step[3];
  double t_max[3], t_delta[3];
  const std::int64_t stride[3] = {1, grid.nx, static_cast<std::int64_t>(grid.nx) * grid.ny};
  for (int a = 0; a < 3; ++a) {
    int ca = static_cast<int>(std::floor(p[a] + t0 * d[a]));
    ca = std::min(std::max(ca, 0), n[a] - 1);
    c[a] = ca;
    // Crossings by multiplying with 1 / d (one division per axis per ray).
    if (d[a] > 0.0) {
      step[a] = 1;
      t_max[a] = (ca + 1 - p[a]) * inv[a];
      t_delta[a] = inv[a];
    } else if (d[a] < 0.0) {
      step[a] = -1;
      t_max[a] = (ca - p[a]) * inv[a];
      t_delta[a] = -inv[a];
    } else {
      step[a] = 0;
      t_max[a] = kInf;
      t_delta[a] = kInf;
    }
  }
  std::int64_t cell = c[0] + stride[1] * c[1] + stride[2] * c[2];
  int entered = -1;  // the axis of the last step
  for (;;) {
    const int a = t_max[0] < t_max[1] ? (t_max[0] < t_max[2] ? 0 : 2) : (t_max[1] < t_max[2] ? 1 : 2);
    if (!visit(static_cast<std::size_t>(cell))) {
      const int next = c[a] + step[a];
      WalkResult r{WalkEnd::kStopped, -1};
      if (step[a] != 0 && next >= 0 && next < n[a]) r.next_cell = cell + step[a] * stride[a];
      if (entered >= 0) r.entry_face = 2 * entered + (step[entered] > 0 ? 0 : 1);
      return r;
    }
    entered = a;
    if (t_max[a] >= max_range) return {WalkEnd::kMaxRange, -1};
    c[a] += step[a];
    if (c[a] < 0 || c[a] >= n[a]) return {WalkEnd::kLeftGrid, -1};
    cell += step[a] * stride[a];
    t_max[a] += t_delta[a];
  }
}

}  // namespace vantage::metrics::detail
