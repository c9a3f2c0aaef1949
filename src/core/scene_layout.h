#pragma once
/// @file
/// Where the scene's fixed parts are, from the config alone (the simulator builds meshes of them;
/// the robot and the map know them a priori).

#include <vector>

#include "vantage/core/config.h"
#include "vantage/core/types.h"

namespace vantage {

/// The table: table_size_x by table_size_y centred at the origin, from the floor (z = 0) to
/// table_height, metres.
inline Aabb tableBox(const SceneConfig& scene) {
  return {Vec3(-0.5 * scene.table_size_x, -0.5 * scene.table_size_y, 0.0),
          Vec3(0.5 * scene.table_size_x, 0.5 * scene.table_size_y, scene.table_height)};
}

/// The boxes the robot and the partial model know in advance: the table.
inline std::vector<Aabb> knownObstacles(const SceneConfig& scene) {
  return {tableBox(scene)};
}

}  // namespace vantage
