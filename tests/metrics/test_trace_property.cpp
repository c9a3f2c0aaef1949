// Properties on random grids: the traversal visits exactly the cells a brute-force fine-step
// walk finds, and trace() equals a plain set-based evaluation of equations 3-9.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <vector>

#include "vantage/core/rng.h"
#include "hand_grid.h"
#include "vantage/metrics/detail/ray_walk.h"
#include "vantage/metrics/trace.h"

namespace vantage::metrics {
namespace {

// Random unseen-face masks on half the occupied cells (every trace must count the cells a ray
// enters through a marked face alike).
void markRandomUnseenFaces(map::DenseGrid& g, Rng& rng) {
  g.unseen_faces.assign(g.size(), 0);
  for (std::size_t c = 0; c < g.size(); ++c)
    if (g.cls[c] == map::VoxelClass::kOccupied && rng.uniform() < 0.5)
      g.unseen_faces[c] = static_cast<std::uint8_t>(1 + rng.below(63));
}

map::DenseGrid randomGrid(Rng& rng, double p_free, double p_occupied) {
  map::DenseGrid g = testing::makeGrid(20, 17, 13, 0.05, Vec3(-0.3, 0.1, 0.2));
  for (float& p : g.probability) {
    const double u = rng.uniform();
    p = u < p_free ? static_cast<float>(rng.uniform(0.12, 0.44))
                   : (u < p_free + p_occupied ? static_cast<float>(rng.uniform(0.56, 0.97))
                                              : static_cast<float>(rng.uniform(0.45, 0.55)));
  }
  testing::finalize(g, true);
  markRandomUnseenFaces(g, rng);
  return g;
}

Vec3 randomUnit(Rng& rng) {
  for (;;) {
    const Vec3 v(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    if (v.norm() > 0.1 && v.norm() <= 1.0) return v.normalized();
  }
}

struct Cell {
  int i, j, k;
  bool operator==(const Cell&) const = default;
};

Cell cellFromIndex(const map::DenseGrid& g, std::size_t c) {
  return {static_cast<int>(c % g.nx), static_cast<int>((c / g.nx) % g.ny), static_cast<int>(c / (g.nx * g.ny))};
}

// Length of the part of segment [0, max_range] of the ray inside cell c, metres.
double chord(const map::DenseGrid& g, const Cell& c, const Vec3& o, const Vec3& d, double max_range) {
  double t0 = 0.0, t1 = max_range;
  const int idx[3] = {c.i, c.j, c.k};
  for (int a = 0; a < 3; ++a) {
    const double lo = g.origin[a] + idx[a] * g.resolution, hi = lo + g.resolution;
    if (d[a] == 0.0) {
      if (o[a] < lo || o[a] >= hi) return 0.0;
      continue;
    }
    double ta = (lo - o[a]) / d[a], tb = (hi - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return std::max(0.0, t1 - t0);
}

// A 40 x 30 sensor: enough rays for every code path, few enough for 200 views per test.
SensorConfig smallSensor() {
  SensorConfig s;
  s.width = 40;
  s.height = 30;
  return s;
}

// A unique-cell trace `u` against the plain trace `p` of the same view: every field it gathers is
// exactly equal; the per-ray sums and `touched` are not gathered.
void expectSameUniqueCellFields(const ViewStats& u, const ViewStats& p, int view) {
  EXPECT_EQ(u.fig, p.fig) << view;
  EXPECT_EQ(u.vuv, p.vuv) << view;
  EXPECT_EQ(u.rsv, p.rsv) << view;
  EXPECT_EQ(u.occupied, p.occupied) << view;
  EXPECT_EQ(u.unseen_faces, p.unseen_faces) << view;
  EXPECT_EQ(u.unknown, p.unknown) << view;
  EXPECT_EQ(u.steps, p.steps) << view;
  EXPECT_EQ(u.rays, p.rays) << view;
  EXPECT_EQ(u.rays_in_grid, p.rays_in_grid) << view;
  EXPECT_EQ(u.touched, 0) << view;
  EXPECT_EQ(u.sig, 0.0) << view;
  EXPECT_EQ(u.occlusion_aware, 0.0) << view;
  EXPECT_EQ(u.unobserved_voxel, 0.0) << view;
}

TEST(TraceProperty, CellSequenceMatchesFineStepReference) {
  Rng rng(20240611);
  const map::DenseGrid g = randomGrid(rng, 0.3, 0.03);
  const Aabb box = g.bounds();
  const double step = 2e-5;  // metres: 1/2500 of a cell
  int rays_checked = 0, stopped = 0;
  for (int r = 0; r < 300; ++r) {
    // Half the origins inside the grid, half around it (out to 0.4 m beyond).
    const double margin = r % 2 == 0 ? 0.0 : 0.4;
    const Vec3 o(rng.uniform(box.min.x() - margin, box.max.x() + margin), rng.uniform(box.min.y() - margin, box.max.y() + margin),
                 rng.uniform(box.min.z() - margin, box.max.z() + margin));
    const Vec3 d = randomUnit(rng);
    const double max_range = rng.uniform(0.05, 1.6);

    std::vector<Cell> dda;
    const detail::WalkResult w = detail::walkRay(g, o, d, max_range, [&](std::size_t c) {
      dda.push_back(cellFromIndex(g, c));
      return g.cls[c] != map::VoxelClass::kOccupied;
    });
    if (w.end == detail::WalkEnd::kStopped) ++stopped;

    std::vector<Cell> ref;
    for (double t = 0.5 * step; t < max_range; t += step) {
      int i, j, k;
      g.cellOf(o + t * d, i, j, k);
      if (!g.inside(i, j, k)) {
        if (!ref.empty()) break;  // left the (convex) grid
        continue;
      }
      const Cell c{i, j, k};
      if (!ref.empty() && ref.back() == c) continue;
      ref.push_back(c);
      if (g.cls[g.index(i, j, k)] == map::VoxelClass::kOccupied) break;
    }

    // Consecutive traversal cells share a face.
    for (std::size_t n = 1; n < dda.size(); ++n) {
      const int dist = std::abs(dda[n].i - dda[n - 1].i) + std::abs(dda[n].j - dda[n - 1].j) +
                       std::abs(dda[n].k - dda[n - 1].k);
      ASSERT_EQ(dist, 1) << "ray " << r;
    }
    // The reference is an ordered subsequence of the traversal; the traversal may only add cells
    // whose chord is too short for the fine step to sample (rays grazing an edge or corner).
    std::size_t m = 0;
    for (const Cell& c : dda) {
      if (m < ref.size() && ref[m] == c) {
        ++m;
      } else {
        EXPECT_LT(chord(g, c, o, d, max_range), 2 * step) << "ray " << r << " extra cell " << c.i << " " << c.j << " " << c.k;
      }
    }
    EXPECT_EQ(m, ref.size()) << "ray " << r << ": traversal misses reference cells";
    if (!ref.empty()) ++rays_checked;
  }
  EXPECT_GT(rays_checked, 170);  // the inside half and some of the others
  EXPECT_GT(stopped, 10);        // and some stop at an occupied cell
}

TEST(TraceProperty, TraceEqualsSetBasedEvaluationAndFigAtMostSig) {
  Rng rng(99);
  const map::DenseGrid g = randomGrid(rng, 0.4, 0.02);
  SensorConfig s;
  s.width = 24;
  s.height = 18;
  const ViewRays rays(s);
  TraceScratch scratch;
  const Vec3 centre = g.bounds().center();
  for (int view = 0; view < 30; ++view) {
    const Vec3 o = centre + rng.uniform(0.0, 0.9) * randomUnit(rng);
    const Vec3 to = centre + 0.2 * randomUnit(rng) - o;
    const double yaw = std::atan2(to.y(), to.x()), pitch = -std::atan2(to.z(), std::hypot(to.x(), to.y()));
    const Pose pose = poseFromXyzRpy(o.x(), o.y(), o.z(), rng.uniform(-0.3, 0.3), pitch, yaw);
    const double max_range = 1.0;
    const ViewStats st = trace(g, pose, rays, max_range, scratch, RayChoice::kFull);

    std::set<std::size_t> cells;
    double sig = 0.0, oa = 0.0;
    std::int64_t rsv = 0;
    const RaySet& set = rays.full();
    for (int r = 0; r < set.count; ++r) {
      const Vec3 d = pose.linear() * Vec3(set.dirs[3 * r], set.dirs[3 * r + 1], set.dirs[3 * r + 2]).cast<double>();
      double vis = 1.0;
      const detail::WalkResult w = detail::walkRay(g, o, d, max_range, [&](std::size_t c) {
        cells.insert(c);
        sig += g.entropy[c];
        if (g.cls[c] == map::VoxelClass::kUnknown) oa += vis * g.entropy[c];
        vis *= 1.0 - g.probability[c];
        return g.cls[c] != map::VoxelClass::kOccupied;
      });
      if (w.end == detail::WalkEnd::kStopped && w.next_cell >= 0 &&
          g.cls[static_cast<std::size_t>(w.next_cell)] == map::VoxelClass::kUnknown) {
        ++rsv;
      }
    }
    double fig = 0.0;
    std::int64_t vuv = 0, occ = 0;
    for (std::size_t c : cells) {
      if (g.cls[c] == map::VoxelClass::kUnknown) fig += g.entropy[c];
      if (g.flags[c] & map::kFlagVisibleUnknown) ++vuv;
      if (g.cls[c] == map::VoxelClass::kOccupied) ++occ;
    }
    EXPECT_EQ(st.touched, static_cast<std::int64_t>(cells.size())) << view;
    EXPECT_NEAR(st.fig, fig, 1e-9 * (1 + fig)) << view;
    EXPECT_NEAR(st.sig, sig, 1e-9 * (1 + sig)) << view;
    EXPECT_NEAR(st.occlusion_aware, oa, 1e-9 * (1 + oa)) << view;
    EXPECT_EQ(st.vuv, vuv) << view;
    EXPECT_EQ(st.occupied, occ) << view;
    EXPECT_EQ(st.rsv, rsv) << view;
    EXPECT_LE(st.fig, st.sig + 1e-9) << view;
    EXPECT_LE(st.unknown, st.touched);
  }
}

// The fast path (pixel-rectangle culling, branch-free visitor) must give exactly what the plain
// reference gives, for views from everywhere: inside the grid, beside it, far away, looking away.
TEST(TraceProperty, FastTraceEqualsPlainTraceExactly) {
  Rng rng(1234);
  const map::DenseGrid g = randomGrid(rng, 0.4, 0.02);
  const ViewRays rays(smallSensor());
  TraceScratch a, b;
  const Vec3 centre = g.bounds().center();
  int culled = 0, traced = 0;
  std::int64_t unseen_faces = 0;
  for (int view = 0; view < 200; ++view) {
    const Vec3 o = centre + rng.uniform(0.0, 2.5) * randomUnit(rng);
    const Vec3 to = (view % 3 == 0 ? randomUnit(rng) : Vec3(centre + 0.2 * randomUnit(rng) - o));
    const double yaw = std::atan2(to.y(), to.x()), pitch = -std::atan2(to.z(), std::hypot(to.x(), to.y()));
    const Pose pose = poseFromXyzRpy(o.x(), o.y(), o.z(), rng.uniform(-3.0, 3.0), pitch, yaw);
    const double max_range = view % 2 == 0 ? 1.8 : 0.7;
    const RaySet& set = rays.atStride(1 + view % 3);
    const ViewStats f = trace(g, pose, set, max_range, a);
    const ViewStats p = tracePlain(g, pose, set, max_range, b);
    // Without `touched`, every other field is the same.
    const ViewStats q = trace(g, pose, set, max_range, a, TraceFields::kPerRaySums);
    EXPECT_EQ(q.fig, p.fig) << view;
    EXPECT_EQ(q.sig, p.sig) << view;
    EXPECT_EQ(q.occlusion_aware, p.occlusion_aware) << view;
    EXPECT_EQ(q.unobserved_voxel, p.unobserved_voxel) << view;
    EXPECT_EQ(q.vuv, p.vuv) << view;
    EXPECT_EQ(q.rsv, p.rsv) << view;
    EXPECT_EQ(q.occupied, p.occupied) << view;
    EXPECT_EQ(q.unseen_faces, p.unseen_faces) << view;
    EXPECT_EQ(q.unknown, p.unknown) << view;
    EXPECT_EQ(q.steps, p.steps) << view;
    EXPECT_EQ(q.touched, 0) << view;
    // The walk without per-ray sums visits the same cells: every unique-cell field equal.
    const ViewStats u = trace(g, pose, set, max_range, a, TraceFields::kUniqueCells);
    expectSameUniqueCellFields(u, p, view);
    EXPECT_EQ(u.visits, u.steps) << view;  // no free_cube: nothing skipped
    EXPECT_EQ(f.fig, p.fig) << view;
    EXPECT_EQ(f.sig, p.sig) << view;
    EXPECT_EQ(f.occlusion_aware, p.occlusion_aware) << view;
    EXPECT_EQ(f.unobserved_voxel, p.unobserved_voxel) << view;
    EXPECT_EQ(f.vuv, p.vuv) << view;
    EXPECT_EQ(f.rsv, p.rsv) << view;
    EXPECT_EQ(f.occupied, p.occupied) << view;
    EXPECT_EQ(f.unseen_faces, p.unseen_faces) << view;
    EXPECT_LE(f.unseen_faces, f.occupied) << view;
    unseen_faces += p.unseen_faces;
    EXPECT_EQ(f.unknown, p.unknown) << view;
    EXPECT_EQ(f.touched, p.touched) << view;
    EXPECT_EQ(f.rays, p.rays) << view;
    EXPECT_EQ(f.rays_in_grid, p.rays_in_grid) << view;
    EXPECT_EQ(f.steps, p.steps) << view;
    const PixelRect rect = raysReaching(set, pose, g.bounds(), max_range);
    EXPECT_GE(rect.count(), p.rays_in_grid) << view;  // never drops a ray that reaches the grid
    if (rect.count() < set.count) ++culled;
    if (p.rays_in_grid > 0) ++traced;
  }
  EXPECT_GT(culled, 50);  // the culling is exercised
  EXPECT_GT(traced, 50);  // and so is the walk
  EXPECT_GT(unseen_faces, 200);  // and the entry faces
}

// A grid that is mostly free space with a few blobs of occupied and unknown cells, as the partial
// model is around an object: the unique-cell walk with free_cube jumps through free cubes and
// must still give exactly the plain walk's unique-cell fields and |M_r| counts.
TEST(TraceProperty, FreeSpaceSkippingKeepsEveryUniqueCellField) {
  Rng rng(777);
  map::DenseGrid g = testing::makeGrid(36, 30, 24, 0.05, Vec3(-0.9, -0.7, 0.0));
  std::vector<Vec3> blobs;
  for (int b = 0; b < 6; ++b) blobs.push_back(g.bounds().min + Vec3(rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.2), rng.uniform(0.2, 1.0)));
  for (int k = 0; k < g.nz; ++k)
    for (int j = 0; j < g.ny; ++j)
      for (int i = 0; i < g.nx; ++i) {
        const Vec3 q = g.cellCenter(i, j, k);
        float p = static_cast<float>(rng.uniform(0.12, 0.3));  // free
        for (const Vec3& b : blobs) {
          const double r = (q - b).norm();
          if (r < 0.12) p = static_cast<float>(rng.uniform(0.6, 0.95));                    // occupied core
          else if (r < 0.2 && p < 0.45f) p = static_cast<float>(rng.uniform(0.45, 0.55));  // unknown shell
        }
        if (rng.uniform() < 0.002) p = 0.5f;  // a few isolated unknown cells in free space
        g.probability[g.index(i, j, k)] = p;
      }
  testing::finalize(g, true);
  markRandomUnseenFaces(g, rng);
  map::DenseGrid skipping = g;
  map::buildFreeCubes(skipping);
  const ViewRays rays(smallSensor());
  TraceScratch a, b, scalar_scratch;
  scalar_scratch.use_avx512 = false;
  const Vec3 centre = g.bounds().center();
  std::int64_t steps = 0, visits = 0;
  for (int view = 0; view < 200; ++view) {
    // Views from inside the grid, beside it and far away; some look away; ranges that end the
    // rays inside the grid.
    const Vec3 o = centre + rng.uniform(0.0, 2.5) * randomUnit(rng);
    const Vec3 to = (view % 4 == 0 ? randomUnit(rng) : Vec3(centre + 0.4 * randomUnit(rng) - o));
    const double yaw = std::atan2(to.y(), to.x()), pitch = -std::atan2(to.z(), std::hypot(to.x(), to.y()));
    const Pose pose = poseFromXyzRpy(o.x(), o.y(), o.z(), rng.uniform(-3.0, 3.0), pitch, yaw);
    const double max_range = view % 2 == 0 ? 1.8 : rng.uniform(0.2, 1.2);
    const RaySet& set = rays.atStride(1 + view % 3);
    const ViewStats p = tracePlain(g, pose, set, max_range, b);
    const ViewStats u = trace(skipping, pose, set, max_range, a, TraceFields::kUniqueCells);
    expectSameUniqueCellFields(u, p, view);
    EXPECT_LE(u.visits, u.steps) << view;
    // The scalar walk (where AVX-512 ran above) takes the same skips: the same cells looked at.
    const ViewStats scalar = trace(skipping, pose, set, max_range, scalar_scratch, TraceFields::kUniqueCells);
    expectSameUniqueCellFields(scalar, p, view);
    EXPECT_EQ(scalar.visits, u.visits) << view;
    // The per-ray sums need every cell: a kAll trace on the same grid does not skip.
    const ViewStats f = trace(skipping, pose, set, max_range, a);
    EXPECT_EQ(f.sig, p.sig) << view;
    EXPECT_EQ(f.touched, p.touched) << view;
    EXPECT_EQ(f.visits, p.steps) << view;
    steps += u.steps;
    visits += u.visits;
  }
  EXPECT_GT(steps, 100000);                   // the views see the grid
  EXPECT_LT(visits, steps * 2 / 3) << steps;  // and many free cells are skipped
}

// The vectorised set-up and unique-cell walk (AVX-512, eight rays at a time) must give the scalar
// code's bits: every field of every trace equal, for views from inside, beside and far from the
// grid, including axis-aligned rays (direction components exactly 0) from origins on cell faces.
TEST(TraceProperty, Avx512GivesTheScalarResults) {
  if (!detail::avx512Available()) GTEST_SKIP() << "this CPU has no AVX-512: only the scalar code runs";
  Rng rng(4242);
  map::DenseGrid g = randomGrid(rng, 0.5, 0.03);
  map::DenseGrid skipping = g;
  map::buildFreeCubes(skipping);
  SensorConfig s = smallSensor();
  s.width = 41;  // odd: the centre column and row look straight ahead (components exactly 0)
  s.height = 31;
  const ViewRays rays(s);
  TraceScratch vec, sca;
  sca.use_avx512 = false;
  const Vec3 centre = g.bounds().center();
  int axis_aligned = 0;
  for (int view = 0; view < 240; ++view) {
    Pose pose;
    if (view % 4 == 0) {
      // Axis-aligned: the sensor's x along a grid axis, from an origin on a cell face (or corner).
      const Vec3 o = g.origin + g.resolution * Vec3(std::floor(rng.uniform(-4, g.nx + 4)),
                                                    std::floor(rng.uniform(-4, g.ny + 4)), rng.uniform(-4, g.nz + 4));
      const double yaw = (view / 4 % 4) * M_PI / 2, pitch = view % 8 == 0 ? 0.0 : M_PI / 2;
      pose = poseFromXyzRpy(o.x(), o.y(), o.z(), 0.0, pitch, yaw);
      ++axis_aligned;
    } else {
      const Vec3 o = centre + rng.uniform(0.0, 2.5) * randomUnit(rng);
      const Vec3 to = (view % 3 == 0 ? randomUnit(rng) : Vec3(centre + 0.3 * randomUnit(rng) - o));
      const double yaw = std::atan2(to.y(), to.x()), pitch = -std::atan2(to.z(), std::hypot(to.x(), to.y()));
      pose = poseFromXyzRpy(o.x(), o.y(), o.z(), rng.uniform(-3.0, 3.0), pitch, yaw);
    }
    const double max_range = view % 2 == 0 ? 1.8 : rng.uniform(0.2, 1.2);
    // Odd strides give rows whose length is not a multiple of 8 (the vectorised tail).
    const RaySet& set = rays.atStride(1 + view % 5);
    for (const map::DenseGrid* grid : {&g, &skipping}) {
      for (TraceFields fields : {TraceFields::kAll, TraceFields::kPerRaySums, TraceFields::kUniqueCells}) {
        const ViewStats v = trace(*grid, pose, set, max_range, vec, fields);
        const ViewStats c = trace(*grid, pose, set, max_range, sca, fields);
        EXPECT_EQ(v.fig, c.fig) << view;
        EXPECT_EQ(v.sig, c.sig) << view;
        EXPECT_EQ(v.occlusion_aware, c.occlusion_aware) << view;
        EXPECT_EQ(v.unobserved_voxel, c.unobserved_voxel) << view;
        EXPECT_EQ(v.vuv, c.vuv) << view;
        EXPECT_EQ(v.rsv, c.rsv) << view;
        EXPECT_EQ(v.occupied, c.occupied) << view;
        EXPECT_EQ(v.unseen_faces, c.unseen_faces) << view;
        EXPECT_EQ(v.unknown, c.unknown) << view;
        EXPECT_EQ(v.touched, c.touched) << view;
        EXPECT_EQ(v.rays_in_grid, c.rays_in_grid) << view;
        EXPECT_EQ(v.steps, c.steps) << view;
        EXPECT_EQ(v.visits, c.visits) << view;
      }
    }
    // And both equal the plain reference walk, except on the axis-aligned views: a ray from an
    // origin on a cell face can cross two faces less than the fixed-point unit (2^-40 m) apart,
    // and then the fast walk takes them in its tie order (either order is a correct traversal).
    if (view % 4 == 0) continue;
    const ViewStats p = tracePlain(g, pose, set, max_range, sca);
    const ViewStats v = trace(g, pose, set, max_range, vec);
    EXPECT_EQ(v.fig, p.fig) << view;
    EXPECT_EQ(v.sig, p.sig) << view;
    EXPECT_EQ(v.steps, p.steps) << view;
    EXPECT_EQ(v.rsv, p.rsv) << view;
    EXPECT_EQ(v.unseen_faces, p.unseen_faces) << view;
  }
  EXPECT_EQ(axis_aligned, 60);
}

TEST(TraceProperty, RaysReachingIsEmptyBehindAndBeyondRange) {
  SensorConfig s;
  const ViewRays rays(s);
  const Aabb box{Vec3(-0.1, -0.1, -0.1), Vec3(0.1, 0.1, 0.1)};
  // Looking along +x from x = 1: the box is behind.
  EXPECT_TRUE(raysReaching(rays.full(), poseFromXyzRpy(1, 0, 0, 0, 0, 0), box, 1.8).empty());
  // Looking at it from 3 m with 1.8 m range: out of range.
  EXPECT_TRUE(raysReaching(rays.full(), poseFromXyzRpy(-3, 0, 0, 0, 0, 0), box, 1.8).empty());
  // From 1 m in front: the box spans tangents [-0.1/0.9, 0.1/0.9]; the image spans tan(0.385).
  const PixelRect r = raysReaching(rays.full(), poseFromXyzRpy(-1, 0, 0, 0, 0, 0), box, 1.8);
  ASSERT_FALSE(r.empty());
  const double th = std::tan(0.5 * s.fov_h);
  const int expect_cols = static_cast<int>(std::floor((0.1 / 0.9) / th * 0.5 * (s.width - 1))) * 2 + 1;
  EXPECT_NEAR(r.col_end - r.col_begin, expect_cols, 2);
  EXPECT_LT(r.count(), rays.full().count / 4);
  // Inside the box: every ray.
  EXPECT_EQ(raysReaching(rays.full(), Pose::Identity(), box, 1.8).count(), rays.full().count);
}

}  // namespace
}  // namespace vantage::metrics
