#include "vantage/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "vantage/core/error.h"
#include "vantage/core/format.h"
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

Eigen::Matrix3d objectUpRotation(const std::string& up) {
  const double h = 0.5 * M_PI;
  if (up == "z") return Eigen::Matrix3d::Identity();
  if (up == "y") return Eigen::AngleAxisd(h, Vec3::UnitX()).toRotationMatrix();    // +y -> +z
  if (up == "-y") return Eigen::AngleAxisd(-h, Vec3::UnitX()).toRotationMatrix();  // -y -> +z
  if (up == "x") return Eigen::AngleAxisd(-h, Vec3::UnitY()).toRotationMatrix();   // +x -> +z
  if (up == "-x") return Eigen::AngleAxisd(h, Vec3::UnitY()).toRotationMatrix();   // -x -> +z
  if (up == "-z") return Eigen::AngleAxisd(M_PI, Vec3::UnitX()).toRotationMatrix();
  throw Error("scene.object_up = '" + up + "' is invalid: allowed z, y, x, -z, -y, -x (the mesh file's axis that points up)");
}

double autoObjectBoxMargin(const Aabb& object_bounds, double resolution) {
  return std::max(0.25 * object_bounds.size().maxCoeff(), 2.0 * resolution);
}

namespace {

/// The largest uniform scale at which an object of extents `e` (at scale 1, already turned),
/// centred in xy at (object_x, object_y) and standing on the table, fits the table top and W_box
/// (or, with an automatic W_box, the workspace's height) with one voxel to spare.
double fitScale(const Vec3& e, const Config& c) {
  const SceneConfig& sc = c.scene;
  const Aabb table = tableBox(sc);
  const double res = c.map.resolution;
  const Vec3 centre(sc.object_x, sc.object_y, 0.0);
  double s = std::numeric_limits<double>::infinity();
  auto limit = [&](double room, double extent) {
    if (extent > 0.0) s = std::min(s, room / extent);
  };
  for (int a = 0; a < 2; ++a) {
    // Half the extent on each side of the centre: room to the nearer edge.
    limit(2.0 * std::min(centre[a] - table.min[a], table.max[a] - centre[a]), e[a]);
    if (!c.map.object_box_auto)
      limit(2.0 * (std::min(centre[a] - c.map.object_box.min[a], c.map.object_box.max[a] - centre[a]) - res), e[a]);
  }
  const double top = c.map.object_box_auto ? c.map.workspace.max.z() : c.map.object_box.max.z();
  limit(top - res - sc.table_height, e.z());
  if (!(s > 0.0) || !std::isfinite(s))
    throw Error("scene.object_scale = fit: the object's centre (scene.object_x = " + std::to_string(sc.object_x) +
                ", scene.object_y = " + std::to_string(sc.object_y) +
                ") leaves no room on the table top or inside map.object_box; move it or enlarge them");
  return s;
}

std::string sizeText(const Vec3& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3g x %.3g x %.3g m", v.x(), v.y(), v.z());
  return buf;
}

std::string footprintText(const Vec3& v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3g x %.3g m", v.x(), v.y());
  return buf;
}

std::string boxText(const Aabb& b) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s, from (%.3g, %.3g, %.3g) to (%.3g, %.3g, %.3g)", sizeText(b.size()).c_str(), b.min.x(),
                b.min.y(), b.min.z(), b.max.x(), b.max.y(), b.max.z());
  return buf;
}

}  // namespace

Scene buildScene(const SceneConfig& config, const std::filesystem::path& data_dir) {
  Config c;
  c.scene = config;
  return buildScene(c, data_dir);
}

Scene buildScene(const Config& full, const std::filesystem::path& data_dir) {
  const SceneConfig& config = full.scene;
  requirePositive("object_height", config.object_height);
  requirePositive("table_size_x", config.table_size_x);
  requirePositive("table_size_y", config.table_size_y);
  requirePositive("table_height", config.table_height);
  requireFinite("object_x", config.object_x);
  requireFinite("object_y", config.object_y);
  requireFinite("object_yaw", config.object_yaw);
  const Eigen::Matrix3d up = objectUpRotation(config.object_up);
  if (config.object_scale != "height" && config.object_scale != "fit" && config.object_scale != "none")
    throw Error("scene.object_scale = '" + config.object_scale + "' is invalid: allowed height, fit, none");

  const TriangleMesh raw = resolveObject(config.object, data_dir);
  // The height along the up axis (the yaw keeps it); the mesh itself is transformed once, by one
  // matrix, so that the default (up z) places it bit for bit as before object_up existed.
  Eigen::Affine3d up_only = Eigen::Affine3d::Identity();
  up_only.rotate(up);
  const double height = transformed(raw, up_only).bounds().size().z();
  if (!(height > 0.0))
    throw Error("scene.object = " + config.object + " is flat (zero height along its up axis, scene.object_up = " +
                config.object_up + "): it cannot stand on the table");

  Eigen::Affine3d scale_rotate = Eigen::Affine3d::Identity();
  scale_rotate.rotate(Eigen::AngleAxisd(config.object_yaw, Vec3::UnitZ()));
  scale_rotate.rotate(up);
  double scale = 1.0;
  if (config.object_scale == "height") {
    scale = config.object_height / height;
  } else if (config.object_scale == "fit") {
    Vec3 extent = transformed(raw, scale_rotate).bounds().size();
    extent.z() = height;
    scale = fitScale(extent, full);
  }
  scale_rotate.scale(scale);
  const TriangleMesh object = transformed(raw, scale_rotate);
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

Config resolveObjectBox(const Config& config, const Scene& scene) {
  Config c = config;
  const Aabb object = scene.object.bounds();
  const double res = c.map.resolution;
  if (c.map.object_box_auto) {
    const double m = autoObjectBoxMargin(object, res);
    Aabb box{object.min - Vec3::Constant(m), object.max + Vec3::Constant(m)};
    box.min.z() = scene.table_height;
    box.min = box.min.cwiseMax(c.map.workspace.min);
    box.max = box.max.cwiseMin(c.map.workspace.max);
    c.map.object_box = box;
  }
  const Aabb& w = c.map.object_box;
  constexpr double kSlack = 1e-6;  // the mesh is single precision
  const bool fits_box = (object.min.head<2>().array() >= w.min.head<2>().array() + res - kSlack).all() &&
                        (object.max.array() <= w.max.array() - res + kSlack).all() && object.min.z() >= w.min.z() - kSlack;
  const std::string keys =
      "change scene.object_height (or scene.object_scale: fit), scene.object_x / scene.object_y, or map.object_box "
      "(or set map.object_box: auto)";
  if (!fits_box)
    throw Error("the object (scene.object = " + c.scene.object + ") placed is " + boxText(object) +
                "; it does not fit W_box (map.object_box" + (c.map.object_box_auto ? ": auto, clipped to map.workspace" : "") +
                ") = " + boxText(w) + " with one voxel (map.resolution = " + formatShortest(res) +
                " m) to spare on every side but the bottom: " + keys);
  const Aabb& t = scene.table_box;
  if ((object.min.head<2>().array() < t.min.head<2>().array() - kSlack).any() ||
      (object.max.head<2>().array() > t.max.head<2>().array() + kSlack).any())
    throw Error("the object (scene.object = " + c.scene.object + ") placed has a footprint of " +
                footprintText(object.size()) + " from (" + formatShortest(object.min.x()) + ", " + formatShortest(object.min.y()) + ") to (" +
                formatShortest(object.max.x()) + ", " + formatShortest(object.max.y()) +
                "), beyond the table top (scene.table_size_x x scene.table_size_y = " + footprintText(t.size()) + ", centred at the origin): change scene.object_height (or "
                "scene.object_scale: fit), scene.object_x / scene.object_y, or scene.table_size_x / scene.table_size_y");
  return c;
}

}  // namespace vantage::sim
