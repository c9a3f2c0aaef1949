#pragma once
/// @file
/// Hand-built DenseGrids for the metric tests and benchmarks: set probabilities cell by cell,
/// then derive classes, entropies and flags the way the map snapshot defines them.

#include <cmath>

#include "vantage/map/dense_grid.h"

namespace vantage::metrics::testing {

/// H(p) = -p ln p - (1-p) ln(1-p), nats (paper, equation 2).
inline double entropyOf(double p) {
  if (p <= 0.0 || p >= 1.0) return 0.0;
  return -p * std::log(p) - (1.0 - p) * std::log(1.0 - p);
}

/// nx x ny x nz cells of `resolution` metres from `origin`, every cell at probability p.
inline map::DenseGrid makeGrid(int nx, int ny, int nz, double resolution = 0.1, const Vec3& origin = Vec3::Zero(),
                               float p = 0.5f) {
  map::DenseGrid g;
  g.origin = origin;
  g.resolution = resolution;
  g.nx = nx;
  g.ny = ny;
  g.nz = nz;
  g.cls.assign(g.size(), map::VoxelClass::kUnknown);
  g.flags.assign(g.size(), 0);
  g.probability.assign(g.size(), p);
  g.entropy.assign(g.size(), 0.0f);
  return g;
}

/// Derives cls and entropy from probability (unknown in [lo, hi]) and the flags: kFlagInBox for
/// every cell off the outer layer when `border` is true (all cells otherwise), and
/// kFlagVisibleUnknown for unknown cells 6-adjacent to a free cell.
inline void finalize(map::DenseGrid& g, bool border = false, double lo = 0.45, double hi = 0.55) {
  for (std::size_t c = 0; c < g.size(); ++c) {
    const double p = g.probability[c];
    g.cls[c] = p < lo ? map::VoxelClass::kFree : (p > hi ? map::VoxelClass::kOccupied : map::VoxelClass::kUnknown);
    g.entropy[c] = static_cast<float>(entropyOf(p));
  }
  const int off[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int k = 0; k < g.nz; ++k) {
    for (int j = 0; j < g.ny; ++j) {
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.index(i, j, k);
        std::uint8_t f = 0;
        const bool edge = i == 0 || j == 0 || k == 0 || i == g.nx - 1 || j == g.ny - 1 || k == g.nz - 1;
        if (!border || !edge) f |= map::kFlagInBox;
        if (g.cls[c] == map::VoxelClass::kUnknown) {
          for (const auto& o : off) {
            const int a = i + o[0], b = j + o[1], d = k + o[2];
            if (g.inside(a, b, d) && g.cls[g.index(a, b, d)] == map::VoxelClass::kFree) {
              f |= map::kFlagVisibleUnknown;
              break;
            }
          }
        }
        g.flags[c] = f;
      }
    }
  }
}

}  // namespace vantage::metrics::testing
