#pragma once
/// @file
/// One ray-tracing pass per candidate view through the dense snapshot of the partial model,
/// gathering everything every information metric and the registration factor need (paper,
/// "View/state evaluation", equations 2-9). A metric is then a cheap function of ViewStats.

#include <cstdint>
#include <vector>

#include "vantage/core/types.h"
#include "vantage/map/dense_grid.h"
#include "vantage/metrics/view_rays.h"

namespace vantage::metrics {

/// What one view's rays touch. A ray r walks (Amanatides-Woo) from the sensor origin through the
/// cells M_r it passes, clipped to the grid, and stops after the first occupied cell (which
/// belongs to M_r), at max_range, or where it leaves the grid. f(x) is the union of the M_r
/// (equation 4). "Unknown" means cls == kUnknown; H is the grid's per-cell entropy (equation 2).
struct ViewStats {
  /// FIG, equation 3: sum of H over the SET of unknown cells in f(x), each cell once. Nats.
  double fig = 0.0;
  /// SIG, equation 5: sum over rays of H over every cell of M_r, a cell touched by k rays
  /// counted k times. As in the paper, all touched cells count (free and occupied cells carry
  /// their own, smaller, entropy), not only unknown ones. Nats.
  double sig = 0.0;
  /// VUV, equations 6-7: unique cells of f(x) flagged kFlagVisibleUnknown (unknown and
  /// 6-adjacent to a free cell).
  std::int64_t vuv = 0;
  /// RSV, equations 8-9 (rear side voxels, Isler et al. 2016): number of rays that stop at an
  /// occupied cell whose next cell along the ray (the cell Amanatides-Woo would enter next)
  /// lies inside the grid and is unknown. Counted per ray, so a rear cell behind several rays
  /// counts several times, as in equation 8.
  std::int64_t rsv = 0;
  /// Occlusion aware (Isler et al. 2016): sum over rays of sum over unknown cells j of M_r of
  /// P_v(j) H(j), with visibility P_v(j) = prod over the cells k before j on the ray of (1 - p_k).
  /// Nats.
  double occlusion_aware = 0.0;
  /// Unobserved voxel (Isler et al. 2016): sum over rays of sum over unknown cells j of M_r of
  /// P_v(j), the visibility-weighted count of unknown cells.
  double unobserved_voxel = 0.0;
  std::int64_t occupied = 0;  ///< unique occupied cells in f(x) (each ray hits at most one)
  /// Unique occupied cells of f(x) that a ray enters through a face flagged in the grid's
  /// map::DenseGrid::unseen_faces (0 when the grid has none): sides of the surface not yet seen.
  std::int64_t unseen_faces = 0;
  std::int64_t unknown = 0;   ///< unique unknown cells in f(x)
  /// Unique cells in f(x). Gathered by TraceFields::kAll only (0 otherwise: the unique-cell walk
  /// may skip free cells, and marking every free cell is what kPerRaySums saves).
  std::int64_t touched = 0;
  std::int64_t rays = 0;      ///< rays cast (including those that miss the grid)
  std::int64_t rays_in_grid = 0;  ///< rays that touch at least one cell
  std::int64_t steps = 0;     ///< cell visits over all rays (the sum of |M_r|)
  /// Cells the walk looked at: `steps` less the free cells skipped (see map::DenseGrid::free_cube).
  std::int64_t visits = 0;
  /// Sensor rays each traced ray stands for (full count / traced count; 1 with full rays).
  /// Per-ray sums (SIG, RSV, occlusion aware, unobserved voxel) are scaled by it in the metrics,
  /// so views traced at different ray densities compare on the scale of the full sensor.
  double ray_weight = 1.0;
};

namespace detail {
/// Where the walks of one image row start, one array per field (trace() sets up a row of rays,
/// then walks them). Arrays hold capacity() entries, a multiple of 8 (the vectorised set-up
/// stores whole registers).
struct RayStarts {
  std::vector<std::int64_t> cell;      ///< flat index of the first cell
  std::vector<std::int64_t> t[3];      ///< next crossing per axis, fixed point
  std::vector<std::int64_t> dt[3];     ///< crossing spacing per axis, fixed point
  std::vector<std::int64_t> dcell[3];  ///< flat index step per axis (0 for an axis that never steps)
  std::vector<std::int64_t> packed;    ///< packed steps-left counters
  std::vector<double> inv_dt[3];       ///< 1 / dt (free-space skipping)
  std::vector<std::int64_t> octant;    ///< the direction's octant, as map::DenseGrid::free_cube indexes it
  /// The vectorised walk's notes of the non-free cells its lanes visit.
  std::vector<std::int64_t> events;
  /// Room for at least n walks (plus a register's worth).
  void reserve(std::size_t n);
};

/// Whether trace() can use AVX-512 on this CPU (x86-64 with AVX-512 F, CD, DQ and VL): the walks'
/// set-up, and the unique-cell walk with free-space skipping, eight rays at a time. Elsewhere the
/// scalar code runs; it gives the same results. Setting the environment variable
/// VANTAGE_DISABLE_AVX512 (to anything but "0") before the first trace makes this false.
bool avx512Available();
}  // namespace detail

/// Per-thread scratch reused across views: per-cell visit marks as a generation counter (a cell
/// is touched in this view when its mark equals the current generation), so no set is built and
/// nothing is cleared between views. One per thread; not shared.
struct TraceScratch {
  /// One byte per cell (a quarter of the memory a 32-bit mark takes, so the marks stay in cache
  /// beside the grid); after 255 views the marks are cleared and the generation restarts.
  std::vector<std::uint8_t> marks;
  std::uint8_t generation = 0;
  /// Visit marks of free cells for the vectorised all-fields walk, as a 32-bit generation.
  std::vector<std::uint32_t> free_marks;
  std::uint32_t free_generation = 0;
  /// The walks' set-up for one image row (internal to trace()).
  detail::RayStarts ray_starts;
  /// The cells hit through an unseen face in the current view (internal to trace()).
  std::vector<std::int64_t> face_hits;
  /// Use AVX-512 where the CPU has it (the default; see detail::avx512Available()). The scalar
  /// code gives the same bits; tests turn this off to check that.
  bool use_avx512 = true;
};

/// Traces `rays` (sensor frame) from `sensor_pose` through `grid` and returns the view's stats.
/// `max_range` in metres (MapConfig::max_range, 1.8 by default). Throws vantage::Error when the
/// grid's arrays do not match its dimensions or max_range is not positive.
/// Fast path: only the rays inside raysReaching() are walked (a view whose frustum misses the
/// grid costs no walk at all) and the cell visitor is branch-free; the result equals
/// tracePlain() field for field (same cells in the same order, same floating-point sums), except
/// where a ray crosses two cell faces less than 2^-40 m (about 1e-12 m) apart: the fast walk's
/// fixed-point crossings tie there and it takes them in its tie order (z, then y, then x), which
/// is also a correct traversal. (Random views never meet this; rays from an origin exactly on a
/// cell face can.)
/// What a trace gathers. Every trace counts fig, vuv, occupied, unknown, rsv, rays and steps; the
/// per-ray sums along the rays (sig, occlusion_aware, unobserved_voxel) with kAll and
/// kPerRaySums, and `touched` (every unique cell, free ones too) with kAll only. Fields not
/// gathered stay 0. kPerRaySums is cheaper than kAll (no visit marks for free cells); kUniqueCells
/// is cheaper still: it only needs the cells that are not free, so on a grid with free_cube it
/// jumps through cubes of free cells.
enum class TraceFields : std::uint8_t { kAll, kPerRaySums, kUniqueCells };

ViewStats trace(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays, double max_range,
                TraceScratch& scratch, TraceFields fields = TraceFields::kAll);

/// The plain reference evaluation, kept for checking trace(): every ray of `rays` is walked with
/// detail::walkRay and a branching visitor. Same contract and result as trace().
ViewStats tracePlain(const map::DenseGrid& grid, const Pose& sensor_pose, const RaySet& rays, double max_range,
                     TraceScratch& scratch);

/// Which rays of a ViewRays to trace.
enum class RayChoice : std::uint8_t {
  kAdaptive,  ///< ViewRays::forView(): the sparsest subset with spacing <= max_spacing_voxels at the grid
  kFull,      ///< every sensor ray
};

/// trace() with the ray set chosen from `rays` for this view.
ViewStats trace(const map::DenseGrid& grid, const Pose& sensor_pose, const ViewRays& rays, double max_range,
                TraceScratch& scratch, RayChoice choice = RayChoice::kAdaptive,
                TraceFields fields = TraceFields::kAll);

/// Registration overlap of SPEC section 6: occupied / (occupied + vuv) among the cells the view
/// touches; 0 when both are 0. The registration factor r(x) is 1 when this reaches
/// UtilityConfig::min_overlap.
double overlap(const ViewStats& stats);

}  // namespace vantage::metrics
