#include <gtest/gtest.h>

#include <cmath>

#include "vantage/core/error.h"
#include "vantage/eval/coverage.h"
#include "vantage/eval/observability.h"
#include "vantage/sim/mesh.h"

namespace vantage::eval {
namespace {

// A 0.1 m cube whose bottom hovers `gap` metres above a 0.6 m x 0.6 m table top at z = 0.
struct CubeOnTable {
  sim::TriangleMesh cube, table;
  explicit CubeOnTable(double gap) {
    cube = sim::transformed(sim::makeBox(Vec3(0.1, 0.1, 0.1)), Eigen::Affine3d(Eigen::Translation3d(0, 0, 0.05 + gap)));
    table = sim::transformed(sim::makeBox(Vec3(0.6, 0.6, 0.4)), Eigen::Affine3d(Eigen::Translation3d(0, 0, -0.2)));
  }
};

// Faces of the cube whose normal points down (the bottom).
std::vector<bool> bottomFaces(const sim::TriangleMesh& m) {
  std::vector<bool> out;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto c = m.corners(t);
    out.push_back(std::abs(c[0].z() - c[1].z()) < 1e-9 && std::abs(c[1].z() - c[2].z()) < 1e-9 &&
                  c[0].z() < 0.05);
  }
  return out;
}

TEST(Observability, BottomOverTheTableIsHiddenOtherFacesSeen) {
  const CubeOnTable s(0.005);  // 5 mm gap: a ray must run 0.25 m under the cube to get out
  const auto mask = observableFaces(s.cube, {&s.table});
  const auto bottom = bottomFaces(s.cube);
  ASSERT_EQ(mask.size(), s.cube.triangles.size());
  int bottoms = 0;
  for (std::size_t t = 0; t < mask.size(); ++t) {
    if (bottom[t]) ++bottoms;
    EXPECT_EQ(mask[t], bottom[t] ? 0 : 1) << "face " << t;
  }
  EXPECT_EQ(bottoms, 2);
}

TEST(Observability, WithoutTheTableEveryFaceIsSeen) {
  const CubeOnTable s(0.005);
  for (const auto v : observableFaces(s.cube, {})) EXPECT_EQ(v, 1);
}

TEST(Observability, ShortFreeDistanceSeesIntoTheGap) {
  // The bottom sees 5 mm of free space straight down (and 0.1 m up through the cube): enough
  // when 4 mm suffice, not when 0.2 m are needed.
  const CubeOnTable s(0.005);
  const auto bottom = bottomFaces(s.cube);
  ObservabilityRequest near;
  near.min_free_distance = 0.004;
  ObservabilityRequest far;
  far.min_free_distance = 0.2;
  far.max_incidence = 0.3;  // rays within 17 degrees of straight down meet the table by 5.3 mm
  const auto a = observableFaces(s.cube, {&s.table}, near);
  const auto b = observableFaces(s.cube, {&s.table}, far);
  for (std::size_t t = 0; t < bottom.size(); ++t)
    if (bottom[t]) {
      EXPECT_EQ(a[t], 1);
      EXPECT_EQ(b[t], 0);
    }
}

TEST(Observability, SampleSurfaceSkipsMaskedFaces) {
  // Sampling with the mask puts every point on a kept face: none on the hidden bottom (z = gap).
  const CubeOnTable s(0.005);
  const auto mask = observableFaces(s.cube, {&s.table});
  Rng rng(3);
  const PointCloud p = sampleSurface(s.cube.vertices, s.cube.triangles, 1e5, -1e9, rng, mask);
  EXPECT_NEAR(static_cast<double>(p.size()), 1e5 * 5 * 0.01, 1.0);  // five 0.01 m^2 faces
  int on_bottom = 0;
  for (const auto& q : p)
    if (std::abs(q.z() - 0.005f) < 1e-6f && std::abs(q.x()) < 0.0499f && std::abs(q.y()) < 0.0499f) ++on_bottom;
  EXPECT_EQ(on_bottom, 0);
  Rng rng2(3);
  EXPECT_THROW((void)sampleSurface(s.cube.vertices, s.cube.triangles, 1e5, -1e9, rng2, {1, 0}), Error);
}

TEST(Observability, BadRequests) {
  const CubeOnTable s(0.005);
  ObservabilityRequest r;
  r.min_free_distance = 0.0;
  EXPECT_THROW((void)observableFaces(s.cube, {}, r), Error);
  r = {};
  r.max_incidence = 2.0;
  EXPECT_THROW((void)observableFaces(s.cube, {}, r), Error);
  r = {};
  r.directions = 0;
  EXPECT_THROW((void)observableFaces(s.cube, {}, r), Error);
}

}  // namespace
}  // namespace vantage::eval
