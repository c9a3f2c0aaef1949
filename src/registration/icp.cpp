#include "registration/icp.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <string>

#include "core/error.h"

namespace vantage::registration {
namespace {

struct Correspondences {
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  std::size_t count = 0;   // source points with a target point within max_correspondence
  std::size_t planar = 0;  // of those, the ones whose target point has a normal
  double sum_r2 = 0.0;
};

// Matches every source point under `t` and accumulates the point-to-plane normal equations
// for a left increment about `center` (rotation omega, translation tau): residual
// n . (p' + omega x (p' - center) + tau - q). Rotating about the scan's centroid keeps the
// translation increment free of the rotation's lever arm.
Correspondences match(const PointCloud& source, const ObjectCloud& target, const Pose& t, double max_dist,
                      const Vec3& center = Vec3::Zero()) {
  Correspondences c;
  const float max2 = static_cast<float>(max_dist * max_dist);
  const auto& pts = target.points();
  const auto& normals = target.normals();
  for (const Vec3f& ps : source) {
    const Vec3 p = t * ps.cast<double>();
    float d2 = 0.0f;
    const int i = target.nearest(p.cast<float>(), &d2);
    if (i < 0 || d2 > max2) continue;
    ++c.count;
    const Vec3 n = normals[i].cast<double>();
    if (n.squaredNorm() == 0.0) continue;  // no plane estimate: counts for fitness only
    ++c.planar;
    const double r = n.dot(p - pts[i].cast<double>());
    Eigen::Matrix<double, 6, 1> j;
    j.head<3>() = (p - center).cross(n);
    j.tail<3>() = n;
    c.ata.selfadjointView<Eigen::Upper>().rankUpdate(j);
    c.atb += j * r;
    c.sum_r2 += r * r;
  }
  c.ata.triangularView<Eigen::StrictlyLower>() = c.ata.transpose();
  return c;
}

}  // namespace

IcpResult registerPointToPlane(const PointCloud& source, const ObjectCloud& target, const Pose& initial,
                               const RegistrationConfig& config) {
  if (config.max_iterations < 1) {
    throw Error("registration.max_iterations is " + std::to_string(config.max_iterations) + "; need >= 1");
  }
  if (!(config.max_correspondence > 0.0)) {
    throw Error("registration.max_correspondence is " + std::to_string(config.max_correspondence) +
                "; need > 0 (metres)");
  }
  IcpResult result;
  result.transform = initial;
  if (source.empty() || target.size() < 3) return result;

  Pose t = initial;
  bool settled = false;
  for (int it = 1; it <= config.max_iterations; ++it) {
    Vec3 center = Vec3::Zero();
    for (const Vec3f& p : source) center += p.cast<double>();
    center = t * (center / static_cast<double>(source.size()));
    const Correspondences c = match(source, target, t, config.max_correspondence, center);
    if (c.planar < 6) break;
    result.iterations = it;
    // Pseudo-inverse: directions the target leaves unconstrained get no update.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(c.ata);
    const double lmax = eig.eigenvalues().maxCoeff();
    if (!(lmax > 0.0)) break;
    Eigen::Matrix<double, 6, 1> x = Eigen::Matrix<double, 6, 1>::Zero();
    for (int k = 0; k < 6; ++k) {
      const double l = eig.eigenvalues()(k);
      if (l > 1e-9 * lmax) {
        const auto v = eig.eigenvectors().col(k);
        x -= v * (v.dot(c.atb) / l);
      }
    }
    const Vec3 omega = x.head<3>();
    const Vec3 tau = x.tail<3>();
    Pose delta = Pose::Identity();
    const double angle = omega.norm();
    if (angle > 0.0) delta.linear() = Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix();
    delta.translation() = center - delta.linear() * center + tau;
    t = delta * t;
    if (tau.norm() < config.convergence_translation && angle < config.convergence_rotation) {
      settled = true;
      break;
    }
  }

  const Correspondences final_match = match(source, target, t, config.max_correspondence);
  const double fitness = static_cast<double>(final_match.count) / static_cast<double>(source.size());
  if (settled && fitness >= config.min_fitness) {
    result.converged = true;
    result.transform = t;
    result.fitness = fitness;
    result.rmse = final_match.planar > 0 ? std::sqrt(final_match.sum_r2 / static_cast<double>(final_match.planar)) : 0.0;
  } else {
    const Correspondences at_initial = match(source, target, initial, config.max_correspondence);
    result.fitness = static_cast<double>(at_initial.count) / static_cast<double>(source.size());
    result.rmse = at_initial.planar > 0 ? std::sqrt(at_initial.sum_r2 / static_cast<double>(at_initial.planar)) : 0.0;
  }
  return result;
}

}  // namespace vantage::registration
