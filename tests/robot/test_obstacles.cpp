// Collision objects against closed forms: a rotated box's and a tilted cylinder's distances at
// points worked out by hand, the box a mesh is checked as, and the bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "vantage_test/temp_dir.h"
#include "vantage/core/error.h"
#include "vantage/robot/collision_checker.h"

namespace vantage::robot {
namespace {

constexpr double kPi = 3.14159265358979323846;

TEST(CollisionObject, RotatedBoxDistancesAreTheClosedForms) {
  // Edges 2 x 1 x 0.5 centred at (1, 2, 3), turned 90 degrees about z: its x axis is world +y,
  // its y axis world -x, so in the world it spans 1 m along x, 2 m along y, 0.5 m along z.
  ObstacleConfig o;
  o.size = Vec3(2.0, 1.0, 0.5);
  o.pose = {1.0, 2.0, 3.0, 0.0, 0.0, kPi / 2};
  const CollisionObject box = makeCollisionObject(o, "box");
  EXPECT_NEAR(box.distance(Vec3(1, 2, 3)), -0.25, 1e-12);           // the centre: the half height deep
  EXPECT_NEAR(box.distance(Vec3(1, 2, 4)), 0.75, 1e-12);            // 1 m above the centre
  EXPECT_NEAR(box.distance(Vec3(2, 2, 3)), 0.5, 1e-12);             // world x: its half width 0.5
  EXPECT_NEAR(box.distance(Vec3(1, 4, 3)), 1.0, 1e-12);             // world y: its half length 1
  EXPECT_NEAR(box.distance(Vec3(1.5 + 1, 3 + 1, 3.25 + 1)), std::sqrt(3.0), 1e-12);  // off a corner
  EXPECT_NEAR(box.distance(Vec3(1.4, 2, 3)), -0.1, 1e-12);          // inside, 0.1 from the x face
  const Aabb b = box.bounds();
  EXPECT_NEAR(b.min.x(), 0.5, 1e-12);
  EXPECT_NEAR(b.max.y(), 3.0, 1e-12);
  EXPECT_NEAR(b.max.z(), 3.25, 1e-12);
}

TEST(CollisionObject, TiltedCylinderDistancesAreTheClosedForms) {
  // Radius 0.2, height 1, axis turned from z onto world -y (roll 90 degrees), centred at the origin.
  ObstacleConfig o;
  o.type = "cylinder";
  o.radius = 0.2;
  o.height = 1.0;
  o.pose = {0.0, 0.0, 0.0, kPi / 2, 0.0, 0.0};
  const CollisionObject c = makeCollisionObject(o, "pillar");
  EXPECT_NEAR(c.distance(Vec3(0, 0.8, 0)), 0.3, 1e-12);           // along the axis, past a cap
  EXPECT_NEAR(c.distance(Vec3(0.5, 0, 0)), 0.3, 1e-12);           // radially
  EXPECT_NEAR(c.distance(Vec3(0, 0.3, 0.6)), 0.4, 1e-12);         // radially at the side, within the length
  EXPECT_NEAR(c.distance(Vec3(0.6, 0.8, 0)), std::hypot(0.4, 0.3), 1e-12);  // off the cap's rim
  EXPECT_NEAR(c.distance(Vec3(0, 0, 0)), -0.2, 1e-12);            // the centre: the radius deep
  EXPECT_NEAR(c.distance(Vec3(0, 0.45, 0)), -0.05, 1e-12);        // inside, near a cap
  // A quaternion pose (x, y, z, qx, qy, qz, qw): the same cylinder 90 degrees about x.
  o.pose = {0.0, 0.0, 0.0, std::sin(kPi / 4), 0.0, 0.0, std::cos(kPi / 4)};
  EXPECT_NEAR(makeCollisionObject(o, "q").distance(Vec3(0, 0.8, 0)), 0.3, 1e-12);
}

TEST(CollisionObject, AMeshIsCheckedAsTheBoxOfItsVertices) {
  // An ASCII PLY tetrahedron with vertices (0,0,0), (1,0,0), (0,2,0), (0,0,3): box [0,1]x[0,2]x[0,3].
  const auto dir = vantage::test::tempDir("vantage_robot", "obstacle_mesh");
  const auto path = dir / "tet.ply";
  std::ofstream(path) << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                         "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
                         "0 0 0\n1 0 0\n0 2 0\n0 0 3\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  ObstacleConfig o;
  o.type = "mesh";
  o.mesh = path.string();
  o.pose = {10.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const CollisionObject m = makeCollisionObject(o, "scene.obstacles[0]");
  EXPECT_NEAR(m.distance(Vec3(10.5, 1.0, 4.0)), 1.0, 1e-6);  // 1 m above the box top z = 3
  EXPECT_NEAR(m.distance(Vec3(12.0, 1.0, 1.5)), 1.0, 1e-6);  // 1 m beyond x = 11
  // Conservative: a point inside the box but outside the tetrahedron counts as inside.
  EXPECT_LT(m.distance(Vec3(10.9, 1.9, 2.9)), 0.0);
  o.mesh = (dir / "missing.stl").string();
  try {
    (void)makeCollisionObject(o, "scene.obstacles[3]");
    FAIL() << "expected vantage::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.obstacles[3].mesh"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace vantage::robot
