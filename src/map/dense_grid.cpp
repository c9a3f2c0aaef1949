#include "vantage/map/dense_grid.h"

#include <algorithm>
#include <string>

#include "vantage/core/error.h"

namespace vantage::map {

void buildFreeCubes(DenseGrid& grid) {
  const std::size_t n = grid.size();
  if (grid.nx < 0 || grid.ny < 0 || grid.nz < 0 || grid.cls.size() != n) {
    throw Error("map::buildFreeCubes: cls holds " + std::to_string(grid.cls.size()) + " cells, the grid " +
                std::to_string(grid.nx) + " x " + std::to_string(grid.ny) + " x " + std::to_string(grid.nz) +
                " needs " + std::to_string(n));
  }
  // One octant at a time on a copy padded by one cell on every side (no bounds checks); the
  // padding holds the cap, as if free space went on beyond the grid's faces.
  const int px = grid.nx + 2, py = grid.ny + 2, pz = grid.nz + 2;
  const std::ptrdiff_t sy = px, sz = static_cast<std::ptrdiff_t>(px) * py;
  std::vector<std::uint8_t> side(static_cast<std::size_t>(px) * py * pz);
  grid.free_cube.assign(8 * n, 0);
  // Whether each cell is free, padded like `side`.
  std::vector<std::uint8_t> free(side.size(), 0);
  for (int k = 0; k < grid.nz; ++k)
    for (int j = 0; j < grid.ny; ++j)
      for (int i = 0; i < grid.nx; ++i) {
        free[static_cast<std::size_t>((i + 1) + sy * (j + 1) + sz * (k + 1))] =
            grid.cls[grid.index(i, j, k)] == VoxelClass::kFree ? 1 : 0;
      }
  std::vector<std::uint8_t> ahead_min(static_cast<std::size_t>(px));
  for (int octant = 0; octant < 8; ++octant) {
    const int dx = (octant & 1) ? -1 : 1, dy = (octant & 2) ? -1 : 1, dz = (octant & 4) ? -1 : 1;
    // The 6 neighbours ahead that lie in rows already done (every e but (1, 0, 0)).
    std::ptrdiff_t ahead[6];
    int m = 0;
    for (int e = 2; e < 8; ++e) ahead[m++] = ((e & 1) ? dx : 0) + sy * ((e & 2) ? dy : 0) + sz * ((e & 4) ? dz : 0);
    std::fill(side.begin(), side.end(), static_cast<std::uint8_t>(kMaxFreeCube));
    std::uint8_t* out = grid.free_cube.data() + static_cast<std::size_t>(octant) * n;
    // Rows from the far corner of the octant, so the neighbours ahead come first.
    for (int kk = 0; kk < grid.nz; ++kk) {
      const int k = dz > 0 ? grid.nz - 1 - kk : kk;
      for (int jj = 0; jj < grid.ny; ++jj) {
        const int j = dy > 0 ? grid.ny - 1 - jj : jj;
        const std::size_t row = static_cast<std::size_t>(sy * (j + 1) + sz * (k + 1));
        // First the minimum over the other rows (no dependence along the row: vectorises), then
        // the running minimum along it.
        const std::uint8_t* r0 = side.data() + row + ahead[0];
        const std::uint8_t* r1 = side.data() + row + ahead[1];
        const std::uint8_t* r2 = side.data() + row + ahead[2];
        const std::uint8_t* r3 = side.data() + row + ahead[3];
        const std::uint8_t* r4 = side.data() + row + ahead[4];
        const std::uint8_t* r5 = side.data() + row + ahead[5];
        std::uint8_t* am = ahead_min.data();
        for (int i = 1; i <= grid.nx; ++i) {
          am[i] = std::min(std::min(std::min(r0[i], r1[i]), std::min(r2[i], r3[i])), std::min(r4[i], r5[i]));
        }
        std::uint8_t* out_row = out + grid.index(0, j, k);
        const std::uint8_t* free_row = free.data() + row;
        std::uint8_t* side_row = side.data() + row;
        std::uint8_t prev = kMaxFreeCube;  // the padding before the row's first cell
        for (int ii = 0; ii < grid.nx; ++ii) {
          const int i = dx > 0 ? grid.nx - ii : ii + 1;  // padded x index
          const std::uint8_t best = std::min(am[i], prev);
          // The cap stays the cap (a cube that reaches beyond the grid).
          const std::uint8_t v = free_row[i] ? static_cast<std::uint8_t>(best + (best < kMaxFreeCube ? 1 : 0)) : std::uint8_t{0};
          side_row[i] = v;
          out_row[i - 1] = v;
          prev = v;
        }
      }
    }
  }
}

}  // namespace vantage::map
