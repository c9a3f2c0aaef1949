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

/// Builds the scene: the object (resolveObject(config.object, data_dir)) is scaled uniformly to
/// object_height, rotated by object_yaw about z, its xy bounding-box centre put at
/// (object_x, object_y) and its lowest point on the table top (z = table_height); the table is a
/// box table_size_x x table_size_y centred at the origin from z = 0 to table_height; the floor a
/// 20 m square at z = 0. Throws vantage::Error naming the scene key for bad values.
Scene buildScene(const SceneConfig& config, const std::filesystem::path& data_dir);

}  // namespace vantage::sim
