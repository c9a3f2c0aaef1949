#pragma once
/// @file
/// RegisterTo of the paper's Algorithm 1: point-to-plane ICP of a scan against P_obj.

#include "core/config.h"
#include "core/types.h"
#include "registration/object_cloud.h"

namespace vantage::registration {

/// Outcome of one registration.
struct IcpResult {
  /// Maps source coordinates into the target frame. Equal to `initial` when not converged,
  /// so a failed registration never moves a scan.
  Pose transform = Pose::Identity();
  /// The increments fell below the convergence thresholds within max_iterations and the
  /// fitness reached min_fitness.
  bool converged = false;
  int iterations = 0;    ///< Gauss-Newton iterations run
  /// Fraction of source points with a target point within max_correspondence, at `transform`.
  double fitness = 0.0;
  /// Root mean square point-to-plane residual over those correspondences, metres (0 if none).
  double rmse = 0.0;
};

/// Point-to-plane ICP: repeatedly matches each transformed source point to its nearest target
/// point within config.max_correspondence (metres) and solves the linearised least squares
/// min sum (n_q . (R p + t - q))^2 for a small rotation and translation (directions the
/// target does not constrain, e.g. sliding along a plane, are left unchanged). The initial
/// misalignment must be below max_correspondence for points to find their partners.
/// Throws vantage::Error on a bad config (max_iterations < 1, max_correspondence <= 0).
IcpResult registerPointToPlane(const PointCloud& source, const ObjectCloud& target, const Pose& initial,
                               const RegistrationConfig& config);

}  // namespace vantage::registration
