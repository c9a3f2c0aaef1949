#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "vantage/core/error.h"
#include "vantage/sim/simulator.h"

namespace vantage::sim {
namespace {

using sensor::RayStatus;

const std::filesystem::path kData = std::filesystem::path(VANTAGE_SOURCE_DIR) / "data";

Eigen::Affine3d translation(const Vec3& t) {
  Eigen::Affine3d a = Eigen::Affine3d::Identity();
  a.translate(t);
  return a;
}

/// A scene whose only surface is a wall: the face x = wall_x of a thick, wide box.
Scene wallScene(double wall_x) {
  Scene s;
  s.floor = false;
  s.object = transformed(makeBox(Vec3(0.2, 40, 40)), translation(Vec3(wall_x + 0.1, 0, 0)));
  return s;
}

SensorConfig exactSensor(int w = 176, int h = 144) {
  SensorConfig c;
  c.width = w;
  c.height = h;
  c.noise_sigma = 0.0;
  return c;
}

TEST(Simulator, WallRangesAreExact) {
  const double wall = 1.3;
  const Simulator sim(wallScene(wall), exactSensor());
  // Sensor at (0.2, -0.1, 0.4), yawed by 0.25 rad: range = (wall - x0) / (R d).x.
  const Pose pose = poseFromXyzRpy(0.2, -0.1, 0.4, 0.0, 0.0, 0.25);
  Rng rng(1);
  const sensor::Scan scan = sim.scan(pose, rng);
  ASSERT_EQ(scan.range.size(), 176u * 144u);
  ASSERT_EQ(scan.points_world.size(), 176u * 144u);
  double worst = 0.0;
  for (int i = 0; i < sim.sensor().rayCount(); ++i) {
    ASSERT_EQ(scan.status[static_cast<std::size_t>(i)], RayStatus::kHit);
    const Vec3 d = pose.linear() * sim.sensor().direction(i).cast<double>();
    const double expected = (wall - 0.2) / d.x();
    worst = std::max(worst, std::abs(scan.range[static_cast<std::size_t>(i)] - expected) / expected);
  }
  EXPECT_LT(worst, 2e-6);  // float precision
  for (std::size_t p = 0; p < scan.points_world.size(); ++p) {
    EXPECT_NEAR(scan.points_world[p].x(), wall, 5e-6);
    EXPECT_EQ(scan.ray_of_point[p], static_cast<int>(p));
    EXPECT_EQ(scan.geometry_of_point[p], kGeometryObject);
    const Vec3 back = pose * scan.points_sensor[p].cast<double>();
    EXPECT_LT((back - scan.points_world[p].cast<double>()).norm(), 1e-5);
  }
}

/// Möller-Trumbore in double: distance along the unit ray to the first triangle hit, or inf.
double bruteForce(const TriangleMesh& mesh, const Vec3& o, const Vec3& d) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto c = mesh.corners(t);
    const Vec3 e1 = c[1] - c[0], e2 = c[2] - c[0];
    const Vec3 p = d.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-15) continue;
    const Vec3 s = o - c[0];
    const double u = s.dot(p) / det;
    if (u < 0 || u > 1) continue;
    const Vec3 q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (v < 0 || u + v > 1) continue;
    const double dist = e2.dot(q) / det;
    if (dist > 0 && dist < best) best = dist;
  }
  return best;
}

/// Distance along the unit ray to a sphere, or inf.
double raySphere(const Vec3& o, const Vec3& d, const Vec3& c, double r) {
  const Vec3 oc = o - c;
  const double b = oc.dot(d);
  const double disc = b * b - (oc.squaredNorm() - r * r);
  if (disc < 0) return std::numeric_limits<double>::infinity();
  return -b - std::sqrt(disc);
}

TEST(Simulator, SphereAgainstBruteForceAndAnalyticBounds) {
  const Vec3 centre(1.5, 0.05, -0.02);
  const double r = 0.4;
  Scene scene;
  scene.floor = false;
  scene.object = transformed(makeSphere(r, 3), translation(centre));
  // Tessellation bound: the mesh lies between the sphere and the sphere of radius r_in, the
  // smallest distance from the centre to a face plane (vertices are on the sphere).
  double r_in = r;
  for (std::size_t t = 0; t < scene.object.triangles.size(); ++t) {
    const auto c = scene.object.corners(t);
    const Vec3 n = (c[1] - c[0]).cross(c[2] - c[0]).normalized();
    r_in = std::min(r_in, std::abs(n.dot(c[0] - centre)));
  }
  ASSERT_GT(r_in, 0.95 * r);
  const Simulator sim(scene, exactSensor(48, 40));
  Rng rng(3);
  const sensor::Scan scan = sim.scan(Pose::Identity(), rng);
  int hits = 0;
  for (int i = 0; i < sim.sensor().rayCount(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3 d = sim.sensor().direction(i).cast<double>();
    const double brute = bruteForce(scene.object, Vec3::Zero(), d);
    const double outer = raySphere(Vec3::Zero(), d, centre, r);
    const double inner = raySphere(Vec3::Zero(), d, centre, r_in);
    if (std::isfinite(inner)) {
      ASSERT_EQ(scan.status[k], RayStatus::kHit) << "ray " << i;
    }
    if (!std::isfinite(outer)) {
      EXPECT_EQ(scan.status[k], RayStatus::kNoReturn) << "ray " << i;
    }
    if (scan.status[k] == RayStatus::kHit) {
      ++hits;
      EXPECT_NEAR(scan.range[k], brute, 1e-5) << "ray " << i;
      EXPECT_GE(scan.range[k], outer - 1e-5);
      if (std::isfinite(inner)) {
        EXPECT_LE(scan.range[k], inner + 1e-5);
      }
    } else {
      EXPECT_FALSE(std::isfinite(brute)) << "ray " << i << " misses but brute force hits at " << brute;
      EXPECT_TRUE(std::isnan(scan.range[k]));
    }
  }
  EXPECT_GT(hits, 100);
}

TEST(Simulator, MissesAreNoReturnAndNeverPoints) {
  SceneConfig config;
  config.object = "sphere";
  const Scene scene = buildScene(config, kData);
  const Simulator sim(scene, exactSensor(32, 24));
  Rng rng(1);
  // Looking up at the sky from above the table: nothing.
  const sensor::Scan scan = sim.scan(poseFromXyzRpy(0, 0, 1.5, 0, -1.2, 0), rng);
  EXPECT_TRUE(scan.points_world.empty());
  EXPECT_TRUE(scan.points_sensor.empty());
  EXPECT_TRUE(scan.ray_of_point.empty());
  for (std::size_t i = 0; i < scan.status.size(); ++i) {
    EXPECT_EQ(scan.status[i], RayStatus::kNoReturn);
    EXPECT_TRUE(std::isnan(scan.range[i]));
  }
  // A wall beyond max_range is no return too.
  const Simulator far_sim(wallScene(5.5), exactSensor(8, 6));
  const sensor::Scan far = far_sim.scan(Pose::Identity(), rng);
  EXPECT_TRUE(far.points_world.empty());
  for (RayStatus s : far.status) EXPECT_EQ(s, RayStatus::kNoReturn);
}

TEST(Simulator, TooNearSurfacesBlockTheRay) {
  // A thin panel at x = 0.2 (< min_range 0.4) in front of a wall at 1 m.
  Scene scene = wallScene(1.0);
  scene.object = merged(scene.object, transformed(makeBox(Vec3(0.01, 0.1, 0.1)), translation(Vec3(0.205, 0, 0))));
  const Simulator sim(scene, exactSensor(64, 48));
  Rng rng(1);
  const sensor::Scan scan = sim.scan(Pose::Identity(), rng);
  int near = 0, hit = 0;
  for (int i = 0; i < sim.sensor().rayCount(); ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Vec3f d = sim.sensor().direction(i);
    const bool through_panel = std::abs(0.2 * d.y() / d.x()) < 0.05 && std::abs(0.2 * d.z() / d.x()) < 0.05;
    const bool clearly_outside = std::abs(0.2 * d.y() / d.x()) > 0.0505 || std::abs(0.2 * d.z() / d.x()) > 0.0505;
    if (through_panel) {
      EXPECT_EQ(scan.status[k], RayStatus::kTooNear) << "ray " << i;
      EXPECT_TRUE(std::isnan(scan.range[k]));
      ++near;
    } else if (clearly_outside) {
      EXPECT_EQ(scan.status[k], RayStatus::kHit) << "ray " << i;
      EXPECT_NEAR(scan.range[k], 1.0 / d.x(), 1e-5);
      ++hit;
    }
  }
  EXPECT_GT(near, 100);
  EXPECT_GT(hit, 100);
  EXPECT_EQ(scan.points_world.size(), static_cast<std::size_t>(sim.sensor().rayCount() - near));
}

TEST(Simulator, NoiseHasTheConfiguredSigmaAndIsReproducible) {
  SensorConfig config = exactSensor();
  config.noise_sigma = 0.01;
  const Simulator sim(wallScene(1.0), config);
  Rng rng(42);
  const sensor::Scan a = sim.scan(Pose::Identity(), rng);
  const sensor::Scan a2 = sim.scan(Pose::Identity(), rng);  // the generator advanced
  double sum = 0, sum2 = 0;
  const int n = sim.sensor().rayCount();
  for (int i = 0; i < n; ++i) {
    const double e = a.range[static_cast<std::size_t>(i)] - 1.0 / sim.sensor().direction(i).x();
    sum += e;
    sum2 += e * e;
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_LT(std::abs(mean), 4 * 0.01 / std::sqrt(n));
  EXPECT_NEAR(sd, 0.01, 4 * 0.01 / std::sqrt(2.0 * n));  // standard error of s is sigma / sqrt(2n)
  // Noise moves the point along its ray.
  const Vec3f p = a.points_sensor[100];
  EXPECT_NEAR(p.norm(), a.range[100], 1e-6);
  EXPECT_LT((p.normalized() - sim.sensor().direction(100)).norm(), 1e-6);

  Rng same(42);
  const sensor::Scan b = sim.scan(Pose::Identity(), same);
  EXPECT_EQ(a.range, b.range);
  EXPECT_NE(a.range, a2.range);
  Rng other(43);
  EXPECT_NE(sim.scan(Pose::Identity(), other).range, a.range);
  // Whatever the thread count.
  tbb::task_arena one(1);
  sensor::Scan c;
  one.execute([&] {
    Rng seq(42);
    c = sim.scan(Pose::Identity(), seq);
  });
  EXPECT_EQ(a.range, c.range);
  EXPECT_EQ(a.points_world, c.points_world);
}

TEST(Simulator, GeometryIdsMatchTheSceneParts) {
  SceneConfig config;
  config.object = "torus";
  const Scene scene = buildScene(config, kData);
  const Simulator sim(scene, exactSensor(88, 72));
  Rng rng(1);
  // 1.2 m away, above the table, looking down at the object.
  const sensor::Scan scan = sim.scan(poseFromXyzRpy(-1.2, 0, 1.1, 0, 0.45, 0), rng);
  int counts[3] = {0, 0, 0};
  const Aabb ob = scene.object.bounds();
  const Vec3 eps = Vec3::Constant(1e-5);
  const Aabb object_box{ob.min - eps, ob.max + eps};
  const Aabb table_box{scene.table_box.min - eps, scene.table_box.max + eps};
  for (std::size_t p = 0; p < scan.points_world.size(); ++p) {
    const Vec3 q = scan.points_world[p].cast<double>();
    const std::uint8_t g = scan.geometry_of_point[p];
    ASSERT_LT(g, 3);
    ++counts[g];
    if (g == kGeometryObject) {
      EXPECT_TRUE(object_box.contains(q));
    } else if (g == kGeometryFloor) {
      EXPECT_NEAR(q.z(), 0.0, 1e-5);
    } else {
      EXPECT_TRUE(table_box.contains(q));
    }
  }
  EXPECT_GT(counts[0], 50);
  EXPECT_GT(counts[1], 50);
  EXPECT_GT(counts[2], 50);
}

TEST(Simulator, BunnyFromOneMetre) {
  if (!std::filesystem::exists(kData / "objects" / "bunny.ply")) GTEST_SKIP() << "data/objects/bunny.ply absent (run scripts/setup.sh)";
  const Scene scene = buildScene(SceneConfig{}, kData);
  const Simulator sim(scene, SensorConfig{});
  Rng rng(5);
  // 1 m from the bunny's centre (0, 0, 0.58), 0.2 m above it, looking at it.
  const double pitch = std::atan2(0.2, 1.0);
  const sensor::Scan scan = sim.scan(poseFromXyzRpy(-1.0, 0, 0.78, 0, pitch, 0), rng);
  std::size_t object = 0;
  for (auto g : scan.geometry_of_point) object += g == kGeometryObject ? 1 : 0;
  const double fraction = static_cast<double>(object) / sim.sensor().rayCount();
  // The bunny (0.30 m tall, ~0.2-0.4 m wide) covers a few percent to a third of a 0.81 x 0.63 m image at 1 m.
  EXPECT_GT(fraction, 0.05);
  EXPECT_LT(fraction, 0.35);
  // The centre ray looks straight at the bunny.
  const int centre = sim.sensor().rayIndex(88, 72);
  EXPECT_EQ(scan.status[static_cast<std::size_t>(centre)], RayStatus::kHit);
  // Rays that fall steeply enough meet the floor within max_range at the latest; upward rays see nothing.
  const Pose pose = scan.sensor_pose;
  for (int i = 0; i < sim.sensor().rayCount(); ++i) {
    const double dz = (pose.linear() * sim.sensor().direction(i).cast<double>()).z();
    const RayStatus s = scan.status[static_cast<std::size_t>(i)];
    if (dz < -0.78 / 5.0) {
      EXPECT_EQ(s, RayStatus::kHit) << "ray " << i;
    } else if (dz >= 0.0) {
      EXPECT_EQ(s, RayStatus::kNoReturn) << "ray " << i;
    }
  }
  RecordProperty("object_fraction", std::to_string(fraction));
}

}  // namespace
}  // namespace vantage::sim
