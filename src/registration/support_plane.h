#pragma once
/// @file
/// The support plane (the table top) of one scan, fitted in the frame the scan is expressed in.
/// With positioning error a scan taken at a believed pose puts the table a few millimetres off
/// its known height and tilted by the rotation error, so a fixed height cut leaves table points
/// in the object cloud (which then drag the registration). The fit finds the plane the scan's own
/// table points lie on, within a band that follows the pose uncertainty.

#include <cstddef>

#include "vantage/core/types.h"

namespace vantage::registration {

/// Where to look for the support plane and how precise the points are.
struct SupportPlaneRequest {
  double height = 0.0;  ///< the plane's known height (world z, metres) when the pose is exact
  /// Half-width of the band around `height` that can hold table points (metres): a few sigma of
  /// the vertical error the pose uncertainty gives at the scan's range, plus the range noise.
  double band = 0.01;
  double noise = 0.001;  ///< range noise sigma, metres (the fit's residuals are not below this)
  /// Only points above this footprint (x, y; z ignored) are candidates: the table top.
  Aabb footprint{Vec3(-0.3, -0.3, 0.0), Vec3(0.3, 0.3, 0.0)};
  std::size_t min_points = 100;  ///< fewer candidates than this: not fitted
};

/// A plane n . p = offset with n a unit normal pointing up (n.z > 0).
struct SupportPlane {
  bool fitted = false;  ///< false: too few candidates; normal and offset are the known plane
  Vec3 normal = Vec3::UnitZ();
  double offset = 0.0;
  std::size_t inliers = 0;  ///< points within 3 sigma of the plane at the end
  double sigma = 0.0;       ///< robust sigma of the inliers' distances, metres

  /// Signed distance of `p` above the plane, metres.
  [[nodiscard]] double height(const Vec3& p) const { return normal.dot(p) - offset; }
};

/// Fits the support plane to `points`. Deterministic, no random draws: the candidates (within
/// the band and above the footprint) are binned by height, the densest 5 mm slab (the lowest
/// one among those holding at least half as many points as the densest, so a flat object face
/// above the table is not taken for it) gives the first plane, then principal-component fits
/// over the points within a shrinking distance of the plane (3 robust sigma, at least 3 x noise)
/// refine it, ten rounds at most. Returns the known plane (fitted = false) when fewer than
/// min_points candidates or inliers remain.
SupportPlane fitSupportPlane(const PointCloud& points, const SupportPlaneRequest& request);

}  // namespace vantage::registration
