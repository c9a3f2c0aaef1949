// scene.object_up, scene.object_scale and the W_box rules (map.object_box, auto) of buildScene
// and resolveObjectBox.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "vantage/core/config.h"
#include "vantage/core/error.h"
#include "vantage/sim/scene.h"

namespace vantage::sim {
namespace {

namespace fs = std::filesystem;
const fs::path kData = fs::path(VANTAGE_SOURCE_DIR) / "data";

fs::path testDir() {
  return fs::temp_directory_path() / ("vantage_object_placement_" + std::to_string(::getpid()));
}

/// Removes the test's meshes when the test program ends.
struct RemoveTestDir {
  ~RemoveTestDir() {
    std::error_code ec;
    fs::remove_all(testDir(), ec);
  }
} remove_test_dir;

/// Writes an axis-aligned box of extents (sx, sy, sz) metres, its min corner at the origin, as an OBJ.
fs::path writeBoxObj(const std::string& name, double sx, double sy, double sz) {
  const fs::path dir = testDir();
  fs::create_directories(dir);
  const fs::path path = dir / (name + ".obj");
  std::ofstream out(path);
  for (int i = 0; i < 8; ++i) out << "v " << (i & 1 ? sx : 0.0) << " " << (i & 2 ? sy : 0.0) << " " << (i & 4 ? sz : 0.0) << "\n";
  // Corner index i + 1 (OBJ counts from 1); two triangles per face.
  const int faces[12][3] = {{1, 3, 4}, {1, 4, 2}, {5, 6, 8}, {5, 8, 7}, {1, 2, 6}, {1, 6, 5},
                            {3, 7, 8}, {3, 8, 4}, {1, 5, 7}, {1, 7, 3}, {2, 4, 8}, {2, 8, 6}};
  for (const auto& f : faces) out << "f " << f[0] << " " << f[1] << " " << f[2] << "\n";
  return path;
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ObjectUp, EveryValueIsARotationTakingItsAxisUp) {
  const std::pair<const char*, Vec3> cases[] = {{"z", Vec3::UnitZ()},   {"y", Vec3::UnitY()},   {"x", Vec3::UnitX()},
                                                {"-z", -Vec3::UnitZ()}, {"-y", -Vec3::UnitY()}, {"-x", -Vec3::UnitX()}};
  for (const auto& [up, axis] : cases) {
    const Eigen::Matrix3d r = objectUpRotation(up);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-12) << up;
    EXPECT_TRUE((r.transpose() * r).isApprox(Eigen::Matrix3d::Identity(), 1e-12)) << up;
    EXPECT_TRUE((r * axis).isApprox(Vec3::UnitZ(), 1e-12)) << up << ": " << (r * axis).transpose();
  }
  EXPECT_THROW((void)objectUpRotation("up"), Error);
}

TEST(ObjectUp, AYUpObjStandsUpright) {
  // Tall along y (0.3 m), as OBJ files usually are.
  Config c;
  c.scene.object = writeBoxObj("tall_y", 0.10, 0.30, 0.05).string();
  c.scene.object_scale = "none";
  c.scene.object_up = "z";
  const Vec3 lying = buildScene(c, kData).object.bounds().size();
  EXPECT_LT(lying.z(), lying.y());  // as the file says: on its side

  c.scene.object_up = "y";
  const Scene scene = buildScene(c, kData);
  const Aabb box = scene.object.bounds();
  EXPECT_NEAR(box.size().z(), 0.30, 1e-6);
  EXPECT_GT(box.size().z(), box.size().x());
  EXPECT_GT(box.size().z(), box.size().y());
  EXPECT_NEAR(box.min.z(), c.scene.table_height, 1e-6);
  EXPECT_NO_THROW((void)resolveObjectBox(c, scene));

  // -y: upright too (upside down), still standing on the table.
  c.scene.object_up = "-y";
  const Aabb flipped = buildScene(c, kData).object.bounds();
  EXPECT_NEAR(flipped.size().z(), 0.30, 1e-6);
  EXPECT_NEAR(flipped.min.z(), c.scene.table_height, 1e-6);
}

TEST(ObjectScale, NoneKeepsMetresHeightScales) {
  Config c;
  c.scene.object = writeBoxObj("small", 0.05, 0.04, 0.10).string();
  c.scene.object_scale = "none";
  EXPECT_NEAR(buildScene(c, kData).object.bounds().size().z(), 0.10, 1e-6);
  c.scene.object_scale = "height";
  c.scene.object_height = 0.2;
  const Vec3 s = buildScene(c, kData).object.bounds().size();
  EXPECT_NEAR(s.z(), 0.2, 1e-6);
  EXPECT_NEAR(s.x(), 0.1, 1e-6);
}

TEST(ObjectBox, AnOversizedObjectIsAClearError) {
  // The case: a 1.45 x 1.04 m model kept at its size, 0.30 m tall, in the default W_box.
  Config c;
  c.scene.object = writeBoxObj("wide", 1.45, 1.04, 0.30).string();
  c.scene.object_scale = "none";
  const Scene scene = buildScene(c, kData);
  try {
    (void)resolveObjectBox(c, scene);
    ADD_FAILURE() << "an object wider than W_box was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_TRUE(contains(m, "1.45 x 1.04 x 0.3 m")) << m;      // the object's size
    EXPECT_TRUE(contains(m, "0.8 x 0.8 x 0.52 m")) << m;       // W_box's size
    EXPECT_TRUE(contains(m, "map.object_box")) << m;
    EXPECT_TRUE(contains(m, "scene.object_height")) << m;
    EXPECT_TRUE(contains(m, "auto")) << m;
  }
  // Touching W_box's side (no voxel to spare) is not enough either (on a table wide enough).
  c.scene.table_size_x = 1.0;
  c.scene.object = writeBoxObj("exact", 0.8, 0.3, 0.3).string();
  EXPECT_THROW((void)resolveObjectBox(c, buildScene(c, kData)), Error);
  c.scene.object = writeBoxObj("one_voxel", 0.76, 0.3, 0.3).string();
  EXPECT_NO_THROW((void)resolveObjectBox(c, buildScene(c, kData)));
}

TEST(ObjectBox, AnObjectBeyondTheTableIsAClearError) {
  Config c;
  c.scene.object = writeBoxObj("long", 0.7, 0.1, 0.1).string();
  c.scene.object_scale = "none";
  c.map.object_box = {Vec3(-0.5, -0.5, 0.43), Vec3(0.5, 0.5, 0.95)};
  try {
    (void)resolveObjectBox(c, buildScene(c, kData));
    ADD_FAILURE() << "an object overhanging the table was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_TRUE(contains(m, "0.7 x 0.1 m")) << m;
    EXPECT_TRUE(contains(m, "0.6 x 0.6 m")) << m;
    EXPECT_TRUE(contains(m, "scene.table_size_x")) << m;
  }
}

TEST(ObjectBox, AutoFollowsTheObjectWithTheMargin) {
  Config c;
  c.scene.object = writeBoxObj("wide_auto", 1.45, 1.04, 0.30).string();
  c.scene.object_scale = "none";
  c.scene.table_size_x = 2.0;
  c.scene.table_size_y = 2.0;
  c.map.object_box_auto = true;
  const Scene scene = buildScene(c, kData);
  const Config r = resolveObjectBox(c, scene);
  const Aabb object = scene.object.bounds();
  const Aabb& w = r.map.object_box;
  const double m = autoObjectBoxMargin(object, c.map.resolution);
  EXPECT_NEAR(m, 0.25 * 1.45, 1e-6);  // a quarter of the largest extent
  EXPECT_NEAR(w.min.x(), object.min.x() - m, 1e-9);
  EXPECT_NEAR(w.max.x(), object.max.x() + m, 1e-9);
  EXPECT_NEAR(w.min.y(), object.min.y() - m, 1e-9);
  EXPECT_NEAR(w.max.y(), object.max.y() + m, 1e-9);
  EXPECT_NEAR(w.max.z(), object.max.z() + m, 1e-9);
  EXPECT_NEAR(w.min.z(), c.scene.table_height, 1e-12);  // the bottom is the table top
  EXPECT_TRUE(r.map.object_box_auto);                     // still "auto" when written back
  // A small object: at least two voxels.
  c.scene.object = writeBoxObj("tiny", 0.05, 0.05, 0.05).string();
  const Scene tiny = buildScene(c, kData);
  EXPECT_NEAR(resolveObjectBox(c, tiny).map.object_box.max.z(), tiny.object.bounds().max.z() + 2 * c.map.resolution, 1e-9);
}

TEST(ObjectScale, FitIsTheLargestScaleThatFits) {
  Config c;
  c.scene.object = writeBoxObj("fit", 0.2, 0.1, 0.1).string();
  c.scene.object_scale = "fit";
  const Scene scene = buildScene(c, kData);
  const Aabb box = scene.object.bounds();
  EXPECT_NO_THROW((void)resolveObjectBox(c, scene));
  // The x extent binds: the table top (0.6 m) is narrower than W_box less two voxels (0.76 m).
  EXPECT_NEAR(box.size().x(), 0.6, 1e-6);
  EXPECT_NEAR(box.size().z(), 0.3, 1e-6);
  // A tall object: W_box's height less one voxel binds.
  c.scene.object = writeBoxObj("fit_tall", 0.05, 0.05, 0.5).string();
  const Aabb tall = buildScene(c, kData).object.bounds();
  EXPECT_NEAR(tall.max.z(), c.map.object_box.max.z() - c.map.resolution, 1e-6);
  EXPECT_NO_THROW((void)resolveObjectBox(c, buildScene(c, kData)));
}

}  // namespace
}  // namespace vantage::sim
