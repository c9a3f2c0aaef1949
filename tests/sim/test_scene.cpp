#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "vantage/core/error.h"
#include "vantage/core/scene_layout.h"
#include "vantage/sim/scene.h"

namespace vantage::sim {
namespace {

const std::filesystem::path kData = std::filesystem::path(VANTAGE_SOURCE_DIR) / "data";

TEST(Scene, PlacesTheObjectOnTheTable) {
  SceneConfig config;
  config.object = "sphere";
  config.object_height = 0.25;
  config.object_x = 0.1;
  config.object_y = -0.05;
  config.table_height = 0.5;
  config.table_size_x = 0.8;
  config.table_size_y = 0.4;
  const Scene scene = buildScene(config, kData);
  const Aabb box = scene.object.bounds();
  EXPECT_NEAR(box.min.z(), 0.5, 1e-6);
  EXPECT_NEAR(box.size().z(), 0.25, 1e-6);
  EXPECT_NEAR(box.center().x(), 0.1, 1e-6);
  EXPECT_NEAR(box.center().y(), -0.05, 1e-6);
  EXPECT_NEAR(scene.table_height, 0.5, 0.0);
  EXPECT_LT((scene.table_box.min - Vec3(-0.4, -0.2, 0.0)).norm(), 1e-12);
  EXPECT_LT((scene.table_box.max - Vec3(0.4, 0.2, 0.5)).norm(), 1e-12);
  EXPECT_LT((scene.table.bounds().min - scene.table_box.min).norm(), 1e-6);
  EXPECT_LT((scene.table.bounds().max - scene.table_box.max).norm(), 1e-6);
  EXPECT_LT((scene.table_box.max - tableBox(config).max).norm(), 1e-12);
  EXPECT_TRUE(scene.floor);
  EXPECT_NEAR(scene.floor_mesh.area(), kFloorSize * kFloorSize, 1e-3);
  EXPECT_NEAR(scene.floor_mesh.bounds().max.z(), 0.0, 0.0);

  config.floor = false;
  EXPECT_TRUE(buildScene(config, kData).floor_mesh.empty());
}

TEST(Scene, YawRotatesAboutZAndFacesOnTable) {
  SceneConfig config;
  config.object = "box";  // unit cube -> 0.3 m cube
  config.object_yaw = 3.14159265358979323846 / 4;
  const Scene scene = buildScene(config, kData);
  const Aabb box = scene.object.bounds();
  EXPECT_NEAR(box.size().x(), 0.3 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(box.size().y(), 0.3 * std::sqrt(2.0), 1e-6);
  EXPECT_NEAR(box.size().z(), 0.3, 1e-6);
  EXPECT_NEAR(box.min.z(), 0.43, 1e-6);
  EXPECT_NEAR(scene.object.area(), 6 * 0.09, 1e-5);  // uniform scale: area scales by s^2
  const auto on_table = scene.objectFacesOnTable();
  int count = 0;
  for (auto f : on_table) count += f;
  EXPECT_EQ(count, 2);  // the two bottom triangles
}

TEST(Scene, RejectsBadValues) {
  SceneConfig config;
  config.object = "sphere";
  config.object_height = 0.0;
  try {
    (void)buildScene(config, kData);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("scene.object_height"), std::string::npos) << e.what();
  }
  config = {};
  config.object = "no/such/file.ply";
  EXPECT_THROW((void)buildScene(config, kData), Error);
}

TEST(Scene, DefaultBunnyScene) {
  if (!std::filesystem::exists(kData / "objects" / "bunny.ply")) GTEST_SKIP() << "data/objects/bunny.ply absent (run scripts/setup.sh)";
  const Scene scene = buildScene(SceneConfig{}, kData);
  const Aabb box = scene.object.bounds();
  EXPECT_NEAR(box.min.z(), 0.43, 1e-6);
  EXPECT_NEAR(box.size().z(), 0.30, 1e-6);
  EXPECT_NEAR(box.center().x(), 0.0, 1e-6);
  EXPECT_NEAR(box.center().y(), 0.0, 1e-6);
  EXPECT_EQ(scene.object.triangles.size(), 3674u);
  // Fits W_box and stands on the table.
  const MapConfig map;
  EXPECT_TRUE(map.object_box.contains(box.min) && map.object_box.contains(box.max));
  EXPECT_GT(box.size().x(), 0.1);
  EXPECT_LT(box.size().x(), 0.6);
}

}  // namespace
}  // namespace vantage::sim
