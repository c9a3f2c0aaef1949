#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "vantage/map/dense_grid.h"
#include "vantage/robot/collision_checker.h"
#include "vantage/robot/distance_field.h"
#include "test_util.h"

namespace vantage::robot {
namespace {

using test::mobileManipulator;

TEST(DistanceField, MatchesBruteForce) {
  const int nx = 9, ny = 6, nz = 7;
  const double res = 0.05;
  const Vec3 origin(-0.2, 0.1, 0.3);
  Rng rng(3);
  std::vector<std::uint8_t> obstacle(nx * ny * nz, 0);
  for (auto& o : obstacle) o = rng.uniform() < 0.04;
  obstacle[5] = 1;
  DistanceField field;
  field.build(origin, res, nx, ny, nz, obstacle.data());
  ASSERT_TRUE(field.hasObstacles());
  const auto idx = [&](int i, int j, int k) { return i + nx * (j + ny * k); };
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i) {
        double best = std::numeric_limits<double>::infinity();
        for (int c = 0; c < nz; ++c)
          for (int b = 0; b < ny; ++b)
            for (int a = 0; a < nx; ++a)
              if (obstacle[idx(a, b, c)])
                best = std::min(
                    best, res * std::sqrt(double((a - i) * (a - i) + (b - j) * (b - j) + (c - k) * (c - k))));
        ASSERT_NEAR(field.cellDistance(i, j, k), best, 1e-5) << i << " " << j << " " << k;
      }
  // clearance() never exceeds the true distance to the obstacle cubes, inside and outside the grid.
  for (int s = 0; s < 500; ++s) {
    const Vec3 p = origin + Vec3(rng.uniform(-0.3, nx * res + 0.3), rng.uniform(-0.3, ny * res + 0.3),
                                 rng.uniform(-0.3, nz * res + 0.3));
    double truth = std::numeric_limits<double>::infinity();
    for (int c = 0; c < nz; ++c)
      for (int b = 0; b < ny; ++b)
        for (int a = 0; a < nx; ++a) {
          if (!obstacle[idx(a, b, c)]) continue;
          const Vec3 lo = origin + res * Vec3(a, b, c);
          const Vec3 q = p.cwiseMax(lo).cwiseMin(lo + Vec3::Constant(res));
          truth = std::min(truth, (p - q).norm());
        }
    const double bound = field.clearance(p);
    EXPECT_LE(bound, truth + 1e-9);
    if (field.bounds().contains(p)) {
      EXPECT_GE(bound, truth - 2.0 * std::sqrt(3.0) * res);  // and is not uselessly loose
    }
  }
}

TEST(DistanceField, EmptyGridHasNoObstacles) {
  std::vector<std::uint8_t> none(27, 0);
  DistanceField field;
  field.build(Vec3::Zero(), 0.1, 3, 3, 3, none.data());
  EXPECT_FALSE(field.hasObstacles());
  EXPECT_TRUE(std::isinf(field.clearance(Vec3(0.1, 0.1, 0.1))));
}

map::DenseGrid boxGrid(const Aabb& box, double res) {
  map::DenseGrid g;
  g.resolution = res;
  g.origin = box.min - Vec3::Constant(res);
  const Vec3 n = (box.size() / res).array().round();
  g.nx = static_cast<int>(n.x()) + 2, g.ny = static_cast<int>(n.y()) + 2, g.nz = static_cast<int>(n.z()) + 2;
  g.cls.assign(g.size(), map::VoxelClass::kFree);
  g.flags.assign(g.size(), 0);
  g.probability.assign(g.size(), 0.1f);
  g.entropy.assign(g.size(), 0.0f);
  return g;
}

TEST(CollisionChecker, MapObstaclesOccupiedAndUnknownInBox) {
  const RobotModel& m = mobileManipulator();
  CollisionChecker checker(m, CollisionWorld{{}, true}, 0.0);
  const std::vector<double> q = m.defaultState();
  const Vec3 sensor = m.sensorPose(q.data()).translation();
  // A small grid around the sensor; one cell right at the sensor.
  map::DenseGrid g = boxGrid({sensor - Vec3::Constant(0.1), sensor + Vec3::Constant(0.1)}, 0.02);
  int i, j, k;
  g.cellOf(sensor, i, j, k);
  ASSERT_TRUE(g.inside(i, j, k));
  checker.setMap(g);
  EXPECT_EQ(checker.firstContact(q.data()), Contact::kNone);  // all free
  g.cls[g.index(i, j, k)] = map::VoxelClass::kUnknown;        // unknown outside W_box: not an obstacle
  checker.setMap(g);
  EXPECT_EQ(checker.firstContact(q.data()), Contact::kNone);
  g.flags[g.index(i, j, k)] = map::kFlagInBox;  // unknown inside W_box: an obstacle
  checker.setMap(g);
  EXPECT_EQ(checker.firstContact(q.data()), Contact::kMap);
  g.flags[g.index(i, j, k)] = 0;
  g.cls[g.index(i, j, k)] = map::VoxelClass::kOccupied;
  checker.setMap(g);
  EXPECT_EQ(checker.firstContact(q.data()), Contact::kMap);
  checker.clearMap();
  EXPECT_EQ(checker.firstContact(q.data()), Contact::kNone);
}

TEST(CollisionChecker, SpheresContainTheGeometry) {
  // Every point of every cylinder and box of the default robot is inside some sphere of its body.
  const RobotModel& m = mobileManipulator();
  const CollisionChecker checker(m, CollisionWorld{}, 0.0);
  std::vector<double> q = m.defaultState();
  std::vector<Pose> poses(m.numLinks());
  m.linkPoses(q.data(), poses.data());
  std::vector<Vec3> centers(checker.spheres().size());
  checker.sphereCenters(q.data(), centers.data());
  Rng rng(5);
  int tested = 0;
  for (int l = 0; l < m.numLinks(); ++l) {
    for (const CollisionShape& s : m.links()[l].collision) {
      for (int n = 0; n < 200; ++n) {
        Vec3 local;
        if (s.type == ShapeType::kCylinder) {
          const double a = rng.uniform(0, 2 * M_PI), r = s.radius * std::sqrt(rng.uniform());
          local = Vec3(r * std::cos(a), r * std::sin(a), rng.uniform(-0.5, 0.5) * s.length);
        } else if (s.type == ShapeType::kBox) {
          local = Vec3(rng.uniform(-0.5, 0.5) * s.size.x(), rng.uniform(-0.5, 0.5) * s.size.y(),
                       rng.uniform(-0.5, 0.5) * s.size.z());
        } else {
          continue;
        }
        const Vec3 p = poses[l] * (s.origin * local);
        bool inside = false;
        for (std::size_t i = 0; i < centers.size() && !inside; ++i)
          inside = (p - centers[i]).norm() <= checker.spheres()[i].radius + 1e-12;
        EXPECT_TRUE(inside) << m.links()[l].name;
        ++tested;
      }
    }
  }
  EXPECT_GT(tested, 1000);
  EXPECT_LE(checker.spheres().size(), 48u);
}

TEST(CollisionChecker, SelfCollisionOfAFoldedArm) {
  const RobotModel& m = mobileManipulator();
  const CollisionChecker checker(m, CollisionWorld{{}, false}, 0.0);
  // Joint 5 swings the sensor (offset 8 cm from the wrist axis) into the forearm (link 3);
  // the opposite swing keeps it clear.
  std::vector<double> q = {0, 0, 0, 0, 1.57, -1.57, 0, 0};
  int hits = 0, free = 0;
  for (double q5 = -1.57; q5 <= 1.57; q5 += 0.1) {
    q[7] = q5;
    const Contact c = checker.firstContact(q.data());
    EXPECT_TRUE(c == Contact::kNone || c == Contact::kSelf);
    hits += c == Contact::kSelf;
    free += c == Contact::kNone;
  }
  EXPECT_GT(hits, 0);
  EXPECT_GT(free, 0);
  // Bodies joined by one moving joint are never checked against each other.
  const auto bodyName = [&](int sphere) {
    return m.links()[checker.bodies()[checker.spheres()[sphere].body].link].name;
  };
  const std::vector<std::pair<std::string, std::string>> adjacent = {{"base_link", "arm_link1"},
                                                                     {"arm_link1", "arm_link2"},
                                                                     {"arm_link2", "arm_link3"},
                                                                     {"arm_link3", "arm_link4"},
                                                                     {"arm_link4", "arm_link5"}};
  ASSERT_FALSE(checker.selfPairs().empty());
  for (const auto& [a, b] : checker.selfPairs()) {
    EXPECT_NE(bodyName(a), bodyName(b));
    for (const auto& [x, y] : adjacent)
      EXPECT_FALSE((bodyName(a) == x && bodyName(b) == y) || (bodyName(a) == y && bodyName(b) == x));
  }
}

TEST(CollisionChecker, SelfContactAgreesWithBruteForceOverPairs) {
  const RobotModel& m = mobileManipulator();
  const CollisionChecker checker(m, CollisionWorld{{}, false}, 0.0);
  Rng rng(13);
  std::vector<double> q(8);
  std::vector<Vec3> c(checker.spheres().size());
  int self = 0;
  for (int n = 0; n < 2000; ++n) {
    for (int j = 0; j < 8; ++j) q[j] = rng.uniform(m.joints()[j].lower, m.joints()[j].upper);
    checker.sphereCenters(q.data(), c.data());
    bool brute = false;
    for (const auto& [a, b] : checker.selfPairs()) {
      brute = brute || (c[a] - c[b]).norm() < checker.spheres()[a].radius + checker.spheres()[b].radius;
    }
    EXPECT_EQ(checker.firstContact(q.data()) == Contact::kSelf, brute);
    self += brute;
  }
  EXPECT_GT(self, 100);
  EXPECT_LT(self, 1900);
}

}  // namespace
}  // namespace vantage::robot
