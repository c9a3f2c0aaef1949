#pragma once
/// @file
/// A conservative sphere approximation of a triangle mesh, for collision checking of URDF links
/// with mesh collision geometry.
///
/// Every point of every triangle lies inside at least one sphere. The proof is by construction:
/// the triangles are split into pieces (each triangle whole in exactly one piece), and the sphere
/// of a piece has as radius the largest distance from its centre to a vertex of the piece's
/// triangles; a ball is convex, so containing the three corners of a triangle it contains the
/// triangle. The radius is rounded up by a relative 1e-9 so that floating-point rounding of the
/// distances cannot undo it.
///
/// Pieces: triangles longer than the tolerance are first cut by longest-edge bisection (so that
/// one long triangle does not force a large sphere), then the piece with the largest sphere is
/// split in two along the longest side of its vertices' bounding box, at the median of its
/// triangles' centroids, until no radius exceeds the tolerance or the sphere count is reached.
/// Deterministic: the same mesh and request give the same spheres.

#include <array>
#include <cstdint>
#include <vector>

#include "vantage/core/types.h"

namespace vantage::robot {

struct Sphere {
  Vec3 center = Vec3::Zero();  ///< metres
  double radius = 0.0;         ///< metres
};

struct MeshSphereRequest {
  int max_spheres = 32;      ///< at most this many spheres (>= 1)
  double tolerance = 0.01;   ///< split until every radius is at most this, metres (> 0)
  /// Triangles are cut while longer than the tolerance, up to this many in all (after which the
  /// remaining long triangles stay whole; the result is conservative either way).
  std::size_t max_triangles = 200000;
};

struct MeshSphereResult {
  std::vector<Sphere> spheres;
  double max_radius = 0.0;      ///< the largest radius, metres
  std::size_t triangles = 0;    ///< triangles after cutting the long ones
};

/// Spheres containing every triangle of the mesh (vertices in metres; each triangle three indices
/// into `vertices`). Throws vantage::Error for a request out of range or an index out of range;
/// an empty mesh gives no spheres.
MeshSphereResult approximateBySpheres(const std::vector<Vec3>& vertices,
                                      const std::vector<std::array<std::uint32_t, 3>>& triangles,
                                      const MeshSphereRequest& request);

}  // namespace vantage::robot
