#pragma once
/// @file
/// The simulated ground-truth scene (SPEC section 3): an object standing on a table (a box), on
/// a floor at z = 0.

#include <cstdint>
#include <filesystem>
#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/types.h"
#include "vantage/sim/mesh.h"

namespace vantage::sim {

/// Geometry ids of the scene parts, as reported per ray by the RayCaster and per point in a Scan.
enum SceneGeometry : std::uint8_t {
  kGeometryObject = 0,
  kGeometryTable = 1,
  kGeometryFloor = 2,
  kGeometryNone = 255,  ///< no surface hit
};

struct Scene {
  TriangleMesh object;      ///< the object placed in the world, metres
  TriangleMesh table;       ///< the table box
  TriangleMesh floor_mesh;  ///< the floor square at z = 0 (empty if !floor)
  bool floor = true;
  Aabb table_box;           ///< the table, from z = 0 to table_height (vantage::tableBox)
  double table_height = 0.0;  ///< z of the table top = z of the object's lowest point, metres

  /// Per object triangle: 1 if all three corners lie within `tolerance` metres of the table top
  /// (faces resting on the table that no sensor can see; the evaluation excludes them).
  [[nodiscard]] std::vector<std::uint8_t> objectFacesOnTable(double tolerance = 1e-4) const;
};

/// Edge of the floor square centred at the origin, metres.
inline constexpr double kFloorSize = 20.0;

/// The rotation taking the mesh file's up axis `up` ("z", "y", "x", "-z", "-y", "-x";
/// scene.object_up) to world +z: a proper rotation (determinant +1). Throws vantage::Error
/// naming scene.object_up for any other value.
Eigen::Matrix3d objectUpRotation(const std::string& up);

/// Builds the scene: the object (resolveObject(config.scene.object, data_dir)) is turned so that
/// its up axis (object_up) points along world +z, rotated by object_yaw about z, scaled uniformly
/// (object_scale: to object_height, to fit W_box and the table, or not at all), its xy
/// bounding-box centre put at (object_x, object_y) and its lowest point on the table top
/// (z = table_height); the table is a box table_size_x x table_size_y centred at the origin from
/// z = 0 to table_height; the floor a 20 m square at z = 0. Only "fit" reads config.map (W_box,
/// the resolution; with map.object_box_auto the workspace). Throws vantage::Error naming the
/// scene key for bad values. Whether the object fits is checked by resolveObjectBox().
Scene buildScene(const Config& config, const std::filesystem::path& data_dir);

/// buildScene() with the default map section.
Scene buildScene(const SceneConfig& config, const std::filesystem::path& data_dir);

/// Margin of the automatic W_box (map.object_box: auto) around the placed object, on every side
/// but the bottom (which is the table top), metres: a quarter of the object's largest extent, at
/// least two voxels.
double autoObjectBoxMargin(const Aabb& object_bounds, double resolution);

/// `config` with W_box settled for `scene` (built from it): with map.object_box_auto, object_box
/// becomes the object's bounding box grown by autoObjectBoxMargin() (bottom at the table top),
/// clipped to map.workspace. Then checks that the placed object fits: its bounding box inside
/// object_box with at least one voxel (map.resolution) to spare on every side but the bottom, and
/// its footprint on the table top. Throws vantage::Error naming both sizes and the keys to change.
Config resolveObjectBox(const Config& config, const Scene& scene);

}  // namespace vantage::sim
