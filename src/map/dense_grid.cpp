#include "map/dense_grid.h"

#include <algorithm>
#include <string>

#include "core/error.h"

namespace vantage::map {

void buildFreeRadius(DenseGrid& grid) {
  const std::size_t n = grid.size();
  if (grid.nx < 0 || grid.ny < 0 || grid.nz < 0 || grid.cls.size() != n) {
    throw Error("map::buildFreeRadius: cls holds " + std::to_string(grid.cls.size()) + " cells, the grid " +
                std::to_string(grid.nx) + " x " + std::to_string(grid.ny) + " x " + std::to_string(grid.nz) +
                " needs " + std::to_string(n));
  }
  // Work on a copy padded by one cell on every side, so the passes need no bounds checks; the
  // padding holds the largest value, as if free space went on beyond the grid's faces.
  const int px = grid.nx + 2, py = grid.ny + 2, pz = grid.nz + 2;
  const std::ptrdiff_t sy = px, sz = static_cast<std::ptrdiff_t>(px) * py;
  std::vector<std::uint8_t> d(static_cast<std::size_t>(px) * py * pz, kMaxFreeRadius);
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i) {
        d[static_cast<std::size_t>((i + 1) + sy * (j + 1) + sz * (k + 1))] =
            grid.cls[grid.index(i, j, k)] == VoxelClass::kFree ? kMaxFreeRadius : 0;
      }
  // The 13 neighbours that precede a cell in raster order (z, then y, then x slowest to fastest);
  // the backward pass uses their negatives. Two passes give the exact chessboard distance.
  std::ptrdiff_t before[13];
  int m = 0;
  for (int dk = -1; dk <= 0; ++dk)
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const std::ptrdiff_t off = di + sy * dj + sz * dk;
        if (off < 0) before[m++] = off;
      }
  const auto relax = [&](std::size_t c, int sign) {
    if (d[c] == 0) return;
    int best = d[c];
    for (const std::ptrdiff_t off : before) best = std::min(best, d[static_cast<std::size_t>(c + sign * off)] + 1);
    d[c] = static_cast<std::uint8_t>(best);
  };
  for (int k = 1; k <= grid.nz; ++k)
    for (int j = 1; j <= grid.ny; ++j)
      for (int i = 1; i <= grid.nx; ++i) relax(static_cast<std::size_t>(i + sy * j + sz * k), 1);
  for (int k = grid.nz; k >= 1; --k)
    for (int j = grid.ny; j >= 1; --j)
      for (int i = grid.nx; i >= 1; --i) relax(static_cast<std::size_t>(i + sy * j + sz * k), -1);
  grid.free_radius.resize(n);
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i) {
        grid.free_radius[grid.index(i, j, k)] = d[static_cast<std::size_t>((i + 1) + sy * (j + 1) + sz * (k + 1))];
      }
}

}  // namespace vantage::map
