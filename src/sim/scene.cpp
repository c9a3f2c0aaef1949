#include "vantage/sim/scene.h"

#include <cmath>
#include <string>

#include "vantage/core/error.h"
#include "vantage/core/scene_layout.h"

namespace vantage::sim {
namespace {

void requirePositive(const char* key, double value) {
  if (!(value > 0.0) || !std::isfinite(value))
    throw Error(std::string("scene.") + key + " = " + std::to_string(value) + " is invalid: allowed a finite value > 0 metres");
}

void requireFinite(const char* key, double value) {
  if (!std::isfinite(value)) throw Error(std::string("scene.") + key + " = " + std::to_string(value) + " is invalid: allowed a finite value");
}

}  // namespace

std::vector<std::uint8_t> Scene::objectFacesOnTable(double tolerance) const {
  std::vector<std::uint8_t> on(object.triangles.size(), 0);
  for (std::size_t t = 0; t < on.size(); ++t) {
    const auto c = object.corners(t);
    on[t] = std::abs(c[0].z() - table_height) <= tolerance && std::abs(c[1].z() - table_height) <= tolerance &&
                    std::abs(c[2].z() - table_height) <= tolerance
                ? 1
                : 0;
  }
  return on;
}

Scene buildScene(const SceneConfig& config, const std::filesystem::path& data_dir) {
  requirePositive("object_height", config.object_height);
  requirePositive("table_size_x", config.table_size_x);
  requirePositive("table_size_y", config.table_size_y);
  requirePositive("table_height", config.table_height);
  requireFinite("object_x", config.object_x);
  requireFinite("object_y", config.object_y);
  requireFinite("object_yaw", config.object_yaw);

  const TriangleMesh raw = resolveObject(config.object, data_dir);
  const Aabb raw_box = raw.bounds();
  const double raw_height = raw_box.size().z();
  if (!(raw_height > 0.0))
    throw Error("scene.object = " + config.object + " is flat (zero height along z): it cannot be scaled to scene.object_height");

  Eigen::Affine3d scale_rotate = Eigen::Affine3d::Identity();
  scale_rotate.rotate(Eigen::AngleAxisd(config.object_yaw, Vec3::UnitZ()));
  scale_rotate.scale(config.object_height / raw_height);
  TriangleMesh object = transformed(raw, scale_rotate);
  const Aabb box = object.bounds();
  const Vec3 shift(config.object_x - box.center().x(), config.object_y - box.center().y(), config.table_height - box.min.z());
  Eigen::Affine3d place = Eigen::Affine3d::Identity();
  place.translate(shift);

  Scene scene;
  scene.object = transformed(object, place);
  scene.table_height = config.table_height;
  scene.table_box = tableBox(config);
  Eigen::Affine3d table_place = Eigen::Affine3d::Identity();
  table_place.translate(scene.table_box.center());
  scene.table = transformed(makeBox(scene.table_box.size()), table_place);
  scene.floor = config.floor;
  if (config.floor) {
    const auto h = static_cast<float>(0.5 * kFloorSize);
    scene.floor_mesh.vertices = {{-h, -h, 0.0f}, {h, -h, 0.0f}, {h, h, 0.0f}, {-h, h, 0.0f}};
    scene.floor_mesh.triangles = {{0, 1, 2}, {0, 2, 3}};
  }
  return scene;
}

}  // namespace vantage::sim
