#include <gtest/gtest.h>

#include <cmath>

#include "vantage/core/config.h"
#include "vantage/core/error.h"
#include "vantage/core/rng.h"
#include "vantage/registration/icp.h"
#include "vantage/registration/object_cloud.h"

namespace vantage::registration {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The inside corner of a box: faces x = 0, y = 0, z = 0 over [0, size]^2, on a grid.
PointCloud cornerGrid(double size, double spacing) {
  PointCloud c;
  const int n = static_cast<int>(std::round(size / spacing));
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      const float a = static_cast<float>(i * spacing), b = static_cast<float>(j * spacing);
      c.emplace_back(a, b, 0.0f);
      if (i > 0 && j > 0) c.emplace_back(a, 0.0f, b);
      if (i > 0 && j > 0) c.emplace_back(0.0f, a, b);
    }
  }
  return c;
}

// Random points on the same corner (not on the target's grid), with Gaussian noise.
PointCloud cornerRandom(double size, int n, double noise, Rng& rng) {
  PointCloud c;
  for (int k = 0; k < n; ++k) {
    const double a = rng.uniform(0.0, size), b = rng.uniform(0.0, size);
    Vec3 p;
    switch (k % 3) {
      case 0: p = Vec3(a, b, 0.0); break;
      case 1: p = Vec3(a, 0.0, b); break;
      default: p = Vec3(0.0, a, b); break;
    }
    p += Vec3(rng.normal(0.0, noise), rng.normal(0.0, noise), rng.normal(0.0, noise));
    c.push_back(p.cast<float>());
  }
  return c;
}

// A smooth bumpy patch z = h(x, y) (constrains all six degrees of freedom on its own).
double bump(double x, double y) { return 0.03 * std::sin(12.0 * x) * std::cos(9.0 * y) + 0.2 * x * y; }
PointCloud bumpGrid(double size, double spacing) {
  PointCloud c;
  const int n = static_cast<int>(std::round(size / spacing));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j) {
      const double x = i * spacing - size / 2, y = j * spacing - size / 2;
      c.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(bump(x, y)));
    }
  return c;
}
PointCloud bumpRandom(double size, int n, double noise, Rng& rng) {
  PointCloud c;
  for (int k = 0; k < n; ++k) {
    const double x = rng.uniform(-size / 2, size / 2), y = rng.uniform(-size / 2, size / 2);
    c.emplace_back(static_cast<float>(x + rng.normal(0, noise)), static_cast<float>(y + rng.normal(0, noise)),
                   static_cast<float>(bump(x, y) + rng.normal(0, noise)));
  }
  return c;
}

PointCloud transformed(const PointCloud& c, const Pose& t) {
  PointCloud out;
  for (const auto& p : c) out.push_back((t * p.cast<double>()).cast<float>());
  return out;
}

double rotationError(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

RegistrationConfig testConfig() {
  RegistrationConfig c;
  c.max_correspondence = 0.06;
  c.max_iterations = 60;
  return c;
}

// The scan seen from a pose that is off by `truth`: registering must return `truth`.
void expectRecovers(const ObjectCloud& target, const PointCloud& surface_points, const Pose& truth, double tol_t,
                    double tol_r, const RegistrationConfig& config = testConfig()) {
  const PointCloud scan = transformed(surface_points, truth.inverse());
  const IcpResult r = registerPointToPlane(scan, target, Pose::Identity(), config);
  EXPECT_TRUE(r.converged);
  EXPECT_LT((r.transform.translation() - truth.translation()).norm(), tol_t);
  EXPECT_LT(rotationError(r.transform, truth), tol_r);
  EXPECT_GE(r.fitness, 0.95);
  EXPECT_LE(r.fitness, 1.0);
  EXPECT_GT(r.iterations, 1);
}

TEST(ObjectCloud, VoxelDeduplication) {
  ObjectCloud cloud(0.001);
  // Grid points at voxel centres (0.5 mm off the voxel faces).
  const PointCloud grid = transformed(cornerGrid(0.05, 0.002), Pose(Eigen::Translation3d(0.0005, 0.0005, 0.0005)));
  EXPECT_EQ(cloud.append(grid), static_cast<int>(grid.size()));
  EXPECT_EQ(cloud.append(grid), 0);  // the same scan again adds nothing
  EXPECT_EQ(cloud.size(), grid.size());
  // Points a quarter millimetre away fall in the same voxels.
  PointCloud shifted = transformed(grid, Pose(Eigen::Translation3d(0.00025, 0.00025, 0.00025)));
  EXPECT_EQ(cloud.append(shifted), 0);
  // Non-finite points are skipped.
  EXPECT_EQ(cloud.append({Vec3f(NAN, 0, 0), Vec3f(1.0f, 1.0f, 1.0f)}), 1);
  EXPECT_THROW(ObjectCloud(0.0), Error);
  EXPECT_THROW(ObjectCloud(0.001, 2), Error);
}

TEST(ObjectCloud, PlaneNormalsAreUnitAndFaceViewpoint) {
  ObjectCloud cloud(0.001, 8);
  PointCloud plane;
  for (int i = 0; i < 30; ++i)
    for (int j = 0; j < 30; ++j) plane.emplace_back(0.003f * i, 0.003f * j, 0.5f);
  cloud.append(plane, Vec3(0.0, 0.0, 2.0));
  ASSERT_EQ(cloud.normals().size(), plane.size());
  for (const auto& n : cloud.normals()) {
    EXPECT_NEAR(n.norm(), 1.0f, 1e-5f);
    EXPECT_NEAR(n.z(), 1.0f, 1e-5f);  // toward the viewpoint above
  }
  float d2 = 0.0f;
  EXPECT_EQ(cloud.nearest(Vec3f(0.0031f, 0.0f, 0.5f), &d2), 30);  // point (1, 0)
  EXPECT_NEAR(d2, 1e-8f, 1e-9f);
  EXPECT_EQ(cloud.kNearest(Vec3f(0, 0, 0.5f), 3).size(), 3u);
}

TEST(ObjectCloud, MoveKeepsIndexValid) {
  ObjectCloud a(0.001);
  a.append(cornerGrid(0.05, 0.005));
  ObjectCloud b(std::move(a));
  EXPECT_EQ(b.nearest(Vec3f(0.0f, 0.0f, 0.0f)), 0);
  a = std::move(b);
  EXPECT_EQ(a.nearest(Vec3f(0.0f, 0.0f, 0.0f)), 0);
}

TEST(Icp, DeclinesCorrectionWhenAligned) {
  ObjectCloud target;
  target.append(cornerGrid(0.2, 0.004));
  Rng rng(1);
  const PointCloud scan = cornerRandom(0.2, 3000, 0.0, rng);
  const IcpResult r = registerPointToPlane(scan, target, Pose::Identity(), testConfig());
  // Already aligned: ICP cannot lower the cost by kMinImprovement, so the scan is not moved.
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(r.transform.isApprox(Pose::Identity()));
  EXPECT_NEAR(r.fitness, 1.0, 1e-12);
  EXPECT_LT(r.rmse, 5e-4);
  EXPECT_GT(r.cost_initial, 0.0);
  EXPECT_GT(r.cost_final, (1.0 - kMinImprovement) * r.cost_initial);
}

// Two noisy views of a bumpy patch that overlap on half their extent, as consecutive scans do:
// the target over x in [-0.15, 0.05], the scan over [-0.05, 0.15] (metres).
struct PartialViews {
  ObjectCloud target;
  PointCloud scan;  // in the true frame
};
PartialViews partialViews(std::uint64_t seed, double target_noise = 0.001) {
  PartialViews v;
  Rng rng(seed);
  PointCloud t, s;
  for (int k = 0; k < 6000; ++k) {
    const double x = rng.uniform(-0.15, 0.05), y = rng.uniform(-0.1, 0.1);
    t.emplace_back(Vec3(x + rng.normal(0, target_noise), y + rng.normal(0, target_noise),
                        bump(x, y) + rng.normal(0, target_noise)).cast<float>());
  }
  for (int k = 0; k < 3000; ++k) {
    const double x = rng.uniform(-0.05, 0.15), y = rng.uniform(-0.1, 0.1);
    s.emplace_back(Vec3(x + rng.normal(0, 0.001), y + rng.normal(0, 0.001), bump(x, y) + rng.normal(0, 0.001)).cast<float>());
  }
  v.target.append(t, Vec3(0.0, 0.0, 1.0));
  v.scan = s;
  return v;
}

TEST(Icp, NoPositioningErrorLeavesNoisyPartialScanInPlace) {
  // The scan is where it belongs; the half without a partner and the noise must not drag it.
  for (std::uint64_t seed = 10; seed < 13; ++seed) {
    const PartialViews v = partialViews(seed);
    RegistrationConfig config;  // the defaults the reconstruction uses
    const IcpResult r = registerPointToPlane(v.scan, v.target, Pose::Identity(), config);
    EXPECT_LT(r.transform.translation().norm(), 3e-4) << "seed " << seed;
    EXPECT_LT(rotationError(r.transform, Pose::Identity()), 1e-3) << "seed " << seed;
  }
}

TEST(Icp, PositioningErrorIsReduced) {
  // A noisy scan (1 mm) of a box corner taken 5 mm / 0.5 degrees off where the robot believed:
  // the registered scan must lie much closer to the truth than the believed one.
  ObjectCloud target;
  target.append(cornerGrid(0.2, 0.004));
  for (std::uint64_t seed = 20; seed < 23; ++seed) {
    Rng rng(seed);
    const PointCloud truth = cornerRandom(0.2, 3000, 0.001, rng);
    const Vec3 axis = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Vec3 dir = Vec3(rng.normal(), rng.normal(), rng.normal()).normalized();
    const Pose error = Eigen::Translation3d(0.005 * dir) * Eigen::AngleAxisd(0.5 * kPi / 180.0, axis);
    const PointCloud believed = transformed(truth, error);  // where the robot puts the scan
    const IcpResult r = registerPointToPlane(believed, target, Pose::Identity(), RegistrationConfig{});
    ASSERT_TRUE(r.converged) << "seed " << seed;
    const Pose residual = r.transform * error;  // identity when the correction undoes the error
    double before = 0.0, after = 0.0;           // mean point displacement, metres
    for (const auto& p : truth) {
      before += (error * p.cast<double>() - p.cast<double>()).norm();
      after += (residual * p.cast<double>() - p.cast<double>()).norm();
    }
    before /= static_cast<double>(truth.size());
    after /= static_cast<double>(truth.size());
    EXPECT_GT(before, 0.003) << "seed " << seed;
    EXPECT_LT(after, 0.1 * before) << "seed " << seed;
  }
}

TEST(Icp, RecoversSmallTransformOnCorner) {
  ObjectCloud target;
  target.append(cornerGrid(0.2, 0.004));
  Rng rng(2);
  const PointCloud surface = cornerRandom(0.2, 3000, 0.0, rng);
  const Pose truth = Eigen::Translation3d(0.02, -0.015, 0.01) *
                     Eigen::AngleAxisd(3.0 * kPi / 180.0, Vec3(1.0, 2.0, -0.5).normalized());
  expectRecovers(target, surface, truth, 1e-4, 1e-3);
}

TEST(Icp, RecoversSmallTransformOnBumpyPatch) {
  ObjectCloud target;
  target.append(bumpGrid(0.3, 0.003));
  Rng rng(3);
  const PointCloud surface = bumpRandom(0.24, 4000, 0.0, rng);
  const Pose truth = Eigen::Translation3d(-0.01, 0.02, 0.005) * Eigen::AngleAxisd(2.0 * kPi / 180.0, Vec3::UnitZ()) *
                     Eigen::AngleAxisd(1.5 * kPi / 180.0, Vec3::UnitX());
  // Its tangential motions are held by the relief alone, more weakly than min_constraint's
  // default lets ICP move: with a lower value it recovers the whole pose ...
  RegistrationConfig loose = testConfig();
  loose.min_constraint = 0.001;
  expectRecovers(target, surface, truth, 5e-4, 3e-3, loose);
  // ... with the default it corrects what the relief holds firmly and leaves the rest, and is
  // never further from the truth than where it started.
  const PointCloud scan = transformed(surface, truth.inverse());
  const IcpResult r = registerPointToPlane(scan, target, Pose::Identity(), testConfig());
  const double start_t = truth.translation().norm(), start_r = rotationError(Pose::Identity(), truth);
  EXPECT_LE((r.transform.translation() - truth.translation()).norm(), start_t);
  EXPECT_LE(rotationError(r.transform, truth), start_r);
}

TEST(Icp, RecoversWithNoise) {
  ObjectCloud target;
  target.append(cornerGrid(0.2, 0.004));
  Rng rng(4);
  const PointCloud surface = cornerRandom(0.2, 4000, 0.001, rng);  // 1 mm sigma
  const Pose truth = Eigen::Translation3d(-0.02, 0.01, 0.025) * Eigen::AngleAxisd(-4.0 * kPi / 180.0, Vec3::UnitZ());
  expectRecovers(target, surface, truth, 1.5e-3, 3e-3);
  const IcpResult r = registerPointToPlane(transformed(surface, truth.inverse()), target, Pose::Identity(), testConfig());
  EXPECT_NEAR(r.rmse, 0.001, 0.0005);  // the residual is the noise
}

TEST(Icp, StartsFromInitialGuess) {
  ObjectCloud target;
  target.append(cornerGrid(0.2, 0.004));
  Rng rng(5);
  const PointCloud surface = cornerRandom(0.2, 3000, 0.0, rng);
  // 30 cm away: far beyond max_correspondence, but the initial guess is within 2 cm.
  const Pose truth = Eigen::Translation3d(0.3, 0.0, 0.1) * Eigen::AngleAxisd(0.3, Vec3::UnitZ());
  const PointCloud scan = transformed(surface, truth.inverse());
  const Pose guess = Eigen::Translation3d(0.29, 0.01, 0.1) * Eigen::AngleAxisd(0.28, Vec3::UnitZ());
  const IcpResult r = registerPointToPlane(scan, target, guess, testConfig());
  EXPECT_TRUE(r.converged);
  EXPECT_LT((r.transform.translation() - truth.translation()).norm(), 1e-4);
  EXPECT_LT(rotationError(r.transform, truth), 1e-3);
}

TEST(Icp, TinyOverlapIsNotConverged) {
  ObjectCloud target;
  target.append(cornerGrid(0.2, 0.004));
  // A plane z = 0 over [0.17, 1.0]^2: only about 0.1 % of it lies over the target.
  PointCloud scan;
  for (int i = 0; i < 60; ++i)
    for (int j = 0; j < 60; ++j) scan.emplace_back(0.17f + 0.014f * i, 0.17f + 0.014f * j, 0.0f);
  const Pose initial = Eigen::Translation3d(0.001, 0.0, 0.003) * Pose::Identity();
  const IcpResult r = registerPointToPlane(scan, target, initial, testConfig());
  EXPECT_FALSE(r.converged);
  EXPECT_TRUE(r.transform.isApprox(initial));
  EXPECT_GE(r.fitness, 0.0);
  EXPECT_LT(r.fitness, testConfig().min_fitness);
}

TEST(Icp, CorrectionWithLessThanHalfOverlapIsRejectedByDefault) {
  // 40 % of the scan lies on the target corner (seen from a pose off by 3 mm), 60 % on a far
  // plane with no counterpart: ICP recovers the offset from the overlap, but a correction
  // resting on 40 % of the points is accepted only when min_fitness allows it.
  ObjectCloud target;
  target.append(cornerGrid(0.2, 0.004));
  Rng rng(5);
  const Pose truth = Eigen::Translation3d(0.003, -0.002, 0.002) * Pose::Identity();
  PointCloud scan = transformed(cornerRandom(0.2, 2000, 0.0, rng), truth.inverse());
  for (int i = 0; i < 50; ++i)
    for (int j = 0; j < 60; ++j) scan.emplace_back(0.6f + 0.004f * i, 0.6f + 0.004f * j, 0.5f);
  RegistrationConfig c = testConfig();
  ASSERT_EQ(c.min_fitness, 0.5);  // the default
  const IcpResult strict = registerPointToPlane(scan, target, Pose::Identity(), c);
  EXPECT_FALSE(strict.converged);
  EXPECT_TRUE(strict.transform.isApprox(Pose::Identity()));
  EXPECT_NEAR(strict.fitness, 0.4, 0.03);
  c.min_fitness = 0.3;
  const IcpResult loose = registerPointToPlane(scan, target, Pose::Identity(), c);
  ASSERT_TRUE(loose.converged);
  EXPECT_NEAR(loose.fitness, 0.4, 0.03);
  // The far plane leaves one motion held by the corner's 40 % only: within 1 mm of the truth.
  EXPECT_LT((loose.transform.translation() - truth.translation()).norm(), 1e-3);
}

// A plate 10 mm thick, faces x = 0 (back) and x = 0.01 (front), over [0, 0.2]^2 in y and z.
PointCloud plateFace(double x, double spacing) {
  PointCloud c;
  const int n = static_cast<int>(std::round(0.2 / spacing));
  for (int i = 0; i <= n; ++i)
    for (int j = 0; j <= n; ++j)
      c.emplace_back(static_cast<float>(x), static_cast<float>(i * spacing), static_cast<float>(j * spacing));
  return c;
}

TEST(Icp, TheBackOfAThinPartIsNotPulledOntoItsFront) {
  // P_obj holds the front face, seen from +x. A scan of the back face from -x, taken exactly where
  // the robot believed: unoriented normals pair it with the front 10 mm away and ICP "corrects"
  // it by 10 mm through the plate; oriented, the faces point opposite ways and it stays put.
  ObjectCloud target;
  target.append(plateFace(0.01, 0.004), Vec3(1.0, 0.1, 0.1));
  const PointCloud back = plateFace(0.0, 0.005);
  const IcpResult unoriented = registerPointToPlane(back, target, Pose::Identity(), testConfig());
  ASSERT_TRUE(unoriented.converged);
  EXPECT_NEAR(unoriented.transform.translation().x(), 0.01, 1e-4);  // the failure this guards against
  IcpOptions options;
  options.viewpoint = Vec3(-1.0, 0.1, 0.1);
  const IcpResult oriented = registerPointToPlane(back, target, Pose::Identity(), testConfig(), options);
  EXPECT_FALSE(oriented.converged);
  EXPECT_TRUE(oriented.transform.isApprox(Pose::Identity()));
  EXPECT_EQ(oriented.fitness, 1.0);  // within the distance gate, yet no match
}

TEST(Icp, OnAThinPartItMatchesTheFaceThatFacesTheSameWay) {
  // P_obj holds both faces of a 3 mm plate, each seen from its own side. A back-face scan off by
  // 2 mm toward the front lies nearer the front face (1 mm) than its own (2 mm): oriented, every
  // point finds the back face among its nearest and ICP recovers the 2 mm; unoriented it snaps
  // onto the front.
  ObjectCloud target;
  target.append(plateFace(0.003, 0.002), Vec3(1.0, 0.1, 0.1));
  target.append(plateFace(0.0, 0.002), Vec3(-1.0, 0.1, 0.1));
  const PointCloud scan = plateFace(0.002, 0.005);  // the back face, 2 mm off in +x
  RegistrationConfig c = testConfig();
  c.max_correspondence = 0.01;
  IcpOptions options;
  options.viewpoint = Vec3(-1.0, 0.1, 0.1);
  const IcpResult oriented = registerPointToPlane(scan, target, Pose::Identity(), c, options);
  ASSERT_TRUE(oriented.converged);
  EXPECT_NEAR(oriented.transform.translation().x(), -0.002, 1e-4);
  const IcpResult unoriented = registerPointToPlane(scan, target, Pose::Identity(), c);
  EXPECT_FALSE(unoriented.converged && std::abs(unoriented.transform.translation().x() + 0.002) < 1e-3);
}

TEST(Icp, EmptyInputsAndBadConfig) {
  ObjectCloud target;
  const PointCloud scan = cornerGrid(0.05, 0.01);
  IcpResult r = registerPointToPlane(scan, target, Pose::Identity(), testConfig());
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.fitness, 0.0);
  target.append(scan);
  r = registerPointToPlane({}, target, Pose::Identity(), testConfig());
  EXPECT_FALSE(r.converged);
  RegistrationConfig bad = testConfig();
  bad.max_iterations = 0;
  EXPECT_THROW((void)registerPointToPlane(scan, target, Pose::Identity(), bad), Error);
  bad = testConfig();
  bad.max_correspondence = 0.0;
  EXPECT_THROW((void)registerPointToPlane(scan, target, Pose::Identity(), bad), Error);
}

}  // namespace
}  // namespace vantage::registration
