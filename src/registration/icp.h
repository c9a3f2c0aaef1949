#pragma once
/// @file
/// RegisterTo of the paper's Algorithm 1: point-to-plane ICP of a scan against P_obj.

#include <optional>

#include "vantage/core/config.h"
#include "vantage/core/types.h"
#include "vantage/registration/object_cloud.h"

namespace vantage::registration {

/// Outcome of one registration.
struct IcpResult {
  /// Maps source coordinates into the target frame. Equal to `initial` unless `converged`, so a
  /// rejected registration never moves a scan.
  Pose transform = Pose::Identity();
  /// The correction was accepted: the iterations settled within max_iterations, the fitness
  /// reached min_fitness and the correction lowered the robust cost significantly (see
  /// registerPointToPlane). False also when the initial pose already fits as well as ICP can
  /// tell, which is the right answer when the scan was taken where the robot believed.
  bool converged = false;
  /// The increments fell below the convergence thresholds, or the points moved by less than 5 x
  /// convergence_translation in each of 4 iterations in a row (a limit cycle of micrometres
  /// among a few correspondence sets).
  bool settled = false;
  int iterations = 0;    ///< Gauss-Newton iterations run
  /// Fraction of source points with a target point within max_correspondence, at `transform`.
  double fitness = 0.0;
  /// Root mean square point-to-plane residual over the inlier correspondences, metres (0 if
  /// none), at `transform`.
  double rmse = 0.0;
  /// Truncated quadratic cost (mean of min(r^2, c^2) over the source points matched at either
  /// pose, c = 3 robust sigma of the final residuals; a point unmatched at one pose counts c^2
  /// there) at the initial pose and at the ICP result, m^2. The correction is accepted only if cost_final <= (1 - kMinImprovement)
  /// cost_initial.
  double cost_initial = 0.0;
  double cost_final = 0.0;
  /// Ratio of the smallest to the largest eigenvalue of the final 6x6 normal matrix (rotation
  /// scaled by the scan's radius of gyration): near 0 when the overlap leaves a motion
  /// unconstrained (a sphere rotating about its centre, a plane sliding); with
  /// IcpOptions::planar, that of the three free motions. Directions below
  /// config.min_constraint get no update.
  double constraint = 0.0;
};

/// Smallest relative decrease of the robust cost for a correction to be accepted. Fitting noise
/// alone lowers it by about 6 / N for N correspondences; a real misalignment by far more.
inline constexpr double kMinImprovement = 0.1;
/// Factor by which the correspondence distance shrinks per iteration from start_correspondence.
inline constexpr double kCorrespondenceShrink = 0.7;
/// Largest angle between a source point's normal and its target point's normal for a match,
/// radians (rejects matches across edges and onto the other side of thin parts).
inline constexpr double kMaxNormalAngle = 0.785398163397448;  // 45 degrees

/// How one registration runs beyond the config.
struct IcpOptions {
  /// The first correspondence distance, metres (config.max_correspondence when smaller): it
  /// shrinks by kCorrespondenceShrink per iteration down to config.max_correspondence. Settling
  /// counts only once it is down there; fitness and costs always use config.max_correspondence.
  double start_correspondence = 0.0;
  /// Only the motions that keep world z and the horizontal plane: a rotation about the vertical
  /// and a horizontal translation (the other three are known, e.g. from the table top).
  bool planar = false;
  /// The sensor origin in the source's frame (before `initial`). With it, the source normals are
  /// turned to face it and a match needs the two normals to agree in sign as well (the target's
  /// face their own viewpoints, ObjectCloud::append): a scan of the back of a part thinner than
  /// the correspondence distance is then never paired with its front, which would pull the scan
  /// through the part by its thickness. Without it the normals are compared unoriented.
  std::optional<Vec3> viewpoint;
};

/// Robust point-to-plane ICP. Each iteration matches every transformed source point to its
/// nearest target point within config.max_correspondence (metres), rejects the match if the
/// target point has no normal or the normals (PCA over the 10 nearest source points, and the
/// target's; oriented when IcpOptions::viewpoint is given) differ by more than kMaxNormalAngle, weights the point-to-plane residuals
/// r = n_q . (R p + t - q) by Huber's function with scale 1.345 sigma (sigma = 1.4826 x the
/// median |r|), and solves the weighted linearised least squares for a small rotation about the
/// scan's centroid and a translation; directions the target does not constrain (below
/// config.min_constraint of the largest eigenvalue) are left unchanged; matches whose tangential offset
/// exceeds 2.5 x the median (a scan point past the border of P_obj paired with the border) are
/// dropped. Iterates until the increment is below the convergence thresholds or
/// max_iterations. The result is accepted (`converged`) only when the iterations settled, the
/// fitness reached config.min_fitness and the truncated quadratic cost fell by at least
/// kMinImprovement;
/// otherwise `transform` = `initial`. The initial misalignment must be below the first
/// correspondence distance (IcpOptions). Throws vantage::Error on a bad config
/// (max_iterations < 1, max_correspondence <= 0).
IcpResult registerPointToPlane(const PointCloud& source, const ObjectCloud& target, const Pose& initial,
                               const RegistrationConfig& config, const IcpOptions& options = {});

}  // namespace vantage::registration
