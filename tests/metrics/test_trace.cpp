// Metric values on small hand-built grids, worked out by hand.
// Grid: 6 x 3 x 3 cells of 0.1 m from the origin; the sensor sits at the centre of cell (0, 1, 1),
// (0.05, 0.15, 0.15) m, looking along +x, so a straight ray walks cells (0..5, 1, 1).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "vantage/core/error.h"
#include "hand_grid.h"
#include "vantage/metrics/metric.h"
#include "vantage/metrics/near_range.h"
#include "vantage/metrics/trace.h"

namespace vantage::metrics {
namespace {

using testing::entropyOf;
const double kLn2 = std::log(2.0);
constexpr double kTol = 1e-5;  // entropies are stored as floats

SensorConfig sensor(int w, double tan_half_h) {
  SensorConfig s;
  s.width = w;
  s.height = 1;
  s.fov_h = 2 * std::atan(tan_half_h);
  s.fov_v = 0.5;
  return s;
}

map::DenseGrid grid() { return testing::makeGrid(6, 3, 3, 0.1); }
void set(map::DenseGrid& g, int i, int j, int k, float p) { g.probability[g.index(i, j, k)] = p; }
const Pose kAtCell0 = poseFromXyzRpy(0.05, 0.15, 0.15, 0, 0, 0);

ViewStats run(const map::DenseGrid& g, const Pose& pose, const SensorConfig& s, double max_range = 1.8) {
  TraceScratch scratch;
  return trace(g, pose, ViewRays(s).full(), max_range, scratch);
}

// Three rays with tan = +0.25, 0, -0.25 in the x-y plane. The outer ones cross into row j = 2
// (resp. 0) at x = 2.5 cells: each touches (0,1) (1,1) (2,1) then (2,2) (3,2) (4,2) (5,2), 7 cells;
// the centre ray touches (0..5, 1), 6 cells. Union: 3 shared + 3 + 4 + 4 = 14 cells; 20 touches.
TEST(Trace, FigCountsSharedCellsOnceSigPerRay) {
  map::DenseGrid g = grid();
  testing::finalize(g);
  const ViewStats s = run(g, kAtCell0, sensor(3, 0.25));
  EXPECT_EQ(s.rays, 3);
  EXPECT_EQ(s.rays_in_grid, 3);
  EXPECT_EQ(s.touched, 14);
  EXPECT_EQ(s.unknown, 14);
  EXPECT_EQ(s.steps, 20);
  EXPECT_NEAR(s.fig, 14 * kLn2, kTol);
  EXPECT_NEAR(s.sig, 20 * kLn2, kTol);
  EXPECT_EQ(s.occupied, 0);
  EXPECT_EQ(s.rsv, 0);
  EXPECT_EQ(s.vuv, 0);
}

// Three rays with tan = +0.25, 0, -0.25 from the centre of cell (0, 1, 1). Cell (3, 1, 1) is
// occupied: the centre ray enters it at x = 0.3 m, 0.25 m from the sensor. The outer rays cross
// into rows 2 and 0 at x = 0.25 m and walk free cells. Cell (5, 2, 1) is occupied too: the upper
// ray enters it at x = 0.5 m, sqrt(0.45^2 + 0.1125^2) = 0.4638 m away.
TEST(Trace, NearBlockedRaysCountsTheRaysThatMeetAnOccupiedCellWithinTheRange) {
  map::DenseGrid g = grid();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k) set(g, i, j, k, 0.2f);
  set(g, 3, 1, 1, 0.9f);
  set(g, 5, 2, 1, 0.9f);
  testing::finalize(g);
  const RaySet rays = ViewRays(sensor(3, 0.25)).full();
  // The occupied cells span x 0.3 - 0.6, y 0.1 - 0.3, z 0.1 - 0.2.
  const Aabb occ = occupiedBounds(g);
  EXPECT_NEAR((occ.min - Vec3(0.3, 0.1, 0.1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((occ.max - Vec3(0.6, 0.3, 0.2)).norm(), 0.0, 1e-12);
  EXPECT_EQ(nearBlockedRays(g, kAtCell0, rays, 0.2, occ), 0);   // nothing within 0.2 m
  EXPECT_EQ(nearBlockedRays(g, kAtCell0, rays, 0.3, occ), 1);   // the centre ray
  EXPECT_EQ(nearBlockedRays(g, kAtCell0, rays, 0.46, occ), 1);  // the upper ray's cell lies at 0.4638 m
  EXPECT_EQ(nearBlockedRays(g, kAtCell0, rays, 0.47, occ), 2);
  EXPECT_EQ(nearBlockedRays(g, kAtCell0, rays, 0.0, occ), 0);
  // The whole grid as the box gives the same counts (the box only saves walks).
  EXPECT_EQ(nearBlockedRays(g, kAtCell0, rays, 0.47, g.bounds()), 2);
  // The full trace of the same rays is not changed by the near range: it still stops at both.
  TraceScratch scratch;
  EXPECT_EQ(trace(g, kAtCell0, rays, 1.8, scratch).occupied, 2);
  // A sensor 1 m before the grid: no cell within 0.5 m, so no ray is walked or blocked.
  EXPECT_EQ(nearBlockedRays(g, poseFromXyzRpy(-1.0, 0.15, 0.15, 0, 0, 0), rays, 0.5, occ), 0);
  // 1.05 m to cell (3, 1, 1) from there.
  EXPECT_EQ(nearBlockedRays(g, poseFromXyzRpy(-0.75, 0.15, 0.15, 0, 0, 0), rays, 1.06, occ), 1);
  // No occupied cell at all: an empty box.
  map::DenseGrid empty = grid();
  testing::finalize(empty);
  const Aabb none = occupiedBounds(empty);
  EXPECT_GT(none.min.x(), none.max.x());
  EXPECT_EQ(nearBlockedRays(empty, kAtCell0, rays, 1.0, none), 0);
}

TEST(Trace, StopsAtTheFirstOccupiedCellAndCountsTheRearVoxel) {
  map::DenseGrid g = grid();
  set(g, 3, 1, 1, 0.9f);
  testing::finalize(g);
  const ViewStats one = run(g, kAtCell0, sensor(1, 0.1));
  EXPECT_EQ(one.touched, 4);  // cells 0 1 2 and the occupied 3
  EXPECT_EQ(one.unknown, 3);
  EXPECT_EQ(one.occupied, 1);
  EXPECT_EQ(one.rsv, 1);  // cell 4 behind the hit is unknown
  EXPECT_NEAR(one.fig, 3 * kLn2, kTol);
  EXPECT_NEAR(one.sig, 3 * kLn2 + entropyOf(0.9), kTol);

  // The fan: the centre ray stops at cell 3 (4 touches), the outer rays never meet it.
  const ViewStats fan = run(g, kAtCell0, sensor(3, 0.25));
  EXPECT_EQ(fan.touched, 12);
  EXPECT_EQ(fan.occupied, 1);
  EXPECT_EQ(fan.rsv, 1);
  EXPECT_NEAR(fan.fig, 11 * kLn2, kTol);
  EXPECT_NEAR(fan.sig, 17 * kLn2 + entropyOf(0.9), kTol);
}

// tan = 0.05: the outer rays reach y = 2 cells only at x = 10.5, so all three rays walk row
// (.., 1, 1) and stop at the same occupied cell: FIG 3 cells once, SIG 9 touches, RSV 3.
TEST(Trace, RearVoxelIsCountedPerRay) {
  map::DenseGrid g = grid();
  set(g, 3, 1, 1, 0.9f);
  testing::finalize(g);
  const ViewStats s = run(g, kAtCell0, sensor(3, 0.05));
  EXPECT_EQ(s.touched, 4);
  EXPECT_EQ(s.occupied, 1);
  EXPECT_EQ(s.rsv, 3);
  EXPECT_NEAR(s.fig, 3 * kLn2, kTol);
  EXPECT_NEAR(s.sig, 9 * kLn2 + 3 * entropyOf(0.9), kTol);
}

TEST(Trace, NoRearVoxelWhenTheNextCellIsKnownOrOutside) {
  map::DenseGrid g = grid();
  set(g, 3, 1, 1, 0.9f);
  set(g, 4, 1, 1, 0.2f);  // free behind the hit
  testing::finalize(g);
  EXPECT_EQ(run(g, kAtCell0, sensor(1, 0.1)).rsv, 0);

  map::DenseGrid h = grid();
  set(h, 5, 1, 1, 0.9f);  // the last cell: the next one is outside the grid
  testing::finalize(h);
  const ViewStats s = run(h, kAtCell0, sensor(1, 0.1));
  EXPECT_EQ(s.occupied, 1);
  EXPECT_EQ(s.touched, 6);
  EXPECT_EQ(s.rsv, 0);
}

// Cells are entered at t = 0, 0.05, 0.15, 0.25, 0.35, ... m.
TEST(Trace, StopsAtMaxRange) {
  map::DenseGrid g = grid();
  testing::finalize(g);
  EXPECT_EQ(run(g, kAtCell0, sensor(1, 0.1), 0.26).touched, 4);
  EXPECT_EQ(run(g, kAtCell0, sensor(1, 0.1), 0.24).touched, 3);
  EXPECT_EQ(run(g, kAtCell0, sensor(1, 0.1), 0.01).touched, 1);
  EXPECT_EQ(run(g, kAtCell0, sensor(1, 0.1), 100.0).touched, 6);  // then it leaves the grid
  EXPECT_THROW(run(g, kAtCell0, sensor(1, 0.1), 0.0), Error);
}

TEST(Trace, RaysOutsideTheGrid) {
  map::DenseGrid g = grid();
  testing::finalize(g);
  // Behind the grid looking away, and beside it looking along it: nothing touched.
  for (const Pose& p : {poseFromXyzRpy(-0.5, 0.15, 0.15, 0, 0, M_PI), poseFromXyzRpy(0.05, -0.5, 0.15, 0, 0, 0)}) {
    const ViewStats s = run(g, p, sensor(3, 0.25));
    EXPECT_EQ(s.rays, 3);
    EXPECT_EQ(s.rays_in_grid, 0);
    EXPECT_EQ(s.touched, 0);
    EXPECT_EQ(s.steps, 0);
    EXPECT_EQ(s.fig, 0.0);
  }
  // From outside toward the grid: cells entered at t = 0.45, 0.55, 0.65, ... m.
  const Pose before = poseFromXyzRpy(-0.45, 0.15, 0.15, 0, 0, 0);
  EXPECT_EQ(run(g, before, sensor(1, 0.1)).touched, 6);
  EXPECT_EQ(run(g, before, sensor(1, 0.1), 0.6).touched, 2);
  EXPECT_EQ(run(g, before, sensor(1, 0.1), 0.44).touched, 0);
}

// Cells (0,1,1) and (1,1,1) free: the visible unknown cells are their unknown 6-neighbours.
// Along the rays only (2,1,1) is one (touched by all three rays, counted once).
TEST(Trace, VisibleUnknownAndOverlap) {
  map::DenseGrid g = grid();
  set(g, 0, 1, 1, 0.2f);
  set(g, 1, 1, 1, 0.2f);
  testing::finalize(g);
  const ViewStats s = run(g, kAtCell0, sensor(3, 0.25));
  EXPECT_EQ(s.vuv, 1);
  EXPECT_EQ(s.touched, 14);
  EXPECT_EQ(s.unknown, 12);
  EXPECT_NEAR(s.fig, 12 * kLn2, kTol);
  EXPECT_NEAR(s.sig, 14 * kLn2 + 6 * entropyOf(0.2), kTol);
  EXPECT_EQ(overlap(s), 0.0);  // no occupied cell

  set(g, 4, 1, 1, 0.9f);  // the centre ray now stops at (4,1,1)
  testing::finalize(g);
  const ViewStats t = run(g, kAtCell0, sensor(3, 0.25));
  EXPECT_EQ(t.touched, 13);
  EXPECT_EQ(t.occupied, 1);
  EXPECT_EQ(t.vuv, 1);
  EXPECT_EQ(t.rsv, 1);
  EXPECT_DOUBLE_EQ(overlap(t), 0.5);

  ViewStats none;
  EXPECT_EQ(overlap(none), 0.0);
  none.occupied = 3;
  EXPECT_EQ(overlap(none), 1.0);
}

// Cells 0..3 at p = 0.2, 0.5, 0.5, 0.9. Visibility before cell 1: 0.8; before cell 2: 0.8 * 0.5.
TEST(Trace, VisibilityWeightedMetrics) {
  map::DenseGrid g = grid();
  set(g, 0, 1, 1, 0.2f);
  set(g, 3, 1, 1, 0.9f);
  testing::finalize(g);
  const ViewStats s = run(g, kAtCell0, sensor(1, 0.1));
  EXPECT_NEAR(s.occlusion_aware, 0.8 * kLn2 + 0.4 * kLn2, kTol);
  EXPECT_NEAR(s.unobserved_voxel, 1.2, kTol);
  EXPECT_NEAR(s.sig, entropyOf(0.2) + 2 * kLn2 + entropyOf(0.9), kTol);
  EXPECT_NEAR(s.fig, 2 * kLn2, kTol);
  EXPECT_EQ(s.rsv, 1);

  // Per ray: the tan = 0.05 fan repeats the same walk three times.
  const ViewStats f = run(g, kAtCell0, sensor(3, 0.05));
  EXPECT_NEAR(f.occlusion_aware, 3 * 1.2 * kLn2, kTol);
  EXPECT_NEAR(f.unobserved_voxel, 3 * 1.2, kTol);
  EXPECT_NEAR(f.fig, 2 * kLn2, kTol);
}

TEST(Trace, ScratchIsReusedAcrossViewsAndGenerationsWrap) {
  map::DenseGrid g = grid();
  set(g, 4, 1, 1, 0.9f);
  testing::finalize(g);
  const ViewRays rays(sensor(3, 0.25));
  const ViewStats fresh = run(g, kAtCell0, sensor(3, 0.25));
  TraceScratch scratch;
  scratch.marks.assign(g.size(), 0);
  scratch.generation = std::numeric_limits<std::uint8_t>::max() - 1;
  for (int view = 0; view < 4; ++view) {  // crosses the wrap-around
    const ViewStats s = trace(g, kAtCell0, rays.full(), 1.8, scratch);
    EXPECT_EQ(s.touched, fresh.touched) << view;
    EXPECT_NEAR(s.fig, fresh.fig, 1e-12) << view;
  }
  EXPECT_EQ(scratch.generation, 3u);  // max, wrap to 1, 2, 3
}

TEST(Trace, AdaptiveChoiceTracesTheSubset) {
  map::DenseGrid g = testing::makeGrid(20, 20, 20, 0.02);
  testing::finalize(g);
  SensorConfig s;  // 176 x 144
  const ViewRays rays(s);
  TraceScratch scratch;
  const Pose far = poseFromXyzRpy(-0.8, 0.2, 0.2, 0, 0, 0);
  const ViewStats a = trace(g, far, rays, 1.8, scratch, RayChoice::kAdaptive);
  const ViewStats f = trace(g, far, rays, 1.8, scratch, RayChoice::kFull);
  EXPECT_EQ(a.rays, rays.forView(g, far.translation(), 1.8).count);
  EXPECT_EQ(f.rays, 176 * 144);
  EXPECT_LT(a.rays, f.rays);
  // Each traced ray stands for full / traced sensor rays; per-ray metrics are scaled by it.
  EXPECT_DOUBLE_EQ(a.ray_weight, static_cast<double>(f.rays) / static_cast<double>(a.rays));
  EXPECT_DOUBLE_EQ(f.ray_weight, 1.0);
  EXPECT_DOUBLE_EQ(Sig().value(a), a.ray_weight * a.sig);
  EXPECT_DOUBLE_EQ(Fig().value(a), a.fig);
}

TEST(Trace, MismatchedGridThrows) {
  map::DenseGrid g = grid();
  testing::finalize(g);
  g.entropy.pop_back();
  EXPECT_THROW(run(g, kAtCell0, sensor(1, 0.1)), Error);
  map::DenseGrid f = grid();
  testing::finalize(f);
  f.unseen_faces.assign(5, 0);  // neither empty nor one per cell
  EXPECT_THROW(run(f, kAtCell0, sensor(1, 0.1)), Error);
}

// Cell (3, 1, 1) occupied, marked as having unseen faces; the centre ray from cell 0 along +x
// enters it through its lower x face (bit 0), a ray along -x from cell 5 through its upper x face
// (bit 1), a ray down from (3, 1, 2) through its upper z face (bit 5). Every trace (plain, scalar,
// vectorised, each field set) counts the cell once, however many rays enter it that way.
TEST(Trace, UnseenFacesCountTheCellsARayEntersThroughAMarkedFace) {
  map::DenseGrid g = grid();
  set(g, 3, 1, 1, 0.9f);
  testing::finalize(g);
  const std::size_t hit = g.index(3, 1, 1);
  const Pose from_high_x = poseFromXyzRpy(0.55, 0.15, 0.15, 0, 0, M_PI);
  const Pose from_above = poseFromXyzRpy(0.35, 0.15, 0.25, 0, M_PI / 2, 0);
  const auto count = [&](const Pose& pose, const SensorConfig& s) {
    TraceScratch plain, scalar, vec;
    scalar.use_avx512 = false;
    const ViewRays view_rays(s);
    const RaySet& rays = view_rays.full();
    const std::int64_t n = tracePlain(g, pose, rays, 1.8, plain).unseen_faces;
    for (TraceFields f : {TraceFields::kAll, TraceFields::kPerRaySums, TraceFields::kUniqueCells}) {
      EXPECT_EQ(trace(g, pose, rays, 1.8, scalar, f).unseen_faces, n);
      EXPECT_EQ(trace(g, pose, rays, 1.8, vec, f).unseen_faces, n);
    }
    return n;
  };
  EXPECT_EQ(count(kAtCell0, sensor(1, 0.1)), 0);  // no mask: nothing counts
  g.unseen_faces.assign(g.size(), 0);
  g.unseen_faces[hit] = 1u << 1;  // the upper x face only
  EXPECT_EQ(count(kAtCell0, sensor(1, 0.1)), 0);
  EXPECT_EQ(count(from_high_x, sensor(1, 0.1)), 1);
  EXPECT_EQ(count(from_above, sensor(1, 0.1)), 0);
  g.unseen_faces[hit] = 1u << 0 | 1u << 5;  // the lower x and the upper z face
  EXPECT_EQ(count(kAtCell0, sensor(1, 0.1)), 1);
  EXPECT_EQ(count(from_high_x, sensor(1, 0.1)), 0);
  EXPECT_EQ(count(from_above, sensor(1, 0.1)), 1);
  // Three rays into the same cell (RSV counts 3): the cell once.
  TraceScratch scratch;
  const ViewRays three_rays(sensor(3, 0.05));
  const ViewStats three = trace(g, kAtCell0, three_rays.full(), 1.8, scratch);
  EXPECT_EQ(three.rsv, 3);
  EXPECT_EQ(three.unseen_faces, 1);
  EXPECT_EQ(count(kAtCell0, sensor(3, 0.05)), 1);
  // A sensor inside the marked cell enters it through no face.
  EXPECT_EQ(count(poseFromXyzRpy(0.35, 0.15, 0.15, 0, 0, 0), sensor(1, 0.1)), 0);
}

}  // namespace
}  // namespace vantage::metrics
