// Everything seen is an obstacle: a scanned wall outside W_box enters the environment map, the
// robot's states and edges avoid it, classify() calls it occupied, the map files keep it, and
// planner.unknown_outside decides what the unseen rest is. Collision objects from the config and
// from the API.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "vantage_test/temp_dir.h"
#include "vantage/core/config.h"
#include "vantage/core/error.h"
#include "vantage/nbv/view_planner.h"

namespace vantage::nbv {
namespace {

namespace fs = std::filesystem;

// A wall in the plane y = -0.8 (x in [-2.5, -0.9], z in [0.05, 1.5]): 400 x 200 = 80,000 points,
// seen from (-1.7, 0.2, 1.0), 1 m in front of it (every point within map.max_range, 1.8 m).
constexpr double kWallY = -0.8;
constexpr double kWallX0 = -2.5, kWallX1 = -0.9, kWallZ0 = 0.05, kWallZ1 = 1.5;
const Vec3 kSensor(-1.7, 0.2, 1.0);

PointCloud wallPoints(double y = kWallY) {
  PointCloud pts;
  for (int k = 0; k < 200; ++k)
    for (int i = 0; i < 400; ++i)
      pts.emplace_back(static_cast<float>(kWallX0 + (kWallX1 - kWallX0) * i / 399.0), static_cast<float>(y),
                       static_cast<float>(kWallZ0 + (kWallZ1 - kWallZ0) * k / 199.0));
  return pts;
}

// The mobile manipulator's default arm pose with its base at (x, y).
std::vector<double> baseAt(double x, double y) { return {x, y, 0.0, 0.0, 1.57, -1.57, 0.0, 0.0}; }

long long rejectedBy(const planning::PlanResult& r, const std::string& cause) {
  for (const auto& [name, n] : r.stats.rejections)
    if (name.find(cause) != std::string::npos) return n;
  return 0;
}

TEST(Environment, AScannedWallMakesTheBaseInsideItInvalid) {
  ViewPlanner planner{Config{}};
  const std::vector<double> inside = baseAt(-1.7, kWallY), away = baseAt(-1.7, -0.2);
  // Before the scan the wall is unknown space outside W_box: free by default (unknown_outside).
  EXPECT_TRUE(planner.isStateValid(inside));
  const map::IntegrationStats stats = planner.integrate(kSensor, wallPoints());
  EXPECT_EQ(stats.rays, 80000u);
  EXPECT_GT(stats.environment_occupied, 0u);
  EXPECT_FALSE(planner.isStateValid(inside));
  EXPECT_TRUE(planner.isStateValid(away));
  // The wall's points are occupied for classify() (outside W_box), the space in front is free.
  const PointCloud wall = wallPoints();
  std::size_t occupied = 0, obstacles = 0, asked = 0;
  for (std::size_t i = 0; i < wall.size(); i += 97, ++asked) {
    occupied += planner.map().classify(wall[i].cast<double>()) == map::VoxelClass::kOccupied ? 1 : 0;
    obstacles += planner.isEnvironmentObstacle(wall[i].cast<double>()) ? 1 : 0;
  }
  EXPECT_EQ(occupied, asked);
  EXPECT_EQ(obstacles, asked);
  EXPECT_EQ(planner.map().classify(Vec3(-1.7, -0.5, 0.5)), map::VoxelClass::kFree);
  EXPECT_FALSE(planner.isEnvironmentObstacle(Vec3(-1.7, -0.5, 0.5)));
  // The state check names the environment as the cause.
  const auto& checker = planner.context().collisionChecker();
  int cause = -1;
  EXPECT_FALSE(checker.keepsClearance(inside.data(), 0.001, &cause));
  EXPECT_EQ(cause, robot::CollisionChecker::kCauseEnvironment);
  EXPECT_EQ(checker.causeName(cause), "the environment (seen or unknown cells outside W_box)");
}

// Closed-form distance from p to the rectangle x in [x0, x1], y = y0, z in [z0, z1].
double distanceToWall(const Vec3& p, double y0) {
  const double dx = std::max({kWallX0 - p.x(), 0.0, p.x() - kWallX1});
  const double dz = std::max({kWallZ0 - p.z(), 0.0, p.z() - kWallZ1});
  return std::sqrt(dx * dx + (p.y() - y0) * (p.y() - y0) + dz * dz);
}

TEST(Environment, APlannedPathNeverComesWithinTheToleranceOfTheScannedWalls) {
  Config c;
  c.planner.adaptive = false;
  c.planner.vertices = 3000;
  ViewPlanner planner{c};
  // Two walls the base would otherwise drive through: y = -0.8 and y = +0.8 (x in [-2.5, -0.9]).
  planner.integrate(kSensor, wallPoints(-0.8));
  planner.integrate(Vec3(-1.7, -0.2, 1.0), wallPoints(0.8));
  const planning::PlanResult r = planner.plan(planner.context().initialState(), 5);
  ASSERT_EQ(r.status, planning::PlanStatus::kSuccess);
  ASSERT_GE(r.path.size(), 2u);
  EXPECT_GT(rejectedBy(r, "the environment"), 0) << "the walls stopped no edge: the test does not test them";
  const auto& ctx = planner.context();
  const auto& checker = ctx.collisionChecker();
  const auto& spheres = checker.spheres();
  std::vector<Vec3> centers(spheres.size());
  std::vector<double> x(ctx.dimension());
  const double tolerance = c.robot.collision_tolerance;
  double closest = 1e9;
  // Every edge of the tree and of the (shortcut) path, at least every 2 mm of link motion.
  std::vector<std::pair<const double*, const double*>> edges;
  for (int v = 1; v < r.vertexCount(); ++v)
    if (r.parent[v] >= 0) edges.emplace_back(r.state(r.parent[v]), r.state(v));
  for (std::size_t i = 1; i < r.path.size(); ++i) edges.emplace_back(r.path[i - 1].data(), r.path[i].data());
  std::size_t checked = 0;
  for (const auto& [from, to] : edges) {
    const int n = std::max(1, static_cast<int>(std::ceil(ctx.motionRate(from, to).max() / 0.002)));
    for (int k = 0; k <= n; ++k) {
      ctx.interpolate(from, to, static_cast<double>(k) / n, x.data());
      checker.sphereCenters(x.data(), centers.data());
      for (std::size_t s = 0; s < spheres.size(); ++s) {
        const double d = std::min(distanceToWall(centers[s], -0.8), distanceToWall(centers[s], 0.8)) - spheres[s].radius;
        closest = std::min(closest, d);
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_GT(closest, tolerance) << "an edge passes within the tolerance of a wall";
}

TEST(Environment, UnknownOutsideOccupiedKeepsTheRobotInSeenSpace) {
  Config occupied;
  occupied.planner.unknown_outside = "occupied";
  ViewPlanner safe{occupied};
  ViewPlanner loose{Config{}};
  const std::vector<double> start = safe.context().initialState();
  const std::vector<double> elsewhere = baseAt(-1.7, -0.9);
  // Nothing seen: the robot stands in its own region (valid), one metre away is unknown.
  EXPECT_TRUE(safe.isStateValid(start));
  EXPECT_FALSE(safe.isStateValid(elsewhere));
  EXPECT_TRUE(loose.isStateValid(elsewhere));
  int cause = -1;
  EXPECT_FALSE(safe.context().collisionChecker().keepsClearance(elsewhere.data(), 0.001, &cause));
  EXPECT_EQ(cause, robot::CollisionChecker::kCauseEnvironment);
  // Misses in every direction from points around the robot there clear the space it needs.
  PointCloud ends;
  std::vector<std::uint8_t> hit;
  for (const Vec3 o : {Vec3(-1.7, -0.9, 0.3), Vec3(-1.7, -0.9, 0.9), Vec3(-1.7, -0.9, 1.5), Vec3(-1.2, -0.9, 0.9),
                       Vec3(-2.2, -0.9, 0.9)}) {
    ends.clear();
    hit.clear();
    for (int a = 0; a < 200; ++a)
      for (int b = 0; b < 100; ++b) {
        const double az = 2.0 * M_PI * a / 200.0, el = M_PI * (b + 0.5) / 100.0 - M_PI / 2;
        ends.push_back((o + 1.7 * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el))).cast<float>());
        hit.push_back(0);
      }
    safe.integrate(o, ends, hit);
  }
  EXPECT_TRUE(safe.isStateValid(elsewhere));
  EXPECT_FALSE(safe.isEnvironmentObstacle(Vec3(-1.7, -0.9, 0.9)));
  EXPECT_TRUE(safe.isEnvironmentObstacle(Vec3(1.5, 1.5, 0.5)));  // never seen
  EXPECT_FALSE(loose.isEnvironmentObstacle(Vec3(1.5, 1.5, 0.5)));
}

TEST(Environment, TheMapFilesKeepTheEnvironment) {
  const fs::path dir = vantage::test::tempDir("vantage_nbv", "environment");
  ViewPlanner planner{Config{}};
  planner.integrate(kSensor, wallPoints());
  for (const std::string ext : {".ot", ".bt"}) {
    const fs::path path = dir / ("map" + ext);
    planner.map().save(path);
    ASSERT_TRUE(fs::is_regular_file(dir / ("map.env" + ext)));
    EXPECT_EQ(map::environmentMapPath(path), dir / ("map.env" + ext));
    ViewPlanner reloaded{Config{}};
    reloaded.loadMap(path);
    const auto& a = planner.map().environment();
    const auto& b = reloaded.map().environment();
    ASSERT_EQ(a.size(), b.size());
    std::size_t same = 0;
    for (std::size_t i = 0; i < a.size(); ++i) same += a.classAt(i) == b.classAt(i) ? 1 : 0;
    EXPECT_EQ(same, a.size()) << ext;
    if (ext == ".ot") EXPECT_EQ(a.logOdds(), b.logOdds());  // .bt keeps the classes only
    EXPECT_FALSE(reloaded.isStateValid(baseAt(-1.7, kWallY))) << ext;
    EXPECT_TRUE(reloaded.isStateValid(baseAt(-1.7, -0.2))) << ext;
  }
  // Without the file beside it the environment starts unknown.
  fs::remove(dir / "map.env.ot");
  ViewPlanner bare{Config{}};
  bare.loadMap(dir / "map.ot");
  EXPECT_EQ(bare.map().environment().count(map::VoxelClass::kOccupied), 0u);
  // An environment file of another resolution is an error naming it and the key.
  planner.map().save(dir / "map.ot");
  Config coarse;
  coarse.map.environment_resolution = 0.1;
  ViewPlanner other{coarse};
  try {
    other.loadMap(dir / "map.ot");
    FAIL() << "expected vantage::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("map.env.ot"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("map.environment_resolution"), std::string::npos) << e.what();
  }
}

TEST(Environment, TheKnownTableAndFloorAreNotCountedTwice) {
  // Hits on the table top and on the floor are explained by the known model: no environment
  // cell becomes occupied, and the robot's check is the same as without the environment map.
  ViewPlanner planner{Config{}};
  PointCloud pts;
  for (int i = 0; i < 100; ++i)
    for (int j = 0; j < 100; ++j) {
      pts.emplace_back(static_cast<float>(-0.29 + 0.0058 * i), static_cast<float>(-0.29 + 0.0058 * j), 0.43f);  // table
      pts.emplace_back(static_cast<float>(-1.5 + 0.01 * i), static_cast<float>(0.5 + 0.01 * j), 0.0f);        // floor
    }
  const map::IntegrationStats s = planner.integrate(Vec3(-0.9, 0.0, 1.4), pts);
  EXPECT_EQ(s.environment_occupied, 0u);
  EXPECT_EQ(planner.map().environment().count(map::VoxelClass::kOccupied), 0u);
  EXPECT_GT(planner.map().environment().count(map::VoxelClass::kFree), 0u);
  EXPECT_FALSE(planner.context().collisionChecker().environmentField().hasObstacles());
}

TEST(Obstacles, ConfigAndApiObstaclesAreAvoided) {
  Config c;
  ObstacleConfig wall;
  wall.type = "box";
  wall.size = Vec3(1.6, 0.1, 1.5);
  wall.pose = {-1.7, kWallY, 0.75, 0.0, 0.0, 0.0};
  c.scene.obstacles = {wall};
  ViewPlanner planner{c};
  EXPECT_FALSE(planner.isStateValid(baseAt(-1.7, kWallY)));
  EXPECT_TRUE(planner.isStateValid(baseAt(-1.7, -0.2)));
  ASSERT_EQ(planner.obstacles().size(), 1u);
  int cause = -1;
  const auto inside = baseAt(-1.7, kWallY);
  EXPECT_FALSE(planner.context().collisionChecker().keepsClearance(inside.data(), 0.001, &cause));
  EXPECT_EQ(planner.context().collisionChecker().causeName(cause), "scene.obstacles[0] (box)");
  planner.clearObstacles();
  EXPECT_TRUE(planner.isStateValid(baseAt(-1.7, kWallY)));
  // A cylinder (a pillar) through the API, where the base would stand.
  ObstacleConfig pillar;
  pillar.type = "cylinder";
  pillar.radius = 0.1;
  pillar.height = 2.0;
  pillar.pose = {-1.7, -0.5, 1.0, 0.0, 0.0, 0.0, 1.0};
  EXPECT_EQ(planner.addObstacle(pillar), 0);
  EXPECT_FALSE(planner.isStateValid(baseAt(-1.7, -0.5)));
  EXPECT_TRUE(planner.isStateValid(baseAt(-1.7, 0.0)));
  const planning::PlanResult r = planner.plan(baseAt(-1.7, 0.0), 2);
  ASSERT_EQ(r.status, planning::PlanStatus::kSuccess);
  // Bad input names the field.
  ObstacleConfig bad = pillar;
  bad.radius = -1.0;
  try {
    planner.addObstacle(bad);
    FAIL() << "expected vantage::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("obstacle[1].radius"), std::string::npos) << e.what();
  }
  ObstacleConfig nan_pose = pillar;
  nan_pose.pose[1] = std::nan("");
  EXPECT_THROW(planner.addObstacle(nan_pose), Error);
  EXPECT_EQ(planner.obstacles().size(), 1u);
}

TEST(Obstacles, AMissingMeshFileIsAnErrorNamingTheKey) {
  Config c;
  ObstacleConfig m;
  m.type = "mesh";
  m.mesh = "/nonexistent/shelf.stl";
  c.scene.obstacles = {m};
  try {
    ViewPlanner planner{c};
    FAIL() << "expected vantage::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.obstacles[0].mesh"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/nonexistent/shelf.stl"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vantage::nbv
