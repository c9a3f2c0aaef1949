#include "vantage/map/thin_parts.h"

#include <string>

#include "vantage/core/error.h"

namespace vantage::map {

ThinCounts countThinOccupied(const DenseGrid& g, const Aabb& region) {
  ThinCounts c;
  const auto free = [&g](int i, int j, int k) { return g.inside(i, j, k) && g.cls[g.index(i, j, k)] == VoxelClass::kFree; };
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t n = g.index(i, j, k);
        if (g.cls[n] != VoxelClass::kOccupied || !(g.flags[n] & kFlagInBox) || !region.contains(g.cellCenter(i, j, k)))
          continue;
        ++c.occupied;
        if ((free(i - 1, j, k) && free(i + 1, j, k)) || (free(i, j - 1, k) && free(i, j + 1, k)) ||
            (free(i, j, k - 1) && free(i, j, k + 1)))
          ++c.thin;
      }
  return c;
}

UnseenFaces parseUnseenFaces(const std::string& value, const std::string& key) {
  if (value == "none") return UnseenFaces::kNone;
  if (value == "thin") return UnseenFaces::kThin;
  if (value == "all") return UnseenFaces::kAll;
  throw Error(key + ": got '" + value + "', expected one of: none, thin, all");
}

void markUnseenFaces(DenseGrid& g, UnseenFaces rule) {
  const std::size_t n = g.size();
  if (rule == UnseenFaces::kNone || g.seen_faces.empty()) {
    g.unseen_faces.clear();
    return;
  }
  if (g.cls.size() != n || g.flags.size() != n || g.seen_faces.size() != n)
    throw Error("map::markUnseenFaces: the grid's cls, flags and seen_faces must hold nx*ny*nz = " +
                std::to_string(n) + " cells");
  g.unseen_faces.assign(n, 0);
  const int dims[3] = {g.nx, g.ny, g.nz};
  const std::ptrdiff_t stride[3] = {1, g.nx, static_cast<std::ptrdiff_t>(g.nx) * g.ny};
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.index(i, j, k);
        if (g.cls[c] != VoxelClass::kOccupied || !(g.flags[c] & kFlagInBox) || g.seen_faces[c] == kAllFaces) continue;
        const int at[3] = {i, j, k};
        std::uint8_t mask = 0;
        for (int a = 0; a < 3; ++a) {
          const bool lower_free = at[a] > 0 && g.cls[c - stride[a]] == VoxelClass::kFree;
          const bool upper_free = at[a] + 1 < dims[a] && g.cls[c + stride[a]] == VoxelClass::kFree;
          const bool open[2] = {lower_free, upper_free};
          for (int side = 0; side < 2; ++side) {
            const int face = 2 * a + side;
            if (!open[side] || (g.seen_faces[c] >> face & 1u)) continue;
            if (rule == UnseenFaces::kThin && !open[1 - side]) continue;
            mask |= static_cast<std::uint8_t>(1u << face);
          }
        }
        g.unseen_faces[c] = mask;
      }
}

std::size_t countUnseenFaceCells(const DenseGrid& g, const Aabb& region) {
  if (g.unseen_faces.size() != g.size()) return 0;
  std::size_t count = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t c = g.index(i, j, k);
        if (g.unseen_faces[c] != 0 && region.contains(g.cellCenter(i, j, k))) ++count;
      }
  return count;
}

}  // namespace vantage::map
