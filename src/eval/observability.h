#pragma once
/// @file
/// Which faces of the ground-truth object any range sensor could observe at all (SPEC section
/// 8: the bottom face on the table is excluded from the surface coverage). A mesh's bottom is
/// rarely one flat face on the table: the Stanford bunny's is a cap of small faces 0 - 10 mm
/// above the table, facing it, which no sensor can see. They are found by ray casting.

#include <cstdint>
#include <vector>

#include "vantage/sim/mesh.h"

namespace vantage::eval {

/// Settings of observableFaces().
struct ObservabilityRequest {
  /// A face is observable when some ray from it runs at least this far through free space
  /// (metres): a sensor could stand there; the sensor's minimum range is the natural value.
  double min_free_distance = 0.4;
  /// Rays leave within this angle of the face normal (radians, in (0, pi/2]): surfaces seen only
  /// more obliquely are sampled too sparsely to be reconstructed.
  double max_incidence = 1.3089969389957472;  // 75 degrees
  /// Ray directions per test point (a Fibonacci spiral on the cone of max_incidence).
  int directions = 96;
};

/// Per triangle of `object`: 1 if a ray from one of its test points (the centroid and three
/// points halfway to the corners), on either side of the face (so the winding does not matter),
/// leaves within max_incidence of the normal and
/// travels min_free_distance without meeting `object` or any of `occluders` (e.g. the table and
/// the floor); 0 otherwise. (The inner side of a closed mesh escapes only where the object is
/// thinner than min_free_distance.) Degenerate faces get 0. Deterministic (no random draws).
/// Throws vantage::Error on a non-positive distance, an incidence outside (0, pi/2] or fewer
/// than 1 direction.
std::vector<std::uint8_t> observableFaces(const sim::TriangleMesh& object,
                                          const std::vector<const sim::TriangleMesh*>& occluders,
                                          const ObservabilityRequest& request = {});

}  // namespace vantage::eval
