#include "map/dense_grid.h"

#include <algorithm>
#include <string>

#include "core/error.h"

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
  for (int octant = 0; octant < 8; ++octant) {
    const int dx = (octant & 1) ? -1 : 1, dy = (octant & 2) ? -1 : 1, dz = (octant & 4) ? -1 : 1;
    std::ptrdiff_t ahead[7];
    int m = 0;
    for (int e = 1; e < 8; ++e) ahead[m++] = ((e & 1) ? dx : 0) + sy * ((e & 2) ? dy : 0) + sz * ((e & 4) ? dz : 0);
    std::fill(side.begin(), side.end(), static_cast<std::uint8_t>(kMaxFreeCube));
    // Visit cells so that the 7 neighbours ahead come first: from the far corner of the octant.
    for (int kk = 0; kk < grid.nz; ++kk) {
      const int k = dz > 0 ? grid.nz - 1 - kk : kk;
      for (int jj = 0; jj < grid.ny; ++jj) {
        const int j = dy > 0 ? grid.ny - 1 - jj : jj;
        for (int ii = 0; ii < grid.nx; ++ii) {
          const int i = dx > 0 ? grid.nx - 1 - ii : ii;
          const std::size_t c = static_cast<std::size_t>((i + 1) + sy * (j + 1) + sz * (k + 1));
          std::uint8_t v = 0;
          if (grid.cls[grid.index(i, j, k)] == VoxelClass::kFree) {
            int best = kMaxFreeCube;
            for (const std::ptrdiff_t off : ahead) best = std::min<int>(best, side[static_cast<std::size_t>(c + off)]);
            v = static_cast<std::uint8_t>(std::min(best + 1, kMaxFreeCube));
          }
          side[c] = v;
          grid.free_cube[8 * grid.index(i, j, k) + static_cast<std::size_t>(octant)] = v;
        }
      }
    }
  }
}

}  // namespace vantage::map
