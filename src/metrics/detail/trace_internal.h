#pragma once
/// @file
/// Internals shared by the three parts of the per-view trace (not installed): trace.cpp (the
/// entry points, the walks' set-up and the scalar walks), trace_reference.cpp (tracePlain, the
/// plain branching walk the others are checked against) and trace_avx512.cpp (the set-up and the
/// walks eight rays per instruction). All three are built without floating-point contraction, so
/// the scalar and the vectorised arithmetic give the same bits.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "vantage/map/dense_grid.h"
#include "vantage/metrics/trace.h"

#if defined(__x86_64__) && defined(__GNUC__)
#define VANTAGE_HAVE_AVX512 1
// The features the vectorised functions need (checked at run time by cpuHasAvx512()); their
// declarations carry it too, so that every caller sees one target.
#define VANTAGE_AVX512_TARGET __attribute__((target("avx512f,avx512cd,avx512dq,avx512vl")))
#endif

namespace vantage::metrics::detail {

/// Throws vantage::Error unless the grid's arrays match its size and max_range > 0.
void checkGrid(const map::DenseGrid& grid, double max_range);
/// The next visit-mark generation of `scratch` for `grid` (marks cleared when it wraps).
std::uint8_t nextGeneration(const map::DenseGrid& grid, TraceScratch& scratch);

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

// Fixed point of the fast walk: ray parameters in units of 2^-40 m (about 1e-12 m), so the axis
// choice and the updates are integer compares, conditional moves and adds. Values are clamped
// below 2^61 so sums never overflow; an axis that far away is never chosen.
constexpr double kFixedScale = 1099511627776.0;  // 2^40 per metre
constexpr double kFixedCap = 2097152.0;          // 2^21 m: 2^61 in fixed point
// Crossing parameter of an axis that never steps: larger than every finite crossing (finite, so
// 0 * it is 0).
constexpr double kNever = 1e300;

// What the set-up of one view's walks needs.
struct SetupView {
  Eigen::Matrix3d rot;     // sensor to world
  double p[3];             // sensor origin in cell units
  int n[3];                // cells per axis
  std::int64_t stride[3];  // flat index step per axis
  double inv_res;
  double max_range;
};

inline std::int64_t toFixed(double t) {
  return static_cast<std::int64_t>(std::min(t, kFixedCap) * kFixedScale + 0.5);
}

// The face (map::DenseGrid::seen_faces numbering) through which walk `w` of `st` entered `cell`,
// or -1 when the walk started there. The walk crossed |cell_a - start_a| faces along each axis a;
// the face it entered `cell` through is its last crossing, the one with the latest parameter
// t_a + (m_a - 1) dt_a. Equal parameters are taken z first, then y, then x (the walk's rule), so
// of tied axes x was crossed last. `nx`, `nxy`: cells per row and per layer.
inline int entryFace(const RayStarts& st, std::size_t w, std::int64_t cell, std::int64_t nx, std::int64_t nxy) {
  const std::int64_t start = st.cell[w];
  const std::int64_t to[3] = {cell % nx, (cell % nxy) / nx, cell / nxy};
  const std::int64_t from[3] = {start % nx, (start % nxy) / nx, start / nxy};
  int face = -1;
  std::int64_t last = -1;
  for (int a = 0; a < 3; ++a) {
    const std::int64_t m = to[a] > from[a] ? to[a] - from[a] : from[a] - to[a];
    if (m == 0) continue;
    const std::int64_t t = st.t[a][w] + (m - 1) * st.dt[a][w];
    if (t > last) {
      last = t;
      face = 2 * a + (st.dcell[a][w] > 0 ? 0 : 1);
    }
  }
  return face;
}

// The cells of `hits` (unsorted, repeats allowed), each once; `hits` is sorted on return.
inline std::int64_t countDistinct(std::vector<std::int64_t>& hits) {
  std::sort(hits.begin(), hits.end());
  return std::unique(hits.begin(), hits.end()) - hits.begin();
}

// What the vectorised walks read and where they add their sums.
struct UniqueWalk {
  const map::VoxelClass* cls;
  const std::uint8_t* flags;
  const float* ent;
  const std::uint8_t* cubes;  // free_cube, 8 * cells bytes
  std::int64_t cells;         // nx * ny * nz
  std::int64_t range_fixed;
  std::uint8_t* marks;
  std::uint8_t gen;
  std::int64_t* events;   // 16 lanes x capacity
  std::int64_t capacity;  // events per lane: more than the cells of any ray
  // The all-fields walk (kAll) only: per-ray sums' inputs and the free cells' visit marks.
  const float* prob = nullptr;
  std::uint32_t* free_marks = nullptr;  // one per cell
  std::uint32_t free_gen = 0;
  // map::DenseGrid::unseen_faces (nullptr: none): the occupied cells a ray enters through such a
  // face go to face_hits. `starts` is the row's set-up (for entryFace()).
  const std::uint8_t* unseen = nullptr;
  std::vector<std::int64_t>* face_hits = nullptr;
  const RayStarts* starts = nullptr;
  std::int64_t nx = 0, nxy = 0;
  // Sums, added to.
  double fig = 0.0, sig = 0.0, oa = 0.0, uv = 0.0;
  std::int64_t vuv = 0, rsv = 0, occupied = 0, unknown = 0, steps = 0, visits = 0, touched_free = 0;
};

// Sets up one row of walks, scalar (defined in trace.cpp).
int setupRowScalar(const SetupView& v, const float* dir, int count, RayStarts& out);

#ifdef VANTAGE_HAVE_AVX512
/// The CPU has what the vectorised code needs, and VANTAGE_DISABLE_AVX512 is unset or "0".
bool cpuHasAvx512();
/// setupRowScalar() eight rays at a time (trace_avx512.cpp).
VANTAGE_AVX512_TARGET int setupRowAvx512(const SetupView& v, const float* dir, int count, RayStarts& out);
/// The walks of one set-up row in AVX-512 lanes (trace_avx512.cpp; instantiated for every
/// combination of the flags).
template <bool kAll, bool kTouched>
VANTAGE_AVX512_TARGET void walkRowAvx512(UniqueWalk& u, const RayStarts& st, int walks);
#endif

}  // namespace vantage::metrics::detail
