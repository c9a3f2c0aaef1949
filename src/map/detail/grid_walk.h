#pragma once
/// @file
/// The voxel walk both maps integrate rays with: Amanatides and Woo's traversal of a segment,
/// clipped to a grid box, visiting every cell the segment crosses once (the partial model's
/// W_box voxels, the environment map's cells).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

#include "vantage/core/types.h"

namespace vantage::map::detail {

struct GridWalk {
  std::ptrdiff_t idx = 0;  ///< the current cell (x fastest)
  int remaining[3] = {0, 0, 0};
  std::ptrdiff_t step[3] = {0, 0, 0};
  double t_max[3] = {0, 0, 0}, t_delta[3] = {0, 0, 0};
  double t_out = 1.0;  ///< where the clipped segment leaves the box (1: its end lies inside)

  /// Starts the walk of a -> b (cell units, the grid's min corner at 0) through lim[0] x lim[1] x
  /// lim[2] cells with the given strides; false when the segment misses the box.
  bool start(const Vec3& a, const Vec3& b, const int lim[3], const std::ptrdiff_t stride[3]) {
    const Vec3 d = b - a;
    double t_in = 0.0;
    t_out = 1.0;
    for (int ax = 0; ax < 3; ++ax) {
      if (std::abs(d[ax]) < 1e-15) {
        if (a[ax] < 0.0 || a[ax] >= static_cast<double>(lim[ax])) return false;
        continue;
      }
      double t0 = (0.0 - a[ax]) / d[ax], t1 = (static_cast<double>(lim[ax]) - a[ax]) / d[ax];
      if (t0 > t1) std::swap(t0, t1);
      t_in = std::max(t_in, t0);
      t_out = std::min(t_out, t1);
      if (t_in > t_out) return false;
    }
    const Vec3 p = a + t_in * d;
    const Vec3 q = a + t_out * d;
    idx = 0;
    for (int ax = 0; ax < 3; ++ax) {
      const int c = std::clamp(static_cast<int>(std::floor(p[ax])), 0, lim[ax] - 1);
      const int e = std::clamp(static_cast<int>(std::floor(q[ax])), 0, lim[ax] - 1);
      idx += c * stride[ax];
      // The walk from cell c to cell e takes exactly |e - c| steps along this axis; an axis
      // whose steps are used up is never stepped again, so rounding cannot leave the box.
      remaining[ax] = std::abs(e - c);
      if (d[ax] > 0.0 && e > c) {
        step[ax] = stride[ax];
        t_delta[ax] = 1.0 / d[ax];
        t_max[ax] = (c + 1 - a[ax]) / d[ax];
      } else if (d[ax] < 0.0 && e < c) {
        step[ax] = -stride[ax];
        t_delta[ax] = -1.0 / d[ax];
        t_max[ax] = (c - a[ax]) / d[ax];
      } else {
        remaining[ax] = 0;
        step[ax] = 0;
        t_delta[ax] = 0.0;
        t_max[ax] = std::numeric_limits<double>::infinity();
      }
    }
    return true;
  }
  /// Steps left after the current cell.
  [[nodiscard]] int steps() const { return remaining[0] + remaining[1] + remaining[2]; }
  /// Moves to the next cell; returns the axis stepped along.
  int next() {
    // Branch-free choice of the axis whose boundary comes first (the pattern is irregular, so a
    // branch here mispredicts often).
    int ax = static_cast<int>(t_max[1] < t_max[0]);
    ax = (t_max[2] < t_max[ax]) ? 2 : ax;
    idx += step[ax];
    if (--remaining[ax] == 0)
      t_max[ax] = std::numeric_limits<double>::infinity();
    else
      t_max[ax] += t_delta[ax];
    return ax;
  }
};

}  // namespace vantage::map::detail
