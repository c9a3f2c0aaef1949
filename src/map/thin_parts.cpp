#include "vantage/map/thin_parts.h"

#include <string>

#include "vantage/core/error.h"

namespace vantage::map {

namespace {

// The faces of cell (i, j, k) whose neighbour is free (DenseGrid::seen_faces numbering: bit 2a the
// lower face along axis a, 2a + 1 the upper); a neighbour beyond the grid is not free.
std::uint8_t freeFaces(const DenseGrid& g, int i, int j, int k) {
  const int at[3] = {i, j, k}, dims[3] = {g.nx, g.ny, g.nz};
  const std::ptrdiff_t stride[3] = {1, g.nx, static_cast<std::ptrdiff_t>(g.nx) * g.ny};
  const std::size_t c = g.index(i, j, k);
  std::uint8_t mask = 0;
  for (int a = 0; a < 3; ++a) {
    if (at[a] > 0 && g.cls[c - stride[a]] == VoxelClass::kFree) mask |= static_cast<std::uint8_t>(1u << (2 * a));
    if (at[a] + 1 < dims[a] && g.cls[c + stride[a]] == VoxelClass::kFree)
      mask |= static_cast<std::uint8_t>(1u << (2 * a + 1));
  }
  return mask;
}

// The faces of `faces` whose opposite face is in it too (free space on both sides along an axis).
std::uint8_t bothSides(std::uint8_t faces) {
  std::uint8_t mask = 0;
  for (int a = 0; a < 3; ++a) {
    const auto pair = static_cast<std::uint8_t>(3u << (2 * a));
    if ((faces & pair) == pair) mask |= pair;
  }
  return mask;
}

// The faces of cell (i, j, k) that count as a side left to see by `rule` (the one copy of the rule).
std::uint8_t unseenFacesOf(const DenseGrid& g, int i, int j, int k, UnseenFaces rule) {
  const std::size_t c = g.index(i, j, k);
  if (rule == UnseenFaces::kNone || g.cls[c] != VoxelClass::kOccupied || !(g.flags[c] & kFlagInBox) ||
      g.seen_faces[c] == kAllFaces)
    return 0;
  const std::uint8_t open = rule == UnseenFaces::kThin ? bothSides(freeFaces(g, i, j, k)) : freeFaces(g, i, j, k);
  return static_cast<std::uint8_t>(open & ~g.seen_faces[c]);
}

void checkFaceArrays(const DenseGrid& g, const char* who) {
  const std::size_t n = g.size();
  if (g.cls.size() != n || g.flags.size() != n || g.seen_faces.size() != n)
    throw Error(std::string(who) + ": the grid's cls, flags and seen_faces must hold nx*ny*nz = " +
                std::to_string(n) + " cells");
}

}  // namespace

ThinCounts countThinOccupied(const DenseGrid& g, const Aabb& region) {
  ThinCounts c;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const std::size_t n = g.index(i, j, k);
        if (g.cls[n] != VoxelClass::kOccupied || !(g.flags[n] & kFlagInBox) || !region.contains(g.cellCenter(i, j, k)))
          continue;
        ++c.occupied;
        if (bothSides(freeFaces(g, i, j, k)) != 0) ++c.thin;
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
  if (rule == UnseenFaces::kNone || g.seen_faces.empty()) {
    g.unseen_faces.clear();
    return;
  }
  checkFaceArrays(g, "map::markUnseenFaces");
  g.unseen_faces.assign(g.size(), 0);
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) g.unseen_faces[g.index(i, j, k)] = unseenFacesOf(g, i, j, k, rule);
}

std::size_t countUnseenFaceCells(const DenseGrid& g, const Aabb& region, UnseenFaces rule) {
  if (g.seen_faces.empty()) return 0;
  checkFaceArrays(g, "map::countUnseenFaceCells");
  std::size_t count = 0;
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i)
        if (region.contains(g.cellCenter(i, j, k)) && unseenFacesOf(g, i, j, k, rule) != 0) ++count;
  return count;
}

}  // namespace vantage::map
